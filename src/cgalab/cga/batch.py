"""The batched constructors and classifiers, run compiled where the batch is large (thesis sec. 7.3, automated).

Each function of the conformal model is written once, with the engine; :func:`run` calls it as it is
(interpreted) or, for a batch of at least :data:`~cgalab.compiler.dispatch.COMPILE_FROM` entries where a C
compiler exists, compiles it for the types of its arguments (coordinates, or multivectors of their blade sets)
and runs the kernel: one pass over the data instead of one NumPy pass per coefficient and product.
``backend`` and ``CGALAB_BACKEND`` choose as in :mod:`cgalab.compiler.dispatch`.

:func:`into` writes a result into the arrays of an earlier one (the functions' ``out=``), after checking that
they have its kind, blades, shape and dtype.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from cgalab.algebra import MultiVector
from cgalab.compiler import dispatch, multivector
from cgalab.compiler.compiled import check_out
from cgalab.errors import BatchShapeError, ParameterError

if TYPE_CHECKING:
    from cgalab.compiler.trace import MultivectorInput


def run(fn: Callable[..., Any], name: str, arguments: dict[str, Any], backend: str = "auto") -> Any:
    """``fn(**arguments)``, interpreted or compiled for the arguments' types (``name``: the kernel's name).

    Coordinates are arrays (..., 3) and multivectors keep their blade sets and forms (so that the compiled
    results carry the forms the interpreted ones would); arguments of any other kind, or batches that do not
    broadcast, run interpreted, so that ``fn`` reports the problem with its own message.
    The compiled kernel does no checks: the caller checks its results as it would the interpreted ones.
    """
    specs: list[tuple[str, MultivectorInput | str]] = []
    values: dict[str, Any] = {}
    batches: list[tuple[int, ...]] = []
    for key, value in arguments.items():
        if isinstance(value, MultiVector):
            specs.append((key, multivector(value.algebra, value.type.names, value.form)))
            batches.append(value.batch_shape)
        else:
            value = np.asarray(value)
            if value.ndim == 0 or value.shape[-1] != 3 or value.dtype.kind not in "iuf":
                return fn(**arguments)
            specs.append((key, "vector"))
            batches.append(value.shape[:-1])
        values[key] = value
    try:
        batch = np.broadcast_shapes(*batches)
    except ValueError:
        return fn(**arguments)
    backend = dispatch.choose(backend, int(np.prod(batch, dtype=np.int64)))
    if backend == "interpreted" or batch == ():
        return fn(**arguments)
    suffix = "_".join(str(value.type.bits) for value in values.values() if isinstance(value, MultiVector))
    return dispatch.kernel(fn, tuple(specs), backend, f"{name}_{suffix}" if suffix else name)(**values)


def into(out: Any, result: Any, what: str) -> Any:
    """``result`` written into ``out``, which is returned; ``result`` itself where ``out`` is None.

    ``out`` is an earlier result of the same kind: a multivector on the same blades and batch shape (its
    coefficient rows float64, C-contiguous, writable: :func:`~cgalab.compiler.compiled.check_out`), an array of
    the same shape, a tuple of them, or a dataclass (a Classification) whose array fields are written (those the
    new result lacks filled with NaN). A wrong kind, blade set, shape or dtype raises a
    :class:`~cgalab.errors.ParameterError` or :class:`~cgalab.errors.BatchShapeError` naming ``what``; nothing
    is written then. A multivector returned carries the new result's form.
    """
    if out is None:
        return result
    _check_into(out, result, f"{what}(out=...)")
    return _write(out, result)


def _check_into(out: Any, result: Any, what: str) -> None:
    """Raise unless ``out`` can take ``result`` (:func:`into`)."""
    if isinstance(result, MultiVector):
        if not isinstance(out, MultiVector) or out.algebra is not result.algebra or out.type != result.type:
            got = f"blades {out.blades}" if isinstance(out, MultiVector) else type(out).__name__
            raise ParameterError(
                f"{what}: out must be a multivector on the blades {result.blades} (an earlier result), got {got}"
            )
        check_out([out.values], [np.shape(result.values)], what)
    elif isinstance(result, tuple):
        if not isinstance(out, tuple) or len(out) != len(result):
            raise ParameterError(f"{what}: out must be a tuple of {len(result)} earlier results")
        for o, r in zip(out, result):
            _check_into(o, r, what)
    elif hasattr(result, "__dataclass_fields__"):
        if type(out) is not type(result):
            raise ParameterError(f"{what}: out must be a {type(result).__name__}, got {type(out).__name__}")
        for name in result.__dataclass_fields__:
            new, old = getattr(result, name), getattr(out, name)
            if isinstance(new, (np.ndarray, MultiVector)):
                if old is None:
                    raise ParameterError(f"{what}: out has no {name} to write (pass a result with the same fields)")
                _check_into(old, new, f"{what}.{name}")
            elif isinstance(old, (np.ndarray, MultiVector)):
                if not (isinstance(old, np.ndarray) and old.dtype == np.float64 and old.flags.writeable):
                    raise ParameterError(f"{what}.{name}: a writable float64 array expected (it is filled with NaN)")
            elif new != old:
                raise ParameterError(f"{what}: out has {name} {old!r}, the result {new!r}")
    else:
        value = np.asarray(result)
        if value.dtype == np.float64:
            check_out([out], [value.shape], what)
        elif (
            not isinstance(out, np.ndarray)
            or out.shape != value.shape
            or out.dtype != value.dtype
            or not out.flags.writeable
        ):
            raise BatchShapeError(
                f"{what}: out must be a writable {value.dtype} array of shape {value.shape}, got "
                f"{getattr(out, 'dtype', type(out).__name__)} {np.shape(out)}"
            )


def _write(out: Any, result: Any) -> Any:
    """``result`` copied into ``out`` (checked by :func:`_check_into`)."""
    if isinstance(result, MultiVector):
        if out.values is not result.values:
            out.values[...] = result.values
        return out if out.form == result.form else out.with_form(result.form)
    if isinstance(result, tuple):
        return tuple(_write(o, r) for o, r in zip(out, result))
    if hasattr(result, "__dataclass_fields__"):
        for name in result.__dataclass_fields__:
            new, old = getattr(result, name), getattr(out, name)
            if isinstance(new, (np.ndarray, MultiVector)):
                _write(old, new)
            elif isinstance(old, np.ndarray):
                old[...] = np.nan
        return out
    out[...] = result
    return out
