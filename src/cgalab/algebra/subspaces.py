"""Join and meet of blades: the smallest subspace containing two blades and the largest one both contain.

The outer product A ^ B is the join of two blades only where they share no vector, and A v B (the regressive
product) their meet only where they span the whole space; CLUCalc's ``|`` and ``&`` (thesis sec. 2.13.1, the
operators of CLUScript) are the general ones, defined for any pair of blades:

- ``join(A, B)``: the blade of span(A) + span(B), A ^ c1 ^ ... ^ cm with c the part of span(B) outside span(A),
  scaled to |<J ~J>_0| = 1 (where J is not null; else to coefficient norm 1); it is A ^ B up to scale where
  that is not zero;
- ``meet(A, B)``: (A _| J^-1) _| B with J = join(A, B) (Dorst, Fontijne, Mann, *Geometric Algebra for Computer
  Science*, eq. 5.9, as clifford's ``MultiVector.meet``), the blade of span(A) ∩ span(B); where J is null
  (no inverse), the wedge of an orthonormal basis of the intersection, scaled by the coefficient norms of A and
  B over that of J.

The span of a blade A of grade k >= 1 is {x : x ^ A = 0} (metric-free: the null space of x -> x ^ A), read with
an SVD at the tolerance ``tol`` relative to A's size; a number (grade 0) spans nothing, so join(s, B) = B and
meet(s, B) = s.
"""

from __future__ import annotations

import numpy as np

from cgalab.algebra.multivector import MultiVector
from cgalab.errors import GradeError


def _grade(x: MultiVector, tol: float) -> int:
    """The one grade of a blade (parts below ``tol`` relative to its size ignored), else a :class:`GradeError`."""
    size = float(x.coefficient_norm())
    grades = [g for g in sorted(x.grades) if float(x.grade(g).coefficient_norm()) > tol * max(size, 1e-300)]
    if size == 0 or not grades:
        return -1  # zero
    if len(grades) > 1:
        raise GradeError(f"join and meet take blades, got a multivector of grades {grades}")
    return grades[0]


def span(x: MultiVector, tol: float = 1e-9) -> np.ndarray:
    """An orthonormal basis (columns, coordinates of the algebra's vectors) of the subspace of the blade ``x``:
    the vectors v with v ^ x = 0."""
    algebra = x.algebra
    n = algebra.dimension
    if _grade(x, tol) <= 0:
        return np.zeros((n, 0))
    columns = [(algebra.vector(np.eye(n)[i]) ^ x).to_dense() for i in range(n)]
    matrix = np.array(columns, dtype=float).T
    _, sigma, vt = np.linalg.svd(matrix)
    top = max(float(sigma[0]) if sigma.size else 0.0, float(x.coefficient_norm()))
    rank = int(np.sum(sigma > tol * top))
    return vt[rank:].T


def _wedge(algebra, basis: np.ndarray) -> MultiVector:
    result = algebra.scalar(1.0)
    for k in range(basis.shape[1]):
        result = result ^ algebra.vector(basis[:, k])
    return result


def _normalized(j: MultiVector, tol: float) -> MultiVector:
    square = float((j * j.reverse()).scalar())
    size = float(j.coefficient_norm())
    if abs(square) > tol * size * size:
        return j / np.sqrt(abs(square))
    return j / size


def join(a: MultiVector, b: MultiVector, tol: float = 1e-9) -> MultiVector:
    """The join of two blades (see the module's text): the smallest blade containing both, normalised."""
    ga, gb = _grade(a, tol), _grade(b, tol)
    if ga < 0 or gb < 0:
        return a.algebra.scalar(0.0)
    if ga == 0:
        return _normalized(b, tol) if gb > 0 else a.algebra.scalar(1.0)
    if gb == 0:
        return _normalized(a, tol)
    ua, ub = span(a, tol), span(b, tol)
    outside = ub - ua @ (ua.T @ ub)
    u, sigma, _ = np.linalg.svd(outside, full_matrices=False)
    extra = u[:, sigma > tol * max(1.0, float(sigma[0]) if sigma.size else 0.0)]
    extra = extra * np.where(extra[np.abs(extra).argmax(axis=0), range(extra.shape[1])] < 0, -1.0, 1.0)
    return _normalized(a ^ _wedge(a.algebra, extra), tol)


def meet(a: MultiVector, b: MultiVector, tol: float = 1e-9) -> MultiVector:
    """The meet of two blades (see the module's text): the largest blade both contain."""
    ga, gb = _grade(a, tol), _grade(b, tol)
    if ga < 0 or gb < 0:
        return a.algebra.scalar(0.0)
    if ga == 0 or gb == 0:
        return a.algebra.scalar(float(a.scalar()) if ga == 0 else float(b.scalar()))
    j = join(a, b, tol)
    square = float((j * j.reverse()).scalar())
    size = float(j.coefficient_norm())
    if abs(square) > tol * size * size:
        return a.left_contraction(j.inverse()).left_contraction(b)
    ua, ub = span(a, tol), span(b, tol)
    _, sigma, vt = np.linalg.svd(np.hstack([ua, -ub]))
    null = vt[int(np.sum(sigma > tol)) :].T  # coefficients of the vectors in both spans
    both = ua @ null[: ua.shape[1]]
    if both.shape[1] == 0:
        return a.algebra.scalar(float(a.coefficient_norm() * b.coefficient_norm() / size))
    q, _ = np.linalg.qr(both)
    return _wedge(a.algebra, q) * float(a.coefficient_norm() * b.coefficient_norm() / size)
