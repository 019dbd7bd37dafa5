"""Dask arrays through the conformal model's batched functions: lazy entities, chunk by chunk (issue 17).

The constructors (``point``, ``sphere``, ``plane``, the ``*_through`` ones, ``circle``, ``line``, ``point_pair``,
``point_pair_of``), ``down``, ``dissect`` and ``classify`` accept dask arrays, of coordinates or scalars, or
multivectors whose coefficient rows ``values`` are a dask array, and answer the same kind of result holding
dask arrays:

* an entity is a :class:`~cgalab.algebra.MultiVector` whose ``values`` is a dask array (rows (k, ...batch), the
  row axis one chunk), with the blade set and form that the in-memory call gives. It is the in-memory result's
  type, as an xarray of dask arrays is an xarray: it reads the same (``.blades``, ``.form``, ``.batch_shape``,
  ``x["e0"]`` a dask array, batch indexing) and flows into the next function lazily (``circle(sphere(c1, r1),
  sphere(c2, r2))`` of dask arrays is one graph). The engine's products are not lazy: combine lazy entities
  through these functions, or :func:`compute` them first;
* arrays are dask arrays; a :class:`~cgalab.cga.Classification` holds dask arrays (:func:`cgalab.cga.classify`).

:func:`compute` turns any of these results into the in-memory one, computing every dask array in it in one
``dask.compute`` call (so that shared parts of the graph run once).

Each chunk runs the public function itself on NumPy arrays (:func:`cgalab.compiler.lazy.map_entries`), with the
backend that the whole batch would choose (``"auto"`` resolved once for the total number of entries), so the
results are the in-memory ones to the last bit; its checks run there too: a degenerate entry raises at compute
time. The blade sets of the results are found beforehand by the same call on two generic entries of the same
types (a result's blade set depends on the types of the inputs, never on their values).
"""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from cgalab.algebra import MultiVector
from cgalab.compiler import dispatch, lazy
from cgalab.errors import BatchShapeError, ParameterError

if TYPE_CHECKING:
    from cgalab.algebra import Algebra, BladeSet

#: the entries of the type probe (two: a batch, so that a compiled backend runs compiled)
_PROBE = 2


def is_lazy(value: Any) -> bool:
    """Whether ``value`` is a dask array or a multivector whose coefficients are one."""
    return lazy.is_dask(value.values if isinstance(value, MultiVector) else value)


def any_lazy(*values: Any) -> bool:
    """Whether one of ``values`` is lazy (:func:`is_lazy`)."""
    return any(is_lazy(v) for v in values)


def accepts_dask(
    entries: dict[str, int] | None = None, probe: dict[str, Any] | None = None
) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Decorator: the function answers lazily (:func:`call`) where one of its arguments is lazy. ``entries``
    names its array arguments with the number of trailing axes of one entry (3D coordinates 1, scalars 0); a
    multivector argument has one entry axis, its blades; the other arguments pass to every chunk as they are
    (``probe``: those to use instead in the type probe, e.g. ``strict=False`` where generic entries fail a check).
    """
    entries = dict(entries or {})

    def decorate(fn: Callable[..., Any]) -> Callable[..., Any]:
        signature = inspect.signature(fn)

        @functools.wraps(fn)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            if not (any_lazy(*args) or any_lazy(*kwargs.values())):  # (no binding: in-memory calls pay ~0.3 us)
                return fn(*args, **kwargs)
            bound = signature.bind(*args, **kwargs)
            bound.apply_defaults()
            if bound.arguments.get("out") is not None:
                raise ParameterError(f"{fn.__name__}: out= needs its inputs in memory (NumPy arrays), not dask arrays")
            arrays = {
                name: value
                for name, value in bound.arguments.items()
                if (name in entries or isinstance(value, MultiVector)) and value is not None
            }
            static = {name: value for name, value in bound.arguments.items() if name not in arrays}
            return call(wrapper, arrays, entries, probe, **static)

        return wrapper

    return decorate


def call(
    fn: Callable[..., Any],
    arrays: dict[str, Any],
    entries: dict[str, int],
    probe: dict[str, Any] | None = None,
    **static: Any,
) -> Any:
    """``fn(**arrays, **static)`` chunk by chunk over the batch axes of ``arrays`` (dask arrays, NumPy arrays,
    numbers or multivectors of either; ``entries``: the trailing entry axes of each non-multivector), lazily.

    ``fn`` must be importable by name (it travels to the workers by reference) and return a multivector, an
    array, or a tuple or dict of them; the result has the same structure with dask arrays in it (module
    docstring). A ``backend`` in ``static`` of "auto" is resolved here for the whole batch; ``probe``: static
    arguments replaced in the type probe.
    """
    names = list(arrays)
    columns: list[Any] = []
    ndims: list[int] = []
    kinds: list[tuple[Algebra, BladeSet, str | None] | None] = []
    for name in names:
        value = arrays[name]
        if isinstance(value, MultiVector):
            values = value.values
            columns.append(_moveaxis(values, 0, -1))
            ndims.append(1)
            kinds.append((value.algebra, value.type, value.form))
        else:
            columns.append(value if lazy.is_dask(value) else np.asarray(value))
            ndims.append(entries[name])
            kinds.append(None)
    shapes = [np.shape(c)[: np.ndim(c) - e] for c, e in zip(columns, ndims)]
    try:
        batch = np.broadcast_shapes(*shapes)
    except ValueError:
        raise BatchShapeError(f"the batch shapes {dict(zip(names, shapes))} do not broadcast") from None
    if isinstance(static.get("backend"), str):
        static["backend"] = dispatch.choose(static["backend"], int(np.prod(batch, dtype=np.int64)))
    sample = fn(**_probe(names, columns, ndims, kinds), **{**static, **(probe or {})})
    leaves: list[Any] = []
    structure = _flatten(sample, leaves)
    outputs = [
        ((len(leaf.type),), "f")
        if isinstance(leaf, MultiVector)
        else (np.shape(leaf)[1:], "b" if np.asarray(leaf).dtype == bool else "f")
        for leaf in leaves
    ]
    templates = tuple(
        (leaf.algebra, leaf.type, leaf.form) if isinstance(leaf, MultiVector) else None for leaf in leaves
    )
    pieces = lazy.map_entries(
        _chunk,
        columns,
        ndims,
        outputs,
        function=fn,
        names=tuple(names),
        kinds=tuple(kinds),
        static=static,
        templates=templates,
    )
    built = [
        piece if template is None else MultiVector(template[0], template[1], _moveaxis(piece, -1, 0), template[2])
        for piece, template in zip(pieces, templates)
    ]
    return _rebuild(structure, built)


def compute(result: Any) -> Any:
    """The in-memory value of a lazy result (a multivector, an array, a dataclass such as a Classification, or a
    tuple, list or dict of them): every dask array in it computed in one ``dask.compute`` call; anything else
    is returned as it is."""
    found: list[Any] = []
    _collect(result, found)
    if not found:
        return result
    import dask

    values = iter(dask.compute(*found))
    return _substitute(result, values)


def _collect(value: Any, found: list[Any]) -> None:
    if lazy.is_dask(value):
        found.append(value)
    elif isinstance(value, MultiVector):
        _collect(value.values, found)
    elif isinstance(value, (tuple, list)):
        for item in value:
            _collect(item, found)
    elif isinstance(value, dict):
        for item in value.values():
            _collect(item, found)
    elif hasattr(value, "__dataclass_fields__"):
        for name in value.__dataclass_fields__:
            _collect(getattr(value, name), found)


def _substitute(value: Any, computed: Any) -> Any:
    import dataclasses

    if lazy.is_dask(value):
        return next(computed)
    if isinstance(value, MultiVector):
        return MultiVector(value.algebra, value.type, _substitute(value.values, computed), value.form)
    if isinstance(value, (tuple, list)):
        return type(value)(_substitute(item, computed) for item in value)
    if isinstance(value, dict):
        return {key: _substitute(item, computed) for key, item in value.items()}
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return dataclasses.replace(
            value,
            **{f.name: _substitute(getattr(value, f.name), computed) for f in dataclasses.fields(value) if f.init},
        )
    return value


def _moveaxis(array: Any, source: int, destination: int) -> Any:
    if lazy.is_dask(array):
        import dask.array as da

        return da.moveaxis(array, source, destination)
    return np.moveaxis(array, source, destination)


def _probe(names: list[str], columns: list[Any], ndims: list[int], kinds: list[Any]) -> dict[str, Any]:
    """Two generic entries of each argument's type and entry shape (positive numbers, no coincidences)."""
    rng = np.random.default_rng(1729)
    probe: dict[str, Any] = {}
    for name, column, ndim, kind in zip(names, columns, ndims, kinds):
        entry = np.shape(column)[np.ndim(column) - ndim :]
        values = rng.uniform(0.5, 1.5, size=(_PROBE,) + tuple(entry))
        probe[name] = values if kind is None else MultiVector(kind[0], kind[1], np.ascontiguousarray(values.T), kind[2])
    return probe


def _chunk(
    *chunks: np.ndarray,
    function: Callable[..., Any],
    names: tuple[str, ...],
    kinds: tuple[Any, ...],
    static: dict[str, Any],
    templates: tuple[Any, ...],
) -> list[np.ndarray]:
    """One chunk: ``function`` of its NumPy arrays, its results' leaves with the entry axes last (a task's work)."""
    arguments = {
        name: chunk
        if kind is None
        else MultiVector(kind[0], kind[1], np.ascontiguousarray(np.moveaxis(chunk, -1, 0)), kind[2])
        for name, chunk, kind in zip(names, chunks, kinds)
    }
    leaves: list[Any] = []
    _flatten(function(**arguments, **static), leaves)
    return [
        np.asarray(leaf) if template is None else np.moveaxis(_on_blades(leaf, template[1]), 0, -1)
        for leaf, template in zip(leaves, templates)
    ]


def _on_blades(x: MultiVector, blades: Any) -> np.ndarray:
    """The coefficient rows of ``x`` on ``blades`` (the probe's blade set; the same as x's in every case)."""
    if x.type == blades:
        return x.values
    return np.stack(np.broadcast_arrays(*(np.asarray(x[name], dtype=float) for name in blades.names)))


def _flatten(value: Any, leaves: list[Any]) -> Any:
    """The structure of a result (leaves replaced by their positions in ``leaves``)."""
    if isinstance(value, tuple):
        return tuple(_flatten(item, leaves) for item in value)
    if isinstance(value, dict):
        return {key: _flatten(item, leaves) for key, item in value.items()}
    leaves.append(value)
    return len(leaves) - 1


def _rebuild(structure: Any, leaves: list[Any]) -> Any:
    if isinstance(structure, tuple):
        return tuple(_rebuild(item, leaves) for item in structure)
    if isinstance(structure, dict):
        return {key: _rebuild(item, leaves) for key, item in structure.items()}
    return leaves[structure]
