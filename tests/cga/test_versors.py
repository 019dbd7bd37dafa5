"""Rotors, translators, motors and screws (sec. 2.9) against rotation matrices and closed-form motion."""

from __future__ import annotations

import numpy as np
import pytest

from cgalab import cga
from cgalab.algebra import CGA
from cgalab.errors import CGAError, DegenerateError

RNG = np.random.default_rng(29)


def rodrigues(axis, angle):
    """Right-handed rotation matrix about a unit axis (Rodrigues' formula)."""
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


@pytest.mark.parametrize("trial", range(10))
def test_rotor_about_any_line_matches_rotation_matrix(trial):
    a, b, x = RNG.standard_normal((3, 3))
    angle = RNG.uniform(-np.pi, np.pi)
    rotor = cga.rotor(cga.line_through(a, b), angle)  # turns right-handedly about a -> b
    expected = a + rodrigues(b - a, angle) @ (x - a)
    np.testing.assert_allclose(cga.down(cga.apply(rotor, cga.point(x))), expected, atol=1e-12)
    assert rotor * ~rotor == CGA.scalar(1.0)
    # the same rotor from the standard form of the line, and about the origin from a direction
    assert cga.rotor(cga.standard(cga.line_through(a, b)), angle) == rotor
    origin = cga.rotor(b - a, angle)
    np.testing.assert_allclose(cga.down(cga.apply(origin, cga.point(x))), rodrigues(b - a, angle) @ x, atol=1e-12)


def test_rotor_convention_of_eq_2_36():
    """exp(-phi/2 L) with L = dual(e0 ^ P(v) ^ einf) rotates by -phi about v (CONVENTIONS.md)."""
    v = np.array([0.0, 0.0, 1.0])
    line = (cga.e0 ^ cga.point(v) ^ cga.einf).dual()
    thesis_rotor = (-0.3 * line).exp()
    assert thesis_rotor == cga.rotor(v, -0.6)


def test_translator_and_motor():
    t, x = RNG.standard_normal((2, 3))
    assert cga.translator([4, 0, 0]) == 1 - 2 * cga.e1 * cga.einf  # eq. 2.42
    np.testing.assert_allclose(cga.down(cga.apply(cga.translator(t), cga.point(x))), x + t, atol=1e-14)
    angle, axis = 0.7, RNG.standard_normal(3)
    motor = cga.motor(cga.rotor(axis, angle), cga.translator(t))  # rotate, then translate
    np.testing.assert_allclose(cga.down(cga.apply(motor, cga.point(x))), rodrigues(axis, angle) @ x + t,
                               atol=1e-12)
    moved_sphere = cga.classify(cga.apply(motor, cga.sphere(x, 0.5)))
    np.testing.assert_allclose(moved_sphere.center, rodrigues(axis, angle) @ x + t, atol=1e-12)
    assert moved_sphere.radius == pytest.approx(0.5)


def test_screw_eq_2_48_2_49():
    a, b, x = RNG.standard_normal((3, 3))
    angle, shift = 1.1, 0.8
    screw = cga.screw(cga.line_through(a, b), angle, shift)
    u = (b - a) / np.linalg.norm(b - a)
    expected = a + rodrigues(u, angle) @ (x - a) + shift * u
    np.testing.assert_allclose(cga.down(cga.apply(screw, cga.point(x))), expected, atol=1e-12)
    twist = cga.twist(screw)
    assert twist.grades == {2}
    assert cga.from_twist(twist) == screw
    assert cga.screw([0, 0, 1], 0.0, 2.0) == cga.translator([0, 0, 2])  # a pure translation
    assert cga.screw([0, 0, 1], 0.4, 0.0) == cga.rotor([0, 0, 1], 0.4)  # a pure rotation


def test_apply_to_every_kind_of_object():
    a, b, c, x = RNG.standard_normal((4, 3))
    motor = cga.motor(cga.rotor(RNG.standard_normal(3), 0.9), cga.translator(RNG.standard_normal(3)))

    def move(p):
        return cga.down(cga.apply(motor, cga.point(p)))

    circle = cga.classify(cga.apply(motor, cga.circle_through(a, b, c)), "direct")
    reference = cga.classify(cga.circle_through(move(a), move(b), move(c)), "direct")
    np.testing.assert_allclose(circle.center, reference.center, atol=1e-10)
    assert circle.radius == pytest.approx(reference.radius)
    line = cga.classify(cga.apply(motor, cga.line_through(a, b)), "direct")
    np.testing.assert_allclose(line.direction, cga.classify(cga.line_through(move(a), move(b)), "direct").direction,
                               atol=1e-12)
    plane = cga.classify(cga.apply(motor, cga.plane([0, 0, 1], 1.0)))
    assert plane.kind == "plane"
    assert cga.signed_distance(move([5, -2, 1]), cga.plane(plane.normal, plane.distance)) == pytest.approx(0)
    # composition: applying M1 then M2 is applying M2 M1
    m2 = cga.translator([1, 2, 3])
    np.testing.assert_allclose(cga.down(cga.apply(m2 * motor, cga.point(x))), move(x) + [1, 2, 3], atol=1e-12)


def test_interpolate_through_twists_eq_2_50_2_51():
    m1 = cga.screw([0, 0, 1], 0.3, 1.0)
    m2 = cga.screw([0, 0, 1], 1.5, 3.0)
    for method in ("twist", "relative"):
        assert cga.interpolate(m1, m2, 0.0, method) == m1
        assert cga.interpolate(m1, m2, 1.0, method) == m2
        # about one common axis the twist is linear: halfway is the screw of the mean angle and shift
        assert cga.interpolate(m1, m2, 0.5, method) == cga.screw([0, 0, 1], 0.9, 2.0)
    path = cga.interpolate(m1, m2, np.linspace(0, 1, 11))
    assert path.batch_shape == (11,)
    with pytest.raises(CGAError, match="method"):
        cga.interpolate(m1, m2, 0.5, "cubic")


def test_earth_sun_rotation_of_sec_2_13_1():
    """The CLUScript: axis = *(a ^ b ^ einf) normalised, R = exp(-angle/2 axis), Earth turned by R."""
    a, b = cga.point([0, -2, 0]), cga.point([0, 2, 0])
    axis = (a ^ b ^ cga.einf).dual()
    axis = axis / abs(axis)
    earth = cga.point([2, 0, 0]) - 0.125 * cga.einf  # VecN3(2,0,0) - 0.125 einf: radius 1/2 at (2, 0, 0)
    sun = cga.e0 - 0.5 * cga.einf
    assert cga.classify(sun).radius == pytest.approx(1.0)
    for degrees in (0, 45, 90, 180):
        angle = np.radians(degrees)
        rotor = (-angle / 2 * axis).exp()
        moved = cga.classify(cga.apply(rotor, earth))
        # the axis runs along the y axis; exp(-angle/2 L) turns by -angle about a -> b = +y (CONVENTIONS.md)
        expected = rodrigues([0, 1, 0], -angle) @ np.array([2.0, 0, 0])
        np.testing.assert_allclose(moved.center, expected, atol=1e-12)
        assert moved.radius == pytest.approx(0.5)


def test_limits_of_chapter_4():
    """A sphere of growing radius tends to a plane (eq. 4.5-4.14); a rotor about a receding line to a translator
    (eq. 4.15-4.23)."""
    n, d = np.array([0.0, 0.0, 1.0]), 0.7
    for t in (1e2, 1e4, 1e6):
        sphere = cga.sphere(-t * n, t + d)  # centre -t n, radius t + d: it touches the plane x . n = d
        limit = -sphere / t
        assert limit.isclose(cga.plane(n, d), atol=10 / t)
    shift = 0.4
    for s in (1e2, 1e4, 1e6):
        line = -(cga.e1 ^ cga.e2) + s * (cga.e2 ^ cga.einf)  # eq. 4.15
        half = np.arctan2(shift, s)
        rotor = np.cos(half) - np.sin(half) * line  # eq. 4.16-4.18
        assert rotor.isclose(1 - shift * (cga.e2 ^ cga.einf), atol=10 / s)  # eq. 4.23


def test_bad_axes_raise():
    with pytest.raises(DegenerateError, match="non-zero direction"):
        cga.rotor([0, 0, 0], 1.0)
    with pytest.raises(CGAError, match="line"):
        cga.rotor(cga.point([1, 2, 3]), 1.0)
    with pytest.raises(CGAError, match="not a line"):
        cga.rotor(cga.circle_through([1, 0, 0], [0, 1, 0], [0, 0, 1]), 1.0)
