"""The conventional arm IK of benchmarks/baselines (NumPy and C) agrees with arm7.solve to 1e-12."""

import pathlib
import sys

import numpy as np
import pytest

from cgalab.kinematics import arm7

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "benchmarks"))
from baselines import arm7_c, arm7_numpy  # noqa: E402

D1, D2 = 1.0, 0.8


def random_targets(seed, n=10_000):
    rng = np.random.default_rng(seed)
    direction = rng.standard_normal((n, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    return direction * rng.uniform(0.25, 1.75, n)[:, None], rng.uniform(0, 2 * np.pi, n)


def assert_same_solution(ours, shoulder, elbow, elbow_point):
    np.testing.assert_allclose(ours.elbow_point, elbow_point, atol=1e-12)
    sign = np.sign(np.sum(ours.shoulder * shoulder, axis=1))[:, None]  # q and -q are one rotation
    np.testing.assert_allclose(ours.shoulder * sign, shoulder, atol=1e-12)
    np.testing.assert_allclose(ours.elbow, elbow, atol=1e-12)


def test_numpy_baseline_agrees_with_cga_solution():
    wrist, phi = random_targets(3)
    assert_same_solution(arm7.solve(wrist, phi, D1, D2), *arm7_numpy.solve(wrist, phi, D1, D2))


@pytest.mark.parametrize("variant", ["matrix", "direct"])
def test_c_baselines_agree_with_cga_solution(variant):
    if arm7_c.compiler() is None:
        pytest.skip("no C compiler on this machine")
    wrist, phi = random_targets(4)
    assert_same_solution(arm7.solve(wrist, phi, D1, D2), *arm7_c.load(variant)(wrist, phi, D1, D2))
