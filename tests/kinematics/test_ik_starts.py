"""The numeric IK's random starts are drawn per entry (ik.starts): SplitMix64 against Vigna's reference values
and a pure-Python implementation, and an entry's solution independent of the batch it is solved in."""

from __future__ import annotations

import numpy as np
import pytest
from robot_models import ROBOTS

from cgalab.kinematics import Chain, ik

pytest.importorskip("yourdfpy")

MASK = (1 << 64) - 1


def splitmix64_reference(state: int) -> int:
    """SplitMix64's output for a state (Vigna, splitmix64.c), in Python integers."""
    z = (state + 0x9E3779B97F4A7C15) & MASK
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
    return z ^ (z >> 31)


def test_splitmix64_is_the_reference_generator():
    # the first outputs of splitmix64.c seeded with 0: states 0, gamma, 2 gamma
    assert int(ik.splitmix64(np.uint64(0))) == 0xE220A8397B1DCDAF
    assert int(ik.splitmix64(np.uint64(0x9E3779B97F4A7C15))) == 0x6E789E6AA1B965F4
    states = np.random.default_rng(3).integers(0, 2 ** 63, 1000, dtype=np.uint64)
    assert [int(v) for v in ik.splitmix64(states)] == [splitmix64_reference(int(s)) for s in states]


def test_starts_are_uniform_in_the_limits_and_keyed_by_entry_and_start():
    panda = Chain.from_urdf(ROBOTS / "panda.urdf")
    entries = np.arange(20000, dtype=np.uint64)
    q = ik.starts(panda, 11, entries, np.zeros(20000, dtype=np.uint64))
    low, high = panda.position_limits[:, 0], panda.position_limits[:, 1]
    assert np.all((q >= low) & (q < high))
    u = (q - low) / (high - low)
    assert np.all(np.abs(u.mean(axis=0) - 0.5) < 0.01) and np.all(np.abs(u.var(axis=0) - 1 / 12) < 0.003)
    assert abs(np.corrcoef(u[:, 0], u[:, 1])[0, 1]) < 0.03
    again = ik.starts(panda, 11, entries[5:9], np.zeros(4, dtype=np.uint64))
    assert np.array_equal(again, q[5:9])
    assert not np.any(ik.starts(panda, 11, entries[:4], np.ones(4, dtype=np.uint64)) == q[:4])
    assert not np.any(ik.starts(panda, 12, entries[:4], np.zeros(4, dtype=np.uint64)) == q[:4])


def test_an_entry_is_solved_the_same_alone_or_in_any_batch():
    """Restarts keyed by the entry's index (and the runner pads a last partial group): a part of the batch solved
    on its own (as a dask chunk is) gives the whole batch's result to the last bit."""
    panda = Chain.from_urdf(ROBOTS / "panda.urdf")
    rng = np.random.default_rng(8)
    targets = panda.forward(panda.random(150, rng)).matrix
    targets[:10, :3, 3] *= 4.0  # out of reach: these restart all their seeds
    whole = ik.solve(panda, targets, rng=4, seeds=3)
    assert not whole.success[:10].any() and whole.success[10:].mean() > 0.9
    part = ik.solve(panda, targets[:70], rng=4, seeds=3)
    for name in ("q", "success", "position_error", "orientation_error", "iterations"):
        assert np.array_equal(getattr(part, name), getattr(whole, name)[:70]), name
