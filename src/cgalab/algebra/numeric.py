"""Array functions that also run on traced (symbolic) coefficients, so one algorithm serves both paths.

The library's algorithms are written once, with NumPy. Most NumPy operations already work on object arrays
of the compiler's expression nodes (``+ - * /``, ``np.sqrt``, ``np.sin`` ... call the element's method), but
data-dependent choices do not: ``np.where`` needs a real boolean, ``if np.any(mask):`` needs a real answer.
These helpers are the traceable forms. On numeric arrays they are the NumPy functions; on object arrays whose
elements are traced values (:class:`Symbolic`) they become expression nodes the compiler keeps (``select``,
``sign``, ``isfinite``, ``minimum``, ``maximum``).

One question, one answer: :func:`is_symbolic` says whether a value is traced (symbolic) rather than numbers,
and :func:`checks_apply` whether the checks on a value's numbers (finite, non-zero, only the expected blades)
are made: not on symbolic values, and not while the compiler traces an algorithm (:func:`unchecked`, which the
tracer sets; the interpreted run of the same source makes the checks).

NumPy compares object arrays to Python booleans, so compare single traced values before indexing them:
``where((reach > 0)[..., None], ...)``, not ``where(reach[..., None] > 0, ...)``.

``needs(mask)`` is the guard for an optional fix-up pass: ``np.any(mask)`` on numbers (skip the pass when no
entry needs it), ``True`` when traced (the compiled code always computes the fix-up and selects per entry).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from typing import Any

import numpy as np

from cgalab.errors import ParameterError


class Symbolic:
    """A traced value: the base class of the compiler's expression nodes (:class:`cgalab.compiler.graph.Traced`),
    so that the engine knows them without importing the compiler.

    A subclass records operations instead of computing them: besides arithmetic it has the methods the helpers
    of this module call, ``select(if_true, if_false)``, ``sign()``, ``isfinite()``, ``minimum(other)`` and
    ``maximum(other)``.
    """

    __slots__ = ()


def is_symbolic(x: Any) -> bool:
    """Whether ``x`` is symbolic rather than numbers: the one test of "is this value traced?".

    True for a traced value (a :class:`Symbolic`) and for an object array (of traced values, or of other
    symbolic coefficients such as SymPy's); False for numbers and numeric arrays. Symbolic values take the
    branch-free forms of this module and skip the checks on numbers (:func:`checks_apply`).

    Examples
    --------
    >>> import numpy as np
    >>> is_symbolic(np.array([1.0, 2.0])), is_symbolic(np.array([1.0, 2.0], dtype=object)), is_symbolic(0.5)
    (False, True, False)
    """
    if isinstance(x, np.ndarray):
        return x.dtype == object
    return isinstance(x, Symbolic)


#: False while the compiler traces an algorithm (set by :func:`unchecked`): the checks on values are off.
_VALUE_CHECKS: ContextVar[bool] = ContextVar("cgalab_value_checks", default=True)


@contextmanager
def unchecked() -> Iterator[None]:
    """Turn the checks on values off for the ``with`` block: the compiler's tracer runs an algorithm in it.

    A traced algorithm computes on symbolic inputs, so a check such as "the coordinates are finite" or "the
    divisor is not zero" has no answer; the interpreted run of the same source makes it. Constants inside the
    traced algorithm are not checked either: the compiled code is the same formula for every input.
    """
    token = _VALUE_CHECKS.set(False)
    try:
        yield
    finally:
        _VALUE_CHECKS.reset(token)


def checks_apply(*values: Any) -> bool:
    """Whether the checks on the numbers of ``values`` are made: not while tracing (:func:`unchecked`), and not
    on symbolic values (:func:`is_symbolic`), which have no numbers to test.

    Examples
    --------
    >>> import numpy as np
    >>> checks_apply(np.array([1.0, np.inf]))
    True
    >>> with unchecked():
    ...     checks_apply(np.array([1.0, np.inf]))
    False
    """
    return _VALUE_CHECKS.get() and not any(is_symbolic(v) for v in values)


def _select(condition: Any, if_true: Any, if_false: Any) -> Any:
    if is_symbolic(condition):
        return condition.select(if_true, if_false)
    return if_true if condition else if_false


def _sign(x: Any) -> Any:
    return x.sign() if is_symbolic(x) else float(np.sign(x))


def _isfinite(x: Any) -> Any:
    return x.isfinite() if is_symbolic(x) else math.isfinite(x)


def _extremum(method: str, plain: Any) -> Any:
    """The entry-wise minimum or maximum: a node where either side is traced, else ``plain``."""

    def pick(a: Any, b: Any) -> Any:
        if is_symbolic(a):
            return getattr(a, method)(b)
        if is_symbolic(b):
            return getattr(b, method)(a)
        return plain(a, b)

    return pick


_select_u = np.frompyfunc(_select, 3, 1)
_sign_u = np.frompyfunc(_sign, 1, 1)
_isfinite_u = np.frompyfunc(_isfinite, 1, 1)
_minimum_u = np.frompyfunc(_extremum("minimum", min), 2, 1)
_maximum_u = np.frompyfunc(_extremum("maximum", max), 2, 1)


def _array(result: Any) -> Any:
    """Object results as arrays, except a single traced value, which stays a node (as ``as_float``)."""
    if isinstance(result, np.ndarray):
        return result[()] if result.ndim == 0 else result
    return result


def where(condition: Any, if_true: Any, if_false: Any) -> Any:
    """``np.where``; a per-entry ``select`` node where the condition is traced."""
    if is_symbolic(condition):
        return _array(_select_u(condition, if_true, if_false))
    return np.where(condition, if_true, if_false)


def sign(x: Any) -> Any:
    """``np.sign`` (-1, 0 or 1)."""
    return _array(_sign_u(x)) if is_symbolic(x) else np.sign(x)


def isfinite(x: Any) -> Any:
    """``np.isfinite``."""
    return _array(_isfinite_u(x)) if is_symbolic(x) else np.isfinite(x)


def minimum(a: Any, b: Any) -> Any:
    """``np.minimum``."""
    return _array(_minimum_u(a, b)) if is_symbolic(a) or is_symbolic(b) else np.minimum(a, b)


def maximum(a: Any, b: Any) -> Any:
    """``np.maximum``."""
    return _array(_maximum_u(a, b)) if is_symbolic(a) or is_symbolic(b) else np.maximum(a, b)


def clip(x: Any, low: Any, high: Any) -> Any:
    """``np.clip``."""
    return minimum(maximum(x, low), high) if is_symbolic(x) else np.clip(x, low, high)


def all_finite(x: Any, axis: int = -1) -> Any:
    """Whether all entries along ``axis`` are finite (``np.isfinite(x).all(axis)``)."""
    if not is_symbolic(x):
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
    if not is_symbolic(v):
        return np.linalg.norm(v, axis=-1)
    return np.sqrt(np.sum(v * v, axis=-1))


def divide(a: Any, b: Any) -> Any:
    """a / b with NumPy's semantics (a zero divisor gives inf or NaN), also where the values are traced or object
    arrays, whose Python-float entries would raise ZeroDivisionError (a blade that is structurally absent)."""
    if is_symbolic(a) or is_symbolic(b):
        nonzero = np.not_equal(b, 0, dtype=object) if isinstance(b, np.ndarray) else b != 0  # entries stay nodes
        b = where(nonzero, b, np.nan)
    return a / b


def needs(mask: Any) -> bool:
    """Whether an optional fix-up pass must run: ``np.any(mask)``, or always when the mask is traced."""
    if is_symbolic(mask):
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
        raise ParameterError(
            f"{name} has complex values; cgalab computes with real numbers (pass {name}.real if "
            "the imaginary parts are meant to be dropped)"
        )
    if kind == "O":
        if any(is_symbolic(v) for v in array.flat):  # traced entries: kept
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
