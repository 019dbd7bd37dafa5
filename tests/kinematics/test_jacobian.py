"""Chain.jacobian against pinocchio in its three reference frames, and against finite differences of forward()."""

from __future__ import annotations

import numpy as np
import pytest
from robot_models import ROBOTS, TIPS, load

from cgalab.errors import BatchShapeError, CGAError, ParameterError
from cgalab.kinematics import Chain

pin = pytest.importorskip("pinocchio")
pytest.importorskip("yourdfpy")

BACKENDS = ("interpreted", "numpy", "c")
# every frame interpreted and compiled to NumPy (the traced graph the C build emits), and in C the frame of the
# IK (each frame is a kernel of its own, built in seconds: a C build of each frame of each robot would cost a
# minute of the suite for what the NumPy run of the same graph and the emitter's own tests already check)
CASES = [(frame, backend) for frame in ("local", "local_world_aligned", "world") for backend in BACKENDS
         if backend != "c" or frame == "local_world_aligned"]
FRAMES = {"world": pin.WORLD, "local": pin.LOCAL, "local_world_aligned": pin.LOCAL_WORLD_ALIGNED}

SLIDER = """<robot name="slider">
  <link name="a"/><link name="b"/><link name="c"/><link name="d"/><link name="e"/>
  <joint name="slide" type="prismatic"><parent link="a"/><child link="b"/>
    <origin xyz="0.1 0.2 0.3" rpy="0.3 -0.2 0.7"/><axis xyz="1 1 0"/>
    <limit lower="-0.5" upper="0.25" effort="10" velocity="1"/></joint>
  <joint name="spin" type="continuous"><parent link="b"/><child link="c"/>
    <origin xyz="0 0.5 0" rpy="0 1.2 0"/><axis xyz="0 0.6 0.8"/></joint>
  <joint name="lift" type="prismatic"><parent link="c"/><child link="d"/>
    <origin xyz="0.2 0 0.1" rpy="0 0 0.4"/><axis xyz="0 0 1"/>
    <limit lower="-0.3" upper="0.3" effort="10" velocity="1"/></joint>
  <joint name="flange" type="fixed"><parent link="d"/><child link="e"/>
    <origin xyz="0 0 0.2" rpy="0.1 0 0"/></joint>
</robot>"""


@pytest.fixture(scope="module", params=sorted(TIPS))
def robot(request):
    """(chain, 1000 configurations, pinocchio's tip Jacobians of them by frame name)."""
    chain, model, data, tip = load(request.param)
    q = chain.random(1000, np.random.default_rng(16))
    reference = {}
    for name, frame in FRAMES.items():
        reference[name] = np.array([pin.computeFrameJacobian(model, data, entry, tip, frame) for entry in q])
    return chain, q, reference


def _world_by_differences(chain, q, h=1e-6):
    """The world Jacobian from central differences of forward(): dT T^-1 = [[w x, v], [0, 0]] per joint."""
    out = np.zeros((6, chain.dof))
    inverse = np.linalg.inv(chain.forward(q).matrix)
    for k in range(chain.dof):
        step = np.zeros(chain.dof)
        step[k] = h
        d = (chain.forward(q + step).matrix - chain.forward(q - step).matrix) / (2 * h)
        s = d @ inverse
        out[:3, k] = s[:3, 3]
        out[3:, k] = (s[2, 1], s[0, 2], s[1, 0])
    return out


@pytest.mark.parametrize("frame, backend", CASES)
def test_jacobian_agrees_with_pinocchio_batched(robot, frame, backend):
    chain, q, reference = robot
    jacobian = chain.jacobian(q, frame=frame, backend=backend)
    assert jacobian.shape == (1000, 6, chain.dof)
    np.testing.assert_allclose(jacobian, reference[frame], atol=1e-10, rtol=0)
    stacked = chain.jacobian(q.reshape(4, 250, chain.dof), frame=frame, backend=backend)  # any leading shape
    assert stacked.shape == (4, 250, 6, chain.dof)
    np.testing.assert_allclose(stacked.reshape(1000, 6, chain.dof), reference[frame], atol=1e-10, rtol=0)


@pytest.mark.parametrize("frame, backend", CASES)
def test_jacobian_agrees_with_pinocchio_one_at_a_time(robot, frame, backend):
    """The first 200 of the 1000 configurations, one call each (a call costs ~0.5 ms: the batched test above
    covers all 1000)."""
    chain, q, reference = robot
    single = np.array([chain.jacobian(entry, frame=frame, backend=backend) for entry in q[:200]])
    assert single.shape == (200, 6, chain.dof)
    np.testing.assert_allclose(single, reference[frame][:200], atol=1e-10, rtol=0)


def test_world_jacobian_agrees_with_differences_of_forward(robot):
    chain, q, reference = robot
    for entry in q[:5]:
        np.testing.assert_allclose(chain.jacobian(entry), _world_by_differences(chain, entry), atol=1e-8, rtol=0)


def test_frames_are_related_by_the_tip_pose(robot):
    chain, q, reference = robot
    pose = chain.forward(q)
    world, aligned, local = (chain.jacobian(q, frame=f) for f in ("world", "local_world_aligned", "local"))
    np.testing.assert_allclose(aligned[:, 3:], world[:, 3:], atol=1e-13)  # one angular part
    # the linear part moved from the base origin to the tip: v_t = v_0 + w x t
    np.testing.assert_allclose(aligned[:, :3], world[:, :3] + np.cross(world[:, 3:], pose.position[:, :, None],
                                                                       axis=1), atol=1e-13)
    rotation = pose.matrix[:, :3, :3]
    for part in (slice(0, 3), slice(3, 6)):
        np.testing.assert_allclose(local[:, part], np.swapaxes(rotation, 1, 2) @ aligned[:, part], atol=1e-13)


@pytest.mark.parametrize("backend", BACKENDS)
def test_prismatic_and_continuous_joints_by_differences(backend):
    chain = Chain.from_urdf(SLIDER)
    assert chain.kinds == ("prismatic", "continuous", "prismatic")
    q = chain.random(6, 4)
    jacobian = chain.jacobian(q, backend=backend)
    for entry, mine in zip(q, jacobian):
        np.testing.assert_allclose(mine, _world_by_differences(chain, entry), atol=1e-8, rtol=0)
    # a prismatic column is its world direction, no angular part; the first one does not move with q
    np.testing.assert_allclose(jacobian[:, 3:, [0, 2]], 0.0, atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(jacobian[:, :3, [0, 2]], axis=1), 1.0, atol=1e-14)
    np.testing.assert_allclose(jacobian[:, :, 0], np.broadcast_to(jacobian[0, :, 0], (6, 6)), atol=1e-15)
    model = pin.buildModelFromXML(SLIDER)  # and pinocchio agrees on all three frames
    data = model.createData()
    tip = model.getFrameId("e")
    for name, frame in FRAMES.items():
        # pinocchio holds a continuous joint's angle as (cos q, sin q)
        config = [[slide, np.cos(spin), np.sin(spin), lift] for slide, spin, lift in q]
        expected = [pin.computeFrameJacobian(model, data, np.array(entry), tip, frame) for entry in config]
        np.testing.assert_allclose(chain.jacobian(q, frame=name, backend=backend), expected, atol=1e-10, rtol=0)


def test_bad_frames_and_shapes_are_named():
    chain = Chain.from_urdf(ROBOTS / "ur5.urdf")
    with pytest.raises(ParameterError, match="frame must be one of") as caught:
        chain.jacobian(np.zeros(6), frame="LOCAL")
    assert isinstance(caught.value, CGAError) and "'LOCAL'" in str(caught.value)
    with pytest.raises(BatchShapeError, match=r"\(\.\.\., 6\)"):
        chain.jacobian(np.zeros((3, 7)))
    with pytest.raises(BatchShapeError, match=r"\(\.\.\., 6\)"):
        chain.jacobian(0.5)
    with pytest.raises(ParameterError, match="non-finite"):
        chain.jacobian(np.full(6, np.inf))
    with pytest.raises(ParameterError, match="backend"):
        chain.jacobian(np.zeros(6), backend="gpu")


def test_compiled_jacobian_is_cached_per_frame():
    chain = Chain.from_urdf(ROBOTS / "iiwa14.urdf")
    q = chain.random(3, 0)
    chain.jacobian(q, frame="local", backend="numpy")
    kernel = chain.kernel(("jacobian", "local", chain.dof), "numpy")
    chain.jacobian(q, frame="local", backend="numpy")
    assert chain.kernel(("jacobian", "local", chain.dof), "numpy") is kernel
    assert chain.kernel(("jacobian", "world", chain.dof), "numpy") is not kernel
