"""Distances and angles from inner products (sec. 5.1, 6.1, 7.1) against closed-form Euclidean geometry."""

from __future__ import annotations

import numpy as np
import pytest

from cgalab import cga
from cgalab.algebra import CGA
from cgalab.errors import DegenerateError

RNG = np.random.default_rng(51)


def test_inner_product_of_vectors_eq_5_10():
    u, v = RNG.standard_normal((2, 5))
    U, V = CGA.vector(u), CGA.vector(v)
    assert (U | V).scalar() == pytest.approx(u[:3] @ v[:3] - u[4] * v[3] - u[3] * v[4])


def test_distances_eq_5_11_to_5_13():
    x, y, c = RNG.standard_normal((3, 100, 3))
    assert cga.distance(x, y) == pytest.approx(np.linalg.norm(x - y, axis=1))
    assert cga.distance(cga.point(x[0]) * 4.0, y[0]) == pytest.approx(np.linalg.norm(x[0] - y[0]))
    n = RNG.standard_normal(3)
    n /= np.linalg.norm(n)
    plane = cga.plane(n * 3.0, 0.5)  # any normal length: plane() normalises
    assert cga.signed_distance(x, plane) == pytest.approx(x @ n - 0.5)
    assert cga.signed_distance(x[0], plane * -2.0) == pytest.approx(-(x[0] @ n - 0.5))
    spheres = cga.sphere(c, 0.3)
    assert cga.plane_sphere_distance(plane, spheres) == pytest.approx(c @ n - 0.5)


def test_sphere_product_and_inside_eq_5_14_5_15():
    c1, c2 = RNG.standard_normal((2, 50, 3))
    r1, r2 = RNG.uniform(0.1, 2, (2, 50))
    value = cga.sphere_product(cga.sphere(c1, r1), cga.sphere(c2, r2))
    np.testing.assert_allclose(2 * value, r1**2 + r2**2 - np.sum((c2 - c1) ** 2, axis=1), atol=1e-12)
    unit = cga.sphere([0, 0, 0], 1.0)
    assert cga.side([0.5, 0, 0], unit) == 1 and cga.inside([0.5, 0, 0], unit)
    assert cga.side([0, 1, 0], unit) == 0
    assert cga.side([0, 2, 0], unit) == -1
    assert cga.side([0, 1 + 1e-12, 0], unit) == 0  # within the tolerance: on the sphere
    np.testing.assert_array_equal(cga.side(np.array([[0, 0, 0], [3, 0, 0]]), unit), [1, -1])


def test_angles_between_lines_and_planes_eq_6_2_6_4():
    for angle in (0.0, 0.3, np.pi / 2, 2.5):
        d2 = np.array([np.cos(angle), np.sin(angle), 0.0])
        l1 = cga.line_through([0, 0, 1], [1, 0, 1])
        l2 = cga.line_through([5, 5, 5], np.array([5, 5, 5]) + d2)
        assert cga.angle(l1, l2) == pytest.approx(angle, abs=1e-7)
        p1 = cga.plane([0, 0, 1], 1.0)
        p2 = cga.plane([0, -np.sin(angle), np.cos(angle)], -2.0)
        assert cga.angle(p1, p2) == pytest.approx(angle, abs=1e-7)  # eq. 6.4: cos = pi1 . pi2
        direct = cga.angle(cga.direct(p1), cga.direct(p2))
        assert direct == pytest.approx(angle, abs=1e-7)


def test_half_angle_quaternion_eq_7_6_7_9():
    i = CGA.blade("e3^e2")
    for phi in (0.0, 0.4, 2.0, np.pi):
        q = cga.half_angle_quaternion(np.cos(phi), i)
        assert q == np.cos(phi / 2) + np.sin(phi / 2) * i
        assert cga.half_angle_quaternion(np.cos(phi), i, sign=-1) == np.cos(phi / 2) - np.sin(phi / 2) * i


def test_rotation_between_points_sec_7_1_1():
    for _ in range(5):
        a = RNG.standard_normal(3)
        b = RNG.standard_normal(3)
        b *= np.linalg.norm(a) / np.linalg.norm(b)
        q = cga.rotation_between(cga.point(a), cga.point(b))
        np.testing.assert_allclose(cga.down(cga.apply(q, cga.point(a))), b, atol=1e-12)
        assert len(cga.to_quaternion(q)) == 4
    with pytest.raises(DegenerateError, match="opposite"):
        cga.rotation_between(cga.point([1, 0, 0]), cga.point([-1, 0, 0]))
