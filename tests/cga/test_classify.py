"""classify on the kinds that constructors do not make directly, on mixed batches, and on non-blades."""

from __future__ import annotations

import numpy as np
import pytest

from cgalab import cga
from cgalab.algebra import CGA, MultiVector
from cgalab.errors import CGAError, DegenerateError, ParameterError


def test_flat_points_directions_and_tangents():
    flat = cga.classify(cga.point([1, 2, 3]) ^ cga.einf, "direct")
    assert flat.kind == "flat_point" and flat.center.tolist() == [1, 2, 3]
    direction = cga.classify(CGA.vector([0, 3, 0, 0, 0]) ^ cga.einf, "direct")
    assert direction.kind == "direction" and direction.direction.tolist() == [0, 1, 0]
    bivector_direction = cga.classify(cga.e1 ^ cga.e2 ^ cga.einf, "direct")
    assert bivector_direction.kind == "direction" and bivector_direction.normal.tolist() == [0, 0, 1]
    # a tangent vector: a point pair whose two points coincide, P ^ (P . (t ^ einf))... built as the limit
    p = cga.point([1, 0, 0])
    tangent = p ^ (p | (cga.e2 ^ cga.einf))  # the tangent vector e2 at (1, 0, 0) (Dorst, sec. 14.2)
    t = cga.classify(tangent, "direct")
    assert t.kind == "tangent" and t.center == pytest.approx([1, 0, 0]) and abs(t.direction[1]) == pytest.approx(1)
    assert cga.classify(cga.point([1, 2, 3]), "direct").kind == "point"
    assert cga.classify(cga.point([1, 2, 3]).dual()).kind == "point"  # the point as a 4-blade
    assert cga.classify(cga.point([1, 2, 3]).dual(), "direct").kind == "point"  # a sphere of radius zero


def test_none_for_non_geometric_elements():
    assert cga.classify(CGA.scalar(2.0)).kind == "none"
    assert cga.classify(cga.I).kind == "none"
    assert cga.classify(cga.e1 + (cga.e1 ^ cga.e2)).kind == "none"  # mixed grades
    non_blade = (cga.e1 ^ cga.e2) + (cga.e3 ^ cga.einf) + (cga.e3 ^ cga.e0)
    assert cga.classify(non_blade, "direct").kind == "none"  # B ^ B != 0
    assert cga.classify(cga.e1 * 0).kind == "none"


def test_mixed_batches_give_arrays_of_kinds():
    radii_squared = np.array([1.0, 0.0, -1.0])
    spheres = cga.sphere(np.zeros((3, 3)), radius_squared=radii_squared)
    result = cga.classify(spheres)
    assert result.kind.tolist() == ["sphere", "point", "sphere"]
    assert result.real.tolist() == [True, True, False]
    np.testing.assert_allclose(result.radius_squared, radii_squared, atol=1e-12)
    planes_and_spheres = CGA.vector(np.array([[0, 0, 1, 2, 0], [0, 0, 0, -0.5, 1]], dtype=float))
    mixed = cga.classify(planes_and_spheres)
    assert mixed.kind.tolist() == ["plane", "sphere"]
    assert np.isnan(mixed.distance[1]) and mixed.distance[0] == 2
    assert np.isnan(mixed.center[0]).all() and mixed.center[1].tolist() == [0, 0, 0]
    with pytest.raises(CGAError, match="one grade at a time"):
        cga.classify(CGA.from_dense(np.eye(32)[[1, 6]]))


def test_representation_argument():
    z = cga.circle_through([1, 0, 0], [0, 1, 0], [-1, 0, 0])
    assert cga.classify(z, "direct").kind == cga.classify(z).kind == "circle"  # the form z carries
    assert cga.classify(z, "standard").kind == "point_pair"  # the same trivector read as a standard form
    assert cga.classify(CGA.from_dense(z.to_dense())).kind == "point_pair"  # without a form: standard
    with pytest.raises(CGAError, match="representation"):
        cga.classify(z, "ipns")


def test_parameters_of_a_known_kind_agree_with_classify_and_compile():
    from cgalab.cga.classify import parameters
    from cgalab.compiler import compile, multivector

    rng = np.random.default_rng(12)
    a, b, c = rng.standard_normal((3, 20, 3))
    cases = [
        (cga.sphere(a, rng.uniform(0.5, 2, 20)), "standard"), (cga.plane(a, rng.standard_normal(20)), "standard"),
        (cga.circle(cga.sphere(a, 2.0), cga.sphere(a + 0.5, 2.0)), "standard"),
        (cga.line_through(a, b), "direct"), (cga.point_pair_of(a, b), "direct"), (cga.point(a), "direct"),
        (cga.point(a) ^ cga.einf, "direct"), (cga.circle_through(a, b, c), "direct"),
    ]
    for blades, representation in cases:
        found = cga.classify(blades, representation)
        kind = str(found.kind[0])
        assert (found.kind == kind).all()
        params = parameters(blades, kind, found.grade, representation)
        for name, value in params.items():
            np.testing.assert_allclose(value, getattr(found, name), rtol=1e-12, atol=1e-12, err_msg=f"{kind} {name}")
        kernel = compile(lambda x, kind=kind, grade=found.grade, representation=representation: parameters(
            x, kind, grade, representation), inputs={"x": multivector(CGA, blades.type.names)}, backend="numpy",
            name=f"parameters_{kind}")
        for name, value in kernel(blades).items():
            np.testing.assert_allclose(value, params[name], rtol=1e-10, atol=1e-12, err_msg=f"{kind} {name}")
    with pytest.raises(CGAError, match="unknown kind"):
        parameters(cga.e1, "cube", 1)


def test_a_round_centred_at_infinity_is_none():
    """einf ^ e0 (the meet of concentric spheres) was a 'circle' with NaN centre and infinite radius."""
    for blade, representation in ((cga.E, "standard"), (cga.I3, "direct")):
        c = cga.classify(blade, representation)
        assert (c.kind, c.real, c.center, c.radius) == ("none", False, None, None)
    batch = cga.classify(cga.E * np.array([1.0, 2.0]) + cga.circle(cga.sphere([0, 0, 0], 1.0),
                                                                    cga.plane([0, 0, 1], 0.0)) * np.array([0.0, 1.0]))
    assert batch.kind.tolist() == ["none", "circle"]
    assert np.isnan(batch.center[0]).all() and np.isfinite(batch.center[1]).all()


def test_dissect_of_a_flat_point_raises_or_gives_nan():
    """A flat point's second point is at infinity: it was returned as infinite or NaN coordinates."""
    flat = cga.point([1.0, 2.0, 3.0]) ^ cga.einf
    with pytest.raises(DegenerateError, match="flat point"):
        cga.dissect(flat, "direct")
    first, second = cga.dissect(flat, "direct", strict=False)
    assert np.isnan(first.values).all() and np.isnan(second.values).all()
    second_points = CGA.vector(np.array([[0.0, 0, 1, 0.5, 1], [0, 0, 0, 1, 0]]))  # a point, then einf
    mixed = cga.point([1.0, 0, 0]) ^ second_points
    a, b = cga.dissect(mixed, "direct", strict=False)
    assert np.isfinite(a.values[:, 0]).all() and np.isnan(a.values[:, 1]).all()


@pytest.mark.parametrize("tolerance", [-1e-9, np.nan, np.inf, 1j, "0.1", [1e-9, 1e-9]])
def test_tolerances_are_checked(tolerance):
    with pytest.raises(ParameterError, match="tolerance"):
        cga.classify(cga.e0, tolerance=tolerance)
    with pytest.raises(ParameterError, match="tolerance"):
        cga.side([0, 0, 0], cga.sphere([0, 0, 0], 1.0), tolerance)


def _entities(kind: str, rng: np.random.Generator, n: int = 4) -> list[tuple[MultiVector, str | None]]:
    """Batches of n blades of ``kind`` with the representation to read them in (None: the form they carry)."""
    a, b, c, d = rng.standard_normal((4, n, 3))
    p = cga.point(a)
    u = CGA.multivector(rng.standard_normal((n, 3)), blades=("e1", "e2", "e3"))
    bivector = CGA.multivector(rng.standard_normal((n, 3)), blades=("e1^e2", "e1^e3", "e2^e3"))
    apart = cga.sphere(a + 5.0, 1.0)  # a unit sphere that the unit sphere at a does not meet
    tangent_vector, tangent_bivector = p ^ (p | (u ^ cga.einf)), p ^ (p | (bivector ^ cga.einf))
    return {
        "point": [(p, None), (p, "direct"), (p.dual(), "standard"), (p.dual(), "direct")],
        "sphere": [(cga.sphere(a, rng.uniform(0.5, 2, n)), None), (cga.sphere_through(a, b, c, d), None),
                   (cga.sphere(a, radius_squared=-rng.uniform(0.5, 2, n)), None)],
        "plane": [(cga.plane(a, rng.standard_normal(n)), None), (cga.plane_through(a, b, c), None)],
        "circle": [(cga.circle(cga.sphere(a, 2.0), cga.sphere(a + 0.5, 2.0)), None),
                   (cga.circle_through(a, b, c), None), (cga.circle(cga.sphere(a, 1.0), apart), None)],
        "line": [(cga.line(cga.plane(a, 1.0), cga.plane(b, -1.0)), None), (cga.line_through(a, b), None)],
        "point_pair": [(cga.point_pair_of(a, b), None), (cga.point_pair(cga.sphere(a, 2.0), cga.sphere(b, 2.0),
                                                                         cga.sphere(c, 2.0)), None),
                       (cga.point_pair(cga.sphere(a, 1.0), apart, cga.plane(b, 0.0)), None)],
        "flat_point": [(p ^ cga.einf, None), ((p ^ cga.einf).dual(), None)],
        "tangent": [(tangent_vector, "direct"), (tangent_vector.dual(), "standard"), (tangent_bivector, "direct"),
                    (tangent_bivector.dual(), "standard")],
        "direction": [(cga.einf * np.ones(n), "direct"), (cga.einf * np.ones(n), "standard"),
                      (u ^ cga.einf, "direct"), (bivector ^ cga.einf, "direct"),
                      ((bivector ^ cga.einf).dual(), "standard"), (cga.I3 * cga.einf * np.ones(n), "direct")],
    }[kind]


def _assert_proportional(x, y):
    """x = lambda y with lambda != 0 for each entry: the normalised coefficients agree up to their sign."""
    u, v = x.to_dense(), y.to_dense()
    u, v = (w / np.linalg.norm(w, axis=-1, keepdims=True) for w in (u, v))
    sign = np.sign(np.sum(u * v, axis=-1, keepdims=True))
    assert (sign != 0).all()
    np.testing.assert_allclose(u, sign * v, atol=1e-9)


@pytest.mark.parametrize("kind", [kind for kind in cga.KINDS if kind != "none"])
def test_blade_rebuilds_every_kind_in_its_form(kind):
    """classify(x).blade() is x up to a non-zero factor, in the form x is read in, for batches and entries."""
    rng = np.random.default_rng(sorted(cga.KINDS).index(kind))
    for x, representation in _entities(kind, rng):
        for entity in (x, x[0]):
            found = cga.classify(entity, representation)
            assert (np.asarray(found.kind) == kind).all(), (kind, found.kind, representation)
            rebuilt = found.blade()
            assert rebuilt.batch_shape == entity.batch_shape and rebuilt.grades == {found.grade}
            _assert_proportional(entity, rebuilt)
            null_vector = found.grade == 1 and kind in ("point", "direction")  # P and einf: both forms (eq. 2.20)
            assert rebuilt.form == ("both" if null_vector else found.representation)
            if entity.form in ("standard", "direct") and representation is None:
                assert rebuilt.form == entity.form
            again = cga.classify(rebuilt)  # read in the form it carries: the same entity
            assert (np.asarray(again.kind) == kind).all() and np.array_equal(again.real, found.real)


def test_blade_of_mixed_batches_and_of_none():
    spheres = cga.sphere(np.zeros((3, 3)) + [1.0, 2.0, 3.0], radius_squared=np.array([1.0, 0.0, -1.0]))
    found = cga.classify(spheres)
    assert found.kind.tolist() == ["sphere", "point", "sphere"]
    rebuilt = found.blade()
    _assert_proportional(spheres, rebuilt)
    assert rebuilt.form == "standard"
    planes_and_spheres = CGA.vector(np.array([[0, 0, 1, 2, 0], [0, 0, 0, -0.5, 1]], dtype=float))
    _assert_proportional(planes_and_spheres, cga.classify(planes_and_spheres).blade())
    with pytest.raises(ParameterError, match="kind 'none'"):
        cga.classify(cga.E).blade()
    with pytest.raises(ParameterError, match=r"kind 'none'.*\(1 of 2 batch entries\)"):
        cga.classify(cga.E * np.array([1.0, 0.0]) + cga.circle_through([1, 0, 0], [0, 1, 0], [-1, 0, 0]).dual()
                     * np.array([0.0, 1.0])).blade()
