"""Compiled loops on several threads (compiler/threads.py): the number of threads and where it comes from, the
parts a batch is split into, and every loop (batch, iterate, reduce over one group and over many) giving the same
bits on 1, 2 and 3 threads."""

from __future__ import annotations

import threading

import numpy as np
import pytest

import cgalab
from cgalab import cga
from cgalab.algebra import CGA
from cgalab.compiler import compile, jit, threads
from cgalab.compiler.trace import multivector
from cgalab.errors import ParameterError

needs_cc = pytest.mark.skipif(jit.find_compiler() is None, reason="no C compiler")
RNG = np.random.default_rng(12)


def test_the_number_of_threads_comes_from_the_context_the_environment_or_the_cores(monkeypatch):
    monkeypatch.delenv("CGALAB_THREADS", raising=False)
    assert threads.count() == threads.available() >= 1  # (pytest runs tests on the main thread)
    with cgalab.threads(3):
        assert threads.count() == 3
        with cgalab.threads(1):
            assert threads.count() == 1
        assert threads.count() == 3
    monkeypatch.setenv("CGALAB_THREADS", "2")
    assert threads.count() == 2
    seen = []
    worker = threading.Thread(target=lambda: seen.append(threads.count()))
    worker.start()
    worker.join()
    assert seen == [2]  # the environment holds everywhere
    monkeypatch.delenv("CGALAB_THREADS")
    worker = threading.Thread(target=lambda: seen.append(threads.count()))
    worker.start()
    worker.join()
    assert seen[-1] == 1  # another thread (a Dask worker, a user's pool) runs its calls on itself alone


@pytest.mark.parametrize("bad", [0, -2, "two", 1.5, True, None])
def test_a_bad_number_of_threads_is_named(bad, monkeypatch):
    with pytest.raises(ParameterError, match="threads"):
        with cgalab.threads(bad):
            pass
    monkeypatch.setenv("CGALAB_THREADS", str(bad))
    with pytest.raises(ParameterError, match="CGALAB_THREADS"):
        threads.count()


@pytest.mark.parametrize("n, k", [(0, 3), (10, 3), (64, 2), (1000, 3), (100_003, 7)])
def test_parts_cover_the_batch_in_aligned_ranges(n, k):
    ranges = threads.parts(n, k)
    assert [r for part in ranges for r in range(*part)] == list(range(n))
    assert all(start % threads.ALIGN == 0 for start, _ in ranges) and len(ranges) <= k


def _kernel(x, v):
    return {"y": np.sin(x) * v + np.sqrt(np.abs(v[0] + x)), "s": np.sum(v * v) - x}


def _step(z, a):
    return {"z": 0.5 * (z + a / z)}


@needs_cc
def test_every_loop_gives_the_same_bits_on_any_number_of_threads():
    from cgalab.compiler.compiled import REDUCE_PART

    n = 3 * threads.GRAIN + 77
    x, v = RNG.standard_normal(n), RNG.standard_normal((n, 3))
    items = int(2.5 * REDUCE_PART)  # one group of items: three parts, their partial sums added in order
    xr, vr = RNG.standard_normal(items), RNG.standard_normal((items, 3))
    batch = compile(_kernel, inputs={"x": "scalar", "v": "vector"}, backend="c", name="threaded")
    newton = compile(_step, inputs={"z": "scalar", "a": "scalar"}, backend="c", carry={"z": "z"}, name="newton_t")
    total = compile(lambda x, v: {"m": v * x, "c": x * x}, inputs={"x": "scalar", "v": "vector"},
                    reduce=("x", "v"), backend="c", name="moments_t")
    rotate = compile(lambda r, s: cga.apply(r, cga.e1 * s + cga.e2), inputs={"r": multivector(CGA, "1 e1^e2"),
                                                                               "s": "scalar"}, backend="c",
                     name="rotate_t")
    angle = RNG.uniform(0, 6, n)
    rotors = CGA.multivector(np.stack([np.cos(angle), np.sin(angle)], axis=-1), blades=("1", "e1^e2"))
    results = []
    for k in (1, 2, 3):
        with cgalab.threads(k):
            y = batch(x, v)
            z = newton.iterate(5, np.ones(n), np.abs(x) + 1)
            one = total(xr, vr)
            many = total(xr[: 30_000].reshape(30, 1000), vr[: 30_000].reshape(30, 1000, 3))  # 30 groups
            entries = batch.run_entries([np.ascontiguousarray(x), np.ascontiguousarray(v)])
            moved = rotate(rotors, x)  # multivector rows in and out (NAME_rows: parts of each row)
        results.append((y["y"], y["s"], z["z"], one["m"], one["c"], many["m"], many["c"], *entries, moved.values))
    for other in results[1:]:
        for a, b in zip(results[0], other):
            assert np.array_equal(a, b)
    expected = np.sin(x)[:, None] * v + np.sqrt(np.abs(v[:, :1] + x[:, None]))
    np.testing.assert_allclose(results[0][0], expected, rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(results[0][3], (vr * xr[:, None]).sum(axis=0), rtol=1e-12)
    np.testing.assert_allclose(results[0][5], (vr[:30_000] * xr[:30_000, None]).reshape(30, 1000, 3).sum(axis=1),
                               rtol=1e-12)
    np.testing.assert_allclose(results[0][2], np.sqrt(np.abs(x) + 1), rtol=1e-12)
    expected = cga.apply(rotors, cga.e1 * x + cga.e2)
    np.testing.assert_allclose(results[0][-1], expected.values, atol=1e-14)
