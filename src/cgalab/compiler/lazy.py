"""Dask arrays through the batched functions: the same kernels, chunk by chunk, on a cluster (issue 17).

A batched public function that is given a dask array answers dask arrays: :func:`map_entries` builds one
``dask.array.blockwise`` task per chunk of the batch axes, which calls the function itself on that chunk's NumPy
arrays. So a worker runs the library as a local call would: it traces and compiles a kernel the first time it
needs it (or loads it from its own disk cache), falls back to NumPy without a C compiler, and needs no shared file
system; a task carries only the function (by reference) and its arguments. A chunk asked to run on the C backend
(a lazy call resolves ``"auto"`` for the whole batch on the client) runs on the NumPy backend where its worker has
no C compiler.

The outputs of one call travel packed: the chunk's results stacked on a last axis of floats, split again into
one lazy dask array per output (a boolean output comes back as ``!= 0``).

dask is optional: nothing here imports it unless a dask array is passed (``pip install 'cgalab[dask]'``).
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from cgalab.compiler import jit


def is_dask(x: Any) -> bool:
    """Whether ``x`` is a dask array (without importing dask)."""
    return type(x).__module__.split(".")[0] == "dask" and hasattr(x, "chunks")


def any_dask(*values: Any) -> bool:
    """Whether one of ``values`` is a dask array."""
    return any(is_dask(v) for v in values)


def map_entries(
    fn: Callable[..., Sequence[np.ndarray]],
    arrays: Sequence[Any],
    entry_ndims: Sequence[int],
    outputs: Sequence[tuple[tuple[int, ...], str]],
    **static: Any,
) -> list[Any]:
    """Lazy ``fn(*chunks, **static)`` over the batch axes of ``arrays`` (dask arrays, NumPy arrays or numbers),
    each with ``entry_ndims`` trailing axes of one entry; ``fn`` returns the NumPy outputs of one chunk, one per
    ``outputs`` item (its entry shape and "f" for floats or "b" for booleans). Returns one dask array per output,
    of the common batch shape plus its entry shape.

    The batch axes broadcast as in NumPy; each array's entry axes are one chunk (rechunked so if needed) and its
    batch axes follow the first dask array's chunks.
    """
    import dask.array as da

    batch = np.broadcast_shapes(*(np.shape(a)[: np.ndim(a) - e] for a, e in zip(arrays, entry_ndims)))
    lead, lead_entry = next((a, e) for a, e in zip(arrays, entry_ndims) if is_dask(a))
    chunks = tuple(lead.chunks[: lead.ndim - lead_entry])
    if len(chunks) < len(batch):  # (the dask array broadcasts along leading axes it lacks: one chunk each)
        chunks = tuple((n,) for n in batch[: len(batch) - len(chunks)]) + chunks
    index = tuple(f"batch{k}" for k in range(len(batch)))
    arguments: list[Any] = []
    for number, (array, entries) in enumerate(zip(arrays, entry_ndims)):
        array = da.asarray(array)
        shape = batch + array.shape[array.ndim - entries :]
        array = da.broadcast_to(array, shape).rechunk(chunks + tuple((size,) for size in shape[len(batch) :]))
        # (each input's entry axes named apart: a position (3) and a quaternion (4) are not one axis to unify)
        arguments += [array, index + tuple(f"entry{number}_{k}" for k in range(entries))]
    sizes = [int(np.prod(shape, dtype=np.int64)) for shape, _ in outputs]
    packed = da.blockwise(
        functools.partial(_packed, fn, tuple(sizes), len(batch), static),
        index + ("packed",),
        *arguments,
        new_axes={"packed": sum(sizes)},
        dtype=float,
        concatenate=True,
    )
    result, start = [], 0
    for (shape, kind), size in zip(outputs, sizes):
        piece = packed[..., start : start + size].reshape(batch + shape)
        result.append(piece != 0 if kind == "b" else piece)
        start += size
    return result


def _packed(
    fn: Callable[..., Sequence[np.ndarray]],
    sizes: tuple[int, ...],
    batch_ndim: int,
    static: dict[str, Any],
    *chunks: np.ndarray,
) -> np.ndarray:
    """One chunk's outputs stacked on a last axis of floats (what a blockwise task returns)."""
    batch = chunks[0].shape[:batch_ndim]
    if static.get("backend") == "c" and not jit.find_compiler():  # this worker has no C compiler: NumPy's kernels
        static = {**static, "backend": "numpy"}  # (the same results to rounding), not a CompilerError
    results = fn(*chunks, **static)
    return np.concatenate(
        [np.asarray(value, dtype=float).reshape(batch + (size,)) for value, size in zip(results, sizes)], axis=-1
    )
