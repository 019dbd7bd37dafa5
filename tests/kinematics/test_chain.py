"""Serial chains from URDF and DH tables: forward kinematics against pinocchio, limits, errors."""

from __future__ import annotations

import sys

import numpy as np
import pytest
from robot_models import ROBOTS, TIPS, load

from cgalab import cga
from cgalab.errors import BatchShapeError, CGAError, MissingDependencyError, NotSupportedError, ParameterError
from cgalab.kinematics import Chain, Pose

pin = pytest.importorskip("pinocchio")
pytest.importorskip("yourdfpy")

BACKENDS = ("interpreted", "numpy", "c")
PI2 = np.pi / 2

# The same robots as DH tables, rows (a, alpha, d, theta).
# Franka's documented modified (Craig) table, the flange 0.107 along z and the hand's -pi/4 about z as the tool.
PANDA_DH = [(0, 0, 0.333, 0), (0, -PI2, 0, 0), (0, PI2, 0.316, 0), (0.0825, PI2, 0, 0),
            (-0.0825, -PI2, 0.384, 0), (0, PI2, 0, 0), (0.088, PI2, 0, 0)]
PANDA_TOOL = np.array([[np.cos(-np.pi / 4), -np.sin(-np.pi / 4), 0, 0], [np.sin(-np.pi / 4), np.cos(-np.pi / 4), 0, 0],
                       [0, 0, 1, 0.107], [0, 0, 0, 1]])
# Universal Robots' published classic DH parameters of the UR5
UR5_DH = [(0, PI2, 0.089159, 0), (-0.425, 0, 0, 0), (-0.39225, 0, 0, 0), (0, PI2, 0.10915, 0),
          (0, -PI2, 0.09465, 0), (0, 0, 0.0823, 0)]
# Corke's classic DH table of the PUMA 560 (Corke and Armstrong-Helouvry, ICRA 1994; roboticstoolbox-python 1.5.0's
# models.DH.Puma560, with its pedestal d1 = 26.45 in), the source of examples/robots/puma560.urdf
PUMA560_DH = [(0, PI2, 0.67183, 0), (0.4318, 0, 0, 0), (0.0203, -PI2, 0.15005, 0), (0, PI2, 0.4318, 0),
              (0, -PI2, 0, 0), (0, 0, 0, 0)]
# KUKA's published classic DH parameters of the LBR iiwa 14 R820 to its flange (d1 = 0.36, d3 = 0.42, d5 = 0.4,
# d7 = 0.126; a = 0), the numbers that examples/robots/iiwa14.urdf's link lengths add up to
IIWA14_DH = [(0, -PI2, 0.36, 0), (0, PI2, 0, 0), (0, PI2, 0.42, 0), (0, -PI2, 0, 0), (0, -PI2, 0.4, 0),
             (0, PI2, 0, 0), (0, 0, 0.126, 0)]
# Each robot's published table: (rows, modified, tool). Between the URDF and the DH chain, derived by hand and checked
# by test_dh_and_urdf_agree: no base transform, no joint offsets, all joint signs +1 (for each robot the URDF's
# joint axes at q = 0 are the DH z axes, same sense, each joint origin on its DH axis, and both zero poses are the
# same pose), and the tool is the published flange/hand transform (only the Panda's: 0.107 along z and -pi/4
# about z, given to from_dh as tool=).
DH_TABLES = {"panda": (PANDA_DH, True, PANDA_TOOL), "ur5": (UR5_DH, False, None),
             "puma560": (PUMA560_DH, False, None), "iiwa14": (IIWA14_DH, False, None)}


def _x_turn(a, alpha):
    """Tx(a) Rx(alpha), the part of a DH step along x (the two commute)."""
    c, s = np.cos(alpha), np.sin(alpha)
    return np.array([[1.0, 0, 0, a], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]])


def _as_modified(rows, tool=None):
    """A classic table as the modified (Craig) table of the same chain, with the tool that makes them equal.

    Classic: T = prod_i Rz(q_i + theta_i) Tz(d_i) [Tx(a_i) Rx(alpha_i)] tool. Regrouping the products, each x step
    [Tx(a_i) Rx(alpha_i)] opens the next modified row, Rx(alpha_i) Tx(a_i) Rz(theta_{i+1}) Tz(d_{i+1}) Rz(q_{i+1})
    (Rz(q + theta) Tz(d) = Rz(theta) Tz(d) Rz(q)): modified row i = (a_{i-1}, alpha_{i-1}, d_i, theta_i) with
    a_0 = alpha_0 = 0, and the last x step moves into the tool: Tx(a_n) Rx(alpha_n) tool."""
    rows = np.asarray(rows, dtype=float)
    shifted = np.column_stack([np.r_[0.0, rows[:-1, 0]], np.r_[0.0, rows[:-1, 1]], rows[:, 2], rows[:, 3]])
    return shifted, _x_turn(*rows[-1, :2]) @ (np.eye(4) if tool is None else tool)


def _as_classic(rows, tool=None):
    """A modified table as the classic table of the same chain (the inverse of :func:`_as_modified`); its first
    x step (a_0, alpha_0) would be a base transform, which from_dh has not, so it must be zero."""
    rows = np.asarray(rows, dtype=float)
    assert np.allclose(rows[0, :2], 0.0), "a_0, alpha_0 would need a base transform"
    shifted = np.column_stack([np.r_[rows[1:, 0], 0.0], np.r_[rows[1:, 1], 0.0], rows[:, 2], rows[:, 3]])
    return shifted, tool


@pytest.fixture(scope="module", params=sorted(TIPS))
def robot(request):
    """(name, chain, pinocchio model, its data, frame id of the tip, 1000 configurations, their tip matrices)."""
    chain, model, data, tip = load(request.param)
    q = chain.random(1000, np.random.default_rng(15))
    reference = []
    for entry in q:
        pin.forwardKinematics(model, data, entry)
        pin.updateFramePlacements(model, data)
        reference.append(data.oMf[tip].homogeneous.copy())
    return request.param, chain, model, data, q, np.array(reference)


@pytest.mark.parametrize("backend", BACKENDS)
def test_forward_agrees_with_pinocchio_batched(robot, backend):
    name, chain, model, data, q, reference = robot
    pose = chain.forward(q, backend=backend)
    assert isinstance(pose, Pose) and pose.matrix.shape == (1000, 4, 4) and pose.position.shape == (1000, 3)
    np.testing.assert_allclose(pose.matrix, reference, atol=1e-10, rtol=0)
    np.testing.assert_allclose(pose.position, reference[:, :3, 3], atol=1e-10, rtol=0)
    # the quaternion is pinocchio's up to the sign of q (w >= 0 here)
    theirs = np.array([pin.Quaternion(r).coeffs() for r in reference[:, :3, :3]])[:, [3, 0, 1, 2]]
    theirs *= np.where(theirs[:, :1] < 0, -1.0, 1.0)
    np.testing.assert_allclose(pose.quaternion, theirs, atol=1e-10, rtol=0)


def test_forward_agrees_with_pinocchio_one_at_a_time(robot):
    name, chain, model, data, q, reference = robot
    matrices = np.array([chain.forward(entry).matrix for entry in q])
    np.testing.assert_allclose(matrices, reference, atol=1e-10, rtol=0)


@pytest.fixture(scope="module")
def link_frames(robot):
    """pinocchio's pose of every link of the chain (after each joint, then the tip) for the robot's 1000
    configurations, (1000, dof + 1, 4, 4)."""
    name, chain, model, data, q, reference = robot
    ids = [model.getFrameId(link) for link in chain.link_names]
    out = []
    for entry in q:
        pin.forwardKinematics(model, data, entry)
        pin.updateFramePlacements(model, data)
        out.append([data.oMf[k].homogeneous for k in ids])
    return np.array(out)


@pytest.mark.parametrize("backend", BACKENDS)
def test_frames_agree_with_pinocchio(robot, link_frames, backend):
    name, chain, model, data, q, reference = robot
    if backend == "c" and name != "ur5":
        pytest.skip("the C build of frames (seconds a robot) is checked on ur5; the others run its NumPy emission")
    frames = chain.frames(q, backend=backend)
    assert frames.matrix.shape == (1000, chain.dof + 1, 4, 4)
    np.testing.assert_allclose(frames.matrix, link_frames, atol=1e-10, rtol=0)


def test_batch_shapes_and_motor(robot):
    name, chain, model, data, q, reference = robot
    pose = chain.forward(q[:12].reshape(3, 4, chain.dof))
    assert pose.motor.batch_shape == (3, 4) and pose.quaternion.shape == (3, 4, 4)
    np.testing.assert_allclose(pose.matrix.reshape(12, 4, 4), reference[:12], atol=1e-10, rtol=0)
    np.testing.assert_allclose(cga.to_matrix4(pose.motor), pose.matrix)
    moved = cga.down(cga.apply(pose.motor, cga.point([0.0, 0, 0])))  # the motor moves the origin to the tip
    np.testing.assert_allclose(moved, pose.position, atol=1e-12)


@pytest.mark.parametrize("name", sorted(DH_TABLES))
@pytest.mark.parametrize("backend", BACKENDS)
def test_dh_and_urdf_agree(name, backend):
    if backend == "c" and name != "puma560":
        pytest.skip("the C build of a DH chain is checked on the PUMA 560; the others run its NumPy emission")
    rows, modified, tool = DH_TABLES[name]
    from_urdf = Chain.from_urdf(ROBOTS / f"{name}.urdf")
    from_dh = Chain.from_dh(rows, modified=modified, tool=tool, limits=from_urdf.limits)
    q = from_urdf.random(1000, 7)
    np.testing.assert_allclose(from_dh.forward(q, backend=backend).matrix, from_urdf.forward(q, backend=backend).matrix,
                               atol=1e-12, rtol=0)


@pytest.mark.parametrize("name", sorted(DH_TABLES))
def test_classic_and_modified_tables_agree_link_by_link(name):
    """The published table and its conversion to the other convention (classic to modified Craig, or back) give
    the URDF's tip pose, and every link's frame in each description is the URDF link's frame moved by one fixed
    transform (the frames differ, the bodies are the same): C_k = DH_k(0)^-1 URDF_k(0), URDF_k(q) = DH_k(q) C_k."""
    rows, modified, tool = DH_TABLES[name]
    from_urdf = Chain.from_urdf(ROBOTS / f"{name}.urdf")
    converted = _as_classic(rows, tool) if modified else _as_modified(rows, tool)
    chains = [Chain.from_dh(rows, modified=modified, tool=tool),
              Chain.from_dh(converted[0], modified=not modified, tool=converted[1])]
    q = from_urdf.random(1000, 8)
    reference = from_urdf.frames(q, backend="interpreted").matrix
    zero = from_urdf.frames(np.zeros(from_urdf.dof), backend="interpreted").matrix
    for chain in chains:
        fixed = np.linalg.inv(chain.frames(np.zeros(chain.dof), backend="interpreted").matrix) @ zero
        np.testing.assert_allclose(fixed[-1], np.eye(4), atol=1e-12)  # the tips coincide: no tool left over
        np.testing.assert_allclose(chain.frames(q, backend="interpreted").matrix @ fixed, reference, atol=1e-12,
                                   rtol=0)
    np.testing.assert_allclose(chains[1].jacobian(q), from_urdf.jacobian(q), atol=1e-12, rtol=0)


def test_names_limits_and_random():
    chain = Chain.from_urdf((ROBOTS / "panda.urdf").read_text())  # the XML text works as well as a path
    assert chain.dof == 7 and chain.joint_names == tuple(f"panda_joint{k}" for k in range(1, 8))
    assert (chain.base, chain.tip, chain.name) == ("panda_link0", "panda_hand", "panda")
    assert chain.link_names[-2:] == ("panda_link7", "panda_hand")
    assert chain.limits.shape == (7, 2) and chain.limits[3].tolist() == [-3.0718, -0.0698]
    assert chain.velocity_limits[0] == 2.175 and chain.effort_limits[-1] == 12
    q = chain.random(10_000, 0)
    assert q.shape == (10_000, 7)
    assert np.all(q >= chain.limits[:, 0]) and np.all(q <= chain.limits[:, 1])
    assert chain.random((2, 3), 0).shape == (2, 3, 7)
    np.testing.assert_array_equal(chain.random(5, 1), chain.random(5, 1))  # seeded
    with pytest.raises(ValueError):
        chain.limits[0, 0] = 1.0  # immutable


def test_axes_are_lines_in_the_parent_frame():
    chain = Chain.from_urdf(ROBOTS / "iiwa14.urdf")
    origin = chain.origins[:-1, :3, 3]
    direction = np.einsum("kij,kj->ki", chain.origins[:-1, :3, :3], chain.directions)
    for step in (0.0, 1.0):
        on_line = cga.point(origin + step * direction) | chain.axes  # P . L = 0 for P on the standard line L
        assert np.all(on_line.coefficient_norm() < 1e-12)


def test_compiled_kernel_is_cached_per_chain():
    chain = Chain.from_urdf(ROBOTS / "ur5.urdf")
    q = chain.random(3, 0)
    chain.forward(q, backend="numpy")
    kernel = chain.kernel("forward", "numpy")
    chain.forward(q, backend="numpy")
    assert chain.kernel("forward", "numpy") is kernel
    assert Chain.from_urdf(ROBOTS / "ur5.urdf")._kernels == {}


PRISMATIC = """<robot name="slider">
  <link name="a"/><link name="b"/><link name="c"/><link name="d"/>
  <joint name="slide" type="prismatic"><parent link="a"/><child link="b"/>
    <origin xyz="0.1 0.2 0.3" rpy="0.3 -0.2 0.7"/><axis xyz="1 1 0"/>
    <limit lower="-0.5" upper="0.25" effort="10" velocity="1"/></joint>
  <joint name="spin" type="continuous"><parent link="b"/><child link="c"/>
    <origin xyz="0 0.5 0" rpy="0 1.2 0"/><axis xyz="0 0.6 0.8"/></joint>
  <joint name="flange" type="fixed"><parent link="c"/><child link="d"/>
    <origin xyz="0 0 0.2" rpy="0.1 0 0"/></joint>
</robot>"""


def _rpy(r, p, y):
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return rz @ ry @ rx


def _frame(xyz, rpy):
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = _rpy(*rpy), xyz
    return m


def _about(axis, angle):
    k = np.asarray(axis) / np.linalg.norm(axis)
    cross = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    m = np.eye(4)
    m[:3, :3] = np.eye(3) + np.sin(angle) * cross + (1 - np.cos(angle)) * cross @ cross  # Rodrigues
    return m


@pytest.mark.parametrize("backend", BACKENDS)
def test_prismatic_and_continuous_joints_against_matrices(backend):
    chain = Chain.from_urdf(PRISMATIC)
    assert chain.kinds == ("prismatic", "continuous") and chain.tip == "d"
    assert chain.limits[1].tolist() == [-np.inf, np.inf] and chain.limits[0].tolist() == [-0.5, 0.25]
    q = chain.random(200, 3)
    assert np.all(np.abs(q[:, 1]) <= np.pi)  # random() draws an unbounded joint in [-pi, pi]
    expected = []
    for slide, spin in q:
        slide_by = np.eye(4)
        slide_by[:3, 3] = slide * np.array([1, 1, 0]) / np.sqrt(2)
        expected.append(_frame([0.1, 0.2, 0.3], [0.3, -0.2, 0.7]) @ slide_by @ _frame([0, 0.5, 0], [0, 1.2, 0])
                        @ _about([0, 0.6, 0.8], spin) @ _frame([0, 0, 0.2], [0.1, 0, 0]))
    np.testing.assert_allclose(chain.forward(q, backend=backend).matrix, expected, atol=1e-12, rtol=0)


def _urdf(joints: str, links: str = "a b c") -> str:
    return f"<robot name='r'>{''.join(f'<link name={chr(34)}{n}{chr(34)}/>' for n in links.split())}{joints}</robot>"


def _joint(name, kind, parent, child, extra=""):
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/><axis xyz="0 0 1"/>'
            f'<limit lower="-1" upper="1" effort="1" velocity="1"/>{extra}</joint>')


@pytest.mark.parametrize("xml, error, words", [
    (_urdf(_joint("j1", "revolute", "a", "b") + _joint("j2", "revolute", "b", "c", '<mimic joint="j1"/>')),
     NotSupportedError, "mimic"),
    (_urdf(_joint("j1", "floating", "a", "b") + _joint("j2", "revolute", "b", "c")), NotSupportedError, "floating"),
    (_urdf(_joint("j1", "planar", "a", "b") + _joint("j2", "revolute", "b", "c")), NotSupportedError, "planar"),
    (_urdf(_joint("j1", "revolute", "a", "b") + _joint("j2", "revolute", "a", "c")), ParameterError, "branches"),
])
def test_unsupported_urdf_features_are_named(xml, error, words):
    with pytest.raises(error, match=words) as caught:
        Chain.from_urdf(xml)
    assert isinstance(caught.value, CGAError)


def test_bad_base_tip_and_files():
    xml = _urdf(_joint("j1", "revolute", "a", "b") + _joint("j2", "revolute", "a", "c"))
    assert Chain.from_urdf(xml, tip="c").joint_names == ("j2",)  # naming the tip picks one branch
    with pytest.raises(ParameterError, match="not below the base"):
        Chain.from_urdf(xml, base="b", tip="c")
    with pytest.raises(ParameterError, match="not a link"):
        Chain.from_urdf(xml, tip="elbow")
    with pytest.raises(ParameterError, match="no URDF file"):
        Chain.from_urdf(ROBOTS / "missing.urdf")


def test_missing_yourdfpy_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "yourdfpy", None)  # import yourdfpy raises ImportError
    with pytest.raises(MissingDependencyError, match=r"cgalab\[robots\]"):
        Chain.from_urdf(ROBOTS / "ur5.urdf")


def test_bad_configurations_and_tables():
    chain = Chain.from_dh(UR5_DH)
    with pytest.raises(BatchShapeError, match=r"\(\.\.\., 6\)"):
        chain.forward(np.zeros((3, 5)))
    with pytest.raises(ParameterError, match="non-finite"):
        chain.forward(np.full(6, np.nan))
    with pytest.raises(ParameterError, match="backend"):
        chain.forward(np.zeros(6), backend="gpu")
    with pytest.raises(BatchShapeError, match="DH table"):
        Chain.from_dh([(0, 0, 0)])


def test_one_configuration_per_call_is_the_batch_answer_bit_for_bit_and_its_errors_are_kept(monkeypatch):
    """Once a chain's kernel is built, one configuration per call runs through its CPython entry point: the bits of
    the same configuration in a batch of one; NaN, a list, out=, CGALAB_BACKEND still take the general path."""
    chain = Chain.from_urdf(ROBOTS / "panda.urdf")
    q = chain.random(30, 3)
    for what in ("forward", "frames"):
        for i in range(30):
            one, batch = getattr(chain, what)(q[i], backend="c"), getattr(chain, what)(q[i:i + 1], backend="c")
            assert np.array_equal(one.matrix, batch.matrix[0]) and np.array_equal(one.coefficients, batch.coefficients[0])
            assert np.all(one.motor.isclose(batch.motor[0])) and one.shape == batch.shape[1:]
        assert chain._kernels.get(("entry", what)) is not None or jit_headers_missing()
    with pytest.raises(ParameterError, match="non-finite"):
        chain.forward(np.full(7, np.nan), backend="c")
    assert np.array_equal(chain.forward(list(q[0]), backend="c").matrix, chain.forward(q[0], backend="c").matrix)
    out = chain.forward(q[1], backend="c")
    assert chain.forward(q[2], backend="c", out=out) is out and np.array_equal(out.matrix, chain.forward(q[2]).matrix)
    monkeypatch.setenv("CGALAB_BACKEND", "interpreted")
    interpreted = chain.forward(q[3])
    assert interpreted._coefficients is None  # the engine's motor: the variable is obeyed, the shortcut not taken
    assert np.allclose(interpreted.matrix, chain.forward(q[3], backend="c").matrix, atol=1e-12)


def jit_headers_missing() -> bool:
    from cgalab.compiler import jit

    return jit.python_includes() is None


def test_solve_all_writes_into_an_earlier_answer():
    """Chain.solve_all(out=) hands out= to the analytic solver (whose own tests check its checks)."""
    chain = Chain.from_urdf(ROBOTS / "puma560.urdf")
    targets = chain.forward(chain.random(50, 4), backend="c").matrix
    earlier = chain.solve_all(targets[::-1], backend="c")
    again = chain.solve_all(targets, backend="c", out=earlier)
    assert again is earlier
    assert np.array_equal(again.q, chain.solve_all(targets, backend="c").q, equal_nan=True)
