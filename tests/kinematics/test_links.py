"""Jacobians of every link (not only the tip) against pinocchio, the Pose record, and the compiled IK step against
the same step interpreted."""

from __future__ import annotations

import numpy as np
import pytest
from robot_models import TIPS, load

from cgalab import cga
from cgalab.errors import BatchShapeError, ParameterError
from cgalab.kinematics import Pose, ik

pin = pytest.importorskip("pinocchio")
pytest.importorskip("yourdfpy")

FRAMES = {"world": pin.WORLD, "local": pin.LOCAL, "local_world_aligned": pin.LOCAL_WORLD_ALIGNED}


@pytest.fixture(scope="module", params=sorted(TIPS))
def robot(request):
    return load(request.param)


@pytest.mark.parametrize("backend", ["interpreted", "numpy"])
def test_every_link_jacobian_agrees_with_pinocchio(robot, backend):
    """Interpreted for every link; compiled (the NumPy emitter: each link and frame is a kernel of its own, and
    the C builds of the tip's run in test_jacobian) for the middle one."""
    chain, model, data, _ = robot
    q = chain.random(100, np.random.default_rng(4))
    links = chain.link_names[:-1] if backend == "interpreted" else [chain.link_names[chain.dof // 2]]
    for link in links:
        k, frame_id = chain.link_index(link), model.getFrameId(link)
        for name, frame in FRAMES.items():
            ours = chain.jacobian(q, frame=name, link=link, backend=backend)
            theirs = np.array([pin.computeFrameJacobian(model, data, entry, frame_id, frame) for entry in q])
            np.testing.assert_allclose(ours, theirs, atol=1e-10, rtol=0, err_msg=f"{link} {name}")
            assert not ours[..., k + 1:].any()  # the joints after the link do not move it


def test_the_tip_is_the_last_link(robot):
    chain = robot[0]
    q = chain.random(5, 1)
    np.testing.assert_array_equal(chain.jacobian(q, link=chain.tip), chain.jacobian(q))
    with pytest.raises(ParameterError, match="is not a link of the chain"):
        chain.jacobian(q, link="no_such_link")


def test_pose_readings_agree(robot):
    chain = robot[0]
    q = chain.random((3, 4), 2)
    pose = chain.forward(q)  # compiled: coefficients and matrix from the kernel
    assert isinstance(pose, Pose) and pose.shape == (3, 4) and pose.coefficients.shape == (3, 4, 8)
    np.testing.assert_allclose(cga.to_matrix4(pose.motor), pose.matrix, atol=1e-14)
    again = Pose(pose.motor)  # from the motor: its matrix computed by pose_matrix on arrays
    np.testing.assert_allclose(again.matrix, pose.matrix, atol=1e-14)
    np.testing.assert_allclose(again.quaternion, pose.quaternion, atol=1e-14)
    frames = chain.frames(q)
    assert frames.shape == (3, 4, chain.dof + 1)
    np.testing.assert_allclose(frames.matrix[..., -1, :, :], pose.matrix, atol=1e-14)
    with pytest.raises(ParameterError, match="one of them"):
        Pose()


@pytest.mark.parametrize("position_only", [False, True])
def test_the_compiled_step_is_the_interpreted_step(robot, position_only):
    """ik.step traced and iterated in C (carry) against the same function on NumPy arrays."""
    chain = robot[0]
    rng = np.random.default_rng(3)
    n = 70  # more than one block of the C loop
    goal = chain.forward(chain.random(n, rng))
    position, rotor = goal.position, goal.quaternion
    q = chain.random(n, rng)
    compiled, interpreted = ik._Steps(chain, position_only, "c"), ik._Steps(chain, position_only, "interpreted")
    e = interpreted.errors(q, position, rotor)
    np.testing.assert_allclose(compiled.errors(q, position, rotor), e, atol=1e-12)
    lam = np.full(n, ik.LAMBDA0)
    for a, b in zip(compiled.run(4, q, e, lam, position, rotor), interpreted.run(4, q, e, lam, position, rotor)):
        np.testing.assert_allclose(a, b, rtol=1e-8, atol=1e-10)


@pytest.mark.parametrize("backend", ["interpreted", "c"])
def test_forward_and_frames_write_into_an_earlier_pose(robot, backend):
    """out=: the arrays of an earlier result are written, not new ones (issue 17's "no allocation you didn't ask
    for"); a pose of another batch shape, or not a Pose, is refused naming the problem."""
    chain = robot[0]
    q = chain.random(300, np.random.default_rng(9))
    for what in ("forward", "frames"):
        call = getattr(chain, what)
        earlier = call(q[::-1].copy(), backend=backend)
        motor, matrix = earlier.coefficients, earlier.matrix
        again = call(q, backend=backend, out=earlier)
        assert again is earlier and again.coefficients is motor and again.matrix is matrix
        fresh = call(q, backend=backend)
        np.testing.assert_array_equal(again.matrix, fresh.matrix)
        np.testing.assert_allclose(again.motor.values, fresh.motor.values, atol=1e-15)
        with pytest.raises(BatchShapeError, match="shape"):
            call(q[:10], backend=backend, out=earlier)
        with pytest.raises(ParameterError, match="Pose"):
            call(q, backend=backend, out=matrix)
