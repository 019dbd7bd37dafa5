"""Kernels: derived blade sets, caching, generated source, and tracebacks into generated code."""

from __future__ import annotations

import linecache
import traceback

import numpy as np
import pytest

from cgalab.algebra import CGA, Algebra


def test_result_type_drops_structural_zeros():
    vectors = CGA.grade_set(1)
    kernel = CGA.bilinear_kernel("outer", vectors, vectors)
    assert kernel.out is CGA.grade_set(2)
    rotor = CGA.blade_set([0, *[CGA.parse_blade(n)[0] for n in ("e1^e2", "e1^e3", "e2^e3")]])
    sandwich = CGA.sandwich_kernel(rotor, vectors)
    assert sandwich.out is vectors  # R X ~R of a vector is a vector: grade 3 terms cancel exactly
    einf = CGA.blade_set([CGA.parse_blade("einf")[0]])
    assert len(CGA.bilinear_kernel("geometric", einf, einf).out) == 0  # einf^2 = 0


def test_kernels_are_cached_per_type_pair():
    alg = Algebra(3, name="fresh")
    assert not alg.bilinear_kernels  # nothing is built before first use
    a, b = alg.e1 + alg.e2, alg.e2 + alg.e3
    a * b
    a * b
    assert list(alg.bilinear_kernels) == [("geometric", a.type.bits, b.type.bits)]
    first = alg.bilinear_kernel("geometric", a.type, b.type)
    assert alg.bilinear_kernel("geometric", a.type, b.type) is first


def test_generated_source_is_readable_and_deterministic():
    vectors = CGA.grade_set(1)
    kernel = CGA.bilinear_kernel("left_contraction", vectors, vectors)
    assert kernel.name == "left_contraction__t3e__t3e"
    assert "a0*b0 + a1*b1 + a2*b2 - a3*b4 - a4*b3,  # 1" in kernel.source  # x.y - einf.e0 - e0.einf
    assert "(e1, e2, e3, einf, e0)" in kernel.source
    fresh = Algebra(4, 1, names=CGA.vector_names, basis=CGA.basis, name="CGA")
    assert fresh.bilinear_kernel("left_contraction", fresh.grade_set(1), fresh.grade_set(1)).source == kernel.source


def test_generic_kernel_runs_on_plain_python_objects():
    kernel = CGA.bilinear_kernel("outer", CGA.grade_set(1), CGA.grade_set(1))
    out = kernel.generic([1, 2, 3, 4, 5], [5, 4, 3, 2, 1])
    expected = (CGA.vector([1, 2, 3, 4, 5]) ^ CGA.vector([5, 4, 3, 2, 1])).values
    np.testing.assert_array_equal(out, expected)


class Exploding:
    """A coefficient type whose multiplication fails, to see where the traceback points."""

    def __add__(self, other):
        return self

    __radd__ = __sub__ = __rsub__ = __add__

    def __neg__(self):
        return self

    def __mul__(self, other):
        raise ArithmeticError("boom")

    __rmul__ = __mul__


def test_tracebacks_show_the_generated_source():
    a = CGA.vector(np.array([Exploding()] * 5, dtype=object))
    with pytest.raises(ArithmeticError) as info:
        a ^ CGA.vector([1.0, 2.0, 3.0, 4.0, 5.0])
    frames = traceback.extract_tb(info.value.__traceback__)
    kernel_frame = [f for f in frames if f.filename.startswith("<cgalab kernel")][-1]
    assert kernel_frame.line.startswith("a0*b1 - a1*b0")
    assert linecache.getline(kernel_frame.filename, kernel_frame.lineno).strip() == kernel_frame.line


def test_large_double_batches():
    """Two large batches run the in-place row kernel: one output array, one temporary."""
    rng = np.random.default_rng(0)
    count = 200_000
    a = CGA.vector(rng.standard_normal((count, 5)))
    b = CGA.vector(rng.standard_normal((count, 5)))
    result = (a ^ b).to_array()
    for n in (0, count // 2, count - 1):
        single = CGA.vector(a.to_array()[n]) ^ CGA.vector(b.to_array()[n])
        np.testing.assert_allclose(result[n], single.values, atol=1e-14)
    left, right = rng.standard_normal((2, 50, 32))
    full = (CGA.from_dense(left) * CGA.from_dense(right)).to_dense()  # a dense kernel, 1024 terms, on rows
    for n in (0, 49):
        single = (CGA.from_dense(left[n]) * CGA.from_dense(right[n])).to_dense()
        np.testing.assert_allclose(full[n], single, atol=1e-12)
