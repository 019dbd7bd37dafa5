"""The conformal basis and the bridges between Euclidean arrays and CGA vectors (thesis sec. 2.7, Table 2.4)."""

from __future__ import annotations

import operator
from typing import Any

import numpy as np

from cgalab.algebra import CGA, MultiVector
from cgalab.algebra.forms import BOTH
from cgalab.algebra.numeric import as_float, checks_apply
from cgalab.errors import (
    AlgebraMismatchError,
    BatchShapeError,
    DegenerateError,
    GradeError,
    OperandTypeError,
    ParameterError,
    batch_entries,
)

e1, e2, e3 = CGA.e1, CGA.e2, CGA.e3
#: The point at infinity and the origin (eq. 2.14, 2.22): null vectors, so both forms at once, as points are
#: (``P1 ^ P2 ^ einf`` is a direct line, ``P - r^2/2 einf`` a standard sphere: :mod:`cgalab.algebra.forms`).
einf, e0 = CGA.einf.with_form(BOTH), CGA.e0.with_form(BOTH)
#: The pseudoscalar e1^e2^e3^einf^e0, I^2 = -1.
I = CGA.I  # noqa: E741 - the thesis's name
#: E = einf ^ e0 = e+ ^ e- (sec. 2.7).
E = CGA.blade("einf^e0")
#: The Euclidean pseudoscalar e1^e2^e3 (eq. 2.5).
I3 = CGA.blade("e1^e2^e3")

EUCLIDEAN = ("e1", "e2", "e3")
VECTOR = ("e1", "e2", "e3", "einf", "e0")
#: The blades of a line in standard form, u e123 + m ^ einf (eq. 3.27): the Pluecker blades.
LINE = ("e1^e2", "e1^e3", "e2^e3", "e1^einf", "e2^einf", "e3^einf")

#: Relative tolerance for the geometric decisions of this package (zero radius, parallel, on a sphere...).
TOLERANCE = 1e-9


def coordinates(x: Any, name: str = "x", check_finite: bool = True) -> np.ndarray:
    """Euclidean coordinates as a float array of shape (..., 3), checked: real numbers, last axis 3, and finite.

    Complex or non-numeric values raise a :class:`~cgalab.errors.ParameterError` naming ``name``
    (:func:`~cgalab.algebra.numeric.as_float`); traced values pass unchecked.
    """
    if isinstance(x, MultiVector):
        raise OperandTypeError(f"{name} must be Euclidean coordinates of shape (..., 3), not a multivector; use down()")
    array = as_float(x, name)
    if array.ndim == 0 or array.shape[-1] != 3:
        raise BatchShapeError(f"{name} must have shape (..., 3) (Euclidean coordinates), got {array.shape}")
    if check_finite and checks_apply(array) and not np.all(np.isfinite(array)):
        raise ParameterError(f"{name} contains non-finite values (NaN or infinity)")
    return array


def scalars(x: Any, name: str) -> np.ndarray:
    """A finite float array (any batch shape) for a scalar parameter such as a radius or an angle.

    Real numbers only, as :func:`coordinates`; traced values pass unchecked.
    """
    if isinstance(x, MultiVector):
        raise OperandTypeError(f"{name} must be a number or an array of numbers, not a multivector")
    array = as_float(x, name)
    if checks_apply(array) and not np.all(np.isfinite(array)):
        raise ParameterError(f"{name} contains non-finite values (NaN or infinity)")
    return array


def parameter(x: Any, name: str, low: float = -np.inf, high: float = np.inf, *, closed: bool = True) -> float:
    """One finite real number in [low, high] (``closed``) or (low, high), for a setting such as a tolerance.

    Anything else raises a :class:`~cgalab.errors.ParameterError` (a :class:`CGAError` and a ``ValueError``)
    naming the parameter and its range.
    """
    value = as_float(x, name)
    if value.ndim != 0:
        raise ParameterError(f"{name} must be one number, got an array of shape {value.shape}")
    value = float(value)
    inside = (low <= value <= high) if closed else (low < value < high)
    if not (np.isfinite(value) and inside):
        raise ParameterError(f"{name} must be {_range(low, high, closed)}, got {value!r}")
    return value


def _range(low: float, high: float, closed: bool) -> str:
    """The words for a range of :func:`parameter`: "a finite positive number", "a number in (0, 1)"..."""
    if low == 0 and high == np.inf:
        return "a finite non-negative number" if closed else "a finite positive number"
    brackets = "[]" if closed else "()"
    return f"a finite number in {brackets[0]}{low:g}, {high:g}{brackets[1]}"


def count(x: Any, name: str, minimum: int = 1) -> int:
    """An integer of at least ``minimum`` (a number of iterations, samples or steps), or a ParameterError."""
    try:
        if isinstance(x, (bool, np.bool_)):
            raise TypeError
        value = operator.index(x)
    except TypeError:
        raise ParameterError(f"{name} must be an integer, got {type(x).__name__} {x!r}") from None
    if value < minimum:
        raise ParameterError(f"{name} must be an integer with {name} >= {minimum}, got {value}")
    return value


def euclidean(x: Any, name: str = "x") -> MultiVector:
    """The Euclidean vector x1 e1 + x2 e2 + x3 e3 of coordinates (..., 3)."""
    return CGA.multivector(coordinates(x, name), blades=EUCLIDEAN)


def euclidean_part(x: MultiVector) -> np.ndarray:
    """The (e1, e2, e3) coefficients of a multivector, shape batch + (3,)."""
    return coefficients(x, EUCLIDEAN)


def coefficients(x: MultiVector, blades: tuple[str, ...]) -> np.ndarray:
    """The coefficients of ``blades`` (names, with signs), shape batch + (len(blades),); absent ones are 0."""
    return np.stack(np.broadcast_arrays(*(as_float(x[b]) for b in blades)), axis=-1)


def restrict(x: MultiVector, blades: tuple[str, ...], what: str, tolerance: float = TOLERANCE) -> MultiVector:
    """x on exactly ``blades``, after checking that its other coefficients vanish (relative to its size)."""
    kept = CGA.multivector(coefficients(x, blades), blades=blades)
    if not checks_apply(x.values):  # a check on values, made by the interpreted run instead
        return kept
    rest = x - kept
    if np.any(rest.coefficient_norm() > tolerance * np.maximum(x.coefficient_norm(), 1e-300)):
        raise GradeError(f"{what}: expected only the blades {', '.join(blades)}")
    return kept


def dual(x: MultiVector) -> MultiVector:
    """X* = X I^-1 = -X I (CONVENTIONS.md): direct (OPNS) to standard (IPNS) form, Table 2.5."""
    return x.dual()


def undual(x: MultiVector) -> MultiVector:
    """X I, the inverse of :func:`dual`: standard (IPNS) to direct (OPNS) form."""
    return x.undual()


def require_cga(x: Any, name: str) -> MultiVector:
    """Check that ``x`` is a multivector of the conformal algebra with real (or traced) coefficients."""
    if not isinstance(x, MultiVector):
        raise OperandTypeError(f"{name} must be a CGA multivector, got {type(x).__name__}")
    if x.algebra is not CGA:
        raise AlgebraMismatchError(f"{name} belongs to {x.algebra.name}; cgalab.cga works in the conformal algebra CGA")
    if x.values.dtype.kind == "c":
        raise ParameterError(f"{name} has complex coefficients; cgalab.cga works with real multivectors")
    return x


def check_nonzero(x: MultiVector, scale: Any, what: str) -> None:
    """Raise :class:`~cgalab.errors.DegenerateError` where ``x`` vanishes relative to ``scale``."""
    check_positive(x.coefficient_norm(), scale, what)


def check_positive(size: Any, scale: Any, what: str) -> None:
    """Raise :class:`~cgalab.errors.DegenerateError` where ``size`` is at most TOLERANCE times ``scale``."""
    bad = np.asarray(size) <= TOLERANCE * np.maximum(np.asarray(scale, dtype=float), 1e-300)
    if np.any(bad):
        raise DegenerateError(f"{what}{batch_entries(bad)}")
