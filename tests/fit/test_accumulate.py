"""The accumulator B of eq. 5.28, compiled and interpreted, and its local frame (one pass, or two)."""

from __future__ import annotations

import numpy as np
import pytest

from cgalab import fit
from cgalab.compiler import dispatch
from cgalab.errors import CGAError, DegenerateError
from cgalab.fit import accumulate as acc
from cgalab.fit.accumulate import accumulate, accumulator, conformal_metric, local_accumulator, normalise

RNG = np.random.default_rng(21)


def reference(x, w):
    """B = G (sum_i w_i P_i P_i^T) G from the points' coordinates, written out (Table 5.1 erratum)."""
    p = np.concatenate([x, 0.5 * np.sum(x * x, axis=-1, keepdims=True), np.ones(x.shape[:-1] + (1,))], axis=-1)
    g = conformal_metric(3)
    return g @ np.einsum("...n,...ni,...nj->...ij", w, p, p) @ g


@pytest.mark.parametrize("weighted", [False, True])
@pytest.mark.parametrize("kind", ["c", "numpy", "interpreted"])
def test_backends_agree_with_the_written_out_accumulator(kind, weighted):
    x = RNG.standard_normal((3, 2, 500, 3)) * 4 + 10
    w = RNG.uniform(0, 2, (3, 2, 500)) if weighted else None
    origin = RNG.standard_normal((3, 2, 3)) + 10
    scale = RNG.uniform(0.5, 2, (3, 2))
    b = accumulate(x, w, origin, scale, backend=kind)
    local = (x - origin[..., None, :]) * scale[..., None, None]
    expected = reference(local, np.ones(x.shape[:-1]) if w is None else w)
    np.testing.assert_allclose(b, expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max())


def test_the_compiled_kernel_is_the_traced_conformal_algorithm():
    kernel = dispatch.kernel(acc.point_moments, acc._INPUTS, "c", "fit_moments", ("x",))
    assert kernel.reduce == ("x",)
    assert "fit_moments_reduce" in kernel.source("c")
    # 15 entries of P P^T from x - origin: 3 squares, 3 cross terms, x_i q, q^2 and q itself
    assert kernel.operations()["multiplications"] <= 12


@pytest.mark.parametrize("weighted", [False, True])
def test_local_frame_fits_agree_with_the_exact_frame(weighted):
    x = RNG.standard_normal((5000, 3)) * 1e-3 + np.array([1e4, -2e4, 5e3])  # far away, small: badly conditioned raw
    w = RNG.uniform(0.5, 1.5, 5000) if weighted else None
    b, origin, spread = local_accumulator(x, w)
    local, mean, sigma = normalise(x, w)
    exact = accumulator(local, np.ones(5000) if w is None else w)
    # another frame of the same points: the Pratt solutions agree (the fit is invariant), as do the frames
    np.testing.assert_allclose(spread, sigma, rtol=0.05)
    assert np.linalg.norm(origin - mean) <= 0.5 * sigma
    moved = (x - origin) / spread
    np.testing.assert_allclose(b, accumulator(moved, np.ones(5000) if w is None else w), rtol=1e-9,
                               atol=1e-9 * np.abs(exact).max())


def test_a_sample_with_outliers_costs_a_second_pass():
    x = RNG.standard_normal((8192, 3))
    x[:: 8192 // acc.FRAME_SAMPLE] += 1e3  # the strided sample is all outliers: its mean is far from the centroid
    calls = []
    original = acc.accumulate

    def counting(*args, **kwargs):
        calls.append(args[2])
        return original(*args, **kwargs)

    acc.accumulate = counting
    try:
        b, origin, spread = local_accumulator(x, None)
    finally:
        acc.accumulate = original
    assert len(calls) == 2
    mean, sigma = acc.frame(x, None)
    np.testing.assert_allclose(origin, mean, atol=1e-9 * sigma)
    np.testing.assert_allclose(spread, sigma, rtol=1e-9)


def test_fits_agree_between_backends():
    centers = RNG.uniform(-100, 100, (20, 3))
    points = centers[:, None, :] + 3 * RNG.standard_normal((20, 300, 3))
    for method in fit.METHODS:
        a = fit.sphere(points, method=method, backend="c")
        b = fit.sphere(points, method=method, backend="interpreted")
        # thesis-eigen works on the raw data (entries of B up to |x|^4 = 1e8 here): it amplifies the rounding
        # of the sums, which the two backends add in different orders, by B's condition number
        rtol = 1e-6 if method == "thesis-eigen" else 1e-12
        np.testing.assert_allclose(a.center, b.center, rtol=rtol, atol=1e-10)
        np.testing.assert_allclose(a.radius, b.radius, rtol=rtol)


def test_a_big_fit_is_compiled_by_default(monkeypatch):
    monkeypatch.delenv("CGALAB_BACKEND")
    assert dispatch.choose("auto", 10**6) == "c"
    assert dispatch.choose("auto", 10) == "interpreted"
    points = RNG.standard_normal((10**5, 3))
    points /= np.linalg.norm(points, axis=1, keepdims=True)
    result = fit.sphere(2 * points + 1)
    np.testing.assert_allclose(result.center, [1, 1, 1], atol=1e-12)
    assert result.radius == pytest.approx(2, abs=1e-12)


def test_bad_points_raise_on_the_compiled_path():
    points = RNG.standard_normal((10**4, 3))
    for bad in (np.nan, np.inf):
        broken = points.copy()
        broken[4321, 1] = bad
        with pytest.raises(CGAError, match="non-finite"):
            fit.sphere(broken, backend="c")
    with pytest.raises(DegenerateError, match="coincide"):
        fit.sphere(np.tile([[1.0, 2.0, 3.0]], (10**4, 1)), backend="c")


def test_the_backend_switch_is_checked(monkeypatch):
    with pytest.raises(CGAError, match="backend must be one of"):
        fit.sphere(RNG.standard_normal((10, 3)), backend="fortran")
    monkeypatch.setenv("CGALAB_BACKEND", "gpu")
    with pytest.raises(CGAError, match="CGALAB_BACKEND"):
        dispatch.choose("auto", 10)
    monkeypatch.setenv("CGALAB_BACKEND", "interpreted")
    assert dispatch.choose("auto", 10**9) == "interpreted"
    assert dispatch.choose("c", 1) == "c"


@pytest.mark.parametrize("dimension", [2, 3])
def test_the_accumulator_maps_back_from_the_local_frame_exactly(dimension):
    """thesis-eigen accumulates in the local frame too (the degeneracy check reads it), then maps B back."""
    x = RNG.standard_normal((2, 40, dimension)) * 3 + 5
    w = RNG.uniform(0.5, 1.5, (2, 40))
    local, mean, spread = normalise(x, w)
    expected = accumulator(x, w)
    np.testing.assert_allclose(acc.original_accumulator(accumulator(local, w), mean, spread), expected,
                               rtol=1e-12, atol=1e-13 * np.abs(expected).max())


@pytest.mark.parametrize("backend", ["interpreted", "c"])
def test_the_accumulators_write_into_out(backend):
    """out=: B written into a given (..., 5, 5) array and returned, equal to a fresh accumulation; a wrong
    shape, dtype or layout is named."""
    from cgalab.errors import BatchShapeError, ParameterError

    rng = np.random.default_rng(12)
    x = rng.normal(size=(2, 5000, 3))
    w = rng.uniform(size=(2, 5000))
    origin = np.array([[0.1, 0.2, 0.3], [0.0, -0.1, 0.2]])
    out = np.empty((2, 5, 5))
    for weights, scale in ((None, 1.0), (w, 0.5), (None, np.array([2.0, 3.0]))):
        assert accumulate(x, weights, origin, scale, backend, out=out) is out
        assert np.array_equal(out, accumulate(x, weights, origin, scale, backend))
    four = np.empty((2, 4, 4))
    assert accumulator(x[..., :2], None, out=four) is four
    np.testing.assert_array_equal(four, accumulator(x[..., :2], None))
    with pytest.raises(BatchShapeError, match=r"accumulate\(out=...\).*\(2, 5, 5\)"):
        accumulate(x, None, origin, 1.0, backend, out=np.empty((5, 5)))
    with pytest.raises(ParameterError, match="C-contiguous"):
        accumulate(x, None, origin, 1.0, backend, out=np.empty((2, 5, 5)).transpose(0, 2, 1))
    with pytest.raises(ParameterError, match="float64"):
        accumulator(x, None, out=np.empty((2, 5, 5), dtype=np.float32))
