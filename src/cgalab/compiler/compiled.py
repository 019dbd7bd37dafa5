"""``cgalab.compile``: trace, optimise, emit, build; a callable over NumPy arrays.

>>> import numpy as np
>>> from cgalab import compile
>>> @compile(inputs={"x": "vector"}, backend="numpy")
... def length(x):
...     return np.sqrt(np.sum(x * x))
>>> float(length(np.array([3.0, 4.0, 0.0])))
5.0
"""

from __future__ import annotations

import builtins
import math
import threading
import warnings
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from cgalab.algebra.multivector import MultiVector
from cgalab.compiler import emit_c, emit_js, emit_numpy, jit, threads
from cgalab.compiler.graph import Graph, Leaf, check_kernel_name
from cgalab.compiler.passes import count_operations, optimize
from cgalab.compiler.trace import trace
from cgalab.errors import AlgebraMismatchError, BatchShapeError, GradeError, OperandTypeError, ParameterError

BACKENDS = ("auto", "c", "numpy")


class CompiledFunction:
    """A traced and optimised algorithm, callable on arrays with any leading batch shape.

    Attributes: ``graph`` (optimised), ``traced`` (as recorded), ``types`` (the multivector types the
    algorithm used: the Gaigen 2 specialisation), ``backend`` (``"c"`` or ``"numpy"``). ``source(target)``
    gives the C, NumPy or JavaScript text; ``operations()`` the operation counts per entry. ``check``, where
    given, is called after tracing and after each optimisation pass: a caller's deadline (it raises to stop).
    """

    def __init__(self, fn: Callable[..., Any], inputs: Mapping[str, Any], backend: str = "auto",
                 name: str | None = None, optimise: bool = True, reduce: tuple[str, ...] = (),
                 check: Callable[[], None] | None = None, carry: Mapping[str, str] | None = None):
        if backend not in BACKENDS:
            raise ParameterError(f"backend must be one of {BACKENDS}, got {backend!r}")
        self.fn = fn
        self.traced = trace(fn, inputs, name)
        if check is not None:
            check()
        self.graph: Graph = optimize(self.traced, check) if optimise else self.traced
        self.name = check_kernel_name(self.graph.name)  # now, not at the first call: "class" fails at def time
        self.reduce = (reduce,) if isinstance(reduce, str) else tuple(reduce)
        unknown = set(self.reduce) - {leaf.name for leaf in self.graph.inputs}
        if unknown:
            raise ParameterError(f"reduce names {sorted(unknown)} that are not inputs of {self.name}")
        self.carry = dict(carry or {})
        if self.carry:
            emit_c.check_carry(self.graph, self.carry)
        self.types = self.graph.types
        self._numpy = None
        self._single = threading.local()  # cache: per thread, the buffers of one-entry calls (_run_single)
        self._c: dict[tuple[frozenset[str], str], Any] = {}
        if backend == "auto":
            backend = "c" if jit.find_compiler() else "numpy"
            if backend == "numpy":
                warnings.warn("no C compiler found: cgalab.compile falls back to the NumPy emitter", stacklevel=3)
        self.backend = backend
        self.__doc__ = getattr(fn, "__doc__", None)
        self.__name__ = getattr(fn, "__name__", self.name)

    # ------------------------------------------------------------------ text
    def source(self, target: str = "c", uniform: tuple[str, ...] = (), only: str | None = None) -> str:
        """The emitted source for ``target`` in ``"c"``, ``"numpy"``, ``"js"`` (C: every loop, or ``only``
        one of :func:`cgalab.compiler.emit_c.emit`)."""
        if target == "c":
            return emit_c.emit(self.graph, uniform=uniform, reduce=self.reduce, carry=self.carry or None, only=only)
        if target == "numpy":
            return emit_numpy.emit(self.graph)
        if target == "js":
            return emit_js.emit(self.graph)
        raise ParameterError(f"target must be 'c', 'numpy' or 'js', got {target!r}")

    def operations(self) -> dict[str, int]:
        """Operation counts of one evaluation (after optimisation)."""
        return count_operations(self.graph)

    def __repr__(self) -> str:
        return f"<compiled {self.name}: {len(self.graph.nodes)} nodes, backend {self.backend!r}>"

    # ------------------------------------------------------------------ calling
    def _arguments(self, args: tuple[Any, ...], kwargs: dict[str, Any]) -> list[np.ndarray]:
        names = [leaf.name for leaf in self.graph.inputs]
        if len(args) > len(names):
            raise OperandTypeError(f"{self.name} takes {len(names)} inputs ({', '.join(names)}), got {len(args)}")
        bound = dict(zip(names, args))
        for key, value in kwargs.items():
            if key not in names:
                raise OperandTypeError(f"{self.name} has no input {key!r} (inputs: {', '.join(names)})")
            if key in bound:
                raise OperandTypeError(f"{self.name}: input {key!r} given twice")
            bound[key] = value
        missing = [n for n in names if n not in bound]
        if missing:
            raise OperandTypeError(f"{self.name}: missing inputs {missing}")
        return [_input_array(leaf, bound[leaf.name]) for leaf in self.graph.inputs]

    def _batches(self, arrays: list[np.ndarray]) -> tuple[list[tuple[int, ...]], tuple[int, ...]]:
        """Each input's batch shape and their broadcast (a :class:`BatchShapeError` where they do not)."""
        batches = [a.shape[:a.ndim - len(leaf.shape)] for a, leaf in zip(arrays, self.graph.inputs)]
        try:
            return batches, np.broadcast_shapes(*batches)
        except ValueError:
            raise BatchShapeError(f"{self.name}: input batch shapes {batches} do not broadcast") from None

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        arrays = self._arguments(args, kwargs)
        if self.reduce:
            leaves = self._run_reduce(arrays, [a.shape[:a.ndim - len(leaf.shape)]
                                               for a, leaf in zip(arrays, self.graph.inputs)])
        else:
            batches, batch = self._batches(arrays)
            leaves = self._run_c(arrays, batches, batch) if self.backend == "c" else self._run_numpy(arrays)
        return _restructure(self.graph.structure, [_output_value(leaf, value)
                                                   for leaf, value in zip(self.graph.outputs, leaves)])

    def _run_reduce(self, arrays: list[np.ndarray], batches: list[tuple[int, ...]]) -> list[np.ndarray]:
        """The outputs summed over the items axis (the last batch axis of the ``reduce`` inputs)."""
        inputs = self.graph.inputs
        items = [leaf.name in self.reduce for leaf in inputs]
        for leaf, batch, item in zip(inputs, batches, items):
            if item and not batch:
                raise BatchShapeError(f"{self.name}: input {leaf.name!r} is summed over, so it needs an axis of "
                                      f"items before its entry shape {leaf.shape}")
        groups = [b[:-1] if item else b for b, item in zip(batches, items)]
        try:
            sets = np.broadcast_shapes(*groups)
            n = np.broadcast_shapes(*((b[-1],) for b, item in zip(batches, items) if item))[0]
        except ValueError:
            raise BatchShapeError(f"{self.name}: input batch shapes {batches} do not broadcast (the last axis "
                                  f"of {', '.join(self.reduce)} is the one summed over)") from None
        if self.backend != "c":
            expanded = [a if item else np.expand_dims(a, a.ndim - len(leaf.shape))
                        for a, leaf, item in zip(arrays, inputs, items)]
            return [np.sum(np.broadcast_to(value, sets + (n,) + leaf.shape), axis=len(sets))
                    for value, leaf in zip(self._run_numpy(expanded), self.graph.outputs)]

        uniform = frozenset(leaf.name for leaf, g, item in zip(inputs, groups, items) if not item and g == ())
        function = self.c_function(uniform, "reduce")
        passed = []
        for leaf, array, item in zip(inputs, arrays, items):
            if leaf.name not in uniform:
                array = np.broadcast_to(array, sets + ((n,) if item else ()) + leaf.shape)
            passed.append(np.ascontiguousarray(array, dtype=float))
        outputs = [np.empty(sets + leaf.shape) for leaf in self.graph.outputs]
        count = int(np.prod(sets, dtype=np.int64))
        if count:
            self._run_reduce_parts(function, count, n, passed, outputs, items, uniform)
        return outputs

    def _run_reduce_parts(self, function: Any, count: int, n: int, inputs: list[np.ndarray],
                          outputs: list[np.ndarray], items: list[bool], uniform: frozenset[str]) -> None:
        """``NAME_reduce`` on the threads: several groups split by groups; one group of many items in fixed parts
        of :data:`REDUCE_PART` items (whatever the number of threads), whose partial sums are added in order,
        so that a sum is bit for bit the same on any number of threads."""
        sizes = [8 * emit_c.entry_size(leaf.shape) for leaf in self.graph.inputs]
        out_sizes = [8 * emit_c.entry_size(leaf.shape) for leaf in self.graph.outputs]
        addresses = [a.ctypes.data for a in inputs]
        if count > 1 or n <= REDUCE_PART:
            group = [0 if leaf.name in uniform else size * (n if item else 1)
                     for leaf, size, item in zip(self.graph.inputs, sizes, items)]

            def groups(start: int, stop: int) -> None:
                function(stop - start, n, *(a + start * g for a, g in zip(addresses, group)),
                         *(o.ctypes.data + start * size for o, size in zip(outputs, out_sizes)))

            threads.run(groups, count, grain=max(1, threads.GRAIN // max(n, 1)))
            return
        chunks = (n + REDUCE_PART - 1) // REDUCE_PART
        partial = [np.empty((chunks,) + leaf.shape) for leaf in self.graph.outputs]

        def chunk(start: int, stop: int) -> None:
            for c in range(start, stop):
                first = c * REDUCE_PART
                function(1, min(REDUCE_PART, n - first),
                         *(a + (first * size if item else 0) for a, size, item in zip(addresses, sizes, items)),
                         *(p.ctypes.data + c * size for p, size in zip(partial, out_sizes)))

        threads.run(chunk, chunks, grain=1)
        for out, p in zip(outputs, partial):
            total = p[0].copy()
            for c in range(1, chunks):
                total += p[c]
            out[...] = total.reshape(out.shape)

    def _run_numpy(self, arrays: list[np.ndarray]) -> tuple[np.ndarray, ...]:
        if self._numpy is None:
            namespace: dict[str, Any] = {}
            exec(builtins.compile(self.source("numpy"), f"<cgalab compiled {self.name}>", "exec"), namespace)  # noqa: S102
            self._numpy = namespace[self.name]
        return self._numpy(*arrays)

    def c_function(self, uniform: frozenset[str] = frozenset(), variant: str = "batch"):
        """The loaded ``NAME_batch`` (``variant`` ``"rows"``: ``NAME_rows``, ``"reduce"``: ``NAME_reduce``,
        ``"iterate"``: ``NAME_iterate``) for this set of uniform inputs (built and cached on first use).

        Its arguments: the sizes (``n``; ``sets, n`` for reduce; ``n, steps`` for iterate; ``n, stride`` for
        rows), then the address
        (``array.ctypes.data``, an int) of each input and output array, float64 and C-contiguous, unchecked: the
        fast path for a caller that has validated its arrays."""
        key = (uniform, variant)
        if key not in self._c:
            import ctypes

            function = jit.function(self.source("c", tuple(sorted(uniform)), variant), f"{self.name}_{variant}")
            function.argtypes = ([ctypes.c_size_t] * (2 if variant in ("reduce", "iterate", "rows") else 1)
                                 + [ctypes.c_void_p] * (len(self.graph.inputs) + len(self.graph.outputs)))
            function.restype = None
            self._c[key] = function
        return self._c[key]

    def run_entries(self, arrays: list[np.ndarray], steps: int | None = None,
                    out: list[np.ndarray] | None = None) -> list[np.ndarray]:
        """The fast path for a caller that has checked its inputs: ``arrays`` (one per input, in order) are
        float64, C-contiguous, with one common leading batch axis and no broadcasting; returns the outputs
        (batch + entry shape, in the order of ``graph.outputs``) of ``NAME_batch``, or of ``NAME_iterate`` run
        ``steps`` times: written into ``out`` where given (one array per output, float64, C-contiguous, writable,
        of that shape: :func:`check_out` checks them). The NumPy backend runs the ordinary call (or
        :meth:`iterate`)."""
        if self.backend != "c":
            result = self(*arrays) if steps is None else self.iterate(steps, *arrays)
            leaves: list[Any] = []
            _flatten_structure(self.graph.structure, result, leaves)
            if out is not None:
                for into, leaf in zip(out, leaves):
                    into[...] = leaf
                return out
            return [np.asarray(leaf) for leaf in leaves]
        batch = arrays[0].shape[:arrays[0].ndim - len(self.graph.inputs[0].shape)]
        n = math.prod(batch)
        variant, sizes = ("batch", (n,)) if steps is None else ("iterate", (n, steps))
        if n == 1 and out is None:
            return self._run_single(arrays, variant, sizes, batch)
        outputs = [np.empty(batch + leaf.shape) for leaf in self.graph.outputs] if out is None else out
        if n:
            self._run_parts(self.c_function(frozenset(), variant), sizes[1:], n, arrays, outputs, frozenset())
        return outputs

    def _run_parts(self, function: Any, extra: tuple[int, ...], n: int, inputs: list[np.ndarray],
                   outputs: list[np.ndarray], uniform: frozenset[str], rows: bool = False) -> None:
        """``function(n, *extra, inputs..., outputs...)``, the n entries split into parts that run on
        :mod:`~cgalab.compiler.threads` (each part the same loop on a range of entries: its arrays' addresses moved
        by its first entry, one number for a multivector's coefficient rows with ``rows``; uniform inputs stay)."""

        def size(leaf: Leaf) -> int:
            return 8 if rows and leaf.kind == "multivector" else 8 * emit_c.entry_size(leaf.shape)

        addresses = [a.ctypes.data for a in inputs + outputs]
        strides = [0 if leaf.name in uniform else size(leaf) for leaf in self.graph.inputs]
        strides += [size(leaf) for leaf in self.graph.outputs]

        def call(start: int, stop: int) -> None:
            function(stop - start, *extra, *(a + start * stride for a, stride in zip(addresses, strides)))

        threads.run(call, n)

    def _run_single(self, arrays: list[np.ndarray], variant: str, sizes: tuple[int, ...],
                    batch: tuple[int, ...]) -> list[np.ndarray]:
        """One entry through buffers made once per thread, their addresses cached: an address costs more than
        the kernel (``ndarray.ctypes`` builds an object), so the entry is copied in and the outputs out."""
        scratch = getattr(self._single, variant, None)
        if scratch is None:
            inputs = [np.empty(leaf.shape) for leaf in self.graph.inputs]
            outputs = [np.empty(leaf.shape) for leaf in self.graph.outputs]
            scratch = (inputs, outputs, [a.ctypes.data for a in inputs + outputs], self.c_function(frozenset(), variant))
            setattr(self._single, variant, scratch)
        inputs, outputs, addresses, function = scratch
        for buffer, array in zip(inputs, arrays):
            buffer.flat = array
        function(*sizes, *addresses)
        return [o.reshape(batch + o.shape).copy() for o in outputs]  # copies: the buffers serve the next call

    def iterate(self, steps: int, *args: Any, **kwargs: Any) -> Any:
        """``fn`` applied ``steps`` times per entry, its ``carry`` outputs fed back into their inputs: what it
        returns after the last step (``steps`` >= 1). In C the loop runs inside the kernel (``NAME_iterate``),
        the carried values kept in its block buffers; the NumPy backend loops in Python."""
        if not self.carry:
            raise ParameterError(f"{self.name} was compiled without carry: nothing to iterate")
        steps = int(steps)
        if steps < 1:
            raise ParameterError(f"steps must be at least 1, got {steps}")
        arrays = self._arguments(args, kwargs)
        batches, batch = self._batches(arrays)
        fed = set(self.carry.values())
        if self.backend != "c":
            index = {leaf.name: k for k, leaf in enumerate(self.graph.inputs)}
            arrays = [np.broadcast_to(a, batch + leaf.shape) if leaf.name in fed else a
                      for a, leaf in zip(arrays, self.graph.inputs)]
            for _ in range(steps):
                leaves = list(self._run_numpy(arrays))
                for leaf, value in zip(self.graph.outputs, leaves):
                    if leaf.name in self.carry:
                        into = index[self.carry[leaf.name]]
                        arrays[into] = np.broadcast_to(value, batch + self.graph.inputs[into].shape)
            leaves = [np.broadcast_to(v, batch + leaf.shape) for leaf, v in zip(self.graph.outputs, leaves)]
        else:
            uniform = frozenset(leaf.name for leaf, b in zip(self.graph.inputs, batches)
                                if b == () and batch != () and leaf.name not in fed)
            function = self.c_function(uniform, "iterate")
            inputs = [np.ascontiguousarray(a if leaf.name in uniform else np.broadcast_to(a, batch + leaf.shape),
                                           dtype=float) for leaf, a in zip(self.graph.inputs, arrays)]
            leaves = [np.empty(batch + leaf.shape) for leaf in self.graph.outputs]
            n = int(np.prod(batch, dtype=np.int64)) if batch else 1
            if n:
                self._run_parts(function, (steps,), n, inputs, leaves, uniform)
            leaves = [o != 0 if leaf.dtype == "b" else o for leaf, o in zip(self.graph.outputs, leaves)]
        return _restructure(self.graph.structure, [_output_value(leaf, value)
                                                   for leaf, value in zip(self.graph.outputs, leaves)])

    def call_into(self, out: Mapping[str, np.ndarray], *args: Any, **kwargs: Any) -> None:
        """The C call with its outputs written into ``out`` (output name -> array of the batch + entry shape:
        float64, C-contiguous and writable for a number output, bool for a boolean one), not into new arrays.
        Array outputs only (a multivector output is refused), C backend only."""
        if self.backend != "c" or emit_c.has_rows(self.graph) or self.reduce:
            raise ParameterError(f"{self.name}: call_into writes the array outputs of a C batch kernel")
        arrays = self._arguments(args, kwargs)
        batches, batch = self._batches(arrays)
        missing = [leaf.name for leaf in self.graph.outputs if leaf.name not in out]
        if missing:
            raise ParameterError(f"{self.name}: out lacks the outputs {missing}")
        for leaf in self.graph.outputs:
            array = out[leaf.name]
            if leaf.dtype == "b":
                if not isinstance(array, np.ndarray) or array.dtype != bool or array.shape != batch + leaf.shape:
                    raise BatchShapeError(f"{self.name}: output {leaf.name!r} must be a bool array of shape "
                                          f"{batch + leaf.shape}")
            else:
                check_out([array], [batch + leaf.shape], f"{self.name}: output {leaf.name!r}")
        self._run_c(arrays, batches, batch, out)

    def _run_c(self, arrays: list[np.ndarray], batches: list[tuple[int, ...]],
               batch: tuple[int, ...], out: Mapping[str, np.ndarray] | None = None) -> list[Any]:
        """Run ``NAME_rows`` where there are multivectors (their coefficient rows pass as they are), else
        ``NAME_batch``; into the arrays of ``out`` where given (:meth:`call_into`: a boolean output through a
        float buffer)."""
        uniform = frozenset(leaf.name for leaf, b in zip(self.graph.inputs, batches) if b == () and batch != ())
        rows = emit_c.has_rows(self.graph)
        function = self.c_function(uniform, "rows" if rows else "batch")
        inputs = []
        for leaf, array, b in zip(self.graph.inputs, arrays, batches):
            if b != batch and leaf.name not in uniform:
                array = np.broadcast_to(array, batch + leaf.shape)
            if rows and leaf.kind == "multivector" and leaf.name not in uniform:
                array = np.moveaxis(array, -1, 0)  # back to the rows a MultiVector stores: no copy for those
            inputs.append(np.ascontiguousarray(array, dtype=float))
        outputs = [out[leaf.name] if out is not None and leaf.dtype != "b" else
                   np.empty(leaf.shape + batch if rows and leaf.kind == "multivector" else batch + leaf.shape)
                   for leaf in self.graph.outputs]
        n = int(np.prod(batch, dtype=np.int64)) if batch else 1
        if n:
            self._run_parts(function, (n,) if rows else (), n, inputs, outputs, uniform, rows)
        if out is not None:
            for leaf, o in zip(self.graph.outputs, outputs):
                if leaf.dtype == "b":
                    np.not_equal(o, 0, out=out[leaf.name])
            return [out[leaf.name] for leaf in self.graph.outputs]
        return [leaf.algebra.from_rows(o, leaf.blades).with_form(leaf.form) if rows and leaf.kind == "multivector"
                else o != 0 if leaf.dtype == "b" else o for leaf, o in zip(self.graph.outputs, outputs)]


def check_out(out: Any, shapes: list[tuple[int, ...]], what: str) -> list[np.ndarray]:
    """``out`` as arrays a kernel can write: one float64, C-contiguous, writable array of each of ``shapes``;
    else a :class:`~cgalab.errors.BatchShapeError` (shape) or :class:`~cgalab.errors.ParameterError` naming
    ``what``."""
    arrays = list(out)
    if len(arrays) != len(shapes):
        raise ParameterError(f"{what}: {len(shapes)} output arrays expected, got {len(arrays)}")
    for k, (array, shape) in enumerate(zip(arrays, shapes)):
        if not isinstance(array, np.ndarray) or array.dtype != np.float64:
            raise ParameterError(f"{what}: output {k} must be a float64 NumPy array, got "
                                 f"{getattr(array, 'dtype', type(array).__name__)}")
        if array.shape != shape:
            raise BatchShapeError(f"{what}: output {k} must have shape {shape}, got {array.shape}")
        if not (array.flags.c_contiguous and array.flags.writeable):
            raise ParameterError(f"{what}: output {k} must be C-contiguous and writable")
    return arrays


#: a sum over more items than this is taken in parts of this many items, their partial sums added in order (the
#: parts run on the threads; their bounds do not depend on the number of threads)
REDUCE_PART = 65536


def _input_array(leaf: Leaf, value: Any) -> np.ndarray:
    if leaf.kind == "multivector":
        if isinstance(value, MultiVector):
            value = _blade_coefficients(value, leaf)
    elif isinstance(value, MultiVector):
        raise OperandTypeError(f"input {leaf.name!r} is an array input, not a multivector")
    array = np.asarray(value, dtype=float)
    if array.shape[array.ndim - len(leaf.shape):] != leaf.shape or array.ndim < len(leaf.shape):
        raise BatchShapeError(f"input {leaf.name!r} must have shape (..., {', '.join(map(str, leaf.shape))}) "
                              f"per entry, got {array.shape}" if leaf.shape else
                              f"input {leaf.name!r} must be scalars, got shape {array.shape}")
    return array


def _blade_coefficients(value: MultiVector, leaf: Leaf) -> np.ndarray:
    """A multivector's coefficients (..., k) on the input's blades, in its order and orientation."""
    if value.algebra is not leaf.algebra:
        raise AlgebraMismatchError(f"input {leaf.name!r} must be a multivector of {leaf.algebra.name}")
    if leaf.blades == value.type.names:  # its own blades: the coefficient rows, entries first
        return np.moveaxis(value.values, 0, -1)
    parsed = [leaf.algebra.parse_blade(b) for b in leaf.blades]
    wanted = {index for index, _ in parsed}
    extra = [i for i in value.type.indices if i not in wanted]
    dense = value.to_dense()
    if extra and np.any(dense[..., extra] != 0):
        names = [value.algebra.blade_names[i] for i in extra]
        raise GradeError(f"input {leaf.name!r} has blades {names} outside its declared type {leaf.blades}")
    return np.stack([dense[..., index] * sign for index, sign in parsed], axis=-1)


def _output_value(leaf: Leaf, value: Any) -> Any:
    if isinstance(value, MultiVector):
        return value
    if leaf.kind == "multivector":
        return leaf.algebra.multivector(value, blades=leaf.blades).with_form(leaf.form)
    return value[()] if value.ndim == 0 else value


def _flatten_structure(structure: Any, value: Any, leaves: list[Any]) -> None:
    """The inverse of :func:`_restructure`: the leaves of ``value`` (laid out as ``structure``), in order."""
    if isinstance(structure, (tuple, list)):
        for s, v in zip(structure, value):
            _flatten_structure(s, v, leaves)
    elif isinstance(structure, dict):
        for key, s in structure.items():
            _flatten_structure(s, value[key], leaves)
    else:
        leaves.append(value)


def _restructure(structure: Any, leaves: list[Any]) -> Any:
    if isinstance(structure, tuple):
        return tuple(_restructure(s, leaves) for s in structure)
    if isinstance(structure, list):
        return [_restructure(s, leaves) for s in structure]
    if isinstance(structure, dict):
        return {k: _restructure(s, leaves) for k, s in structure.items()}
    return leaves[structure]


def compile(fn: Callable[..., Any] | None = None, *, inputs: Mapping[str, Any], backend: str = "auto",
            name: str | None = None, optimise: bool = True, reduce: tuple[str, ...] = (),
            carry: Mapping[str, str] | None = None) -> Any:
    """Compile an algorithm written with cgalab into a fast kernel (also usable as a decorator).

    Parameters
    ----------
    fn : callable
        The algorithm; called once with symbolic values of ``inputs`` (tracing). Data-dependent choices must
        use :mod:`cgalab.algebra.numeric` (``where``, ``sign``, ``needs``) rather than Python ``if``.
    inputs : mapping
        Argument name -> ``"scalar"``, ``"vector"``, a shape tuple, or
        :func:`cgalab.compiler.multivector` (an algebra and a blade set).
    backend : {"auto", "c", "numpy"}
        ``"auto"``: C through the system compiler, or the NumPy emitter (with a warning) where none exists.
    name : str, optional
        The kernel's name in the emitted code (an identifier; default: the function's name).
    reduce : tuple of str, optional
        Inputs that are summed over: each has an axis of items (the last batch axis) and the callable returns
        the sum of ``fn``'s outputs over it, per group of the remaining batch axes, in one pass over the data
        (the fitting accumulators of sec. 5.3). The other inputs have one entry per group, or one for all.
    carry : mapping, optional
        Output name -> input name (same entry size): ``f.iterate(steps, ...)`` applies ``fn`` ``steps`` times
        per entry, each step's carried outputs becoming the next step's inputs (an iterative solver's state), in
        one C call.

    Returns
    -------
    CompiledFunction
        Called with arrays (any common leading batch shape); returns what ``fn`` returns, with arrays
        (batch + entry shape) and multivectors in place of the traced values.
    """
    if fn is None:
        return lambda f: CompiledFunction(f, inputs, backend, name, optimise, reduce, carry=carry)
    return CompiledFunction(fn, inputs, backend, name, optimise, reduce, carry=carry)
