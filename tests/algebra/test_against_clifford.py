"""Every product and unary operation against the `clifford` package, on every pair of grades, in six algebras
(three of the thesis, CGA in a permuted basis order, degenerate PGA, spacetime), scalar and batched."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from oracle import (
    ALGEBRAS,
    NONDEGENERATE,
    algebra_ids,
    assert_dense_close,
    from_clifford,
    random_blades,
    to_clifford,
)

PRODUCTS = {
    "geometric": (lambda a, b: a * b, lambda a, b: a * b),
    "outer": (lambda a, b: a ^ b, lambda a, b: a ^ b),
    "left_contraction": (lambda a, b: a | b, lambda a, b: a.lc(b)),
    # clifford has no right contraction: A |_ B = ~(~B _| ~A)
    "right_contraction": (lambda a, b: a.right_contraction(b), lambda a, b: ~((~b).lc(~a))),
    "scalar_product": (lambda a, b: a.scalar_product(b), lambda a, b: (a * b)(0)),
    "hestenes_inner": (lambda a, b: a.hestenes_inner(b), lambda a, b: a | b),
    "commutator": (lambda a, b: a.commutator(b), lambda a, b: a.commutator(b)),
    "anticommutator": (lambda a, b: a.anticommutator(b), lambda a, b: a.anticommutator(b)),
    "regressive": (lambda a, b: a & b, lambda a, b: a.vee(b)),
}

UNARY = {
    "reverse": (lambda a: ~a, lambda a: ~a),
    "involution": (lambda a: a.involution(), lambda a: a.gradeInvol()),
    "conjugate": (lambda a: a.conjugate(), lambda a: a.conjugate()),
    "grade1": (lambda a: a.grade(1), lambda a: a(1)),
    "grade02": (lambda a: a.grade(0, 2), lambda a: a(0) + a(2)),
}


def grade_pairs(alg):
    grades = range(alg.dimension + 1)
    return list(itertools.product(grades, grades)) + [("all", "all")]


def _grades(alg, g):
    return tuple(range(alg.dimension + 1)) if g == "all" else (g,)


@pytest.mark.parametrize("alg", ALGEBRAS, ids=algebra_ids)
@pytest.mark.parametrize("product", list(PRODUCTS))
def test_products_on_every_grade_pair(alg, product):
    ours, theirs = PRODUCTS[product]
    rng = np.random.default_rng(abs(hash((alg.name, product))) % 2**32)
    for r, s in grade_pairs(alg):
        a = random_blades(alg, _grades(alg, r), rng)
        b = random_blades(alg, _grades(alg, s), rng)
        expected = from_clifford(alg, theirs(to_clifford(a), to_clifford(b)))
        assert_dense_close(ours(a, b).to_dense(), expected, atol=1e-12)


@pytest.mark.parametrize("alg", ALGEBRAS, ids=algebra_ids)
@pytest.mark.parametrize("product", list(PRODUCTS))
def test_products_batched_match_elementwise(alg, product):
    """(3, 1) x (4,) batches broadcast to (3, 4) and agree with clifford entry by entry."""
    ours, theirs = PRODUCTS[product]
    rng = np.random.default_rng(7)
    a = random_blades(alg, range(alg.dimension + 1), rng, batch=(3, 1))
    b = random_blades(alg, (1, 2), rng, batch=(4,))
    result = ours(a, b).to_dense()
    assert result.shape == (3, 4, alg.size)
    for i, j in itertools.product(range(3), range(4)):
        ai = alg.from_dense(a.to_dense()[i, 0])
        bj = alg.from_dense(b.to_dense()[j])
        expected = from_clifford(alg, theirs(to_clifford(ai), to_clifford(bj)))
        assert_dense_close(result[i, j], expected, atol=1e-12)
    # one side unbatched: the folded-matrix path
    c = random_blades(alg, (0, 2), rng)
    result = ours(a, c).to_dense()
    for i in range(3):
        ai = alg.from_dense(a.to_dense()[i, 0])
        assert_dense_close(result[i, 0], from_clifford(alg, theirs(to_clifford(ai), to_clifford(c))), atol=1e-12)


@pytest.mark.parametrize("alg", ALGEBRAS, ids=algebra_ids)
@pytest.mark.parametrize("op", list(UNARY))
def test_unary_operations(alg, op):
    ours, theirs = UNARY[op]
    rng = np.random.default_rng(3)
    for g in range(alg.dimension + 1):
        a = random_blades(alg, (g,), rng)
        assert_dense_close(ours(a).to_dense(), from_clifford(alg, theirs(to_clifford(a))), atol=1e-12)
    a = random_blades(alg, range(alg.dimension + 1), rng, batch=(5,))
    batched = ours(a).to_dense()
    for i in range(5):
        ai = alg.from_dense(a.to_dense()[i])
        assert_dense_close(batched[i], from_clifford(alg, theirs(to_clifford(ai))), atol=1e-12)


@pytest.mark.parametrize("alg", NONDEGENERATE, ids=algebra_ids)
def test_dual_undual_inverse_norm(alg):
    rng = np.random.default_rng(11)
    inverse_pseudoscalar = to_clifford(alg.pseudoscalar).inv()
    for g in range(alg.dimension + 1):
        a = random_blades(alg, (g,), rng)
        ca = to_clifford(a)
        assert_dense_close(a.dual().to_dense(), from_clifford(alg, ca * inverse_pseudoscalar), atol=1e-12)
        assert_dense_close(a.undual().to_dense(), from_clifford(alg, ca * to_clifford(alg.pseudoscalar)))
        assert abs(a) == pytest.approx(np.sqrt(abs(float((ca * ~ca)[()]))), rel=1e-12)
    a = random_blades(alg, range(alg.dimension + 1), rng)
    assert_dense_close(a.inverse().to_dense(), from_clifford(alg, to_clifford(a).inv()), atol=1e-9)


@pytest.mark.parametrize("alg", NONDEGENERATE, ids=algebra_ids)
def test_regressive_agrees_with_duals_up_to_sign(alg):
    """A v B spans what (A* ^ B*) I spans; the complement convention (clifford's, kingdon's) fixes the sign."""
    rng = np.random.default_rng(5)
    for r, s in grade_pairs(alg)[:-1]:
        a = random_blades(alg, (r,), rng)
        b = random_blades(alg, (s,), rng)
        ours = (a & b).to_dense()
        via_duals = (a.dual() ^ b.dual()).undual().to_dense()
        same = np.allclose(ours, via_duals, atol=1e-12)
        opposite = np.allclose(ours, -via_duals, atol=1e-12)
        assert same or opposite, (r, s)


@pytest.mark.parametrize("alg", ALGEBRAS, ids=algebra_ids)
def test_sandwich_equals_two_products(alg):
    rng = np.random.default_rng(2)
    for grades in [(0, 2), (1,), (0, 2, 4), tuple(range(alg.dimension + 1))]:
        v = random_blades(alg, grades, rng)
        for g in range(alg.dimension + 1):
            x = random_blades(alg, (g,), rng, batch=(2,))
            assert_dense_close(v.sandwich(x).to_dense(), (v * x * ~v).to_dense(), atol=1e-12)
        xs = random_blades(alg, (1,), rng, batch=(3,))
        vs = random_blades(alg, grades, rng, batch=(3,))
        assert_dense_close(vs.sandwich(xs).to_dense(), (vs * xs * ~vs).to_dense(), atol=1e-12)
