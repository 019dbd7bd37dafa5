"""The conventional NumPy arm IK of benchmarks/baselines agrees with arm7.solve to 1e-12."""

import pathlib
import sys

import numpy as np

from cgalab.kinematics import arm7

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "benchmarks"))
from baselines import arm7_numpy  # noqa: E402


def test_baseline_agrees_with_cga_solution():
    rng = np.random.default_rng(3)
    n, d1, d2 = 10_000, 1.0, 0.8
    direction = rng.standard_normal((n, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    wrist = direction * rng.uniform(0.25, 1.75, n)[:, None]
    phi = rng.uniform(0, 2 * np.pi, n)
    ours = arm7.solve(wrist, phi, d1, d2)
    shoulder, elbow, elbow_point = arm7_numpy.solve(wrist, phi, d1, d2)
    np.testing.assert_allclose(ours.elbow_point, elbow_point, atol=1e-12)
    sign = np.sign(np.sum(ours.shoulder * shoulder, axis=1))[:, None]  # q and -q are one rotation
    np.testing.assert_allclose(ours.shoulder * sign, shoulder, atol=1e-12)
    np.testing.assert_allclose(ours.elbow, elbow, atol=1e-12)


def test_c_baseline_agrees_with_cga_solution():
    import pytest

    from baselines import arm7_c

    if arm7_c.compiler() is None:
        pytest.skip("no C compiler on this machine")
    solve_c = arm7_c.load()
    rng = np.random.default_rng(4)
    n, d1, d2 = 10_000, 1.0, 0.8
    direction = rng.standard_normal((n, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    wrist = direction * rng.uniform(0.25, 1.75, n)[:, None]
    phi = rng.uniform(0, 2 * np.pi, n)
    ours = arm7.solve(wrist, phi, d1, d2)
    shoulder, elbow, elbow_point = solve_c(wrist, phi, d1, d2)
    np.testing.assert_allclose(ours.elbow_point, elbow_point, atol=1e-12)
    sign = np.sign(np.sum(ours.shoulder * shoulder, axis=1))[:, None]
    np.testing.assert_allclose(ours.shoulder * sign, shoulder, atol=1e-12)
    np.testing.assert_allclose(ours.elbow, elbow, atol=1e-12)
