"""Array functions that also run on traced (symbolic) coefficients, so one algorithm serves both paths.

The library's algorithms are written once, with NumPy. Most NumPy operations already work on object arrays
of the compiler's expression nodes (``+ - * /``, ``np.sqrt``, ``np.sin`` ... call the element's method), but
data-dependent choices do not: ``np.where`` needs a real boolean, ``if np.any(mask):`` needs a real answer.
These helpers are the traceable forms. On numeric arrays they are the NumPy functions; on object arrays whose
elements are traced values (anything with a ``select`` method) they become expression nodes the compiler
keeps (``select``, ``sign``, ``isfinite``, ``minimum``, ``maximum``).

NumPy compares object arrays to Python booleans, so compare single traced values before indexing them:
``where((reach > 0)[..., None], ...)``, not ``where(reach[..., None] > 0, ...)``.

``needs(mask)`` is the guard for an optional fix-up pass: ``np.any(mask)`` on numbers (skip the pass when no
entry needs it), ``True`` when traced (the compiled code always computes the fix-up and selects per entry).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from cgalab.errors import ParameterError


def is_traced(x: Any) -> bool:
    """Whether ``x`` holds traced values: an object array (or element) of the compiler's expression nodes."""
    if isinstance(x, np.ndarray):
        return x.dtype == object and x.size > 0 and any(hasattr(v, "select") for v in x.flat)
    return hasattr(x, "select")


def _select(condition: Any, if_true: Any, if_false: Any) -> Any:
    if hasattr(condition, "select"):
        return condition.select(if_true, if_false)
    return if_true if condition else if_false


def _sign(x: Any) -> Any:
    return x.sign() if hasattr(x, "sign") else float(np.sign(x))


def _isfinite(x: Any) -> Any:
    return x.isfinite() if hasattr(x, "isfinite") else math.isfinite(x)


def _extremum(method: str, plain: Any) -> Any:
    """The entry-wise minimum or maximum: a node where either side is traced, else ``plain``."""
    def pick(a: Any, b: Any) -> Any:
        if hasattr(a, method):
            return getattr(a, method)(b)
        if hasattr(b, method):
            return getattr(b, method)(a)
        return plain(a, b)
    return pick


_select_u = np.frompyfunc(_select, 3, 1)
_sign_u = np.frompyfunc(_sign, 1, 1)
_isfinite_u = np.frompyfunc(_isfinite, 1, 1)
_minimum_u = np.frompyfunc(_extremum("minimum", min), 2, 1)
_maximum_u = np.frompyfunc(_extremum("maximum", max), 2, 1)


def _object(x: Any) -> bool:
    return isinstance(x, np.ndarray) and x.dtype == object or hasattr(x, "select")


def _array(result: Any) -> Any:
    """Object results as arrays, except a single traced value, which stays a node (as ``as_float``)."""
    if isinstance(result, np.ndarray):
        return result[()] if result.ndim == 0 else result
    return result


def where(condition: Any, if_true: Any, if_false: Any) -> Any:
    """``np.where``; a per-entry ``select`` node where the condition is traced."""
    if _object(condition):
        return _array(_select_u(condition, if_true, if_false))
    return np.where(condition, if_true, if_false)


def sign(x: Any) -> Any:
    """``np.sign`` (-1, 0 or 1)."""
    return _array(_sign_u(x)) if _object(x) else np.sign(x)


def isfinite(x: Any) -> Any:
    """``np.isfinite``."""
    return _array(_isfinite_u(x)) if _object(x) else np.isfinite(x)


def minimum(a: Any, b: Any) -> Any:
    """``np.minimum``."""
    return _array(_minimum_u(a, b)) if _object(a) or _object(b) else np.minimum(a, b)


def maximum(a: Any, b: Any) -> Any:
    """``np.maximum``."""
    return _array(_maximum_u(a, b)) if _object(a) or _object(b) else np.maximum(a, b)


def clip(x: Any, low: Any, high: Any) -> Any:
    """``np.clip``."""
    return minimum(maximum(x, low), high) if _object(x) else np.clip(x, low, high)


def all_finite(x: Any, axis: int = -1) -> Any:
    """Whether all entries along ``axis`` are finite (``np.isfinite(x).all(axis)``)."""
    if not _object(x):
        return np.isfinite(x).all(axis=axis)
    flags = isfinite(x)
    flags = np.moveaxis(flags, axis, 0)
    result = flags[0]
    for flag in flags[1:]:
        result = result & flag
    return result


def mask_nan(value: Any, keep: Any) -> Any:
    """``value`` where ``keep`` holds, NaN elsewhere; ``keep`` has the batch shape, ``value`` may have more axes.

    A select, not a product with a NaN mask: the compiler folds ``0 * NaN`` of a structural zero to 0.
    """
    extra = np.ndim(value) - np.ndim(keep)
    return where(np.reshape(keep, np.shape(keep) + (1,) * extra), value, np.nan)


def finite_entries(outputs: dict[str, Any], valid: Any, scalars: tuple[str, ...] = ()) -> dict[str, Any]:
    """A batched solver's outputs and validity made consistent: ``valid`` True exactly where it held (the
    solver's own conditions, e.g. a reachable target) and every output of the entry is finite; the outputs of
    the other entries NaN. Returned as ``outputs`` with the key ``"valid"`` added.

    ``scalars`` names the outputs with one number per entry; the others have theirs on the last axis. An entry
    is finite exactly when the sum of its outputs is (a NaN or an infinity propagates), for outputs far from
    overflow (unit quaternions, angles, points in the solver's units): one test per entry. The checks are
    selects, so a compiled solver computes them in its kernel and an interpreted one with NumPy, from the same
    source.
    """
    total = 0.0
    for name, value in outputs.items():
        total = total + (value if name in scalars else np.sum(value, axis=-1))
    valid = valid & isfinite(total)
    return {name: mask_nan(value, valid) for name, value in outputs.items()} | {"valid": valid}


def norm(v: Any) -> Any:
    """The Euclidean norm along the last axis (``np.linalg.norm(v, axis=-1)``)."""
    if not _object(v):
        return np.linalg.norm(v, axis=-1)
    return np.sqrt(np.sum(v * v, axis=-1))


def divide(a: Any, b: Any) -> Any:
    """a / b with NumPy's semantics (a zero divisor gives inf or NaN), also where the values are traced or object
    arrays, whose Python-float entries would raise ZeroDivisionError (a blade that is structurally absent)."""
    if _object(a) or _object(b):
        nonzero = np.not_equal(b, 0, dtype=object) if isinstance(b, np.ndarray) else b != 0  # entries stay nodes
        b = where(nonzero, b, np.nan)
    return a / b


def needs(mask: Any) -> bool:
    """Whether an optional fix-up pass must run: ``np.any(mask)``, or always when the mask is traced."""
    if _object(mask):
        return True
    return bool(np.any(mask))


def as_float(x: Any, name: str = "value") -> Any:
    """Real numbers as a float array (``np.asarray(x, dtype=float)``), except that traced values stay nodes.

    The one conversion of numeric arguments: complex values, strings and other objects that are not real
    numbers raise a :class:`~cgalab.errors.ParameterError` naming the operand ``name``, where NumPy would drop
    an imaginary part with a warning or read the string ``"1.5"`` as 1.5. Booleans and integers become floats.
    The check is on the array's type (no pass over float data), except for object arrays, whose entries are
    looked at one by one: numbers such as ``Fraction`` are converted, traced values (an object array, or one
    node) are kept.

    Examples
    --------
    >>> as_float([1, 2.5]).tolist()
    [1.0, 2.5]
    >>> as_float(2j, "radius")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    cgalab.errors.ParameterError: radius has complex values; ...
    """
    try:
        array = np.asarray(x)
    except (TypeError, ValueError) as error:  # ragged nesting, objects NumPy cannot hold
        raise ParameterError(f"{name} must be real numbers: {error}") from None
    kind = array.dtype.kind
    if kind in "biuf":
        return array if array.dtype == np.float64 else array.astype(np.float64)
    if kind == "c":
        raise ParameterError(f"{name} has complex values; cgalab computes with real numbers (pass {name}.real if "
                             "the imaginary parts are meant to be dropped)")
    if kind == "O":
        if is_traced(array):
            return array[()] if array.ndim == 0 else array
        return _object_floats(array, name)
    raise ParameterError(f"{name} must be real numbers, got {_describe(array)}")


def _object_floats(array: np.ndarray, name: str) -> np.ndarray:
    """An object array of real numbers (int, float, Fraction, ...) as floats; anything else names ``name``."""
    for value in array.flat:
        if isinstance(value, (str, bytes, complex, np.complexfloating)):
            break
    else:
        try:
            return np.asarray(array, dtype=np.float64)
        except (TypeError, ValueError, OverflowError) as error:
            raise ParameterError(f"{name} must be real numbers: {error}") from None
    raise ParameterError(f"{name} must be real numbers, got {type(value).__name__} {value!r}")


def _describe(array: np.ndarray) -> str:
    """What a non-numeric array holds, for an error message: its first entry and dtype."""
    if not array.size:
        return f"an empty array of dtype {array.dtype}"
    first = array.flat[0]
    return f"values of dtype {array.dtype} such as {getattr(first, 'item', lambda: first)()!r}"
