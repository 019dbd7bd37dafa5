"""Feasible swivel intervals under joint limits, checked by brute force over the swivel angle."""

from __future__ import annotations

import numpy as np
import pytest

from cgalab.errors import CGAError, ParameterError
from cgalab.kinematics.limits import JointLimits, feasible_swivel, within_limits


def inside_intervals(phi, intervals):
    result = np.zeros(phi.shape, bool)
    for start, end in intervals:
        result |= (phi >= start) & (phi <= end) if start <= end else (phi >= start) | (phi <= end)
    return result


@pytest.mark.parametrize("seed", range(6))
def test_intervals_match_brute_force(seed):
    rng = np.random.default_rng(seed)
    d1, d2 = 1.0, 0.8
    direction = rng.standard_normal(3)
    wrist = direction / np.linalg.norm(direction) * rng.uniform(0.5, 1.6)
    limits = JointLimits(shoulder=[[-2.0, 2.0], [-0.9, 1.2], [-1.5, 1.0]])
    hand = rng.standard_normal(4)
    limits_with_wrist = JointLimits(shoulder=limits.shoulder, wrist=[[-1.5, 1.5], [-1.0, 1.0], [-2.5, 2.5]])
    for lim, h in ((limits, None), (limits_with_wrist, hand / np.linalg.norm(hand))):
        intervals = feasible_swivel(wrist, d1, d2, lim, hand=h)
        fine = np.linspace(0, 2 * np.pi, 20_000, endpoint=False)
        truth = within_limits(wrist, fine, d1, d2, lim, hand=h)
        ours = inside_intervals(fine, intervals)
        boundary = np.zeros_like(truth)  # points within 1e-9 of a boundary may go either way
        for start, end in intervals:
            boundary |= (np.abs(fine - start) < 1e-9) | (np.abs(fine - end) < 1e-9)
        assert np.all((ours == truth) | boundary)


def test_no_limits_whole_circle_and_impossible_limits():
    assert feasible_swivel([0.5, 0.3, 0.9], 1.0, 0.8, JointLimits()) == [(0.0, 2 * np.pi)]
    assert feasible_swivel([0.5, 0.3, 0.9], 1.0, 0.8, JointLimits(elbow=(3.0, 3.1))) == []
    with pytest.raises(CGAError, match="hand orientation"):
        feasible_swivel([0.5, 0.3, 0.9], 1.0, 0.8, JointLimits(wrist=[[-1, 1]] * 3))


def test_limits_and_inputs_are_checked():
    """NaN limits made every swivel angle infeasible without a word; complex angles were truncated."""
    with pytest.raises(ParameterError, match="limits.shoulder"):
        within_limits([0.5, 0.3, 0.9], 0.0, 1.0, 0.8, JointLimits(shoulder=[[np.nan, 1.0]] * 3))
    with pytest.raises(ParameterError, match="low <= high"):
        within_limits([0.5, 0.3, 0.9], 0.0, 1.0, 0.8, JointLimits(elbow=(2.0, 1.0)))
    with pytest.raises(ParameterError, match="shape"):
        within_limits([0.5, 0.3, 0.9], 0.0, 1.0, 0.8, JointLimits(shoulder=[-1.0, 1.0]))
    with pytest.raises(ParameterError, match="^swivel .*complex"):
        within_limits([0.5, 0.3, 0.9], 1j, 1.0, 0.8, JointLimits(elbow=(0.0, 3.0)))
    assert within_limits([0.5, 0.3, 0.9], 0.0, 1.0, 0.8, JointLimits(elbow=(0.0, np.inf)))  # no upper limit


def test_an_interval_narrower_than_the_old_grid_step_is_found():
    """A shoulder pitch limit 2e-8 below the pitch's largest value over the circle leaves a feasible interval of a
    few 1e-4 rad: a grid of 720 steps (the old bracketing) missed it; the closed form finds it, its ends where the
    pitch equals the limit."""
    from cgalab.kinematics import arm7

    wrist, d1, d2 = np.array([0.4, -0.3, 0.9]), 1.0, 0.8
    fine = np.linspace(0, 2 * np.pi, 100_000, endpoint=False)
    pitch = arm7.euler_zyx(arm7.solve(np.broadcast_to(wrist, (fine.size, 3)), fine, d1, d2).shoulder)[:, 1]
    limit = np.max(pitch) - 2e-8  # (0.507: a smooth maximum, inside [-pi/2, pi/2])
    limits = JointLimits(shoulder=[[-np.pi, np.pi], [limit, np.pi], [-np.pi, np.pi]])
    intervals = feasible_swivel(wrist, d1, d2, limits)
    assert len(intervals) == 1 and 0 < intervals[0][1] - intervals[0][0] < 1e-3
    ends = arm7.euler_zyx(arm7.solve(np.broadcast_to(wrist, (2, 3)), np.array(intervals[0]), d1, d2).shoulder)
    np.testing.assert_allclose(ends[:, 1], limit, atol=1e-9)
    truth = within_limits(wrist, fine, d1, d2, limits)
    assert truth.any() and np.all((inside_intervals(fine, intervals) == truth) | (np.abs(pitch - limit) < 1e-9))
