"""Product tables of a Clifford algebra, derived from its metric (never written by hand).

Blades of an orthogonal basis f_1..f_n are bitmasks; their geometric product is a signed XOR (the
reordering sign times the squares of the shared vectors). A user basis e_i = sum_m B[i, m] f_m (for CGA the
null vectors einf = e- + e+, e0 = (e- - e+)/2 of thesis eq. 2.14) is reached by the outermorphism matrix of B,
so every table below is exact in any basis: ``table[k, i, j]`` is the coefficient of blade k in the product
of blades i and j, with blades numbered in the algebra's dense order.

Each product is one rule on the geometric-product table: a filter on the grades of the two factors and the
result (thesis Table 2.6 and sec. 2.4), or a combination of two geometric products (the commutator). The
outer and regressive products are metric-free and built from the blade masks directly.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np


def popcount(x: int) -> int:
    return bin(x).count("1")


def reorder_sign(a: int, b: int) -> int:
    """Sign of moving the vectors of blade mask ``a`` past those of ``b`` into ascending order."""
    a >>= 1
    swaps = 0
    while a:
        swaps += popcount(a & b)
        a >>= 1
    return -1 if swaps & 1 else 1


def snap(table: np.ndarray) -> np.ndarray:
    """Round entries that are within 1e-9 of a multiple of 2**-20 onto it, removing basis-change round-off.

    Tables of the usual bases (orthonormal, null pairs with factors 1/2) are dyadic rationals; snapping keeps
    structurally zero terms exactly zero, so that kernels never carry ``0.0 * a3 * b7``.
    """
    scaled = table * 2.0**20
    rounded = np.round(scaled)
    close = np.abs(scaled - rounded) <= 1e-9 * 2.0**20
    return np.where(close, rounded / 2.0**20, table)


_POPCOUNT = np.array([popcount(i) for i in range(256)])  # algebras have at most 8 vectors


def reorder_signs(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """:func:`reorder_sign` for arrays of masks."""
    swaps = np.zeros(np.broadcast_shapes(a.shape, b.shape), dtype=np.int64)
    for shift in range(1, 8):
        swaps += _POPCOUNT[(a >> shift) & b]
    return np.where(swaps % 2 == 0, 1.0, -1.0)


def orthogonal_geometric_product(squares: Sequence[float]) -> np.ndarray:
    """Geometric-product table over blade masks of an orthogonal basis with the given vector squares."""
    n = len(squares)
    size = 1 << n
    a, b = np.meshgrid(np.arange(size), np.arange(size), indexing="ij")
    common = a & b
    metric = np.ones((size, size))
    for m in range(n):
        metric = np.where(common >> m & 1, metric * squares[m], metric)
    table = np.zeros((size, size, size))
    table[a ^ b, a, b] = reorder_signs(a, b) * metric
    return table


def outer_product(masks: Sequence[int]) -> np.ndarray:
    """Outer-product table in any basis: e_A ^ e_B = (reordering sign) e_(A|B) for disjoint A, B, else 0.

    It needs no metric, so it is built directly rather than filtered out of the geometric product.
    """
    mask = np.array(masks)
    index = np.zeros(1 << int(np.log2(len(masks))), dtype=np.intp)
    index[mask] = np.arange(len(masks))
    a, b = np.meshgrid(mask, mask, indexing="ij")
    i, j = np.meshgrid(np.arange(len(masks)), np.arange(len(masks)), indexing="ij")
    disjoint = (a & b) == 0
    table = np.zeros((len(masks),) * 3)
    table[index[(a | b)[disjoint]], i[disjoint], j[disjoint]] = reorder_signs(a, b)[disjoint]
    return table


def outermorphism(basis: np.ndarray, masks: Sequence[int]) -> np.ndarray:
    """Matrix whose column i is user blade ``masks[i]`` (a wedge of rows of ``basis``) in orthogonal masks."""
    n = basis.shape[0]
    size = 1 << n
    columns = np.zeros((size, len(masks)))
    for col, mask in enumerate(masks):
        blade = np.zeros(size)
        blade[0] = 1.0
        for i in range(n):
            if not mask >> i & 1:
                continue
            grown = np.zeros(size)
            for a in np.nonzero(blade)[0]:
                for m in range(n):
                    if basis[i, m] != 0 and not (int(a) >> m) & 1:
                        grown[int(a) | 1 << m] += reorder_sign(int(a), 1 << m) * blade[a] * basis[i, m]
            blade = grown
        columns[:, col] = blade
    return columns


def geometric_product(squares: Sequence[float], basis: np.ndarray, masks: Sequence[int]) -> np.ndarray:
    """Geometric-product table in the user basis: ``C^-1 G_orth(C x, C y)`` with C the outermorphism of basis."""
    ortho = orthogonal_geometric_product(squares)
    if np.array_equal(basis, np.eye(len(squares))):
        order = list(masks)
        return ortho[order][:, order][:, :, order]
    change = outermorphism(basis, masks)
    inverse = np.linalg.inv(change)
    # three matrix products instead of one four-operand einsum (whose path search costs more than the work)
    table = np.matmul(ortho.transpose(0, 2, 1), change)  # [m, q, i]
    table = np.matmul(table.transpose(0, 2, 1), change)  # [m, i, j]
    table = np.tensordot(inverse, table, axes=(1, 0))  # [k, i, j]
    return snap(table)


# One rule per product: which (grade of left, grade of right, grade of result) terms of the geometric
# product it keeps. ``None`` keeps all.
GradeRule = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]

GRADE_RULES: dict[str, GradeRule | None] = {
    "geometric": None,
    "left_contraction": lambda r, s, k: k == s - r,
    "right_contraction": lambda r, s, k: k == r - s,
    "scalar_product": lambda r, s, k: k == 0,
    "hestenes_inner": lambda r, s, k: (r > 0) & (s > 0) & (k == np.abs(r - s)),
}


def product_table(name: str, gp: np.ndarray, grades: np.ndarray) -> np.ndarray:
    """The table of product ``name``, derived from the geometric-product table ``gp``."""
    if name == "commutator":  # A x B = (AB - BA) / 2
        return (gp - gp.transpose(0, 2, 1)) / 2
    if name == "anticommutator":  # (AB + BA) / 2
        return (gp + gp.transpose(0, 2, 1)) / 2
    rule = GRADE_RULES[name]
    if rule is None:
        return gp
    k, r, s = np.meshgrid(grades, grades, grades, indexing="ij")
    return np.where(rule(r, s, k), gp, 0.0)


def complement_matrix(masks: Sequence[int], n: int) -> np.ndarray:
    """Right complement as a signed permutation: e_A ^ comp(e_A) = e_1^...^e_n for every user blade A."""
    index = {m: i for i, m in enumerate(masks)}
    full = (1 << n) - 1
    matrix = np.zeros((len(masks), len(masks)))
    for i, mask in enumerate(masks):
        rest = full ^ mask
        matrix[index[rest], i] = reorder_sign(mask, rest)
    return matrix


def regressive_table(outer: np.ndarray, complement: np.ndarray) -> np.ndarray:
    """Regressive product A v B = comp^-1(comp(A) ^ comp(B)): metric-free, so it works in degenerate algebras."""
    table = np.matmul(outer.transpose(0, 2, 1), complement)
    table = np.matmul(table.transpose(0, 2, 1), complement)
    return np.tensordot(complement.T, table, axes=(1, 0))
