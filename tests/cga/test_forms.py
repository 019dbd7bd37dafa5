"""Entities carry their form (issue 14): each constructor's form against its thesis equation, the consumers that
read it, and the examples of the issue, for single entities and batches on every backend."""

from __future__ import annotations

import numpy as np
import pytest

from cgalab import cga
from cgalab.algebra import CGA
from cgalab.algebra.forms import BOTH, DIRECT, STANDARD
from cgalab.compiler import compile
from cgalab.errors import CGAError

RNG = np.random.default_rng(14)
A, B, C = [1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]


def plain(x):
    """``x`` without its form, as if built from its coefficients."""
    return CGA.from_rows(x.values, x.type)


def on(x, entity):
    """Does the point x lie on the entity, read in the form it carries (X . A = 0 or X ^ A = 0)?"""
    p = cga.point(x)
    product = (p | entity) if entity.form == STANDARD else (p ^ entity)
    return bool(np.all(product.coefficient_norm() <= 1e-12 * entity.coefficient_norm()))


@pytest.mark.parametrize("backend", ["auto", "numpy"])
def test_the_issue_examples_single(backend):
    line = cga.line_through([0, 0, 0], [1, 1, 1], backend=backend)
    assert cga.classify(line, backend=backend).kind == "line"
    assert cga.classify(cga.circle_through(A, B, C, backend=backend), backend=backend).kind == "circle"
    first, second = cga.dissect(cga.point_pair_of(A, B, backend=backend), backend=backend)
    np.testing.assert_allclose([cga.down(first), cga.down(second)], [A, B], atol=1e-12)
    pair = cga.classify(cga.meet(cga.direct(cga.sphere([0, 0, 0], 2.0)), line), backend=backend)
    assert pair.kind == "point_pair" and pair.real
    np.testing.assert_allclose(sorted(pair.points[:, 0]), 2 / np.sqrt(3) * np.array([-1, 1]), atol=1e-12)
    np.testing.assert_allclose(pair.points[:, 0:1] * np.ones(3), pair.points, atol=1e-12)  # on the line x=y=z


@pytest.mark.parametrize("backend", ["auto", "numpy"])
def test_the_issue_examples_batched(backend):
    n = 7
    t, d, a, b, c = RNG.standard_normal((5, n, 3))
    radius = RNG.uniform(0.5, 2.0, n)
    lines = cga.line_through(t, t + d, backend=backend)
    assert lines.form == DIRECT and set(cga.classify(lines, backend=backend).kind) == {"line"}
    circles = cga.circle_through(a, b, c, backend=backend)
    assert circles.form == DIRECT and set(cga.classify(circles, backend=backend).kind) == {"circle"}
    first, second = cga.dissect(cga.point_pair_of(a, b, backend=backend), backend=backend)
    np.testing.assert_allclose(cga.down(first), a, atol=1e-9)
    np.testing.assert_allclose(cga.down(second), b, atol=1e-9)
    pairs = cga.classify(cga.meet(cga.direct(cga.sphere(t, radius)), lines), backend=backend)
    assert set(pairs.kind) == {"point_pair"} and np.all(pairs.real)
    unit = d / np.linalg.norm(d, axis=-1, keepdims=True)
    expected = t[:, None] + np.array([1.0, -1.0])[:, None] * (radius[:, None] * unit)[:, None]  # t +- r u
    found = np.sort(pairs.points, axis=1)
    np.testing.assert_allclose(found, np.sort(expected, axis=1), atol=1e-9)


def constructors():
    """(name, entity, form, the entity built by its thesis equation without forms, a point on it)."""
    e0, einf = CGA.e0, CGA.einf

    def p(x):
        x = np.asarray(x, dtype=float)
        return CGA.vector(np.r_[x, x @ x / 2, 1.0])  # eq. 2.20

    sphere, ground, side = cga.sphere([0, 0, 0], 1.0), cga.plane([0, 0, 1], 0.0), cga.plane([0, 1, 0], 0.0)
    return [
        ("point 2.20", cga.point([1, 2, 3]), BOTH, p([1, 2, 3]), [1, 2, 3]),
        ("sphere 2.24", sphere, STANDARD, p([0, 0, 0]) - 0.5 * einf, C),
        ("sphere_through 2.25", cga.sphere_through(A, B, C, [-1, 0, 0]), DIRECT,
         p(A) ^ p(B) ^ p(C) ^ p([-1, 0, 0]), [0, -1, 0]),
        ("plane 2.26", ground, STANDARD, CGA.e3 + 0 * einf, [2, 3, 0]),
        ("plane_through 2.27", cga.plane_through(A, B, [-1, 0, 0]), DIRECT, p(A) ^ p(B) ^ p([-1, 0, 0]) ^ einf,
         [2, 3, 0]),
        ("circle 2.28", cga.circle(sphere, ground), STANDARD, (p([0, 0, 0]) - 0.5 * einf) ^ CGA.e3, [0, -1, 0]),
        ("circle_through 2.29", cga.circle_through(A, B, [-1, 0, 0]), DIRECT, p(A) ^ p(B) ^ p([-1, 0, 0]),
         [0, -1, 0]),
        ("line 2.30", cga.line(ground, side), STANDARD, CGA.e3 ^ CGA.e2, [5, 0, 0]),
        ("line_through 2.31", cga.line_through([0, 0, 0], A), DIRECT, e0 ^ p(A) ^ einf, [5, 0, 0]),
        ("point_pair 2.33", cga.point_pair(sphere, ground, side), STANDARD,
         (p([0, 0, 0]) - 0.5 * einf) ^ CGA.e3 ^ CGA.e2, A),
        ("point_pair_of 2.34", cga.point_pair_of(A, B), DIRECT, p(A) ^ p(B), B),
        ("line_from_plucker 3.27", cga.line_from_plucker([1, 0, 0, 0, 0, 0]), STANDARD, CGA.blade("e2^e3"),
         [5, 0, 0]),
        ("axis 6.31", cga.classify(cga.circle(sphere, ground)).axis, DIRECT,
         ((p([0, 0, 0]) - 0.5 * einf) ^ CGA.e3) ^ einf, [0, 0, 5]),
    ]


@pytest.mark.parametrize("case", constructors(), ids=lambda case: case[0])
def test_every_constructor_carries_the_form_of_its_thesis_equation(case):
    name, entity, form, formula, x = case
    assert entity.form == form, name
    assert entity == formula, name  # the thesis's equation, coefficient for coefficient
    assert on(x, entity if form != BOTH else entity.with_form(STANDARD))
    assert on(x, entity if form != BOTH else entity.with_form(DIRECT))  # a point: both null spaces are x
    assert cga.e0.form == cga.einf.form == BOTH  # the origin (eq. 2.22) and the point at infinity


def test_batches_of_constructors_carry_the_same_forms():
    a, b, c, d = RNG.standard_normal((4, 6, 3))
    spheres, planes = cga.sphere(a, 2.0), cga.plane(b, 0.3)
    made = [(cga.point(a), BOTH), (spheres, STANDARD), (planes, STANDARD), (cga.sphere_through(a, b, c, d), DIRECT),
            (cga.plane_through(a, b, c), DIRECT), (cga.circle(spheres, planes), STANDARD),
            (cga.circle_through(a, b, c), DIRECT), (cga.line(planes, cga.plane(c, 0.1)), STANDARD),
            (cga.line_through(a, b), DIRECT), (cga.point_pair(spheres, planes, cga.plane(c, 0.1)), STANDARD),
            (cga.point_pair_of(a, b), DIRECT)]
    for entity, form in made:
        assert entity.batch_shape == (6,) and entity.form == form and entity[2].form == form


def test_standard_and_direct_are_idempotent_and_convert_what_has_no_form():
    s, line, p = cga.sphere([1, 2, 3], 2.0), cga.line_through(A, B), cga.point(C)
    assert cga.standard(s) is s and cga.direct(line) is line and cga.standard(p) is p and cga.direct(p) is p
    d = cga.direct(s)
    assert d.form == DIRECT and cga.direct(d) is d and cga.standard(d) == s and cga.standard(d).form == STANDARD
    assert cga.standard(cga.standard(line)).form == STANDARD
    untagged = plain(line)  # taken to be in the other form: the conversion converts, as it always did
    assert cga.standard(untagged) == line.dual() and cga.standard(untagged).form == STANDARD
    assert cga.direct(plain(s)) == s.undual() and cga.direct(plain(s)).form == DIRECT


def test_meet_takes_any_mix_of_forms_and_answers_in_the_form_of_its_first_argument():
    s1, s2 = cga.sphere([0, 0, 0], 1.0), cga.sphere([1, 0, 0], 1.0)
    d1, d2 = cga.direct(s1), cga.direct(s2)
    circle = s1 ^ s2
    for a, b, form in ((s1, s2, STANDARD), (d1, d2, DIRECT), (s1, d2, STANDARD), (d1, s2, DIRECT)):
        z = cga.meet(a, b)
        assert z.form == form and (z if form == STANDARD else cga.standard(z)) == circle
        found = cga.classify(z)
        assert found.kind == "circle" and found.center == pytest.approx([0.5, 0, 0]) and found.radius == pytest.approx(
            np.sqrt(3) / 2)
    assert cga.meet(plain(s1), plain(s2)) == circle  # without forms: standard forms
    assert cga.meet(plain(d1), plain(d2), "direct") == cga.direct(circle)  # representation overrides
    plane = cga.join(cga.point([0, 0, 5]), cga.line_through([0, 0, 0], A))
    assert plane.form == DIRECT and cga.classify(plane).kind == "plane"
    mixed = cga.join(cga.point(A), cga.standard(cga.line_through([0, 0, 5], [1, 0, 5])))  # read as its form
    assert mixed.form == DIRECT and cga.classify(mixed).kind == "plane"
    pair = cga.join(cga.point(A), cga.point(B))
    assert pair.form == DIRECT and pair == cga.point_pair_of(A, B)


def test_classify_and_dissect_read_the_form_and_representation_overrides_it():
    z = cga.circle_through(A, B, C)
    assert cga.classify(z).representation == "direct" and cga.classify(z).kind == "circle"
    assert cga.classify(z, "standard").kind == "point_pair"  # the argument overrides the form
    assert cga.classify(plain(z)).kind == "point_pair"  # no form: read as a standard form, as before
    assert cga.classify(cga.standard(z)).kind == "circle" and cga.classify(cga.point(A)).kind == "point"
    pp = cga.point_pair_of(A, B)
    for pair in (pp, cga.standard(pp), cga.apply(cga.rotor([0, 0, 1], 0.0), pp)):
        first, second = cga.dissect(pair)
        assert first.form == second.form == BOTH
        np.testing.assert_allclose([cga.down(first), cga.down(second)], [A, B], atol=1e-12)
    with pytest.raises(CGAError, match="a standard point pair has grade 3"):
        cga.dissect(plain(pp))
    np.testing.assert_allclose(cga.down(cga.dissect(plain(pp), "direct")[0]), A, atol=1e-12)
    from cgalab.cga.classify import parameters

    assert parameters(z, "circle", 3)["radius"] == pytest.approx(cga.classify(z).radius)


def test_operations_keep_the_form_of_an_entity():
    z = cga.circle_through(A, B, C)
    motor = cga.motor(cga.rotor([1, 1, 0], 0.7), cga.translator([1, 2, 3]))
    for moved in (cga.apply(motor, z), motor * z * ~motor, 2 * z, -z, z / abs(z)):
        assert moved.form == DIRECT and cga.classify(moved).kind == "circle"
    found = cga.classify(cga.apply(motor, z))
    assert found.radius == pytest.approx(cga.classify(z).radius)
    assert (z * z).form is None and (z ^ cga.sphere([0, 0, 0], 1.0)).form is None  # no rule: no form


def test_measures_read_the_form():
    x = [0.3, -0.2, 2.0]
    flat, through = cga.plane([0, 0, 1], 1.0), cga.plane_through([0, 0, 1], [0, 1, 1], [1, 0, 1])
    assert cga.signed_distance(x, through) == pytest.approx(cga.signed_distance(x, flat)) == pytest.approx(1.0)
    ball = cga.sphere_through(A, B, C, [-1, 0, 0])
    assert cga.side([0.1, 0, 0], ball) == cga.side([0.1, 0, 0], cga.sphere([0, 0, 0], 1.0)) == 1
    assert cga.sphere_product(ball, cga.sphere([0, 0, 0], 1.0)) == pytest.approx(1.0)
    assert cga.plane_sphere_distance(through, ball) == pytest.approx(-1.0)
    l1, l2 = cga.line_through([0, 0, 0], A), cga.line_through([0, 0, 0], [1, 1, 0])
    assert cga.angle(l1, cga.standard(l2)) == pytest.approx(cga.angle(l1, l2)) == pytest.approx(np.pi / 4)
    assert cga.angle(cga.standard(l1), l2) == pytest.approx(np.pi / 4)
    np.testing.assert_allclose(cga.plucker(cga.standard(l1)), cga.plucker(l1), atol=1e-15)
    np.testing.assert_allclose(cga.plucker(plain(cga.standard(l1))), cga.plucker(l1), atol=1e-15)  # by its grade


@pytest.mark.parametrize("target", ["numpy", "c"])
def test_compiled_entities_carry_their_forms(target):
    def entities(a, b):
        line = cga.point(a) ^ cga.point(b) ^ cga.einf  # eq. 2.31, the form from the engine's rules
        return line, cga.meet(cga.sphere(a, 1.0), cga.sphere(b, 1.5)), cga.join(cga.point(a), line)

    f = compile(entities, inputs={"a": "vector", "b": "vector"}, backend=target)
    line, circle, plane = f(RNG.standard_normal((3, 3)), RNG.standard_normal((3, 3)))
    assert (line.form, circle.form, plane.form) == (DIRECT, STANDARD, DIRECT)
    assert set(cga.classify(line).kind) == {"line"} and set(cga.classify(circle).kind) <= {"circle"}
