"""A serial robot in the viewer: what ``cgalab view --robot`` and ``cgalab.show(chain)`` draw of a
:class:`~cgalab.kinematics.Chain`, in one JSON form that ``web/src/robot.js`` draws for the page and the widget.

The drawing is the chain's own kinematics, read through its public API (``frames``, ``origins``, ``directions``,
``solve``, ``solve_all``): the frame of joint k in the base is J_k = F_{k-1} O_k, with F_k = ``frames(q)[k]`` the
pose of the link after joint k (F_{-1} the identity) and O_k = ``origins[k]``; joint k's origin is J_k's
translation and its axis J_k's rotation of ``directions[k]``. (Joint k turns about, or slides along, that axis, so
the axis is the same before and after its own motion.)

* :meth:`Robot.description`: ``{"name", "base", "tip", "dof", "joints": [{"name", "kind", "link", "lower",
  "upper"}], "home", "reach", "family", "meshes", "urdf"}``. ``lower``/``upper`` are a slider's range: the
  joint's limits, [-pi, pi] for a continuous joint; ``home`` the configuration shown first (the middle of every
  range, or the one :meth:`Robot.load` was given); ``family`` the chain's analytic family (``chain.family``:
  the page then offers the closed form, :func:`analytic`) or None;
  ``reach`` the summed length of the links at home (the page sizes its arrows by it); ``meshes`` maps each mesh
  file the page may load, as the URDF writes it, to its URL on the server, and ``urdf`` is the URDF's text where
  there are any (the page then draws them with urdf-loader), else None.
* :func:`pose`: ``{"q", "points", "axes", "tip"}``: the base origin, every joint origin and the tip's origin
  (dof + 2 points; the links are the segments between consecutive ones), every joint's unit axis and the tip's
  pose (a 4x4 matrix, as rows).
* :func:`analytic`: one branch of ``chain.solve_all`` at a target, swivel and branch, with every branch's
  flags and, for an SRS arm, the swivel intervals and the elbow circle.

Mesh files are those that a link's ``<visual>`` names and that exist: a plain path relative to the URDF's
folder (or absolute, or ``file://``), or ``package://PKG/PATH`` resolved next to the URDF: PATH in the URDF's
folder or one of its two parents when that folder is named PKG (the ROS layout ``PKG/urdf/robot.urdf``), or in
a folder PKG beside any of those. The server serves those files and no others (:data:`MESH_ROUTE` and an
index: a client names no path).
"""

from __future__ import annotations

import contextlib
import functools
import logging
import math
import pathlib
import threading
import xml.etree.ElementTree as ElementTree
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from cgalab.errors import BatchShapeError, ParameterError
from cgalab.kinematics import Chain

#: the route that serves the k-th mesh file of a robot (``MESH_ROUTE + str(k)``)
MESH_ROUTE = "/api/robot/mesh/"
#: the mesh formats the page loads (three.js's STL, COLLADA and OBJ loaders), with their media types
MESH_TYPES = {".stl": "model/stl", ".dae": "model/vnd.collada+xml", ".obj": "model/obj"}
#: a slider's range for a prismatic joint without limits, in metres
PRISMATIC_RANGE = 1.0
#: the inverse kinematics of a drag: few restarts and iterations, so that an answer comes within a second or so
#: even for a target out of reach (the drag sends the next target from where this one left the robot)
IK_SEEDS, IK_ITERATIONS = 2, 60
#: the chain's backend for the viewer's one configuration at a time: interpreted answers a pose in about 10 ms and
#: a solve in 0.1 to 1 s from the first request on, where compiling a chain's kernels costs seconds to minutes per
#: robot and process before the first answer (the compiled kernels pay off on batches, not here)
BACKEND = "interpreted"
LIMIT_SLACK = 1e-9  # how far outside its limits a joint value is still taken (a slider's rounding)


@dataclass(frozen=True)
class Mesh:
    """A mesh file a URDF names: ``filename`` as the URDF writes it, ``path`` the file on disk."""

    filename: str
    path: pathlib.Path

    @property
    def media_type(self) -> str:
        return MESH_TYPES[self.path.suffix.lower()]


@dataclass(frozen=True, eq=False)
class Robot:
    """A chain read from a URDF file with the mesh files it names (:func:`mesh_files`), as the server holds it.

    The description is computed once, when the robot is loaded; ``lock`` serialises the solves (the server
    answers requests in threads).
    """

    chain: Chain
    path: pathlib.Path | None = None
    urdf: str | None = None
    meshes: tuple[Mesh, ...] = ()
    start: tuple[float, ...] | None = None  # the configuration shown first, where not the middle of the ranges
    lock: threading.Lock = field(default_factory=threading.Lock, repr=False)
    _geometry: dict[Any, Any] = field(default_factory=dict, repr=False)  # the last target's, see analytic()

    @classmethod
    def load(cls, path: str | pathlib.Path, base: str | None = None, tip: str | None = None, home: Any = None) -> Robot:
        """The chain from ``base`` to ``tip`` of the URDF file at ``path`` (:meth:`Chain.from_urdf`), shown first
        at the joint values ``home`` (default: the middle of every range, :func:`home`).

        :class:`~cgalab.errors.ParameterError` for a missing or unreadable file, an unknown link, a chain
        without moving joints or a ``home`` that is not one value per joint within its limits, each in one line
        (yourdfpy's own log messages are held back).
        """
        file = pathlib.Path(path)
        with _quiet("yourdfpy"):
            chain = Chain.from_urdf(file, base=base, tip=tip)
        if not chain.dof:
            raise ParameterError(f"the chain from {chain.base!r} to {chain.tip!r} of {file} has no moving joints")
        start = None if home is None else tuple(joint_values(chain, home, "home").tolist())
        text = file.read_text(encoding="utf-8")
        robot = cls(chain, file.resolve(), text, tuple(mesh_files(text, file.resolve().parent)), start)
        robot.description()
        return robot

    def description(self) -> dict[str, Any]:
        """What the page draws and slides (module docstring): with the meshes' URLs and the URDF where there
        are meshes."""
        return self._description

    @functools.cached_property
    def _description(self) -> dict[str, Any]:
        found = description(self.chain)
        if self.start is not None:
            found["home"] = list(self.start)
        if self.meshes:
            found["meshes"] = {mesh.filename: f"{MESH_ROUTE}{k}" for k, mesh in enumerate(self.meshes)}
            found["urdf"] = self.urdf
        return found

    def pose(self, q: Any) -> dict[str, Any]:
        return pose(self.chain, q)

    def solve(self, position: Any, quaternion: Any, q0: Any, position_only: bool = False) -> dict[str, Any]:
        with self.lock:
            return solve(self.chain, position, quaternion, q0, position_only)

    def analytic(
        self, position: Any, quaternion: Any, swivel: float | None = None, branch: int | None = None, q: Any = None
    ) -> dict[str, Any]:
        """:func:`analytic`, with the target's swivel intervals and elbow circle kept for the next request: a
        swivel slider or a branch choice asks again about the same target."""
        target = target_of(position, quaternion)
        key = tuple(np.concatenate(target).tolist())
        with self.lock:
            if key not in self._geometry:
                self._geometry.clear()
                self._geometry[key] = target_geometry(self.chain, *target)
            return analytic(self.chain, *target, swivel, branch, q, geometry=self._geometry[key])


def ranges(chain: Chain) -> np.ndarray:
    """(dof, 2): each joint's slider range, its limits where they are finite; [-pi, pi] for a continuous (or
    unlimited revolute) joint, +-:data:`PRISMATIC_RANGE` metres for an unlimited prismatic one."""
    unlimited = np.array([PRISMATIC_RANGE if kind == "prismatic" else math.pi for kind in chain.kinds])
    low, high = chain.limits[:, 0], chain.limits[:, 1]
    return np.stack([np.where(np.isfinite(low), low, -unlimited), np.where(np.isfinite(high), high, unlimited)], -1)


def home(chain: Chain) -> np.ndarray:
    """The configuration shown first: the middle of every joint's range (0 for a continuous joint)."""
    return ranges(chain).mean(axis=-1)


def description(chain: Chain) -> dict[str, Any]:
    """The chain as the page and the widget draw it (module docstring), without meshes.

    >>> arm = Chain.from_dh([(1.0, 0, 0, 0), (1.0, 0, 0, 0)], names=["shoulder", "elbow"])
    >>> found = description(arm)
    >>> [joint["name"] for joint in found["joints"]], found["reach"]
    (['shoulder', 'elbow'], 2.0)
    """
    low, high = ranges(chain).T
    joints = [
        {"name": name, "kind": kind, "link": link, "lower": float(lo), "upper": float(hi)}
        for name, kind, link, lo, hi in zip(chain.joint_names, chain.kinds, chain.link_names, low, high)
    ]
    points = np.array(pose(chain, home(chain))["points"])
    reach = float(np.linalg.norm(np.diff(points, axis=0), axis=-1).sum())
    return {
        "name": chain.name,
        "base": chain.base,
        "tip": chain.tip,
        "dof": chain.dof,
        "joints": joints,
        "home": home(chain).tolist(),
        "reach": reach,
        "family": chain.family,
        "meshes": {},
        "urdf": None,
    }


def joint_values(chain: Chain, q: Any, name: str = "q") -> np.ndarray:
    """``q`` as (dof,) floats: one finite value per joint, within the joint's limits; a
    :class:`~cgalab.errors.BatchShapeError` or :class:`~cgalab.errors.ParameterError` naming the joint otherwise."""
    try:
        values = np.asarray(q, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be {chain.dof} numbers, one per joint") from None
    if values.shape != (chain.dof,):
        raise BatchShapeError(
            f"{name} must have {chain.dof} values, one per joint ({', '.join(chain.joint_names)})"
            f", got shape {values.shape}"
        )
    low, high = chain.limits.T
    for k, value in enumerate(values):
        if not math.isfinite(value):
            raise ParameterError(f"{name}[{k}] ({chain.joint_names[k]}) is not a finite number")
        if not low[k] - LIMIT_SLACK <= value <= high[k] + LIMIT_SLACK:
            raise ParameterError(
                f"{name}[{k}] = {value:g} is outside the limits [{low[k]:g}, {high[k]:g}] of {chain.joint_names[k]}"
            )
    return np.clip(values, low, high)


def pose(chain: Chain, q: Any) -> dict[str, Any]:
    """The drawing of the chain at joint values ``q`` (module docstring): points, axes and the tip's pose.

    >>> arm = Chain.from_dh([(1.0, 0, 0, 0), (1.0, 0, 0, 0)])       # a planar 2R arm along x
    >>> drawn = pose(arm, [0.0, np.pi / 2])
    >>> (np.round(drawn["points"], 12) + 0.0).tolist()               # base, joint 1, joint 2, tip
    [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]
    >>> drawn["axes"]
    [[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]]
    """
    q = joint_values(chain, q)
    frames = chain.frames(q, backend=BACKEND).matrix  # (dof + 1, 4, 4): the link after each joint, then the tip
    before = np.concatenate([np.eye(4)[None], frames[:-2]])  # F_{k-1} for every joint k
    joints = before @ chain.origins[: chain.dof]  # J_k = F_{k-1} O_k
    axes = np.einsum("kij,kj->ki", joints[:, :3, :3], chain.directions)
    axes /= np.linalg.norm(axes, axis=-1, keepdims=True)
    points = np.concatenate([np.zeros((1, 3)), joints[:, :3, 3], frames[-1:, :3, 3]])
    return {"q": q.tolist(), "points": _clean(points), "axes": _clean(axes), "tip": _clean(frames[-1])}


def solve(chain: Chain, position: Any, quaternion: Any, q0: Any, position_only: bool = False) -> dict[str, Any]:
    """Inverse kinematics from the page: ``chain.solve((position, quaternion), q0=q0)``, its answer and the pose
    it leads to: ``{"q", "success", "position_error", "orientation_error", "iterations", "pose"}``.

    ``quaternion`` (w, x, y, z) is normalised (a zero one is refused); ``q0`` must be within the limits. The
    solver starts at ``q0`` and restarts at most :data:`IK_SEEDS` times (seeded: the same request, the same
    answer); out of reach, ``success`` is False and ``q`` the nearest configuration found.

    >>> arm = Chain.from_dh([(1.0, 0, 0, 0), (1.0, 0, 0, 0)])
    >>> found = solve(arm, [1.0, 1.0, 0.0], [1, 0, 0, 0], [0.1, 0.1], position_only=True)
    >>> found["success"], (np.round(found["pose"]["tip"], 9)[:3, 3] + 0.0).tolist()
    (True, [1.0, 1.0, 0.0])
    """
    q0 = joint_values(chain, q0, "q0")
    result = chain.solve(
        target_of(position, quaternion),
        q0=q0,
        position_only=bool(position_only),
        seeds=IK_SEEDS,
        max_iterations=IK_ITERATIONS,
        rng=0,
        backend=BACKEND,
    )
    q = np.clip(result.q, *chain.limits.T)
    return {
        "q": q.tolist(),
        "success": bool(result.success),
        "position_error": float(result.position_error),
        "orientation_error": float(result.orientation_error),
        "iterations": int(result.iterations),
        "pose": pose(chain, q),
    }


def analytic(
    chain: Chain,
    position: Any,
    quaternion: Any,
    swivel: float | None = None,
    branch: int | None = None,
    q: Any = None,
    geometry: tuple[Any, Any] | None = None,
) -> dict[str, Any]:
    """The closed-form inverse kinematics of a robot of a known family (``chain.family``: "srs", the iiwa's
    shoulder, revolute elbow and spherical wrist; "spherical_wrist"; "ur"), for the page's target, swivel slider
    and branch selector: ``chain.solve_all`` at the target pose (thesis ch. 7: the elbow on the circle of two
    spheres, turned by the swivel angle about the shoulder-wrist line).

    The answer: ``{"family", "branches", "branch", "swivel", "reachable", "valid", "q", "outside", "pose",
    "intervals", "circle", "elbow"}``: the eight branches' names, which one is answered, the swivel angle it was
    solved at (None for a family without one), each branch's reachable and valid flags (valid: reachable and
    within the joint limits), the branch's joint values (None where it cannot reach the target), the names of
    the joints they put outside their limits, the drawing at them (:func:`pose`; None unless the branch is
    valid: a page never draws a pose the robot cannot take), and for "srs" the feasible swivel intervals of every
    branch (``chain.swivel_intervals``: (start, end) in [0, 2 pi), start > end through 0), the elbow circle
    (``{"center", "normal", "radius", "reference"}``, ``chain.elbow_circle``) and the elbow's point on it at the
    swivel, else None.

    ``swivel`` (radians, taken modulo 2 pi) and ``branch`` (0 to 7) where given; otherwise from ``q``, the
    configuration the robot is in: the swivel of its elbow (``chain.swivel``) and the branch nearest to it, so
    that switching to the analytic IK does not move the robot. Without either, the library's default swivel and
    the first valid branch (else the first reachable one). ``geometry``: the target's
    :func:`target_geometry`, where it was computed already.
    """
    if chain.family is None:
        raise ParameterError(
            f"{chain.name} has no closed-form inverse kinematics (chain.family is None): its "
            "target is solved numerically (chain.solve)"
        )
    target = target_of(position, quaternion)
    current = None if q is None else joint_values(chain, q)
    intervals, circle = geometry if geometry is not None else target_geometry(chain, *target)
    srs = chain.family == "srs"
    if srs and swivel is None and current is not None:
        swivel = float(chain.swivel(current))
    if swivel is not None:
        swivel = float(swivel) % (2 * math.pi)
    found = chain.solve_all(target, swivel=swivel if srs else None, backend=BACKEND)
    reachable, valid = np.asarray(found.reachable, bool), np.asarray(found.valid, bool)
    if branch is None:
        branch = nearest_branch(found.q, reachable, valid, current)
    elif not 0 <= branch < len(found.branches):
        raise ParameterError(
            f"branch must be one of 0 to {len(found.branches) - 1} ({', '.join(found.branches)}), got {branch}"
        )
    values = np.asarray(found.q, dtype=float)[branch]
    low, high = chain.limits.T
    solved = bool(reachable[branch]) and bool(np.all(np.isfinite(values)))
    outside = [
        name
        for name, x, lo, hi in zip(chain.joint_names, values, low, high)
        if solved and not lo - LIMIT_SLACK <= x <= hi + LIMIT_SLACK
    ]
    at = None if found.swivel is None or not srs else float(found.swivel)
    elbow = None
    if circle is not None and at is not None:
        ref, normal = np.array(circle["reference"]), np.array(circle["normal"])
        elbow = _clean(
            np.array(circle["center"]) + circle["radius"] * (math.cos(at) * ref + math.sin(at) * np.cross(normal, ref))
        )
    return {
        "family": found.family,
        "branches": list(found.branches),
        "branch": int(branch),
        "swivel": at,
        "reachable": reachable.tolist(),
        "valid": valid.tolist(),
        "q": _clean(values) if solved else None,
        "outside": outside,
        "pose": pose(chain, np.clip(values, low, high)) if valid[branch] and solved else None,
        "intervals": intervals,
        "circle": circle,
        "elbow": elbow,
    }


def target_geometry(
    chain: Chain, position: np.ndarray, quaternion: np.ndarray
) -> tuple[list[list[list[float]]] | None, dict[str, Any] | None]:
    """What depends on the target alone, for an "srs" robot: the feasible swivel intervals of each branch (as
    [start, end] lists) and the elbow circle as JSON; (None, None) for another family. A target the elbow
    cannot reach has no circle (None)."""
    if chain.family != "srs":
        return None, None
    target = (position, quaternion)
    intervals = [[[float(start), float(end)] for start, end in branch] for branch in chain.swivel_intervals(target)]
    found = chain.elbow_circle(target)
    if not np.isfinite(found.radius):  # NaN: the wrist is out of reach, no elbow circle
        return intervals, None
    return intervals, {
        "center": _clean(found.center),
        "normal": _clean(found.normal),
        "radius": float(found.radius),
        "reference": _clean(found.reference),
    }


def nearest_branch(q: np.ndarray, reachable: np.ndarray, valid: np.ndarray, current: np.ndarray | None) -> int:
    """The branch to answer when the page names none: among the valid branches (else the reachable ones) the
    one whose joint values are nearest to ``current`` (the largest joint's move), or the first of them; 0 when
    none reaches.

    >>> q = np.array([[0.0, 1.0], [0.0, -1.0], [np.nan, np.nan]])
    >>> nearest_branch(q, np.array([True, True, False]), np.array([True, True, False]), np.array([0.1, -0.8]))
    1
    """
    for allowed in (valid, reachable):
        candidates = np.flatnonzero(allowed)
        if candidates.size:
            if current is None:
                return int(candidates[0])
            moves = np.abs(np.asarray(q, dtype=float)[candidates] - current).max(axis=-1)
            return int(candidates[int(np.nanargmin(moves))])
    return 0


def target_of(position: Any, quaternion: Any) -> tuple[np.ndarray, np.ndarray]:
    """A target pose from the page: ``position`` 3 finite numbers, ``quaternion`` (w, x, y, z) 4, normalised (a
    zero one is refused), as the chain's solvers take it."""
    position = _vector(position, 3, "position")
    quaternion = _vector(quaternion, 4, "quaternion")
    norm = float(np.linalg.norm(quaternion))
    if norm < 1e-9:
        raise ParameterError("the quaternion (w, x, y, z) must not be zero")
    return position, quaternion / norm


def mesh_files(urdf: str, folder: pathlib.Path) -> list[Mesh]:
    """The mesh files of ``urdf`` (its text; ``folder`` the URDF's) that exist and the page can load, each once
    (the module docstring says how a name is resolved). A URDF that is not well-formed XML names none."""
    try:
        root = ElementTree.fromstring(urdf)
    except ElementTree.ParseError:
        return []
    found: dict[str, Mesh] = {}
    for mesh in root.iterfind("./link/visual/geometry/mesh"):
        filename = mesh.get("filename", "")
        if filename in found or pathlib.PurePath(filename).suffix.lower() not in MESH_TYPES:
            continue
        path = next((p for p in _candidates(filename, folder) if p.is_file()), None)
        if path is not None:
            found[filename] = Mesh(filename, path.resolve())
    return list(found.values())


def _candidates(filename: str, folder: pathlib.Path) -> Iterator[pathlib.Path]:
    """Where a mesh named ``filename`` may be, in order (module docstring)."""
    if filename.startswith("package://"):
        package, _, rest = filename.removeprefix("package://").partition("/")
        if not package or not rest:
            return
        for near in [folder, *folder.parents][:3]:
            if near.name == package:
                yield near / rest
            yield near / package / rest
    else:
        yield folder / filename.removeprefix("file://")  # an absolute path stays itself


def _vector(value: Any, length: int, name: str) -> np.ndarray:
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        array = np.full(0, np.nan)
    if array.shape != (length,) or not np.all(np.isfinite(array)):
        raise ParameterError(f"{name} must be {length} finite numbers, got {value!r}")
    return array


def _clean(array: np.ndarray) -> list[Any]:
    """An array as nested lists of floats, without negative zeros (the JSON the page reads)."""
    return (np.asarray(array, dtype=float) + 0.0).tolist()


@contextlib.contextmanager
def _quiet(logger: str) -> Iterator[None]:
    """Hold back a library's log messages (yourdfpy logs a parse error before raising it: the error says it)."""
    log = logging.getLogger(logger)  # its modules' loggers (yourdfpy.urdf) take its level
    level = log.level
    log.setLevel(logging.CRITICAL + 1)
    try:
        yield
    finally:
        log.setLevel(level)


__all__ = [
    "MESH_ROUTE",
    "Mesh",
    "Robot",
    "analytic",
    "description",
    "home",
    "joint_values",
    "mesh_files",
    "nearest_branch",
    "pose",
    "ranges",
    "solve",
    "target_geometry",
    "target_of",
]
