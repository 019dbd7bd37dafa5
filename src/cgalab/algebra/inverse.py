"""Inverses of multivectors (thesis sec. 2.4.3: A A^-1 = 1).

* :func:`versor_inverse`: ~A / <A ~A>_0 for versors (vectors, rotors, translators, motors, blades); it keeps
  the blade set, so a rotor's inverse is a rotor.
* :func:`inverse`: every invertible element. Where A ~A is a scalar it is the versor inverse; otherwise the
  closed forms of Hitzer and Sangwine (2017) for n <= 5, built from products and the involutions only (so
  they also trace symbolically); above 5 dimensions, a linear solve with the left-multiplication matrix.
  With Abar the Clifford conjugate, Ahat the grade involution and m_{a,b} the negation of grades a and b:

  - n <= 2: A^-1 = Abar / (A Abar)
  - n = 3:  A^-1 = Abar Ahat ~A / (A Abar Ahat ~A)
  - n = 4:  A^-1 = Abar m_{3,4}(A Abar) / (A Abar m_{3,4}(A Abar))
  - n = 5:  A^-1 = Abar Ahat ~A m_{1,4}(A Abar Ahat ~A) / (A Abar Ahat ~A m_{1,4}(A Abar Ahat ~A))

  The denominators are scalars (the determinant of A's matrix representation, up to a power); zero means
  A is not invertible (einf, 1 + e1 in G3, ...), reported as a :class:`~cgalab.errors.NotInvertibleError`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from cgalab.algebra.kernels import per_blade
from cgalab.algebra.numeric import checks_apply, is_symbolic
from cgalab.errors import NotInvertibleError, batch_entries

if TYPE_CHECKING:
    from cgalab.algebra.multivector import MultiVector

# Relative size below which a denominator counts as zero: |den| <= _SINGULAR * scale**degree.
_SINGULAR = 1e-12


def _scale(a: MultiVector) -> np.ndarray | float:
    """The sum of |coefficients|: a bound on the size of every product of A with itself, for tolerances."""
    if is_symbolic(a.values):
        return 1.0
    return np.sum(np.abs(a.values), axis=0) if len(a.type) else np.zeros(a.batch_shape)


def _check_denominator(a: MultiVector, denominator, degree: int, why: str) -> None:
    if not checks_apply(np.asarray(denominator)):
        return  # symbolic or tracing: nothing to test
    scale = _scale(a)
    singular = np.abs(denominator) <= _SINGULAR * np.maximum(scale, 1e-300) ** degree
    if np.any(singular):
        raise NotInvertibleError(f"{a._describe()} has no inverse{batch_entries(singular)}: {why}")


def versor_inverse(a: MultiVector) -> MultiVector:
    """~A / <A ~A>_0; raises :class:`NotInvertibleError` when <A ~A>_0 = 0 (a null versor such as a point)."""
    norm2 = a.norm2()
    _check_denominator(a, norm2, 2, "<A ~A>_0 is zero (a null element such as einf or a conformal point)")
    return a.reverse() / norm2


def _negate_grades(x: MultiVector, *grades: int) -> MultiVector:
    signs = np.array([-1.0 if x.algebra.grade_of_index[i] in grades else 1.0 for i in x.type.indices])
    return x._new(x.type, x.values * per_blade(signs, x.values))


def _is_scalar(x: MultiVector, reference: MultiVector) -> bool:
    """Is x (computed from ``reference``) a scalar: structurally, or numerically for float data?"""
    others = [p for p, i in enumerate(x.type.indices) if i != 0]
    if not others:
        return True
    if is_symbolic(x.values):
        return False
    scale = np.maximum(_scale(reference), 1e-300) ** 2
    return bool(np.all(np.abs(x.values[others]) <= 1e-12 * np.asarray(scale)))


def inverse(a: MultiVector) -> MultiVector:
    """A^-1 for any invertible multivector A (see the module docstring for the formulas)."""
    a_rev = a.reverse()
    if _is_scalar(a * a_rev, a):
        return versor_inverse(a)
    n = a.algebra.dimension
    if n <= 2:
        numerator = a.conjugate()
        degree = 2
    elif n == 3:
        numerator = a.conjugate() * a.involution() * a_rev
        degree = 4
    elif n == 4:
        first = a * a.conjugate()
        numerator = a.conjugate() * _negate_grades(first, 3, 4)
        degree = 4
    elif n == 5:
        partial = a.conjugate() * a.involution() * a_rev
        numerator = partial * _negate_grades(a * partial, 1, 4)
        degree = 8
    else:
        return _inverse_by_solve(a)
    denominator = (a * numerator).scalar()
    _check_denominator(a, denominator, degree, "its determinant is zero (a zero divisor)")
    result = numerator / denominator
    _check_result(a, result)
    return result


def _check_result(a: MultiVector, result: MultiVector) -> None:
    """A posteriori: A A^-1 must be 1. A nearly singular A passes the determinant test but fails this one."""
    if not checks_apply(a.values):
        return
    residual = (a * result - 1.0).max_abs()
    if np.any(~(residual <= 1e-6)):
        raise NotInvertibleError(
            f"{a._describe()} has no inverse{batch_entries(~(residual <= 1e-6))}: it is "
            "numerically singular "
            f"(A A^-1 differs from 1 by {float(np.max(residual)):.3g})"
        )


def _inverse_by_solve(a: MultiVector) -> MultiVector:
    """Solve L(A) x = 1 with the left-multiplication matrix L(A)[k, j] = sum_i G[k, i, j] a_i."""
    algebra = a.algebra
    dense = a.to_dense()
    matrix = np.einsum("kij,...i->...kj", algebra.table("geometric"), dense)
    unit = np.zeros(algebra.size)
    unit[0] = 1.0
    singular = ~(np.linalg.cond(matrix) < 1e12)
    if np.any(singular):
        raise NotInvertibleError(
            f"{a._describe()} has no inverse{batch_entries(singular)}: its left-multiplication matrix is singular"
        )
    solution = np.linalg.solve(matrix, np.broadcast_to(unit, dense.shape)[..., None])[..., 0]
    result = algebra.from_dense(solution).prune(0.0)
    _check_result(a, result)
    return result
