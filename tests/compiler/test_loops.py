"""The C batch loops: blocks of entries transposed into unit-stride buffers (emit_c.loop), and ``carry``
(``NAME_iterate``: a kernel applied several times per entry inside one C call), against NumPy and Python loops."""

from __future__ import annotations

import numpy as np
import pytest

from cgalab.compiler import compile, jit
from cgalab.compiler.emit_c import ENTRIES
from cgalab.errors import ParameterError

needs_cc = pytest.mark.skipif(jit.find_compiler() is None, reason="no C compiler")
RNG = np.random.default_rng(5)


def _mixed(q, v, s):
    """Entries of 7 numbers (a block buffer), 3 (read in place), 1 (a column); outputs of 8, 2 and 1."""
    total = np.sum(q * q) + s
    wide = np.concatenate([q * v[0] - s, [np.sin(q[0]) * v[2]]])
    return {"wide": wide, "pair": np.array([total, v[1] * q[6]]), "one": np.cos(q[3]) + v[0]}


@needs_cc
@pytest.mark.parametrize("n", [0, 1, ENTRIES - 1, ENTRIES, ENTRIES + 1, 3 * ENTRIES + 5])
def test_blocked_loops_agree_with_numpy_for_every_batch_size(n):
    inputs = {"q": (7,), "v": "vector", "s": "scalar"}
    c, numpy = (compile(_mixed, inputs=inputs, backend=b, name="mixed") for b in ("c", "numpy"))
    q, v, s = RNG.standard_normal((n, 7)), RNG.standard_normal((n, 3)), RNG.standard_normal(n)
    got, expected = c(q, v, s), numpy(q, v, s)
    for key in expected:
        assert got[key].shape == expected[key].shape
        np.testing.assert_allclose(got[key], expected[key], rtol=1e-13, atol=1e-14)
    single = c(q[:1][0], v[:1][0], s[:1][0]) if n else None  # one entry, no batch axis
    if n:
        np.testing.assert_allclose(single["wide"], expected["wide"][0], rtol=1e-13)


def _affine(z, a, b):
    """One step of z <- A z + b per entry, with A (6, 6) a uniform input: the state has six numbers."""
    return {"z": np.array([sum(a[i, j] * z[j] for j in range(6)) + b[i] for i in range(6)]),
            "norm": np.sqrt(np.sum(z * z))}


@pytest.mark.parametrize("backend", [pytest.param("c", marks=needs_cc), "numpy"])
@pytest.mark.parametrize("n", [1, ENTRIES + 3])
def test_iterate_feeds_the_carried_outputs_back(backend, n):
    f = compile(_affine, inputs={"z": (6,), "a": (6, 6), "b": (6,)}, backend=backend, carry={"z": "z"})
    a = 0.3 * RNG.standard_normal((6, 6))
    z, b = RNG.standard_normal((n, 6)), RNG.standard_normal((n, 6))
    expected = z.copy()
    for _ in range(9):
        previous = expected
        expected = previous @ a.T + b
    got = f.iterate(9, z, a, b)
    np.testing.assert_allclose(got["z"], expected, rtol=1e-12, atol=1e-12)
    # the other outputs are those of the last step: computed from the state before it
    np.testing.assert_allclose(got["norm"], np.linalg.norm(previous, axis=-1), rtol=1e-12)
    np.testing.assert_allclose(f.iterate(1, z, a, b)["z"], f(z, a, b)["z"], rtol=1e-14)


def _newton(x, a):
    """Heron's step for the square root of a: x <- (x + a / x) / 2."""
    return 0.5 * (x + a / x)


@needs_cc
def test_iterate_one_scalar_state():
    f = compile(_newton, inputs={"x": "scalar", "a": "scalar"}, backend="c", carry={"out": "x"})
    a = RNG.uniform(0.5, 4.0, 100)
    np.testing.assert_allclose(f.iterate(30, np.ones(100), a), np.sqrt(a), rtol=1e-15)
    np.testing.assert_allclose(f.iterate(30, 1.0, a), np.sqrt(a), rtol=1e-15)  # a carried input broadcasts


def test_carry_is_checked():
    inputs = {"z": (6,), "a": (6, 6), "b": (6,)}
    with pytest.raises(ParameterError, match="not an output and an input"):
        compile(_affine, inputs=inputs, backend="numpy", carry={"zz": "z"})
    with pytest.raises(ParameterError, match="entry shapes"):
        compile(_affine, inputs=inputs, backend="numpy", carry={"norm": "z"})
    with pytest.raises(ParameterError, match="without carry"):
        compile(_affine, inputs=inputs, backend="numpy").iterate(2, np.zeros(6), np.eye(6), np.zeros(6))
    f = compile(_affine, inputs=inputs, backend="numpy", carry={"z": "z"})
    with pytest.raises(ParameterError, match="steps"):
        f.iterate(0, np.zeros(6), np.eye(6), np.zeros(6))


@needs_cc
def test_a_body_cut_into_several_loops_computes_the_same(monkeypatch):
    """Past CHUNK operations the loop body is cut (values that cross a cut spill): with a tiny CHUNK, every
    kernel here is cut in many places, in the batch loop and in the iterated one."""
    from cgalab.compiler import emit_c

    monkeypatch.setattr(emit_c, "CHUNK", 3)
    inputs = {"q": (7,), "v": "vector", "s": "scalar"}
    c = compile(_mixed, inputs=inputs, backend="c", name="mixed_cut")
    assert "spill[" in c.source("c")
    q, v, s = RNG.standard_normal((70, 7)), RNG.standard_normal((70, 3)), RNG.standard_normal(70)
    got, expected = c(q, v, s), _mixed_numpy(q, v, s)
    for key in expected:
        np.testing.assert_allclose(got[key], expected[key], rtol=1e-13, atol=1e-14)
    f = compile(_affine, inputs={"z": (6,), "a": (6, 6), "b": (6,)}, backend="c", carry={"z": "z"})
    a, z, b = 0.3 * RNG.standard_normal((6, 6)), RNG.standard_normal((70, 6)), RNG.standard_normal((70, 6))
    expected = z
    for _ in range(5):
        expected = expected @ a.T + b
    np.testing.assert_allclose(f.iterate(5, z, a, b)["z"], expected, rtol=1e-12, atol=1e-12)


def _mixed_numpy(q, v, s):
    return compile(_mixed, inputs={"q": (7,), "v": "vector", "s": "scalar"}, backend="numpy")(q, v, s)


@needs_cc
def test_one_entry_results_are_not_the_reused_buffers():
    """run_entries on one entry goes through per-thread buffers: what it returns must survive the next call."""
    f = compile(_affine, inputs={"z": (6,), "a": (6, 6), "b": (6,)}, backend="c", carry={"z": "z"})
    a = 0.3 * RNG.standard_normal((6, 6))
    for batch in ((), (1,)):
        z1, z2, b = (RNG.standard_normal(batch + (6,)) for _ in range(3))
        first = f.run_entries([z1, np.broadcast_to(a, batch + (6, 6)).copy(), b], steps=2)
        kept = [x.copy() for x in first]
        f.run_entries([z2, np.broadcast_to(a, batch + (6, 6)).copy(), b], steps=2)
        for x, y in zip(first, kept):
            np.testing.assert_array_equal(x, y)
        np.testing.assert_allclose(first[0], f.iterate(2, z1, a, b)["z"], rtol=1e-14)


def _transcendental(x, m):
    """sin, atan2, acos, exp: the functions whose vector (libmvec) and scalar (libm) versions round differently."""
    a = np.arctan2(x[0], x[1]) + np.sin(x[2]) * np.cos(m[0])
    return {"a": a, "b": np.array([np.arccos(x[1] / (1.0 + x[1] * x[1])), np.exp(0.1 * x[2]) * m[1]])}


@needs_cc
def test_an_entry_gets_the_same_bits_whatever_the_batch_around_it():
    """A last group of fewer than PAD entries is computed padded, in the vector body: a batch of one, any slice, a
    thread's part or a Dask chunk give an entry the bits it has in the whole batch (batch, rows and iterate)."""
    from cgalab.algebra import CGA
    from cgalab.compiler import multivector
    from cgalab.compiler.emit_c import PAD

    x, m = RNG.standard_normal((700, 3)), RNG.standard_normal((700, 2))
    f = compile(_transcendental, inputs={"x": "vector", "m": (2,)}, backend="c", name="bits_batch")
    whole = f(x, m)
    uniform = f(x, m[0])  # m shared by the batch: one entry, read in place by every part
    for n in (1, 2, PAD - 1, PAD, PAD + 1, 13, ENTRIES - 1, ENTRIES + 3, 201):
        for start in (0, 5, 64, 333):
            part = f(x[start:start + n], m[start:start + n])
            assert np.array_equal(part["a"], whole["a"][start:start + n])
            assert np.array_equal(part["b"], whole["b"][start:start + n])
            assert np.array_equal(f(x[start:start + n], m[0])["b"], uniform["b"][start:start + n])
    one = f(x[17], m[17])  # (the CPython entry point: a batch of one)
    assert np.array_equal(one["b"], whole["b"][17]) and one["a"] == whole["a"][17]

    point = multivector(CGA, ("e1", "e2", "e3"))
    g = compile(lambda p: p * np.arctan2(p["e1"], p["e2"]), inputs={"p": point}, backend="c", name="bits_rows")
    rows = CGA.multivector(x, blades=("e1", "e2", "e3"))
    expected = g(rows)
    for n in (1, 3, PAD + 3, 77):
        assert np.array_equal(g(rows[10:10 + n]).values, expected.values[:, 10:10 + n])

    step = compile(lambda z, c: {"z": np.sin(z) * c + np.arctan2(z, c)}, inputs={"z": "scalar", "c": "scalar"},
                   carry={"z": "z"}, backend="c", name="bits_iterate")
    z, c = RNG.standard_normal(300), RNG.standard_normal(300)
    after = step.iterate(4, z, c)["z"]
    for n in (1, 6, 71):
        assert np.array_equal(step.iterate(4, z[40:40 + n], c[40:40 + n])["z"], after[40:40 + n])
