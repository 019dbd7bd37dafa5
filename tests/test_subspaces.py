"""Join and meet of blades (cgalab.algebra.subspaces) against clifford's MultiVector.join and .meet."""

from __future__ import annotations

import numpy as np
import pytest

from cgalab.algebra import CGA, G3, P3
from cgalab.algebra.subspaces import join, meet, span

clifford = pytest.importorskip("clifford")


def to_clifford(x, layout):
    """x in clifford's orthonormal basis: cgalab's einf = e- + e+ and e0 = (e- - e+)/2 (e4 = e+, e5 = e-)."""
    n = x.algebra.dimension
    vectors = list(layout.blades_of_grade(1))
    if x.algebra is CGA:
        ep, em = vectors[3], vectors[4]
        vectors = vectors[:3] + [em + ep, 0.5 * (em - ep)]
    out = 0 * layout.scalar
    for name in x.type.names:
        term = layout.scalar * float(x[name])
        for v in (name.split("^") if name not in ("", "1") else []):
            term = term ^ vectors[x.algebra.vector_names.index(v)]
        out = out + term
    assert len(vectors) == n
    return out


def same_up_to_sign(a, b, tol=1e-9):
    a, b = np.asarray(a.value), np.asarray(b.value)
    return np.allclose(a, b, atol=tol) or np.allclose(a, -b, atol=tol)


def random_vectors(rng, algebra, count):
    return [rng.normal(size=algebra.dimension) for _ in range(count)]


def wedge(algebra, vectors):
    x = algebra.scalar(1.0)
    for v in vectors:
        x = x ^ algebra.vector(v)
    return x


def contract(x, gx, y, gy):
    """The left contraction of blades of grades gx and gy, <x y>_(gy - gx) (clifford's geometric product)."""
    return (x * y)(gy - gx) if gy >= gx else 0 * x


def unit(x):
    """``x`` scaled to |<x ~x>_0| = 1 (clifford)."""
    return x / np.sqrt(abs(float((x * ~x)[()])))


@pytest.mark.parametrize("algebra, signature", [(G3, (3, 0)), (P3, (4, 0)), (CGA, (4, 1))])
def test_join_and_meet_of_blades_sharing_vectors_agree_with_clifford(algebra, signature):
    """Against clifford's products on the blades' generating vectors: the join is A ^ (B's vectors outside A) (the
    pseudoscalar where they span the space), scaled to |<J ~J>_0| = 1; the meet is (A _| J^-1) _| B (Dorst et al.
    eq. 5.9). (clifford's own ``join`` builds a numba kernel per layout that takes a minute: its products are the
    oracle here, cgalab's join reads spans with an SVD.)"""
    layout, _ = clifford.Cl(*signature)
    rng = np.random.default_rng(7)
    n = algebra.dimension
    for trial in range(12):
        shared = random_vectors(rng, algebra, 1)
        ka, kb = rng.integers(1, n), rng.integers(1, n)
        more_a, more_b = random_vectors(rng, algebra, ka - 1), random_vectors(rng, algebra, kb - 1)
        a, b = wedge(algebra, shared + more_a), wedge(algebra, shared + more_b)
        j, m = join(a, b), meet(a, b)
        ca, cb = to_clifford(a, layout), to_clifford(b, layout)
        cj = layout.pseudoScalar if ka + kb - 1 >= n else ca ^ to_clifford(wedge(algebra, more_b), layout)
        cj = unit(cj)
        kj = min(ka + kb - 1, n)
        inside = contract(ca, ka, ~cj / (cj * ~cj)[()], kj)  # A _| J^-1, of grade kj - ka
        assert same_up_to_sign(to_clifford(j, layout), cj), (trial, a, b)
        assert same_up_to_sign(to_clifford(m, layout), contract(inside, kj - ka, cb, kb)), (trial, a, b)
        assert span(m).shape[1] == ka + kb - span(j).shape[1]


def test_special_cases():
    e1, e2, e3 = G3.e1, G3.e2, G3.e3
    assert join(e1 ^ e2, e2 ^ e3) == e1 ^ e2 ^ e3 and meet(e1 ^ e2, e2 ^ e3) == -e2
    assert join(e1, 2 * e2) == e1 ^ e2 and join(G3.scalar(3.0), 2 * e1) == e1
    assert meet(e1 ^ e2, e1 ^ e2) == e1 ^ e2 and meet(e1, e2).grades == {0}  # disjoint: a number
    with pytest.raises(Exception, match="take blades"):
        join(e1 + (e1 ^ e2), e3)
