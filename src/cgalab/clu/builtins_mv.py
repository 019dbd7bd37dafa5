"""CLUCalc's multivector built-ins (any of the three algebras), with CLUCalc 4.3's semantics.

- ``proj(X, A)`` = (X . A) ~A / (A ~A): the projection of X onto the blade A; ``rej(X, A)`` = X - proj(X, A).
- ``cp(A, B)`` = (AB - BA)/2 and ``acp(A, B)`` = (AB + BA)/2, the commutator and anti-commutator products;
  ``iprod(A, B)`` = A . B, ``oprod(A, B)`` = A ^ B (the function forms of the operators).
- ``GradeList(X)``: the grades present in X (ascending; ``[0]`` of a number).
- ``BladeIdxList(X)``: the indices (from 1, cgalab's blade order) of X's non-zero coefficients; ``MV2Mask(X)``: a
  list over all blades, 1 where X has a coefficient.
- ``FactorizeBlade(X)``: a blade of grade k as the list of k orthonormal vectors whose outer product is X up to
  a positive factor, followed by that factor: ``[a1, ..., ak, s]`` (a scalar blade: ``[s]``). Blades of a
  non-Euclidean metric (null blades of N3) are refused.
- ``sub(L)``: L(1) - L(2) - ... (one per sub-list of a list of lists).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from cgalab.algebra import MultiVector
from cgalab.clu.builtins_lists import _fold
from cgalab.clu.limits import HeldList
from cgalab.clu.values import OperandError, binary, describe, is_number, simplify


def _mv(x: Any, name: str) -> MultiVector:
    if not isinstance(x, MultiVector) or x.batch_shape != ():
        raise OperandError(f"{name} needs a multivector, got {describe(x)}")
    return x


def proj(x: Any, a: Any) -> Any:
    """proj(X, A) = (X . A) ~A / (A ~A)."""
    x, a = _mv(x, "proj"), _mv(a, "proj")
    norm = float((a * a.reverse()).scalar())
    if norm == 0:
        raise OperandError("proj: A ~A is zero (a null blade has no projection)")
    return simplify(x.hestenes_inner(a) * a.reverse() / norm)


def rej(x: Any, a: Any) -> Any:
    """rej(X, A) = X - proj(X, A)."""
    return simplify(_mv(x, "rej") - multivector_of(proj(x, a), x))


def multivector_of(value: Any, like: MultiVector) -> MultiVector:
    return value if isinstance(value, MultiVector) else like.algebra.scalar(float(value))


def _half(x: Any) -> Any:
    return simplify(x * 0.5) if isinstance(x, MultiVector) else binary("*", x, 0.5)


def commutator(a: Any, b: Any) -> Any:
    """cp(A, B) = (AB - BA)/2."""
    return _half(binary("-", binary("*", a, b), binary("*", b, a)))


def anticommutator(a: Any, b: Any) -> Any:
    """acp(A, B) = (AB + BA)/2."""
    return _half(binary("+", binary("*", a, b), binary("*", b, a)))


def _present(x: MultiVector, tolerance: float = 1e-12) -> list[str]:
    scale = max((abs(float(x[n])) for n in x.type.names), default=0.0)
    return [n for n in x.type.names if scale and abs(float(x[n])) > tolerance * max(scale, 1.0)]


def grade_list(x: Any) -> HeldList:
    """GradeList(X): the grades X has (beyond 1e-12, CLUCalc's precision), ascending."""
    if is_number(x):
        return HeldList([0.0])
    x = _mv(x, "GradeList")
    grades = sorted({0 if n == "1" else n.count("^") + 1 for n in _present(x)})
    return HeldList([float(g) for g in grades])


def blade_indices(x: Any) -> HeldList:
    """BladeIdxList(X): the 1-based indices (in algebra.blade_names) of X's non-zero coefficients."""
    x = _mv(x, "BladeIdxList")
    present = set(_present(x))
    return HeldList([float(k + 1) for k, n in enumerate(x.algebra.blade_names) if n in present])


def mask(x: Any) -> HeldList:
    """MV2Mask(X): 1 for each blade (algebra.blade_names) where X has a coefficient, else 0."""
    x = _mv(x, "MV2Mask")
    present = set(_present(x))
    return HeldList([1.0 if n in present else 0.0 for n in x.algebra.blade_names])


def factorize_blade(x: Any) -> HeldList:
    """FactorizeBlade(X): ``[a1, ..., ak, s]``, see the module."""
    x = _mv(x, "FactorizeBlade")
    algebra = x.algebra
    present = _present(x)
    grades = {0 if n == "1" else n.count("^") + 1 for n in present}
    if not grades or grades == {0}:
        return HeldList([float(x.scalar()) if present else 0.0])
    if len(grades) != 1:
        raise OperandError(f"FactorizeBlade needs a blade, got {describe(x)}")
    (k,) = grades
    if np.any(np.asarray(algebra.squares) != 1):
        raise OperandError(
            f"FactorizeBlade: only blades of a Euclidean algebra (E3) are factorized here; "
            f"{algebra.name} has a non-Euclidean metric"
        )
    n = algebra.dimension
    basis = [algebra.vector(np.eye(n)[i]) for i in range(n)]
    # the vectors of the blade's subspace: projections of the basis vectors onto X, orthonormalised
    rows = []
    for e in basis:
        p = multivector_of(proj(e, x), x)
        rows.append([float(p[name]) if name in p.type.names else 0.0 for name in algebra.vector_names])
    projected = np.array(rows)
    u, s, _ = np.linalg.svd(projected.T)
    vectors = [algebra.vector(u[:, i]) for i in range(k)]
    wedge = vectors[0]
    for v in vectors[1:]:
        wedge = wedge ^ v
    ratio = float((x * wedge.reverse()).scalar()) / float((wedge * wedge.reverse()).scalar())
    if ratio < 0:
        vectors[0] = -vectors[0]
        ratio = -ratio
    return HeldList([*vectors, ratio])


def _subtract(a: Any, b: Any) -> Any:
    return binary("-", a, b)


sub_list = _fold("sub", _subtract)
