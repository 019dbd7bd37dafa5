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

import functools
import warnings
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from cgalab.algebra.multivector import MultiVector
from cgalab.compiler import jit, program, runners
from cgalab.compiler.graph import Graph, Leaf
from cgalab.compiler.runners import REDUCE_PART  # noqa: F401 (re-exported: where the parts' size is documented)
from cgalab.errors import AlgebraMismatchError, BatchShapeError, GradeError, OperandTypeError, ParameterError


class CompiledFunction:
    """A traced and optimised algorithm, callable on arrays with any leading batch shape.

    It is a :class:`~cgalab.compiler.program.Program` (what was compiled) and a runner of
    :mod:`~cgalab.compiler.runners` (how it runs on ``backend``); this class binds a call's arguments to the
    program's inputs, checks their shapes and hands back what ``fn`` returns.

    Attributes: ``graph`` (optimised), ``traced`` (as recorded), ``types`` (the multivector types the
    algorithm used: the Gaigen 2 specialisation), ``backend`` (``"c"`` or ``"numpy"``). ``source(target)``
    gives the C, NumPy or JavaScript text; ``operations()`` the operation counts per entry. ``check``, where
    given, is called after tracing and after each optimisation pass: a caller's deadline (it raises to stop).

    One entry per call (every input a number or an array of exactly its entry shape, on the C backend) goes
    through the kernel's CPython entry point (:mod:`~cgalab.compiler.emit_cpython`), built with the batch loop at
    the first such call: no broadcasting, no ctypes.
    """

    def __init__(
        self,
        fn: Callable[..., Any],
        inputs: Mapping[str, Any],
        backend: str = "auto",
        name: str | None = None,
        optimise: bool = True,
        reduce: tuple[str, ...] = (),
        check: Callable[[], None] | None = None,
        carry: Mapping[str, str] | None = None,
    ):
        if backend != "auto" and backend not in runners.RUNNERS:
            raise ParameterError(f"backend must be one of {('auto', *runners.RUNNERS)}, got {backend!r}")
        self.fn = fn
        self.program = program.build(fn, inputs, name, optimise, reduce, check, carry)
        if backend == "auto":
            backend = "c" if jit.find_compiler() else "numpy"
            if backend == "numpy":
                warnings.warn("no C compiler found: cgalab.compile falls back to the NumPy emitter", stacklevel=3)
        self.runner = runners.runner(self.program, backend)
        self._entry: Any = None  # cache: the runner's entry point, looked up at the first one-entry call
        self._assemble: Callable[[tuple[Any, ...]], Any] = self._returned  # cache: its outputs -> fn's structure
        self.__doc__ = getattr(fn, "__doc__", None)
        self.__name__ = getattr(fn, "__name__", self.name)

    # ------------------------------------------------------------------ what was compiled
    @property
    def graph(self) -> Graph:
        return self.program.graph

    @property
    def traced(self) -> Graph:
        return self.program.traced

    @property
    def types(self) -> list[tuple[str, tuple[str, ...]]]:
        return self.program.graph.types

    @property
    def name(self) -> str:
        return self.program.name

    @property
    def reduce(self) -> tuple[str, ...]:
        return self.program.reduce

    @property
    def carry(self) -> dict[str, str]:
        return self.program.carry

    @property
    def backend(self) -> str:
        return self.runner.backend

    def source(self, target: str = "c", uniform: tuple[str, ...] = (), only: str | None = None) -> str:
        """The emitted source for ``target`` in ``"c"``, ``"numpy"``, ``"js"`` (C: every loop, or ``only``
        one of :func:`cgalab.compiler.emit_c.emit`)."""
        return self.program.source(target, uniform, only)

    def operations(self) -> dict[str, int]:
        """Operation counts of one evaluation (after optimisation)."""
        return self.program.operations()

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
        batches = [a.shape[: a.ndim - len(leaf.shape)] for a, leaf in zip(arrays, self.graph.inputs)]
        try:
            return batches, np.broadcast_shapes(*batches)
        except ValueError:
            raise BatchShapeError(f"{self.name}: input batch shapes {batches} do not broadcast") from None

    def _returned(self, leaves: Sequence[Any]) -> Any:
        """What ``fn`` returns, with the outputs' values in place of the traced ones."""
        return _restructure(
            self.graph.structure, [_output_value(leaf, value) for leaf, value in zip(self.graph.outputs, leaves)]
        )

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        if self._entry is not None and not kwargs:
            found = self._entry(*args)
            if found is not None:
                return self._assemble(found)
        arrays = self._arguments(args, kwargs)
        if self.reduce:
            return self._returned(
                self.runner.reduce(
                    arrays, [a.shape[: a.ndim - len(leaf.shape)] for a, leaf in zip(arrays, self.graph.inputs)]
                )
            )
        batches, batch = self._batches(arrays)
        if batch == () and self._entry is None:
            self._entry = self.runner.entry()
            if self._entry is not None:
                self._assemble = _assembler(self.graph.structure, self.graph.outputs)
                found = self._entry(*arrays)
                if found is not None:
                    return self._assemble(found)
        return self._returned(self.runner.batch(arrays, batches, batch))

    def entry(self, checked: bool = False) -> Any:
        """The kernel's CPython function of one entry (:mod:`~cgalab.compiler.emit_cpython`): ``entry(*inputs)``
        gives the tuple of outputs, or None where the inputs are not one entry each (float64 arrays of the entry
        shape, or numbers); ``checked``: also None where an input is not finite. None on the NumPy backend, for
        a reduction, or where Python's headers are missing: the library's single calls then go the general way."""
        return self.runner.entry(checked)

    def c_function(self, uniform: frozenset[str] = frozenset(), variant: str = "batch") -> Any:
        """The loaded ``NAME_batch`` (``variant`` ``"rows"``: ``NAME_rows``, ``"reduce"``: ``NAME_reduce``,
        ``"iterate"``: ``NAME_iterate``) for this set of uniform inputs (built and cached on first use).

        Its arguments: the sizes (``n``; ``sets, n`` for reduce; ``n, steps`` for iterate; ``n, stride`` for
        rows), then the address
        (``array.ctypes.data``, an int) of each input and output array, float64 and C-contiguous, unchecked: the
        fast path for a caller that has validated its arrays."""
        runner = self.runner
        if not isinstance(runner, runners.CRunner):  # (the runner of the "c" backend)
            raise ParameterError(f"{self.name} runs on the {self.backend} backend: it has no C function")
        return runner.function(uniform, variant)

    def run_entries(
        self, arrays: list[np.ndarray], steps: int | None = None, out: list[np.ndarray] | None = None
    ) -> list[np.ndarray]:
        """The fast path for a caller that has checked its inputs: ``arrays`` (one per input, in order) are
        float64, C-contiguous, with one common leading batch axis and no broadcasting; returns the outputs
        (batch + entry shape, in the order of ``graph.outputs``) of ``NAME_batch``, or of ``NAME_iterate`` run
        ``steps`` times: written into ``out`` where given (one array per output, float64, C-contiguous, writable,
        of that shape: :func:`check_out` checks them). The NumPy backend runs its function on them."""
        return self.runner.entries(arrays, steps, out)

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
        return self._returned(self.runner.iterate(steps, arrays, batches, batch))

    def call_into(self, out: Mapping[str, np.ndarray], *args: Any, **kwargs: Any) -> None:
        """The C call with its outputs written into ``out`` (output name -> array of the batch + entry shape:
        float64, C-contiguous and writable for a number output, bool for a boolean one), not into new arrays.
        Array outputs only (a multivector output is refused), C backend only."""
        if self.backend != "c" or self.program.rows or self.reduce:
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
                    raise BatchShapeError(
                        f"{self.name}: output {leaf.name!r} must be a bool array of shape {batch + leaf.shape}"
                    )
            else:
                check_out([array], [batch + leaf.shape], f"{self.name}: output {leaf.name!r}")
        self.runner.into(out, arrays, batches, batch)


def check_out(out: Any, shapes: list[tuple[int, ...]], what: str) -> list[np.ndarray]:
    """``out`` as arrays a kernel can write: one float64, C-contiguous, writable array of each of ``shapes``;
    else a :class:`~cgalab.errors.BatchShapeError` (shape) or :class:`~cgalab.errors.ParameterError` naming
    ``what``."""
    arrays = list(out)
    if len(arrays) != len(shapes):
        raise ParameterError(f"{what}: {len(shapes)} output arrays expected, got {len(arrays)}")
    for k, (array, shape) in enumerate(zip(arrays, shapes)):
        if not isinstance(array, np.ndarray) or array.dtype != np.float64:
            raise ParameterError(
                f"{what}: output {k} must be a float64 NumPy array, got {getattr(array, 'dtype', type(array).__name__)}"
            )
        if array.shape != shape:
            raise BatchShapeError(f"{what}: output {k} must have shape {shape}, got {array.shape}")
        if not (array.flags.c_contiguous and array.flags.writeable):
            raise ParameterError(f"{what}: output {k} must be C-contiguous and writable")
    return arrays


def _input_array(leaf: Leaf, value: Any) -> np.ndarray:
    if leaf.kind == "multivector":
        if isinstance(value, MultiVector):
            value = _blade_coefficients(value, leaf)
    elif isinstance(value, MultiVector):
        raise OperandTypeError(f"input {leaf.name!r} is an array input, not a multivector")
    array = np.asarray(value, dtype=float)
    if array.shape[array.ndim - len(leaf.shape) :] != leaf.shape or array.ndim < len(leaf.shape):
        raise BatchShapeError(
            f"input {leaf.name!r} must have shape (..., {', '.join(map(str, leaf.shape))}) per entry, got {array.shape}"
            if leaf.shape
            else f"input {leaf.name!r} must be scalars, got shape {array.shape}"
        )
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


def _assembler(structure: Any, outputs: list[Leaf]) -> Callable[[tuple[Any, ...]], Any]:
    """A function from an entry point's outputs (arrays and NumPy scalars, in the order of ``outputs``) to what
    ``fn`` returns: one expression made once (``{'y': v[0], 'n': v[1]}``; output names are identifiers), since
    walking the structure costs more per call than the kernel."""
    namespace: dict[str, Any] = {}

    def text(s: Any) -> str:
        if isinstance(s, tuple):
            return "(" + "".join(f"{text(x)}, " for x in s) + ")"
        if isinstance(s, list):
            return "[" + ", ".join(text(x) for x in s) + "]"
        if isinstance(s, dict):
            return "{" + ", ".join(f"{key!r}: {text(x)}" for key, x in s.items()) + "}"
        if outputs[s].kind == "multivector":
            namespace[f"m{s}"] = functools.partial(_output_value, outputs[s])
            return f"m{s}(v[{s}])"
        return f"v[{s}]"

    return eval(f"lambda v: {text(structure)}", namespace)  # noqa: S307 (indices and identifiers, no input)


def _restructure(structure: Any, leaves: list[Any]) -> Any:
    if isinstance(structure, tuple):
        return tuple(_restructure(s, leaves) for s in structure)
    if isinstance(structure, list):
        return [_restructure(s, leaves) for s in structure]
    if isinstance(structure, dict):
        return {k: _restructure(s, leaves) for k, s in structure.items()}
    return leaves[structure]


def compile(
    fn: Callable[..., Any] | None = None,
    *,
    inputs: Mapping[str, Any],
    backend: str = "auto",
    name: str | None = None,
    optimise: bool = True,
    reduce: tuple[str, ...] = (),
    carry: Mapping[str, str] | None = None,
) -> Any:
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
