"""Constructors of sec. 2.8 checked by classify against closed-form geometry on random inputs."""

from __future__ import annotations

import numpy as np
import pytest

from cgalab import cga
from cgalab.algebra import CGA
from cgalab.errors import BatchShapeError, CGAError, DegenerateError, ParameterError

RNG = np.random.default_rng(20061213)


def circumsphere(points):
    """Centre and radius of the sphere through four points: solve 2 (p_i - p_0) . c = |p_i|^2 - |p_0|^2."""
    p0, rest = points[0], points[1:]
    center = np.linalg.solve(2 * (rest - p0), np.sum(rest**2, axis=1) - p0 @ p0)
    return center, np.linalg.norm(points[0] - center)


def circumcircle(a, b, c):
    """Centre, radius and unit normal of the circle through three points (closed form)."""
    ab, ac = b - a, c - a
    normal = np.cross(ab, ac)
    center = a + (np.cross(normal, ab) * (ac @ ac) + np.cross(ac, normal) * (ab @ ab)) / (2 * normal @ normal)
    return center, np.linalg.norm(a - center), normal / np.linalg.norm(normal)


def parallel(u, v):
    return np.allclose(np.cross(u, v), 0, atol=1e-9) and u @ v != 0


def test_point_and_down_at_any_scale():
    x = RNG.standard_normal((100, 3))
    p = cga.point(x)
    assert p.batch_shape == (100,)
    np.testing.assert_allclose(cga.down(p), x, atol=1e-14)
    np.testing.assert_allclose(cga.down(p * -3.7), x, atol=1e-13)
    assert cga.point([0, 1, 0]) == cga.e2 + 0.5 * cga.einf + cga.e0  # eq. 2.23
    assert cga.point([0, 0, 0]) == cga.e0  # eq. 2.22
    with pytest.raises(CGAError, match="no e0 part"):
        cga.down(cga.plane([0, 0, 1], 1.0))


@pytest.mark.parametrize("trial", range(10))
def test_sphere_through_four_random_points(trial):
    pts = RNG.standard_normal((4, 3)) * 3
    center, radius = circumsphere(pts)
    c = cga.classify(cga.sphere_through(*pts), "direct")
    assert (c.kind, c.real) == ("sphere", True)
    np.testing.assert_allclose(c.center, center, atol=1e-8)
    assert c.radius == pytest.approx(radius, rel=1e-8)
    standard = cga.standard(cga.sphere_through(*pts))  # and the standard form is the sphere of eq. 2.24
    assert cga.classify(standard).center == pytest.approx(center, abs=1e-8)
    for p in pts:  # every point lies on it: P . S = 0
        assert (cga.point(p) | standard).scalar() == pytest.approx(0, abs=1e-9 * radius**4)


def test_sphere_standard_form_and_imaginary_sphere():
    s = cga.sphere([1, 2, 3], 2.0)
    assert s == cga.point([1, 2, 3]) - 2.0 * cga.einf
    c = cga.classify(s)
    assert (c.kind, c.real, c.radius, c.radius_squared) == ("sphere", True, 2.0, 4.0)
    imaginary = cga.classify(cga.sphere([1, 2, 3], radius_squared=-4.0))
    assert (imaginary.kind, imaginary.real, imaginary.radius, imaginary.radius_squared) == ("sphere", False, 2, -4)
    with pytest.raises(CGAError, match="radius must be >= 0"):
        cga.sphere([0, 0, 0], -1.0)


@pytest.mark.parametrize("trial", range(10))
def test_plane_through_three_random_points(trial):
    pts = RNG.standard_normal((3, 3))
    normal = np.cross(pts[1] - pts[0], pts[2] - pts[0])
    normal /= np.linalg.norm(normal)
    c = cga.classify(cga.plane_through(*pts), "direct")
    assert c.kind == "plane"
    assert parallel(c.normal, normal)
    np.testing.assert_allclose(pts @ c.normal, c.distance, atol=1e-12)  # x . n = d for the three points
    np.testing.assert_allclose(c.support, c.normal * c.distance, atol=1e-12)
    p = cga.classify(cga.plane([0, 0, 2], 1.5))
    assert p.normal.tolist() == [0, 0, 1] and p.distance == 1.5


@pytest.mark.parametrize("trial", range(10))
def test_circle_through_three_random_points(trial):
    a, b, c = RNG.standard_normal((3, 3)) * 2
    center, radius, normal = circumcircle(a, b, c)
    z = cga.classify(cga.circle_through(a, b, c), "direct")
    assert (z.kind, z.real) == ("circle", True)
    np.testing.assert_allclose(z.center, center, atol=1e-9)
    assert z.radius == pytest.approx(radius, rel=1e-9)
    assert parallel(z.normal, normal)
    axis = cga.classify(z.axis, "direct")  # Z ^ einf (eq. 6.31) is the line through the centre along the normal
    assert axis.kind == "line" and parallel(axis.direction, normal)
    np.testing.assert_allclose(np.cross(center - axis.support, axis.direction), 0, atol=1e-9)


def test_circle_of_two_spheres_closed_form():
    """Spheres at 0 and (d, 0, 0) of radii r1, r2 meet in the circle x = (d^2 + r1^2 - r2^2)/(2d)."""
    d, r1, r2 = 3.0, 2.0, 2.5
    z = cga.classify(cga.circle(cga.sphere([0, 0, 0], r1), cga.sphere([d, 0, 0], r2)))
    x = (d * d + r1 * r1 - r2 * r2) / (2 * d)
    assert (z.kind, z.real) == ("circle", True)
    np.testing.assert_allclose(z.center, [x, 0, 0], atol=1e-12)
    assert z.radius == pytest.approx(np.sqrt(r1 * r1 - x * x))
    assert parallel(z.normal, np.array([1.0, 0, 0]))
    apart = cga.classify(cga.circle(cga.sphere([0, 0, 0], 1.0), cga.sphere([d, 0, 0], 1.0)))
    assert (apart.kind, apart.real) == ("circle", False)  # spheres that do not meet: an imaginary circle
    # sphere ^ plane: the circle of latitude z = 1 on the sphere of radius 2
    lat = cga.classify(cga.circle(cga.sphere([0, 0, 0], 2.0), cga.plane([0, 0, 1], 1.0)))
    np.testing.assert_allclose(lat.center, [0, 0, 1], atol=1e-12)
    assert lat.radius == pytest.approx(np.sqrt(3))


def test_lines_from_points_and_planes():
    a, b = RNG.standard_normal((2, 3))
    l_ = cga.classify(cga.line_through(a, b), "direct")
    assert l_.kind == "line"
    np.testing.assert_allclose(l_.direction, (b - a) / np.linalg.norm(b - a), atol=1e-12)
    np.testing.assert_allclose(l_.moment, np.cross(a, l_.direction), atol=1e-12)
    foot = a - ((a @ l_.direction) * l_.direction)
    np.testing.assert_allclose(l_.support, foot, atol=1e-12)
    meet = cga.classify(cga.line(cga.plane([1, 0, 0], 1.0), cga.plane([0, 1, 0], 2.0)))  # x = 1, y = 2
    assert meet.kind == "line" and parallel(meet.direction, np.array([0, 0, 1.0]))
    np.testing.assert_allclose(meet.support, [1, 2, 0], atol=1e-12)


def test_point_pairs_from_points_and_spheres():
    a, b = RNG.standard_normal((2, 3))
    pp = cga.classify(cga.point_pair_of(a, b), "direct")
    assert (pp.kind, pp.real) == ("point_pair", True)
    np.testing.assert_allclose(pp.points, [a, b], atol=1e-12)
    np.testing.assert_allclose(pp.center, (a + b) / 2, atol=1e-12)
    assert pp.radius == pytest.approx(np.linalg.norm(b - a) / 2)
    # three unit spheres around (0,0,0), (1,0,0), (0,1,0) meet at (1/2, 1/2, +-1/sqrt(2))
    spheres = [cga.sphere(c, 1.0) for c in ([0, 0, 0], [1, 0, 0], [0, 1, 0])]
    both = cga.classify(cga.point_pair(*spheres))
    z = np.sqrt(0.5)
    assert sorted(both.points[:, 2].tolist()) == pytest.approx([-z, z])
    np.testing.assert_allclose(both.points[:, :2], 0.5, atol=1e-12)
    first, second = cga.dissect(cga.point_pair_of(a, b), "direct")
    np.testing.assert_allclose([cga.down(first), cga.down(second)], [a, b], atol=1e-12)
    # a sphere and a plane that do not meet, intersected with another plane: an imaginary pair
    far = cga.point_pair(cga.sphere([0, 0, 0], 1.0), cga.plane([0, 0, 1], 3.0), cga.plane([1, 0, 0], 0.0))
    assert cga.classify(far).real is False
    with pytest.raises(CGAError, match="imaginary"):
        cga.dissect(far)
    p1, _ = cga.dissect(far, strict=False)
    assert np.isnan(p1["e1"])


def test_representations_round_trip():
    pts = RNG.standard_normal((4, 3))
    for direct_form in (cga.sphere_through(*pts), cga.circle_through(*pts[:3]), cga.line_through(*pts[:2]),
                        cga.point_pair_of(*pts[:2]), cga.plane_through(*pts[:3])):
        assert cga.direct(cga.standard(direct_form)) == direct_form
        assert cga.classify(cga.standard(direct_form)).kind == cga.classify(direct_form, "direct").kind


def test_meet_and_join_of_direct_forms():
    s1 = cga.sphere_through([1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, 0, 1])  # unit sphere
    s2 = cga.sphere_through([2, 0, 0], [0, 0, 0], [1, 1, 0], [1, 0, 1])  # unit sphere at (1, 0, 0)
    c = cga.classify(cga.meet(s1, s2), "direct")
    assert c.kind == "circle"
    np.testing.assert_allclose(c.center, [0.5, 0, 0], atol=1e-12)
    plane = cga.join(cga.point([0, 0, 5]), cga.line_through([0, 0, 0], [1, 0, 0]))
    assert cga.classify(plane, "direct").kind == "plane"


def test_batches_of_entities():
    a, b, c = RNG.standard_normal((3, 1000, 3))
    circles = cga.circle_through(a, b, c)
    assert circles.batch_shape == (1000,)
    result = cga.classify(circles, "direct")
    assert result.kind.shape == (1000,) and set(result.kind) == {"circle"}
    for n in (0, 999):
        center, radius, _ = circumcircle(a[n], b[n], c[n])
        np.testing.assert_allclose(result.center[n], center, atol=1e-7)
        assert result.radius[n] == pytest.approx(radius, rel=1e-7)
    spheres = cga.sphere(a, np.abs(b[:, 0]) + 0.1)
    assert cga.classify(spheres).radius == pytest.approx(np.abs(b[:, 0]) + 0.1)


def test_degenerate_inputs_raise_clear_errors():
    with pytest.raises(DegenerateError, match="coincide"):
        cga.line_through([1, 2, 3], [1, 2, 3])
    with pytest.raises(DegenerateError, match="collinear"):
        cga.plane_through([0, 0, 0], [1, 1, 1], [2, 2, 2])
    with pytest.raises(DegenerateError, match="coincide"):
        cga.circle_through([0, 0, 0], [0, 0, 0], [1, 0, 0])
    with pytest.raises(DegenerateError, match="parallel"):
        cga.line(cga.plane([0, 0, 1], 0.0), cga.plane([0, 0, 2], 1.0))
    with pytest.raises(DegenerateError, match="normal"):
        cga.plane([0, 0, 0], 1.0)
    with pytest.raises(DegenerateError, match=r"1 of 2 batch entries"):
        cga.point_pair_of([[0, 0, 0], [1, 1, 1]], [[0, 0, 0], [2, 2, 2]])
    with pytest.raises(BatchShapeError, match=r"shape \(\.\.\., 3\)"):
        cga.point([1, 2])
    with pytest.raises(CGAError, match="non-finite"):
        cga.point([np.nan, 0, 0])
    # collinear points give the line through them: a circle of infinite radius, said so by classify
    assert cga.classify(cga.circle_through([0, 0, 0], [1, 0, 0], [2, 0, 0]), "direct").kind == "line"
    assert cga.classify(cga.sphere_through([0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 3, 0]), "direct").kind == "plane"
    with pytest.raises(DegenerateError, match="one circle"):
        cga.sphere_through([0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0])  # four concyclic points


def test_sphere_and_plane_that_do_not_meet_give_an_imaginary_circle():
    z = cga.classify(cga.circle(cga.sphere([0, 0, 0], 1.0), cga.plane([0, 0, 1], 2.0)))
    assert (z.kind, z.real) == ("circle", False)
    np.testing.assert_allclose(z.center, [0, 0, 2], atol=1e-12)  # the foot of the centre on the plane
    assert z.radius_squared == pytest.approx(1.0 - 4.0)  # r^2 - d^2 < 0


def test_plane_broadcasts_normal_and_distance():
    planes = cga.plane([0, 0, 2], np.array([0.0, 1.0, 2.5]))
    assert planes.batch_shape == (3,)
    np.testing.assert_allclose(cga.classify(planes).distance, [0.0, 1.0, 2.5])
    with pytest.raises(BatchShapeError, match="do not broadcast"):
        cga.plane(np.ones((2, 3)), np.ones(3))


@pytest.mark.parametrize("make, operand", [
    (lambda: cga.point([1 + 5j, 0, 0]), "x"),
    (lambda: cga.point(["1", "2", "3"]), "x"),  # NumPy would parse the strings
    (lambda: cga.sphere([0, 0, 0], 2j), "radius"),
    (lambda: cga.sphere([0, 0, 0], radius_squared=[1, 1j]), "radius_squared"),
    (lambda: cga.sphere([0, 1j, 0], 1.0), "center"),
    (lambda: cga.plane([0, 0, 1j], 1.0), "normal"),
    (lambda: cga.plane([0, 0, 1], 1 + 0j), "distance"),
    (lambda: cga.line_through([0, 0, 0], [1j, 0, 0]), "p2"),
    (lambda: cga.sphere_through([0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, "1"]), "p4"),
    (lambda: cga.point_pair_of(np.zeros((2, 3)), np.ones((2, 3)) * 1j), "p2"),
    (lambda: cga.circle(CGA.vector(np.array([1j, 0, 0, 0, 1])), cga.sphere([0, 0, 0], 1.0)), "s1"),
    (lambda: cga.down(CGA.vector(np.array([1j, 0, 0, 0, 1]))), "down's argument"),
    (lambda: cga.translator([0, 2j, 0]), "t"),
    (lambda: cga.rotor([0, 0, 1], 1j), "angle"),
    (lambda: cga.distance([0, 0, 0], [1j, 0, 0]), "b"),
])
def test_complex_and_non_numeric_input_is_rejected_naming_the_operand(make, operand):
    """Complex values were truncated to their real part (a ComplexWarning at most), strings parsed."""
    with pytest.raises(ParameterError, match=f"^{operand} "):
        make()


def _spheres(centers, radius):
    return cga.sphere(np.asarray(centers, float), radius)


def test_meets_at_infinity_raise_instead_of_nan_centres():
    """Concentric spheres gave a 'circle' with NaN centre and infinite radius; one check, einf ^ X != 0."""
    with pytest.raises(DegenerateError, match="concentric"):
        cga.circle(cga.sphere([1, 2, 3], 1.0), cga.sphere([1, 2, 3], 2.0))
    with pytest.raises(DegenerateError, match=r"concentric .* \(1 of 2 batch entries\)"):  # compiled (c backend)
        cga.circle(_spheres([[0, 0, 0], [0, 0, 0]], 1.0), _spheres([[0, 0, 0], [1, 0, 0]], 2.0))
    with pytest.raises(DegenerateError, match="parallel"):
        cga.circle(cga.plane([0, 0, 1], 0.0), cga.plane([0, 0, 1], 1.0))
    with pytest.raises(DegenerateError, match="collinear"):  # coaxial spheres: no point pair
        cga.point_pair(cga.sphere([0, 0, 0], 1.0), cga.sphere([1, 0, 0], 1.5), cga.sphere([3, 0, 0], 1.0))
    with pytest.raises(DegenerateError, match="coplanar"):  # the three faces of a prism
        cga.point_pair(*(cga.plane(n, 0.5) for n in ([1, 0, 0], [0, 1, 0], [1, 1, 0])))
    with pytest.raises(DegenerateError, match="collinear"):  # a plane parallel to the two spheres' circle
        cga.point_pair(cga.sphere([0, 0, 0], 1.0), cga.sphere([0, 0, 1], 1.0), cga.plane([0, 0, 1], 3.0))
    # what still meets: a sphere and a plane, two planes (a line), three spheres in general position
    assert cga.classify(cga.circle(cga.sphere([0, 0, 0], 1.0), cga.plane([0, 0, 1], 0.5))).kind == "circle"
    assert cga.classify(cga.circle(cga.plane([1, 0, 0], 0.0), cga.plane([0, 0, 1], 0.5))).kind == "line"
    pair = cga.point_pair(cga.sphere([0, 0, 0], 1.0), cga.sphere([1, 0, 0], 1.0), cga.sphere([0, 1, 0], 1.0))
    assert cga.classify(pair).kind == "point_pair"
