"""The robot-kinematics libraries that benchmarks/robots.py measures beside cgalab's Chain, each built from the same
URDF file (examples/robots) and wrapped in one :class:`Peer` record of plain callables; and the analytic IK that
benchmarks/analytic_ik.py measures beside ``chain.solve_all`` (:class:`AnalyticPeer`: rtb's ``ikine_a`` of the
PUMA 560, :func:`rtb_puma_analytic`).

* roboticstoolbox-python (rtb): its URDF reader (``URDF_read``) and the robot's ETS from the base to the tip link
  (its C++ kinematics): ``ets.fkine(q)`` per call and on a (n, dof) batch, ``ets.jacob0(q)`` (the base frame's axes
  at the tip: pinocchio's LOCAL_WORLD_ALIGNED), ``ets.ik_LM(Tep, q0, tol, joint_limits=True)`` (Levenberg-Marquardt
  with random restarts within the limits).
* pygafro: reads its own YAML description, not URDF, so the URDF's joints (origins, axes, limits) are written into
  that format (JSON is YAML), plus one fixed joint with the identity at the tip as its end-effector joint (the
  y component of a revolute axis written negated, as pygafro 1.3.5 reads it: :func:`_gafro_axis`); ``getEEMotor(q).toTransformationMatrix()`` and ``getEEGeometricJacobian(q)`` (twists in the base frame:
  pinocchio's WORLD) per call. It has no IK solver.
* ikpy: ``Chain.from_urdf_file`` from the base link, its fixed joints inactive; ``forward_kinematics`` per call and
  ``inverse_kinematics_frame(target, q0, orientation_mode="all")`` (SciPy least squares within the joint bounds,
  one start per call).

A library that cannot be imported is left out with a note (:func:`peers`); none of them is a cgalab dependency
(the ``bench`` extra installs them).
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from importlib.metadata import version

import numpy as np


@dataclass(frozen=True)
class Peer:
    """One library's kinematics of one robot; a callable is None where the library has no such function."""

    library: str
    version: str
    fk: Callable[[np.ndarray], np.ndarray]  #: one configuration (dof,) -> tip matrix (4, 4)
    fk_batch: Callable[[np.ndarray], object] | None  #: (n, dof) -> the library's batch result
    fk_batch_matrices: Callable[[object], np.ndarray] | None  #: that result -> (n, 4, 4)
    jacobian: Callable[[np.ndarray], object] | None  #: one configuration -> the library's Jacobian
    jacobian_rows: Callable[[object], np.ndarray] | None  #: that Jacobian -> (6, dof), rows (linear; angular)
    jacobian_frame: str | None  #: the pinocchio frame of those rows: "world" or "local_world_aligned"
    ik: Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, bool]] | None  #: (target (4, 4), q0) -> (q, own flag)
    ik_call: str = ""  #: how the IK is called, for the report


def rtb(urdf: str, chain) -> Peer:
    """roboticstoolbox-python's ETS of the chain, read by its own URDF reader."""
    import roboticstoolbox
    from roboticstoolbox.models.URDF.URDFRobot import URDF_read

    links, name, _ = URDF_read(os.path.abspath(urdf))
    robot = roboticstoolbox.Robot(links, name=name)
    ets = robot.ets(start=chain.base, end=chain.tip)
    if ets.n != chain.dof:
        raise ValueError(f"rtb's ETS of {name} has {ets.n} joints, the chain {chain.dof}")

    def ik(target: np.ndarray, q0: np.ndarray) -> tuple[np.ndarray, bool]:
        solution = ets.ik_LM(target, q0=q0, tol=1e-10, joint_limits=True)
        return np.asarray(solution.q, dtype=float), bool(solution.success)

    return Peer("rtb", version("roboticstoolbox-python"), lambda q: ets.fkine(q).A, ets.fkine,
                lambda result: np.asarray(result.A), ets.jacob0, np.asarray, "local_world_aligned", ik,
                "ets.ik_LM(Tep, q0, tol=1e-10, joint_limits=True) (its defaults: 30 iterations, 100 searches)")


def _quaternion(rotation: np.ndarray) -> dict:
    """(w, x, y, z) of a rotation matrix (Shepperd's method, the largest of the four squares first)."""
    m = rotation
    traces = [m[0, 0] + m[1, 1] + m[2, 2], m[0, 0] - m[1, 1] - m[2, 2], -m[0, 0] + m[1, 1] - m[2, 2],
              -m[0, 0] - m[1, 1] + m[2, 2]]
    k = int(np.argmax(traces))
    s = 2.0 * np.sqrt(1.0 + traces[k])
    if k == 0:
        q = (s / 4, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s)
    elif k == 1:
        q = ((m[2, 1] - m[1, 2]) / s, s / 4, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s)
    elif k == 2:
        q = ((m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, s / 4, (m[1, 2] + m[2, 1]) / s)
    else:
        q = ((m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, s / 4)
    return dict(zip("wxyz", map(float, q)))


def _gafro_axis(joint) -> list[float]:
    """A joint's axis as pygafro 1.3.5 reads it: a revolute joint of description axis (x, y, z) turns about
    (x, -y, z) there (measured: a URDF joint about +y or -y turned the wrong way, one about x or z did not, an
    oblique one about its mirror image), so the y component is written negated; fixed joints have none."""
    if joint.type == "fixed":
        return [0.0, 0.0, 0.0]
    x, y, z = map(float, joint.axis)
    return [x, -y, z] if joint.type in ("revolute", "continuous") else [x, y, z]


def gafro_description(urdf: str, tip: str) -> tuple[dict, str]:
    """The URDF's joints and links in pygafro's description format, and the name of its end-effector joint (a
    fixed joint with the identity added below ``tip``). No inertia: kinematics only."""
    import yourdfpy

    robot = yourdfpy.URDF.load(urdf, build_scene_graph=False, load_meshes=False).robot
    joints, parent_joint = {}, {}
    for joint in robot.joints:
        origin = np.eye(4) if joint.origin is None else np.asarray(joint.origin, dtype=float)
        entry = {"type": joint.type, "name": joint.name, "parent_link": joint.parent, "child_link": joint.child,
                 "transform": {"translation": dict(zip("xyz", map(float, origin[:3, 3]))),
                               "rotation": _quaternion(origin[:3, :3])},
                 "axis": dict(zip("xyz", _gafro_axis(joint)))}
        if joint.type != "fixed":
            limit = joint.limit
            entry["limits"] = {"lower": float(limit.lower), "upper": float(limit.upper),
                               "velocity": float(limit.velocity), "effort": float(limit.effort)}
        joints[joint.name] = entry
        parent_joint[joint.child] = joint.name
    ee_joint, ee_link = "cgalab_tip_joint", "cgalab_tip"
    joints[ee_joint] = {"type": "fixed", "name": ee_joint, "parent_link": tip, "child_link": ee_link,
                        "transform": {"translation": {"x": 0.0, "y": 0.0, "z": 0.0},
                                      "rotation": {"w": 1.0, "x": 0.0, "y": 0.0, "z": 0.0}},
                        "axis": {"x": 0.0, "y": 0.0, "z": 0.0}}
    parent_joint[ee_link] = ee_joint
    no_mass = {"mass": 0.0, "inertia": dict.fromkeys(("xx", "xy", "yy", "yz", "zz", "xz"), 0.0),
               "origin": {"position": {"x": 0.0, "y": 0.0, "z": 0.0},
                          "orientation": {"w": 1.0, "x": 0.0, "y": 0.0, "z": 0.0}}}
    links = {}
    for name in [link.name for link in robot.links] + [ee_link]:
        entry = {"name": name, "inertial": no_mass}
        below = [j["name"] for j in joints.values() if j["parent_link"] == name]
        if below:
            entry["joints"] = below
        if name in parent_joint:
            entry["parent_joint"] = parent_joint[name]
        links[name] = entry
    roots = [name for name in links if name not in parent_joint]
    return {"system": {"name": robot.name, "root_link": roots[0]}, "joints": joints, "links": links}, ee_joint


def _gafro_rows(twists: list) -> np.ndarray:
    """pygafro's Jacobian (one motor generator B per joint, coefficients on e12, e13, e23, e1i, e2i, e3i) as
    pinocchio's WORLD rows (v; w): v = (B_e1i, B_e2i, B_e3i), w = (B_e23, -B_e13, B_e12) (read off against
    pinocchio, and checked by the benchmark before timing)."""
    g = np.array([np.asarray(t.vector(), dtype=float).ravel() for t in twists]).T
    return np.vstack([g[3:6], g[2], -g[1], g[0]])


def pygafro(urdf: str, chain) -> Peer:
    """pygafro's manipulator of the chain, from the URDF's joints written in its description format."""
    import pygafro as gafro

    if chain.base != _root(urdf):
        raise ValueError("pygafro's manipulator starts at the root link")
    description, ee_joint = gafro_description(urdf, chain.tip)
    with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False) as f:
        json.dump(description, f)
    try:
        manipulator = gafro.createManipulator(f.name, chain.dof, ee_joint)
    finally:
        os.unlink(f.name)
    return Peer("pygafro", version("pygafro"), lambda q: manipulator.getEEMotor(q).toTransformationMatrix(), None,
                None, manipulator.getEEGeometricJacobian, _gafro_rows, "world", None)


def _root(urdf: str) -> str:
    import yourdfpy

    robot = yourdfpy.URDF.load(urdf, build_scene_graph=False, load_meshes=False).robot
    children = {joint.child for joint in robot.joints}
    return next(link.name for link in robot.links if link.name not in children)


def ikpy(urdf: str, chain) -> Peer:
    """ikpy's chain from the base link, its fixed joints (and its origin link) inactive."""
    import logging
    import warnings

    import ikpy.chain

    logging.getLogger("ikpy").setLevel(logging.ERROR)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the first read, without a mask, warns about the fixed links
        links = ikpy.chain.Chain.from_urdf_file(urdf, base_elements=[chain.base]).links
    mask = [link.joint_type in ("revolute", "prismatic") for link in links]
    mask[0] = False  # ikpy's origin link
    model = ikpy.chain.Chain.from_urdf_file(urdf, base_elements=[chain.base], active_links_mask=mask)
    if sum(mask) != chain.dof:
        raise ValueError(f"ikpy's chain has {sum(mask)} active joints, the chain {chain.dof}")
    zeros = np.zeros(len(links))

    def fk(q: np.ndarray) -> np.ndarray:
        return model.forward_kinematics(model.active_to_full(q, zeros))

    def ik(target: np.ndarray, q0: np.ndarray) -> tuple[np.ndarray, bool]:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            full = model.inverse_kinematics_frame(target, initial_position=model.active_to_full(q0, zeros),
                                                  orientation_mode="all", tol=1e-12)
        return model.active_from_full(full), False

    return Peer("ikpy", version("ikpy"), fk, None, None, None, None, None, ik,
                'chain.inverse_kinematics_frame(T, q0, orientation_mode="all", tol=1e-12) (one start)')


@dataclass(frozen=True)
class AnalyticPeer:
    """One library's closed-form IK of one robot: the configuration of one named branch per call."""

    library: str
    version: str
    configs: tuple[str, ...]  #: the library's names of the branches it can be asked for
    #: (target (4, 4), config) -> (q (dof,), own flag); (targets (n, 4, 4), config) -> (q (n, dof), all flags)
    ik: Callable[[np.ndarray, str], tuple[np.ndarray, bool]]
    ik_call: str = ""  #: how the IK is called, for the report


def rtb_puma_analytic(chain, check: int = 100) -> AnalyticPeer:
    """rtb's hand-written PUMA 560 solution (Paul and Zhang 1986), ``models.DH.Puma560().ikine_a(T, config)``,
    config one of the 8 strings l/r (shoulder), u/d (elbow), n/f (wrist not flipped / flipped).

    The URDF of ``chain`` (examples/robots/puma560.urdf) is written from that model's classic DH table, pedestal
    included, with no base or tool transform (its comment), so a target of the chain is a target of rtb's model
    as it is: that is checked here (rtb's ``fkine`` against ``chain.forward`` on ``check`` random configurations
    within the limits, 1e-9), and a model that differs (a base or tool set, another table) raises ValueError.
    ``ikine_a`` ignores the joint limits and reports success when its answer reaches the target to its own
    residual (0.5 e^T e <= 1e-6, e the 6-vector of the angle-axis error)."""
    import roboticstoolbox

    robot = roboticstoolbox.models.DH.Puma560()
    if robot.n != chain.dof:
        raise ValueError(f"rtb's Puma560 has {robot.n} joints, the chain {chain.dof}")
    q = chain.random(check, np.random.default_rng(0))
    error = np.abs(np.array([robot.fkine(e).A for e in q]) - chain.forward(q, backend="numpy").matrix).max()
    if error > 1e-9:
        raise ValueError(f"rtb's Puma560 differs from the chain {chain.name!r} by {error:.1e} (> 1e-9)")

    def ik(target: np.ndarray, config: str) -> tuple[np.ndarray, bool]:
        solution = robot.ikine_a(target, config=config)
        return np.asarray(solution.q, dtype=float), bool(solution.success)

    configs = tuple(a + b + c for a in "lr" for b in "ud" for c in "nf")
    return AnalyticPeer("rtb", version("roboticstoolbox-python"), configs, ik,
                        "models.DH.Puma560().ikine_a(T, config) (config l/r, u/d, n/f; no joint limits)")


LIBRARIES = {"rtb": rtb, "pygafro": pygafro, "ikpy": ikpy}


def peers(urdf: str, chain, notes: dict[str, str]) -> list[Peer]:
    """Every library's :class:`Peer` for the robot of ``urdf``. A library whose import fails is skipped from then
    on, the reason kept in ``notes`` under its name; one that cannot model this robot is skipped for it, the
    reason under "library/robot" (the benchmark prints the notes)."""
    out = []
    for library, build in LIBRARIES.items():
        if library in notes:
            continue
        try:
            out.append(build(str(urdf), chain))
        except ImportError as error:
            notes[library] = f"skipped: import failed ({error})"
        except Exception as error:  # a library's own error types: the robot is left out for it, with the reason
            notes[f"{library}/{chain.name}"] = f"skipped: {type(error).__name__}: {error}"
    return out
