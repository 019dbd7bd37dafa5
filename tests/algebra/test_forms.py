"""The form tag a multivector carries (cgalab.algebra.forms): each propagation rule, and that the tag survives
batching, indexing, copy, pickling and tracing, in every algebra (the engine never reads the tag)."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest
from oracle import ALGEBRAS, NONDEGENERATE

from cgalab.algebra import CGA, Algebra
from cgalab.algebra.forms import BOTH, DIRECT, DUAL, FORMS, OUTER, STANDARD, SUM
from cgalab.compiler import compile, multivector
from cgalab.errors import CGAError

RNG = np.random.default_rng(29)
TAGS = (STANDARD, DIRECT, BOTH, None)
OTHER = Algebra(2, 1, name="forms_test")  # unpickled, its multivectors come back to this algebra object


def vector(algebra, form=None, batch=()):
    return algebra.vector(RNG.standard_normal(batch + (algebra.dimension,))).with_form(form)


def bivector(algebra, form=None):
    return (vector(algebra) ^ vector(algebra)).with_form(form)


def rotor(algebra):
    """An untagged even versor: exp of a bivector of the first two vectors (each squares to +-1 or 0)."""
    return (algebra.blade(f"{algebra.vector_names[0]}^{algebra.vector_names[1]}") * 0.3).exp()


@pytest.mark.parametrize("algebra", ALGEBRAS, ids=lambda a: a.name)
def test_what_is_built_from_coefficients_has_no_form(algebra):
    assert vector(algebra).form is None
    assert algebra.multivector([1.0], blades=[1]).form is None and algebra.pseudoscalar.form is None
    assert all(vector(algebra, form).form == form for form in TAGS)
    with pytest.raises(CGAError, match="form must be one of"):
        vector(algebra).with_form("IPNS")


@pytest.mark.parametrize("algebra", ALGEBRAS, ids=lambda a: a.name)
@pytest.mark.parametrize("form", FORMS)
def test_scalar_multiples_negation_and_normalisation_keep_the_form(algebra, form):
    a = vector(algebra, form)
    kept = [2 * a, a * 2.5, np.float64(3) * a, a * np.array([1.0, 2.0]), -a, +a, a / 4, algebra.scalar(2.0) * a,
            a * algebra.scalar(2.0), ~a, a.involution(), a.conjugate(), a.grade(1), a.prune()]
    if abs(a.norm2()) > 1e-9:
        kept.append(a.normalized())
    assert [x.form for x in kept] == [form] * len(kept)


@pytest.mark.parametrize("algebra", ALGEBRAS, ids=lambda a: a.name)
def test_sums_keep_a_common_form_and_mixed_sums_have_none(algebra):
    for left in TAGS:
        for right in TAGS:
            a, b = vector(algebra, left), bivector(algebra, right)  # different blade sets: the union path too
            expected = None if left is None and right is None else SUM.get((left, right))
            assert (a + b).form == expected and (a - b).form == expected, (left, right)
            assert (a + vector(algebra, right)).form == expected  # the same blade set
    assert SUM[BOTH, BOTH] == STANDARD  # P1 - P2 is the mid-plane, P - r^2/2 einf a sphere (eq. 2.24)
    assert (vector(algebra, STANDARD) + 1).form is None and (1 - vector(algebra, DIRECT)).form is None


@pytest.mark.parametrize("algebra", ALGEBRAS, ids=lambda a: a.name)
def test_outer_products_of_two_standard_or_two_direct_forms(algebra):
    for left in TAGS:
        for right in TAGS:
            assert (vector(algebra, left) ^ vector(algebra, right)).form == OUTER.get((left, right)), (left, right)
    assert OUTER[STANDARD, STANDARD] == STANDARD and OUTER[DIRECT, DIRECT] == DIRECT  # intersection, join
    assert OUTER[BOTH, BOTH] == DIRECT and OUTER.get((STANDARD, DIRECT)) is None  # P1 ^ P2; a mixed wedge
    assert OUTER.get((BOTH, STANDARD)) is None and (2 ^ vector(algebra, DIRECT)).form == DIRECT  # a scalar


@pytest.mark.parametrize("algebra", NONDEGENERATE, ids=lambda a: a.name)
@pytest.mark.parametrize("form", FORMS)
def test_versor_sandwiches_keep_the_form(algebra, form):
    x, r = vector(algebra, form), rotor(algebra)
    assert r.sandwich(x).form == form and (r * x * ~r).form == form
    assert (r * x).form == form  # half of the sandwich: a product with an untagged even multivector
    assert vector(algebra, STANDARD).sandwich(x).form == form  # a tagged versor (a reflection) too
    assert r.sandwich(vector(algebra)).form is None


@pytest.mark.parametrize("algebra", NONDEGENERATE, ids=lambda a: a.name)
def test_geometric_products_of_entities_and_other_products_have_no_form(algebra):
    a, b = vector(algebra, STANDARD), vector(algebra, STANDARD)
    assert (a * b).form is None and (a * vector(algebra, DIRECT)).form is None
    assert (a * vector(algebra)).form is None and (vector(algebra) * a).form is None  # an odd factor: no versor
    for product in ("left_contraction", "right_contraction", "scalar_product", "hestenes_inner", "commutator",
                    "anticommutator", "regressive"):
        assert getattr(a, product)(b).form is None, product
    if abs(a.norm2()) > 1e-9:
        assert a.inverse().form == STANDARD  # ~a / (a ~a) for a vector: a scalar multiple
    assert bivector(algebra, STANDARD).exp().form is None


@pytest.mark.parametrize("algebra", NONDEGENERATE, ids=lambda a: a.name)
def test_dual_and_undual_convert_the_form(algebra):
    for form in TAGS:
        a = bivector(algebra, form)
        assert a.dual().form == DUAL[form] and a.undual().form == DUAL[form], form
        assert (a * algebra.pseudoscalar).form == DUAL[form]  # A I by hand: the undual
        assert a.dual().undual().form == form and a.dual().undual() == a
    assert DUAL[BOTH] == BOTH  # a null vector and its dual have the same null spaces


@pytest.mark.parametrize("form", FORMS)
def test_the_form_survives_batching_indexing_copy_and_pickling(form):
    batch = vector(CGA, form, (6, 2))
    assert batch.form == form and batch.batch_shape == (6, 2)
    for entry in (batch[3], batch[1:4], batch[np.arange(6) % 2 == 0], batch[2, 1]):
        assert entry.form == form
    single = batch[0, 0]
    for twin in (copy.copy(single), copy.deepcopy(batch), pickle.loads(pickle.dumps(batch))):
        assert twin.form == form and twin.algebra is CGA and twin == (single if not twin.batch_shape else batch)
    assert pickle.loads(pickle.dumps(vector(CGA))).form is None
    assert pickle.loads(pickle.dumps(OTHER.e1.with_form(form))).algebra is OTHER


def test_repr_shows_the_form_and_str_the_terms():
    p = CGA.multivector(e1=1.0, e0=1.0)
    assert repr(p) == str(p) == "e1 + e0"
    assert repr(p.with_form(STANDARD)) == "e1 + e0 (standard form)"
    assert repr(p.with_form(DIRECT)) == "e1 + e0 (direct form)" and repr(p.with_form(BOTH)) == "e1 + e0 (both forms)"
    assert str(p.with_form(DIRECT)) == f"{p.with_form(DIRECT)}" == "e1 + e0"
    assert f"{p.with_form(BOTH):.2f}" == "1.00e1 + 1.00e0"
    assert repr(vector(CGA, DIRECT, (3,))).endswith("form='direct')")


def test_the_form_survives_tracing_and_compiled_outputs_carry_it():
    spec = multivector(CGA, ("e1", "e2", "e3", "einf", "e0"), form=BOTH)

    def join(p, q):
        return p ^ q, p | (p ^ q)

    for backend in ("numpy", "c"):
        f = compile(join, inputs={"p": spec, "q": spec}, backend=backend)
        pair, contraction = f(RNG.standard_normal((4, 5)), RNG.standard_normal((4, 5)))
        assert pair.form == DIRECT and contraction.form is None, backend
        assert f.graph.outputs[0].form == DIRECT and f.graph.inputs[0].form == BOTH
    untagged = compile(join, inputs={"p": multivector(CGA, "e1 e2"), "q": multivector(CGA, "e1 e2")},
                       backend="numpy")
    assert untagged(np.ones(2), np.ones(2))[0].form is None
    with pytest.raises(CGAError, match="form must be"):
        multivector(CGA, "e1", form="OPNS")
