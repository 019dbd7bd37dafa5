"""Shared test helpers: the algebras under test, random multivectors, and the `clifford` package as oracle.

Our multivectors are converted to clifford's through the basis vectors themselves: each dense blade of ours
is the wedge of clifford vectors sum_m B[i, m] f_m, so the oracle never relies on a shared blade order.
"""

from __future__ import annotations

import functools

import numpy as np

from cgalab.algebra import CGA, G3, P3, Algebra

#: CGA with its vectors listed in another order: blades such as e0^e1 are canonical here, so sign bugs that
#: only appear in a permuted basis (kingdon had one) cannot hide.
CGA_PERMUTED = Algebra(
    4, 1, names=("e0", "e3", "einf", "e1", "e2"),
    basis=[[0, 0, 0, -0.5, 0.5], [0, 0, 1, 0, 0], [0, 0, 0, 1, 1], [1, 0, 0, 0, 0], [0, 1, 0, 0, 0]],
    name="CGA_PERMUTED",
)
PGA = Algebra(3, 0, 1, names=("e1", "e2", "e3", "e0"), name="PGA")
STA = Algebra(1, 3, names=("g0", "g1", "g2", "g3"), name="STA")

ALGEBRAS = [G3, P3, CGA, CGA_PERMUTED, PGA, STA]
NONDEGENERATE = [G3, P3, CGA, CGA_PERMUTED, STA]


def algebra_ids(alg: Algebra) -> str:
    return alg.name


@functools.cache
def clifford_layout(alg: Algebra):
    import clifford

    layout, _ = clifford.Cl(sig=[int(s) for s in alg.squares])
    basis_vectors = layout.basis_vectors_lst
    user = [sum(float(alg.basis[i, m]) * basis_vectors[m] for m in range(alg.dimension)) for i in range(alg.dimension)]
    columns = []
    for mask in alg.masks:
        blade = layout.scalar
        for i in range(alg.dimension):
            if mask >> i & 1:
                blade = blade ^ user[i]
        columns.append(blade.value)
    to_clifford = np.array(columns).T  # clifford value = to_clifford @ our dense
    return layout, to_clifford, np.linalg.inv(to_clifford)


def to_clifford(mv):
    layout, matrix, _ = clifford_layout(mv.algebra)
    dense = mv.to_dense()
    if dense.ndim != 1:
        raise ValueError("convert one multivector at a time")
    return layout.MultiVector(matrix @ dense)


def from_clifford(alg: Algebra, cmv) -> np.ndarray:
    """Our dense coefficients of a clifford multivector."""
    _, _, inverse = clifford_layout(alg)
    return inverse @ cmv.value


def random_blades(alg: Algebra, grades, rng: np.random.Generator, batch=()):
    """A random multivector holding all blades of the given grades, with an optional batch shape."""
    blade_set = alg.grade_set(*grades)
    return alg.multivector(rng.standard_normal(tuple(batch) + (len(blade_set),)), blades=blade_set)


def assert_dense_close(actual, expected, atol=1e-9):
    actual = np.asarray(actual)
    expected = np.asarray(expected)
    scale = max(1.0, float(np.max(np.abs(expected))) if expected.size else 1.0)
    np.testing.assert_allclose(actual, expected, rtol=0, atol=atol * scale)
