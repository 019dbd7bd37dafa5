"""Sphere, plane and circle fits (thesis ch. 5): worked examples, exact data, bias on caps, invariance, RANSAC."""

from __future__ import annotations

import numpy as np
import pytest

from cgalab import fit
from cgalab.cga import e0, e1, e2, e3, einf
from cgalab.errors import BatchShapeError, CGAError, DegenerateError, ParameterError
from cgalab.fit import solvers
from cgalab.fit.accumulate import accumulator

RNG = np.random.default_rng(5)
THESIS_POINTS = np.array([[1, 0, 0], [1, 1, 0], [0, 0, 1], [0, 1, 1], [-1, 0, 1]], dtype=float)


def on_sphere(center, radius, n, cap_degrees=180.0, noise=0.0, rng=RNG):
    z = rng.uniform(np.cos(np.radians(cap_degrees)), 1, n)
    phi = rng.uniform(0, 2 * np.pi, n)
    s = np.sqrt(1 - z * z)
    p = np.stack([s * np.cos(phi), s * np.sin(phi), z], axis=1)
    return center + radius * p + noise * rng.standard_normal(p.shape)


def on_plane(normal, distance, n):
    normal = normal / np.linalg.norm(normal)
    a = np.cross(normal, [1.0, 0, 0] if abs(normal[0]) < 0.9 else [0, 1.0, 0])
    a /= np.linalg.norm(a)
    b = np.cross(normal, a)
    uv = RNG.uniform(-3, 3, (n, 2))
    return distance * normal + uv[:, :1] * a + uv[:, 1:] * b


def test_thesis_example_sphere_sec_5_3_4():
    s = solvers.eigen(accumulator(THESIS_POINTS, np.ones(5)))
    expected = np.array([-0.301511, 0.301511, -0.301511, -0.603023, 0.603023])
    np.testing.assert_allclose(s * np.sign(s[-1]), expected, atol=1e-6)
    result = fit.sphere(THESIS_POINTS, method="thesis-eigen")
    # the printed centre (0.5, 0.5, -0.5) has a sign typo (CONVENTIONS.md): it is (-0.5, 0.5, -0.5)
    np.testing.assert_allclose(result.center, [-0.5, 0.5, -0.5], atol=1e-12)
    assert result.radius**2 == pytest.approx(2.75)
    assert result.vector == -0.5 * e1 + 0.5 * e2 - 0.5 * e3 - einf + e0  # the thesis's second form of S
    for method in fit.METHODS:  # exact data: every method agrees
        np.testing.assert_allclose(fit.sphere(THESIS_POINTS, method=method).center, [-0.5, 0.5, -0.5], atol=1e-9)


def test_thesis_example_plane_sec_5_3_4():
    points = THESIS_POINTS.copy()
    points[4] = [-1, 0, 2]
    s = solvers.eigen(accumulator(points, np.ones(5)))
    np.testing.assert_allclose(s * np.sign(s[0]), [0.57735, 0, 0.57735, 0.57735, 0], atol=1e-5)
    for method in ("thesis-eigen", "pratt", "geometric"):
        result = fit.sphere_or_plane(points, method=method)
        assert result.kind == "plane"
        sign = np.sign(result.normal[0])
        np.testing.assert_allclose(sign * result.normal, np.array([1, 0, 1]) / np.sqrt(2), atol=1e-12)
        assert sign * result.distance == pytest.approx(1 / np.sqrt(2))  # the plane x + z = 1
        assert np.isnan(result.radius) and np.isnan(result.center).all()
    with pytest.raises(DegenerateError, match="coplanar"):
        fit.sphere(points)


@pytest.mark.parametrize("method", fit.METHODS)
def test_exact_spheres_are_recovered(method):
    for _ in range(5):
        center, radius = RNG.uniform(-10, 10, 3), RNG.uniform(0.5, 5)
        result = fit.sphere(on_sphere(center, radius, 50), method=method)
        np.testing.assert_allclose(result.center, center, atol=1e-9 * max(1, np.abs(center).max()))
        assert result.radius == pytest.approx(radius, abs=1e-9)
        assert result.rms < 1e-9


@pytest.mark.parametrize("method", ["thesis-eigen", "pratt", "geometric"])
def test_exact_planes_are_recovered(method):
    for _ in range(5):
        normal, distance = RNG.standard_normal(3), RNG.uniform(-5, 5)
        normal /= np.linalg.norm(normal)
        result = fit.sphere_or_plane(on_plane(normal, distance, 40), method=method)
        assert result.kind == "plane"
        sign = np.sign(result.normal @ normal)
        np.testing.assert_allclose(sign * result.normal, normal, atol=1e-9)
        assert sign * result.distance == pytest.approx(distance, abs=1e-9)


@pytest.mark.parametrize("cap, pratt_tolerance", [(90, 0.01), (30, 0.01), (15, 0.02)])
def test_radius_bias_on_noisy_caps(cap, pratt_tolerance):
    """Noise 0.01 on a unit sphere: Pratt and geometric stay within the noise, Kasa shrinks on small caps."""
    rng = np.random.default_rng(cap)
    sets = np.stack([on_sphere(np.zeros(3), 1.0, 300, cap, noise=0.01, rng=rng) for _ in range(20)])
    bias = {m: np.mean(fit.sphere(sets, method=m).radius) - 1 for m in fit.METHODS}
    assert abs(bias["pratt"]) < pratt_tolerance
    assert abs(bias["geometric"]) < pratt_tolerance
    if cap <= 30:
        assert bias["thesis-linear"] < -0.03  # Kasa's known shrinkage
        assert bias["thesis-linear"] < bias["pratt"] - 0.02


@pytest.mark.parametrize("method", ["pratt", "geometric"])
def test_invariant_under_moves_and_scaling(method):
    points = on_sphere(np.zeros(3), 1.0, 100, 40, noise=0.02)
    reference = fit.sphere(points, method=method)
    shift, scale = np.array([1e3, -2e3, 5e2]), 250.0
    moved = fit.sphere(points * scale + shift, method=method)
    np.testing.assert_allclose(moved.center, reference.center * scale + shift, rtol=0, atol=1e-6 * scale)
    assert moved.radius == pytest.approx(reference.radius * scale, rel=1e-9)
    np.testing.assert_allclose(moved.residuals, reference.residuals * scale, atol=1e-6 * scale)


def test_thesis_eigen_depends_on_the_origin():
    points = on_sphere(np.zeros(3), 1.0, 100, 40, noise=0.02)
    a = fit.sphere(points, method="thesis-eigen").radius
    b = fit.sphere(points + 50.0, method="thesis-eigen").radius
    assert abs(a - b) > 1e-3  # the faithful sec. 5.3 fit is not translation invariant


def test_geometric_fit_against_scipy_least_squares():
    from scipy.optimize import least_squares

    points = on_sphere(np.array([1.0, 2.0, 3.0]), 2.0, 60, 50, noise=0.05)
    ours = fit.sphere(points, method="geometric")
    start = fit.sphere(points, method="pratt")
    ref = least_squares(lambda p: np.linalg.norm(points - p[:3], axis=1) - p[3],
                        np.r_[start.center, start.radius], xtol=1e-15, ftol=1e-15, gtol=1e-15)
    np.testing.assert_allclose(np.r_[ours.center, ours.radius], ref.x, atol=1e-8)
    assert ours.rms <= start.rms + 1e-15


def test_weights_and_batches():
    points = on_sphere(np.zeros(3), 1.0, 40, noise=0.01)
    outliers = RNG.uniform(-3, 3, (10, 3))
    weights = np.r_[np.ones(40), np.zeros(10)]
    weighted = fit.sphere(np.vstack([points, outliers]), weights=weights)
    plain = fit.sphere(points)
    np.testing.assert_allclose(weighted.center, plain.center, atol=1e-12)
    assert weighted.radius == pytest.approx(plain.radius)
    sets = np.stack([on_sphere(RNG.uniform(-1, 1, 3), RNG.uniform(1, 2), 30, noise=0.01) for _ in range(6)])
    batch = fit.sphere(sets, method="geometric")
    assert batch.center.shape == (6, 3) and batch.residuals.shape == (6, 30)
    for m in range(6):
        single = fit.sphere(sets[m], method="geometric")
        np.testing.assert_allclose(batch.center[m], single.center, atol=1e-10)
    mixed = fit.sphere_or_plane(np.stack([on_plane(np.array([0, 0, 1.0]), 1.0, 30), sets[0]]))
    assert mixed.kind.tolist() == ["plane", "sphere"]


def test_circle_fit():
    center, radius = np.array([1.0, -2.0, 0.5]), 1.7
    normal = np.array([1.0, 2.0, 2.0]) / 3
    a = np.cross(normal, [1.0, 0, 0])
    a /= np.linalg.norm(a)
    b = np.cross(normal, a)
    t = RNG.uniform(0, 2 * np.pi, 25)
    points = center + radius * (np.cos(t)[:, None] * a + np.sin(t)[:, None] * b)
    for method in fit.METHODS:
        result = fit.circle(points, method=method)
        np.testing.assert_allclose(result.center, center, atol=1e-9)
        assert result.radius == pytest.approx(radius, abs=1e-9)
        assert abs(result.normal @ normal) == pytest.approx(1)
        assert result.rms < 1e-9
    from cgalab import cga

    z = cga.classify(result.vector)  # the standard form S ^ pi is that circle
    assert z.kind == "circle" and z.radius == pytest.approx(radius)
    noisy = fit.circle(points + 0.01 * RNG.standard_normal(points.shape))
    assert noisy.radius == pytest.approx(radius, abs=0.02)


def test_ransac_with_40_percent_outliers():
    rng = np.random.default_rng(7)
    center, radius = np.array([0.5, -1.0, 2.0]), 1.5
    good = on_sphere(center, radius, 120, noise=0.002, rng=rng)
    bad = rng.uniform(-4, 4, (80, 3)) + center
    points = np.vstack([good, bad])
    result = fit.ransac(points, "sphere", threshold=0.02, rng=1)
    np.testing.assert_allclose(result.center, center, atol=0.01)
    assert result.radius == pytest.approx(radius, abs=0.01)
    assert result.inliers[:120].mean() > 0.95 and result.inliers[120:].mean() < 0.1
    plane_points = np.vstack([on_plane(np.array([0, 1.0, 0]), 2.0, 60), rng.uniform(-3, 3, (40, 3))])
    plane = fit.ransac(plane_points, "plane", threshold=0.01, rng=2)
    assert plane.kind == "plane" and abs(plane.normal[1]) == pytest.approx(1, abs=1e-9)
    either = fit.ransac(points, "sphere_or_plane", threshold=0.02, rng=3)
    assert either.kind == "sphere"


def test_bad_input_raises_clear_errors():
    with pytest.raises(CGAError, match="at least 4 points"):
        fit.sphere(THESIS_POINTS[:3])
    with pytest.raises(CGAError, match="non-finite"):
        fit.sphere(np.vstack([THESIS_POINTS, [np.nan, 0, 0]]))
    with pytest.raises(DegenerateError, match="coincide"):
        fit.sphere(np.ones((10, 3)))
    with pytest.raises(DegenerateError):
        fit.sphere(np.outer(np.arange(10.0), [1, 2, 3]))  # collinear
    with pytest.raises(BatchShapeError, match=r"\(\.\.\., N, 3\)"):
        fit.sphere(np.ones((10, 2)))
    with pytest.raises(CGAError, match="unknown method"):
        fit.sphere(THESIS_POINTS, method="least-squares")
    with pytest.raises(CGAError, match="non-negative"):
        fit.sphere(THESIS_POINTS, weights=[1, 1, 1, 1, -1])
    with pytest.raises(CGAError, match="model"):
        fit.ransac(THESIS_POINTS, "cylinder")


_T = np.linspace(0, 2 * np.pi, 12, endpoint=False)
#: point sets that span too little for some model, with the words of the error and how many directions they span
DEGENERATE = {
    "coincident": (np.ones((10, 3)), "coincide", 0),
    "two distinct points": (np.array([[0, 0, 0], [1, 2, 3]] * 5, float), "collinear", 1),
    "collinear": (np.outer(np.arange(10.0), [1, 2, 3]) + [5, -1, 2], "collinear", 1),
    "three distinct points": (np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]] * 4, float) + [1, 2, 3], "coplanar", 2),
    "concyclic": (np.stack([np.cos(_T), np.sin(_T), np.zeros(12)], 1) * 2 + [1, 2, 3], "coplanar", 2),
}


@pytest.mark.parametrize("method", fit.METHODS)
@pytest.mark.parametrize("name", DEGENERATE)
def test_every_method_raises_on_point_sets_that_span_too_little(name, method):
    """thesis-eigen fitted a sphere of radius 2.57 with rms 0 to ten coincident points; concyclic points gave
    one of the infinitely many spheres through their circle. One check, on the points' spread, for all."""
    points, words, rank = DEGENERATE[name]
    with pytest.raises(DegenerateError, match=words):
        fit.sphere(points, method=method)
    if rank < 2 or method == "thesis-linear":  # Kasa fixes the e0 coefficient: no plane
        with pytest.raises(DegenerateError, match=words):
            fit.sphere_or_plane(points, method=method)
    else:
        plane = fit.sphere_or_plane(points, method=method)  # coplanar points: their plane, for every method
        assert plane.kind == "plane" and abs(plane.normal[2]) == pytest.approx(1.0)
        assert plane.distance * np.sign(plane.normal[2]) == pytest.approx(3.0) and plane.rms < 1e-12
    if rank < 2:
        with pytest.raises(DegenerateError, match=words):
            fit.circle(points, method=method)
    else:
        circle = fit.circle(points, method=method)
        assert np.isfinite(circle.radius) and circle.rms < 1e-6
    with pytest.raises(DegenerateError, match=words):
        fit.ransac(points, "sphere", method=method, rng=0)
    if rank < 2:
        with pytest.raises(DegenerateError, match=words):
            fit.ransac(points, "plane", method=method, rng=0)


def test_degenerate_sets_are_found_in_batches_and_by_their_weights():
    good = on_sphere(np.zeros(3), 1.0, 12)
    with pytest.raises(DegenerateError, match=r"coplanar \(1 of 2 batch entries\)"):
        fit.sphere(np.stack([good, DEGENERATE["concyclic"][0]]))
    weights = np.r_[np.ones(4), np.zeros(8)]  # only four points count, and they lie in one plane
    flat = good.copy()
    flat[:4, 2] = 0.25
    with pytest.raises(DegenerateError, match="coplanar"):
        fit.sphere(flat, weights=weights)
    far = DEGENERATE["concyclic"][0] + 1e6  # exactly concyclic data far away stay concyclic
    with pytest.raises(DegenerateError, match="coplanar"):
        fit.sphere(far)
    assert fit.sphere_or_plane(far).kind == "plane"
    cap = on_sphere(np.zeros(3), 1.0, 50, cap_degrees=1.0)  # a thin cap is no plane
    assert fit.sphere(cap).radius == pytest.approx(1.0)


def test_ransac_checks_its_parameters():
    points = on_sphere(np.zeros(3), 1.0, 50)
    for bad in ({"iterations": 0}, {"iterations": -5}, {"iterations": 2.5}, {"threshold": -0.1},
                {"threshold": 0.0}, {"threshold": np.nan}, {"confidence": 1.0}, {"confidence": 0.0},
                {"confidence": np.nan}):
        name = next(iter(bad))
        with pytest.raises(ParameterError, match=name) as raised:
            fit.ransac(points, **bad)
        assert isinstance(raised.value, ValueError)
    with pytest.raises(CGAError, match="unknown method"):
        fit.ransac(points, method="least-squares")
    few = fit.ransac(points, iterations=3, rng=0)  # never more samples than asked for
    assert few.kind == "sphere"


def test_ransac_plane_model_gives_a_plane():
    rng = np.random.default_rng(3)
    flat = np.c_[rng.uniform(-1, 1, (200, 2)), 0.001 * rng.standard_normal(200)]
    points = np.vstack([flat, rng.uniform(-1, 1, (50, 3))])
    for method in fit.METHODS:
        plane = fit.ransac(points, "plane", threshold=0.005, method=method, rng=1)
        assert plane.kind == "plane" and abs(plane.normal[2]) == pytest.approx(1.0, abs=1e-3)


@pytest.mark.parametrize("fitter", [fit.sphere, fit.sphere_or_plane, fit.circle, fit.ransac])
def test_complex_points_and_weights_are_rejected(fitter):
    """Complex points were truncated to their real parts with a ComplexWarning."""
    with pytest.raises(ParameterError, match="^points .*complex"):
        fitter(THESIS_POINTS + 1j)
    if fitter is not fit.ransac:
        with pytest.raises(ParameterError, match="^weights .*complex"):
            fitter(THESIS_POINTS, weights=np.ones(5) * (1 + 1j))


def test_fitted_vectors_carry_the_standard_form():
    """A fit's ``.vector`` is a standard form (eq. 2.24, 2.26, 2.28) and says so: classify reads it as one."""
    sphere_points = on_sphere(np.array([1.0, 2.0, 3.0]), 2.0, 40)
    plane_points = on_plane(np.array([0.0, 0.0, 1.0]), 1.5, 40)
    circle_points = np.c_[np.cos(np.linspace(0, 6, 20)), np.sin(np.linspace(0, 6, 20)), np.zeros(20)]
    results = [(fit.sphere(sphere_points), "sphere"), (fit.sphere_or_plane(plane_points), "plane"),
               (fit.sphere_or_plane(np.stack([sphere_points, sphere_points + 1])), "sphere"),
               (fit.circle(circle_points), "circle"), (fit.ransac(sphere_points, "sphere", rng=4), "sphere")]
    from cgalab import cga

    for result, kind in results:
        assert result.vector.form == "standard", kind
        assert np.all(cga.classify(result.vector).kind == kind)
