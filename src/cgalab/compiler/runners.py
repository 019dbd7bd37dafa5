"""Runners: how a :class:`~cgalab.compiler.program.Program` runs on arrays, one per backend.

Every runner answers the same calls, on arrays its caller has bound and shaped (one per input, in order, float64,
batch axes first; ``batches`` each input's batch shape, ``batch`` their broadcast):

* ``batch(arrays, batches, batch)``: the outputs (arrays, or multivectors for multivector outputs);
* ``reduce(arrays, batches)``: the outputs summed over the items axis of the ``reduce`` inputs;
* ``iterate(steps, arrays, batches, batch)``: the outputs after ``steps`` applications, carried values fed back;
* ``entries(arrays, steps, out)``: the unchecked fast path of the library's own calls (one common batch axis);
* ``entry(checked)``: the CPython function of one entry (:mod:`~cgalab.compiler.emit_cpython`), or None.

:class:`CRunner` owns the C calling conventions (the ``batch``, ``rows``, ``reduce`` and ``iterate`` loops of
:mod:`~cgalab.compiler.emit_c`, their argument types, uniform inputs, threads, ``out=`` and the entry point);
:class:`NumpyRunner` runs the NumPy emitter's function. :data:`RUNNERS` is the backends' one table.
"""

from __future__ import annotations

import builtins
import ctypes
import math
import threading
from collections.abc import Mapping
from typing import Any

import numpy as np

from cgalab.compiler import emit_c, emit_cpython, jit, threads
from cgalab.compiler.graph import Leaf
from cgalab.compiler.program import Program
from cgalab.errors import BatchShapeError, ParameterError

#: a sum over more items than this is taken in parts of this many items, their partial sums added in order (the
#: parts run on the threads; their bounds do not depend on the number of threads)
REDUCE_PART = 65536

_UNSET = object()


def reduce_shapes(
    program: Program, batches: list[tuple[int, ...]]
) -> tuple[list[bool], list[tuple[int, ...]], tuple[int, ...], int]:
    """(which inputs are summed over, each input's group shape, the groups' broadcast, the number of items) of a
    reduction, or a :class:`BatchShapeError` naming the input whose axes do not fit."""
    inputs = program.graph.inputs
    items = [leaf.name in program.reduce for leaf in inputs]
    for leaf, batch, item in zip(inputs, batches, items):
        if item and not batch:
            raise BatchShapeError(
                f"{program.name}: input {leaf.name!r} is summed over, so it needs an axis of "
                f"items before its entry shape {leaf.shape}"
            )
    groups = [b[:-1] if item else b for b, item in zip(batches, items)]
    try:
        sets = np.broadcast_shapes(*groups)
        n = np.broadcast_shapes(*((b[-1],) for b, item in zip(batches, items) if item))[0]
    except ValueError:
        raise BatchShapeError(
            f"{program.name}: input batch shapes {batches} do not broadcast (the last axis "
            f"of {', '.join(program.reduce)} is the one summed over)"
        ) from None
    return items, groups, sets, n


class NumpyRunner:
    """The NumPy emitter's function, executed once per process (no compiler needed)."""

    backend = "numpy"

    def __init__(self, program: Program):
        self.program = program
        self._function: Any = None

    def _call(self, arrays: list[np.ndarray]) -> tuple[np.ndarray, ...]:
        if self._function is None:
            namespace: dict[str, Any] = {}
            code = builtins.compile(self.program.source("numpy"), f"<cgalab compiled {self.program.name}>", "exec")
            exec(code, namespace)  # noqa: S102 (the emitter's own text, never a user's)
            self._function = namespace[self.program.name]
        return self._function(*arrays)

    def batch(self, arrays: list[np.ndarray], batches: list[tuple[int, ...]], batch: tuple[int, ...]) -> list[Any]:
        return list(self._call(arrays))

    def reduce(self, arrays: list[np.ndarray], batches: list[tuple[int, ...]]) -> list[np.ndarray]:
        inputs, outputs = self.program.graph.inputs, self.program.graph.outputs
        items, _, sets, n = reduce_shapes(self.program, batches)
        expanded = [
            a if item else np.expand_dims(a, a.ndim - len(leaf.shape)) for a, leaf, item in zip(arrays, inputs, items)
        ]
        return [
            np.sum(np.broadcast_to(value, sets + (n,) + leaf.shape), axis=len(sets))
            for value, leaf in zip(self._call(expanded), outputs)
        ]

    def iterate(
        self, steps: int, arrays: list[np.ndarray], batches: list[tuple[int, ...]], batch: tuple[int, ...]
    ) -> list[np.ndarray]:
        graph, carry = self.program.graph, self.program.carry
        fed = set(carry.values())
        index = {leaf.name: k for k, leaf in enumerate(graph.inputs)}
        arrays = [
            np.broadcast_to(a, batch + leaf.shape) if leaf.name in fed else a for a, leaf in zip(arrays, graph.inputs)
        ]
        for _ in range(steps):
            leaves = list(self._call(arrays))
            for leaf, value in zip(graph.outputs, leaves):
                if leaf.name in carry:
                    into = index[carry[leaf.name]]
                    arrays[into] = np.broadcast_to(value, batch + graph.inputs[into].shape)
        return [np.broadcast_to(v, batch + leaf.shape) for leaf, v in zip(graph.outputs, leaves)]

    def entries(
        self, arrays: list[np.ndarray], steps: int | None = None, out: list[np.ndarray] | None = None
    ) -> list[np.ndarray]:
        batch = arrays[0].shape[: arrays[0].ndim - len(self.program.graph.inputs[0].shape)]
        batches = [batch] * len(arrays)
        leaves = self.batch(arrays, batches, batch) if steps is None else self.iterate(steps, arrays, batches, batch)
        if out is not None:
            for into, leaf in zip(out, leaves):
                into[...] = leaf
            return out
        return [np.asarray(leaf) for leaf in leaves]

    def into(
        self,
        out: Mapping[str, np.ndarray],
        arrays: list[np.ndarray],
        batches: list[tuple[int, ...]],
        batch: tuple[int, ...],
    ) -> None:
        raise ParameterError(f"{self.program.name}: call_into writes the array outputs of a C batch kernel")

    def entry(self, checked: bool = False) -> None:
        """No entry point: the NumPy backend's single calls take the general path."""
        return None


class CRunner:
    """The C loops of :mod:`~cgalab.compiler.emit_c`, built by :mod:`~cgalab.compiler.jit` per set of uniform
    inputs and loop (cached), called through ctypes with the GIL released, in parts on the threads."""

    backend = "c"

    def __init__(self, program: Program):
        self.program = program
        self._functions: dict[tuple[frozenset[str], str], Any] = {}
        self._single = threading.local()  # cache: per thread, the buffers of one-entry calls (_run_single)
        self._entries: Any = _UNSET  # cache: (entry, checked) of the CPython entry point, or None
        self._sources: dict[tuple[frozenset[str], str], str] = {}  # cache: emitted C
        self._modules: dict[tuple[frozenset[str], str], Any] = {}  # cache: the loops' Loop objects

    # ------------------------------------------------------------------ building
    def library_source(self, uniform: frozenset[str] = frozenset(), variant: str = "batch") -> str:
        """The C text that is built for one loop: plain C99, the loop and its packed form
        (:func:`emit_cpython.packed`)."""
        return self._source(uniform, variant)

    def _source(self, uniform: frozenset[str], variant: str) -> str:
        key = (uniform, variant)
        found = self._sources.get(key)
        if found is None:
            found = self.program.source("c", tuple(sorted(uniform)), variant)
            if variant != "reduce":
                found += "\n" + "\n".join(emit_cpython.packed(self.program.graph, self.program.name, variant))
            self._sources[key] = found
        return found

    def _module(self, uniform: frozenset[str], variant: str) -> Any:
        """The ``Loop`` of :mod:`~cgalab.compiler.emit_cpython` that calls one loop (made once), or None where
        there is none: no headers, a reduction, or a leaf of more axes than the module reads."""
        key = (uniform, variant)
        found = self._modules.get(key, _UNSET)
        if found is _UNSET:
            graph = self.program.graph
            found = None
            if (
                variant != "reduce"
                and jit.python_includes() is not None
                and all(len(leaf.shape) <= emit_cpython.MAX_DIMS for leaf in (*graph.inputs, *graph.outputs))
            ):
                packed = jit.function(self._source(uniform, variant), f"{self.program.name}_{variant}_packed")
                address = ctypes.cast(packed, ctypes.c_void_p)
                found = jit.load_module(*emit_cpython.source()).Loop(
                    address.value,
                    variant in ("rows", "iterate"),
                    len(graph.inputs),
                    emit_cpython.leaves(graph, variant, uniform),
                    variant == "batch" and not uniform,
                )
            self._modules[key] = found
        return found

    def function(self, uniform: frozenset[str] = frozenset(), variant: str = "batch") -> Any:
        """The loaded ``NAME_<variant>`` for this set of uniform inputs (built and cached on first use); its
        arguments: the sizes (``n``; ``sets, n`` for reduce; ``n, steps`` for iterate; ``n, stride`` for rows),
        then the address of each input and output array (float64, C-contiguous, unchecked)."""
        key = (uniform, variant)
        found = self._functions.get(key)
        if found is None:
            graph = self.program.graph
            found = jit.function(self._source(uniform, variant), f"{self.program.name}_{variant}")
            found.argtypes = [ctypes.c_size_t] * (2 if variant in ("reduce", "iterate", "rows") else 1) + [
                ctypes.c_void_p
            ] * (len(graph.inputs) + len(graph.outputs))
            found.restype = None
            self._functions[key] = found
        return found

    def entry(self, checked: bool = False) -> Any:
        """The CPython function of one entry (``checked``: the one that answers None for a non-finite input),
        built with the batch loop on first use; None where Python's or NumPy's headers are missing, or the
        program sums (a reduction has no entry of its own)."""
        if self._entries is _UNSET:
            module = None if self.program.reduce else self._module(frozenset(), "batch")
            self._entries = None if module is None else (module.entry, module.checked)
        return None if self._entries is None else self._entries[checked]

    # ------------------------------------------------------------------ calls
    def batch(
        self,
        arrays: list[np.ndarray],
        batches: list[tuple[int, ...]],
        batch: tuple[int, ...],
        out: Mapping[str, np.ndarray] | None = None,
    ) -> list[Any]:
        """Run ``NAME_rows`` where there are multivectors (their coefficient rows pass as they are), else
        ``NAME_batch``; into the arrays of ``out`` where given (a boolean output through a float buffer)."""
        graph = self.program.graph
        uniform = frozenset(leaf.name for leaf, b in zip(graph.inputs, batches) if b == () and batch != ())
        rows = self.program.rows
        inputs = []
        for leaf, array, b in zip(graph.inputs, arrays, batches):
            if b != batch and leaf.name not in uniform:
                array = np.broadcast_to(array, batch + leaf.shape)
            if rows and leaf.kind == "multivector" and leaf.name not in uniform:
                array = np.moveaxis(array, -1, 0)  # back to the rows a MultiVector stores: no copy for those
            inputs.append(np.ascontiguousarray(array, dtype=float))
        outputs = [
            out[leaf.name]
            if out is not None and leaf.dtype != "b"
            else np.empty(leaf.shape + batch if rows and leaf.kind == "multivector" else batch + leaf.shape)
            for leaf in graph.outputs
        ]
        n = math.prod(batch)
        if n:
            self._parts("rows" if rows else "batch", uniform, (n,) if rows else (), n, inputs, outputs, rows)
        if out is not None:
            for leaf, o in zip(graph.outputs, outputs):
                if leaf.dtype == "b":
                    np.not_equal(o, 0, out=out[leaf.name])
            return [out[leaf.name] for leaf in graph.outputs]
        return [
            leaf.algebra.from_rows(o, leaf.blades).with_form(leaf.form)
            if rows and leaf.kind == "multivector"
            else o != 0
            if leaf.dtype == "b"
            else o
            for leaf, o in zip(graph.outputs, outputs)
        ]

    def into(
        self,
        out: Mapping[str, np.ndarray],
        arrays: list[np.ndarray],
        batches: list[tuple[int, ...]],
        batch: tuple[int, ...],
    ) -> None:
        if self.program.rows or self.program.reduce:
            raise ParameterError(f"{self.program.name}: call_into writes the array outputs of a C batch kernel")
        self.batch(arrays, batches, batch, out)

    def reduce(self, arrays: list[np.ndarray], batches: list[tuple[int, ...]]) -> list[np.ndarray]:
        inputs = self.program.graph.inputs
        items, groups, sets, n = reduce_shapes(self.program, batches)
        uniform = frozenset(leaf.name for leaf, g, item in zip(inputs, groups, items) if not item and g == ())
        function = self.function(uniform, "reduce")
        passed = []
        for leaf, array, item in zip(inputs, arrays, items):
            if leaf.name not in uniform:
                array = np.broadcast_to(array, sets + ((n,) if item else ()) + leaf.shape)
            passed.append(np.ascontiguousarray(array, dtype=float))
        outputs = [np.empty(sets + leaf.shape) for leaf in self.program.graph.outputs]
        count = math.prod(sets)
        if count:
            self._reduce_parts(function, count, n, passed, outputs, items, uniform)
        return outputs

    def _reduce_parts(
        self,
        function: Any,
        count: int,
        n: int,
        inputs: list[np.ndarray],
        outputs: list[np.ndarray],
        items: list[bool],
        uniform: frozenset[str],
    ) -> None:
        """``NAME_reduce`` on the threads: several groups split by groups; one group of many items in fixed parts
        of :data:`REDUCE_PART` items (whatever the number of threads), whose partial sums are added in order,
        so that a sum is bit for bit the same on any number of threads."""
        graph = self.program.graph
        sizes = [8 * emit_c.entry_size(leaf.shape) for leaf in graph.inputs]
        out_sizes = [8 * emit_c.entry_size(leaf.shape) for leaf in graph.outputs]
        addresses = [a.ctypes.data for a in inputs]
        if count > 1 or n <= REDUCE_PART:
            group = [
                0 if leaf.name in uniform else size * (n if item else 1)
                for leaf, size, item in zip(graph.inputs, sizes, items)
            ]

            def groups(start: int, stop: int) -> None:
                function(
                    stop - start,
                    n,
                    *(a + start * g for a, g in zip(addresses, group)),
                    *(o.ctypes.data + start * size for o, size in zip(outputs, out_sizes)),
                )

            threads.run(groups, count, grain=max(1, threads.GRAIN // max(n, 1)))
            return
        chunks = (n + REDUCE_PART - 1) // REDUCE_PART
        partial = [np.empty((chunks,) + leaf.shape) for leaf in graph.outputs]

        def chunk(start: int, stop: int) -> None:
            for c in range(start, stop):
                first = c * REDUCE_PART
                function(
                    1,
                    min(REDUCE_PART, n - first),
                    *(a + (first * size if item else 0) for a, size, item in zip(addresses, sizes, items)),
                    *(p.ctypes.data + c * size for p, size in zip(partial, out_sizes)),
                )

        threads.run(chunk, chunks, grain=1)
        for out, p in zip(outputs, partial):
            total = p[0].copy()
            for c in range(1, chunks):
                total += p[c]
            out[...] = total.reshape(out.shape)

    def iterate(
        self, steps: int, arrays: list[np.ndarray], batches: list[tuple[int, ...]], batch: tuple[int, ...]
    ) -> list[np.ndarray]:
        graph = self.program.graph
        fed = set(self.program.carry.values())
        uniform = frozenset(
            leaf.name for leaf, b in zip(graph.inputs, batches) if b == () and batch != () and leaf.name not in fed
        )
        inputs = [
            np.ascontiguousarray(a if leaf.name in uniform else np.broadcast_to(a, batch + leaf.shape), dtype=float)
            for leaf, a in zip(graph.inputs, arrays)
        ]
        outputs = [np.empty(batch + leaf.shape) for leaf in graph.outputs]
        n = math.prod(batch)
        if n:
            self._parts("iterate", uniform, (steps,), n, inputs, outputs)
        return [o != 0 if leaf.dtype == "b" else o for leaf, o in zip(graph.outputs, outputs)]

    def entries(
        self, arrays: list[np.ndarray], steps: int | None = None, out: list[np.ndarray] | None = None
    ) -> list[np.ndarray]:
        graph = self.program.graph
        batch = arrays[0].shape[: arrays[0].ndim - len(graph.inputs[0].shape)]
        n = math.prod(batch)
        variant, sizes = ("batch", (n,)) if steps is None else ("iterate", (n, steps))
        if n == 1 and out is None and self._module(frozenset(), variant) is None:  # (ctypes: addresses cached)
            return self._run_single(arrays, variant, sizes, batch)
        outputs = [np.empty(batch + leaf.shape) for leaf in graph.outputs] if out is None else out
        if n:
            self._parts(variant, frozenset(), sizes[1:], n, arrays, outputs)
        return outputs

    def _parts(
        self,
        variant: str,
        uniform: frozenset[str],
        extra: tuple[int, ...],
        n: int,
        inputs: list[np.ndarray],
        outputs: list[np.ndarray],
        rows: bool = False,
    ) -> None:
        """``NAME_<variant>(n, *extra, inputs..., outputs...)``, the n entries split into parts that run on
        :mod:`~cgalab.compiler.threads` (each part the same loop on a range of entries, its arrays moved by its
        first entry: one number for a multivector's coefficient rows with ``rows``; uniform inputs stay): through
        the loop's extension module (``part``), or ctypes where it has none."""
        module = self._module(uniform, variant)
        if module is not None:
            part, arrays = module.part, inputs + outputs

            def call(start: int, stop: int) -> None:
                part(start, stop, *extra, *arrays)
        else:
            function = self.function(uniform, variant)
            graph = self.program.graph

            def size(leaf: Leaf) -> int:
                return 8 if rows and leaf.kind == "multivector" else 8 * emit_c.entry_size(leaf.shape)

            addresses = [a.ctypes.data for a in inputs + outputs]
            strides = [0 if leaf.name in uniform else size(leaf) for leaf in graph.inputs]
            strides += [size(leaf) for leaf in graph.outputs]

            def call(start: int, stop: int) -> None:
                function(stop - start, *extra, *(a + start * stride for a, stride in zip(addresses, strides)))

        threads.run(call, n)

    def _run_single(
        self, arrays: list[np.ndarray], variant: str, sizes: tuple[int, ...], batch: tuple[int, ...]
    ) -> list[np.ndarray]:
        """One entry through ctypes (where the loop has no extension module), via buffers made once per thread,
        their addresses cached: an address costs more than the kernel (``ndarray.ctypes`` builds an object), so
        the entry is copied in and the outputs out."""
        scratch = getattr(self._single, variant, None)
        graph = self.program.graph
        if scratch is None:
            inputs = [np.empty(leaf.shape) for leaf in graph.inputs]
            outputs = [np.empty(leaf.shape) for leaf in graph.outputs]
            scratch = (inputs, outputs, [a.ctypes.data for a in inputs + outputs], self.function(frozenset(), variant))
            setattr(self._single, variant, scratch)
        inputs, outputs, addresses, function = scratch
        for buffer, array in zip(inputs, arrays):
            buffer.flat = array  # type: ignore[misc]  # assignable at run time; NumPy's stubs declare flat read-only
        function(*sizes, *addresses)
        return [o.reshape(batch + o.shape).copy() for o in outputs]  # copies: the buffers serve the next call


#: backend name -> its runner (the compiled backends; ``"auto"`` picks one, ``"interpreted"`` runs no program)
RUNNERS: dict[str, type[NumpyRunner] | type[CRunner]] = {"c": CRunner, "numpy": NumpyRunner}


def runner(program: Program, backend: str) -> NumpyRunner | CRunner:
    """The runner of ``program`` on ``backend`` (a key of :data:`RUNNERS`)."""
    try:
        return RUNNERS[backend](program)
    except KeyError:
        raise ParameterError(f"no runner for backend {backend!r} (one of {sorted(RUNNERS)})") from None
