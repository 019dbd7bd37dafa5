"""Chain.solve: batched damped-least-squares IK on Panda, UR5, iiwa14 and PUMA 560, checked independently through
forward()."""

from __future__ import annotations

import numpy as np
import pytest
from robot_models import ROBOTS, TIPS

from cgalab.errors import BatchShapeError, ParameterError
from cgalab.kinematics import Chain, IKResult

pytest.importorskip("yourdfpy")

# The least share of 200 random reachable targets solved to 1e-10 within the limits, by robot. The PUMA 560 is
# a 6R arm with a spherical wrist: each pose has two wrist solutions (q4, q5, q6 and q4 + pi, -q5, q6 + pi) for
# each arm solution, and its asymmetric joint-4 range (-110..170 deg) often puts one of the two beyond the limit.
# The targets it misses are such: the solver ends with q4 at 170 deg, on its way to the flipped wrist, a few mm
# from the target (the 3 misses of these 200: goal q4 0.18, 0.77, -0.15 rad, whose partners q4 + pi are out of
# range). Measured: 98.5 % of these 200 with the default 20 seeds, 99.6 % of 1000, 100 % of 1000 with seeds=100.
LEAST_SUCCESS = {"puma560": 0.98}


@pytest.fixture(scope="module", params=sorted(TIPS))
def chain(request):
    return Chain.from_urdf(str(ROBOTS / f"{request.param}.urdf"))


def _within(chain, q):
    return np.all((q >= chain.limits[:, 0]) & (q <= chain.limits[:, 1]), axis=-1)


def _reached(chain, q, target):
    """Position (m) and orientation (rad) errors of forward(q) to target matrices, computed from the matrices."""
    reached = chain.forward(q).matrix
    position = np.linalg.norm(reached[..., :3, 3] - target[..., :3, 3], axis=-1)
    relative = np.swapaxes(target[..., :3, :3], -1, -2) @ reached[..., :3, :3]
    orientation = np.linalg.norm(relative - np.eye(3), axis=(-2, -1)) / np.sqrt(2)  # 2 sin(a/2) ~ a
    return position, orientation


def test_random_reachable_targets(chain):
    target = chain.forward(chain.random(200, np.random.default_rng(7))).matrix
    result = chain.solve(target, rng=np.random.default_rng(8))
    assert isinstance(result, IKResult)
    assert result.q.shape == (200, chain.dof) and result.success.shape == (200,)
    assert result.success.mean() >= LEAST_SUCCESS.get(chain.name, 0.99), result.success.mean()
    assert np.all(_within(chain, result.q))
    position, orientation = _reached(chain, result.q[result.success], target[result.success])
    assert position.max() <= 1e-9 and orientation.max() <= 1e-9
    assert np.all(result.position_error[result.success] <= 1e-10)
    assert np.all(result.orientation_error[result.success] <= 1e-10)
    assert np.all(result.iterations >= 1)


def test_position_only_and_batch_shape(chain):
    target = chain.forward(chain.random((4, 5), np.random.default_rng(9))).matrix
    result = chain.solve(target, position_only=True, rng=1)
    assert result.q.shape == (4, 5, chain.dof) and result.success.shape == (4, 5)
    assert result.success.all()
    position = np.linalg.norm(chain.forward(result.q).position - target[..., :3, 3], axis=-1)
    assert position.max() <= 1e-9
    assert np.all(_within(chain, result.q))


def test_unreachable_target(chain):
    target = np.eye(4)
    target[:3, 3] = (5.0, 0.0, 0.5)
    result = chain.solve(target, seeds=2, rng=3)
    assert result.success.shape == () and not result.success
    assert np.all(np.isfinite(result.q)) and _within(chain, result.q)
    assert result.position_error > 3.0


def test_target_forms_agree():
    chain = Chain.from_urdf(str(ROBOTS / "ur5.urdf"))
    pose = chain.forward(chain.random(6, np.random.default_rng(11)))
    q0 = chain.random(6, np.random.default_rng(12))
    answers = [chain.solve(form, q0, rng=5) for form in (pose.matrix, pose, (pose.position, pose.quaternion))]
    for other in answers[1:]:
        assert np.allclose(other.q, answers[0].q, atol=1e-8)
        assert np.array_equal(other.success, answers[0].success)
    assert answers[0].success.all()


def test_bad_inputs_raise():
    chain = Chain.from_urdf(str(ROBOTS / "ur5.urdf"))
    good = chain.forward(np.zeros(chain.dof)).matrix
    with pytest.raises(BatchShapeError, match="target"):
        chain.solve(np.eye(3))
    nan = good.copy()
    nan[0, 3] = np.nan
    with pytest.raises(ParameterError, match="target"):
        chain.solve(nan)
    skew = good.copy()
    skew[:3, :3] *= 1.01
    with pytest.raises(ParameterError, match="rotation"):
        chain.solve(skew)
    with pytest.raises(ParameterError, match="quaternion"):
        chain.solve((np.zeros(3), np.array([2.0, 0, 0, 0])))
    with pytest.raises(BatchShapeError, match="target position"):
        chain.solve((np.zeros(2), np.array([1.0, 0, 0, 0])))
    with pytest.raises(BatchShapeError, match="q0"):
        chain.solve(good, np.zeros(3))
    with pytest.raises(ParameterError, match="q0"):
        chain.solve(good, np.full(chain.dof, np.nan))
    with pytest.raises(ParameterError, match="tolerance"):
        chain.solve(good, tolerance=0.0)
