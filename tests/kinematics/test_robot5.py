"""The 5-DOF robot of thesis sec. 6.2: forward(solve(x)) == x for both elbows, and the joint geometry."""

from __future__ import annotations

import numpy as np
import pytest

from cgalab.errors import CGAError, ParameterError
from cgalab.kinematics import robot5

LENGTHS = np.array([1.0, 0.8, 0.7, 0.2])


def random_angles(n, rng):
    theta = np.stack([rng.uniform(-np.pi, np.pi, n), rng.uniform(-1.2, 1.2, n), rng.uniform(0.2, 2.5, n),
                      np.zeros(n), np.zeros(n)], axis=1)
    theta[:, 3] = np.pi / 2 - theta[:, 1] - theta[:, 2]  # the gripper horizontal (sec. 6.2)
    return theta


@pytest.mark.parametrize("elbow", ["up", "down"])
def test_forward_of_solve_is_the_target(elbow):
    rng = np.random.default_rng(1)
    targets = robot5.forward(random_angles(2000, rng), LENGTHS)
    horizontal = np.hypot(targets[:, 0], targets[:, 2])
    targets = targets[horizontal > 0.05]  # away from the vertical axis, where the arm plane is undefined
    solution = robot5.solve(targets, LENGTHS, elbow=elbow)
    assert solution.valid.all()
    np.testing.assert_allclose(robot5.forward(solution.angles, LENGTHS), targets, atol=1e-10)
    d1, d2, d3, d4 = LENGTHS
    np.testing.assert_allclose(solution.p0, np.broadcast_to([0, d1, 0], solution.p0.shape), atol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(solution.p1 - solution.p0, axis=1), d2, atol=1e-10)
    np.testing.assert_allclose(np.linalg.norm(solution.p2 - solution.p1, axis=1), d3, atol=1e-10)
    np.testing.assert_allclose(np.linalg.norm(targets - solution.p2, axis=1), d4, atol=1e-10)
    np.testing.assert_allclose(solution.p2[:, 1], targets[:, 1], atol=1e-12)  # P2 in the gripper plane (eq. 6.6)
    a2, a3, a4 = (np.cumsum(solution.angles[:, 1:4], axis=1)).T
    np.testing.assert_allclose(np.cos(a4), 0, atol=1e-10)  # the gripper is horizontal
    assert np.all(solution.angles[:, 4] == 0)  # eq. 6.23


def test_the_two_elbows_differ_and_agree_in_the_base():
    rng = np.random.default_rng(2)
    target = robot5.forward(random_angles(1, rng), LENGTHS)[0]
    up, down = robot5.solve(target, LENGTHS, "up"), robot5.solve(target, LENGTHS, "down")
    assert up.valid and down.valid
    assert up.angles[0] == pytest.approx(down.angles[0])
    reach = up.p2 - up.p0
    upward = np.array([0.0, 1.0, 0.0]) - reach * reach[1] / (reach @ reach)
    assert (up.p1 - up.p0) @ upward > 0 > (down.p1 - down.p0) @ upward  # the two sides of the line P0 -> P2


def test_unreachable_targets_and_bad_input():
    far = np.array([[5.0, 1.0, 0.0], [0.9, 1.2, 0.3]])
    solution = robot5.solve(far, LENGTHS)
    assert solution.valid.tolist() == [False, True]
    assert np.isnan(solution.angles[0]).all()
    with pytest.raises(CGAError, match="out of reach"):
        robot5.solve(far[0], LENGTHS, strict=True)
    with pytest.raises(CGAError, match="vertical axis"):
        robot5.solve([0.0, 1.5, 0.0], LENGTHS)
    with pytest.raises(CGAError, match="four positive"):
        robot5.solve([1.0, 1.0, 0.0], [1.0, 0.8, 0.7])
    with pytest.raises(CGAError, match="'up' or 'down'"):
        robot5.solve([1.0, 1.0, 0.0], LENGTHS, elbow="left")


@pytest.mark.parametrize("scale", [1e-200, 1e200])
def test_the_solution_does_not_depend_on_the_unit_of_length(scale):
    """Coordinates of 1e200 made the interpreted CGA code raise about an internal 'x' (their squares overflow)."""
    target = np.array([1.0, 0.5, 0.3])
    reference = robot5.solve(target, LENGTHS)
    scaled = robot5.solve(target * scale, LENGTHS * scale)
    assert scaled.valid
    np.testing.assert_allclose(scaled.angles, reference.angles, atol=1e-12)
    np.testing.assert_allclose(scaled.p1 / scale, reference.p1, atol=1e-12)


def test_valid_is_true_exactly_where_every_output_is_finite():
    solution = robot5.solve([[1.0, 0.5, 0.3], [10.0, 0, 0], [1e300, 0, 1.0]], LENGTHS)
    assert solution.valid.tolist() == [True, False, False]
    for field in (solution.angles, solution.p0, solution.p1, solution.p2):
        assert np.isfinite(field[0]).all() and np.isnan(field[1:]).all()
    with pytest.raises(CGAError, match="out of reach"):
        robot5.solve([1e300, 0, 1.0], LENGTHS, strict=True)
    with pytest.raises(ParameterError, match="^target .*complex"):
        robot5.solve([1.0, 0.5j, 0.3], LENGTHS)
    with pytest.raises(ParameterError, match="^lengths .*complex"):
        robot5.solve([1.0, 0.5, 0.3], LENGTHS * 1j)
