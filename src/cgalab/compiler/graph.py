"""The typed expression graph the compiler records, and the traced values that record it.

A graph is a list of scalar nodes in topological order (SSA form): node ``k`` is ``(op, args, value)`` with
``args`` indices of earlier nodes. ``value`` is the number of a ``const`` node and ``(name, index)`` of an
``input`` node. Every node has a dtype: ``"f"`` (double) or ``"b"`` (boolean: comparisons, ``and``, ``or``,
``not``, ``isfinite``). Multivectors never appear as nodes: a traced multivector is an object array of
scalar nodes, one per blade of its (known, static) blade set, so the graph is already specialised per type.

:class:`Builder` appends nodes; with ``share`` it reuses an identical node (hash-consing: common
subexpressions are found while tracing), with ``fold`` it evaluates operations on constants, with
``identities`` it applies ``x + 0 = x``, ``x * 1 = x``, ``x * 0 = 0`` ... (so structurally zero terms of
the engine's kernels vanish). The passes in :mod:`cgalab.compiler.passes` rebuild a graph through a builder.

:class:`Traced` is a node seen from Python: the operators, NumPy's ufuncs (``np.sqrt``, ``np.arctan2`` ...)
and the ``select``/``sign``/``isfinite`` protocol of :mod:`cgalab.algebra.numeric` make new nodes, so the
engine's generic kernels and the library's NumPy code run on it unchanged.
"""

from __future__ import annotations

import keyword
import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from enum import StrEnum
from typing import Any, TypeGuard

import numpy as np

from cgalab.algebra.numeric import Symbolic
from cgalab.errors import CGAError


class TracingError(CGAError, TypeError):
    """An algorithm did something that cannot be compiled (a Python branch on a traced value): a ``TypeError``, as
    a traced value is a type without a truth value or a number."""


class InvalidNameError(CGAError, ValueError):
    """A name the emitted code cannot carry: a kernel ``"class"`` or ``"Math"``, an input ``"a b"`` or ``"_x"``."""


# The emitters keep the user's names apart from their own: inputs and outputs appear only with a prefix
# (``in_x``, ``out_x``), which no keyword, global (``np``, ``Math``) or temporary (``t0``) starts with. The kernel's
# name is the one name written bare (``def NAME``, ``function NAME``), so it must not be a keyword of Python or
# JavaScript, nor a global that the emitted JavaScript reads (a function named Math would hide Math).
_JAVASCRIPT_WORDS = frozenset(
    "await break case catch class const continue debugger default delete do else enum export extends false finally "
    "for function if implements import in instanceof interface let new null package private protected public "
    "return static super switch this throw true try typeof var void while with yield "
    "arguments eval globalThis undefined Infinity NaN Math Number".split()
)
RESERVED_KERNEL_NAMES = frozenset(keyword.kwlist) | _JAVASCRIPT_WORDS


def is_kernel_name(name: object) -> TypeGuard[str]:
    """Whether ``name`` can name a kernel in every target: an identifier that no language reserves."""
    return isinstance(name, str) and name.isidentifier() and name not in RESERVED_KERNEL_NAMES


def check_kernel_name(name: object) -> str:
    """``name``, or an :class:`InvalidNameError` naming it (raised when compiling, not when first called)."""
    if not is_kernel_name(name):
        raise InvalidNameError(
            f"kernel name must be an identifier that is no keyword of Python or JavaScript "
            f"(nor Math, Number, NaN, Infinity, undefined), got {name!r}"
        )
    return name


def is_leaf_name(name: object) -> TypeGuard[str]:
    """Whether ``name`` can name an input or output: an identifier not starting with ``_`` (keywords are fine:
    the emitted code always prefixes them)."""
    return isinstance(name, str) and name.isidentifier() and not name.startswith("_")


def check_leaf_name(name: object) -> str:
    """``name``, or an :class:`InvalidNameError` naming it (see :func:`is_leaf_name`)."""
    if not is_leaf_name(name):
        raise InvalidNameError(f"input and output names must be plain identifiers, got {name!r}")
    return name


class Op(StrEnum):
    """An operation of the graph, with its arity and the dtype of its result ("f" a float, "b" a boolean). Its
    value is its name (an Op is the str it names: nodes, emitters and passes compare and key by name)."""

    INPUT = "input", 0, "f"
    CONST = "const", 0, "f"
    ADD, SUB, MUL, DIV = ("add", 2, "f"), ("sub", 2, "f"), ("mul", 2, "f"), ("div", 2, "f")
    NEG, RECIP, SQUARE, POW = ("neg", 1, "f"), ("recip", 1, "f"), ("square", 1, "f"), ("pow", 2, "f")
    SQRT, RSQRT, SIN, COS, TAN = ("sqrt", 1, "f"), ("rsqrt", 1, "f"), ("sin", 1, "f"), ("cos", 1, "f"), ("tan", 1, "f")
    ASIN, ACOS, ATAN, ATAN2 = ("asin", 1, "f"), ("acos", 1, "f"), ("atan", 1, "f"), ("atan2", 2, "f")
    EXP, LOG, ABS, FLOOR, SIGN = ("exp", 1, "f"), ("log", 1, "f"), ("abs", 1, "f"), ("floor", 1, "f"), ("sign", 1, "f")
    MIN, MAX = ("min", 2, "f"), ("max", 2, "f")
    LT, LE, GT, GE = ("lt", 2, "b"), ("le", 2, "b"), ("gt", 2, "b"), ("ge", 2, "b")
    EQ, NE = ("eq", 2, "b"), ("ne", 2, "b")
    AND, OR, NOT, ISFINITE = ("and", 2, "b"), ("or", 2, "b"), ("not", 1, "b"), ("isfinite", 1, "b")
    SELECT = "select", 3, "f"

    arity: int
    dtype: str

    def __new__(cls, name: str, arity: int, dtype: str) -> Op:
        member = str.__new__(cls, name)
        member._value_ = name
        member.arity, member.dtype = arity, dtype
        return member


#: op name -> (arity, dtype of the result): :class:`Op` as a table
OPS: dict[str, tuple[int, str]] = {op.value: (op.arity, op.dtype) for op in Op}
COMMUTATIVE = frozenset({"add", "mul", "min", "max", "eq", "ne", "and", "or"})

_NUMPY: dict[str, Callable[..., Any]] = {
    "add": np.add,
    "sub": np.subtract,
    "mul": np.multiply,
    "div": np.divide,
    "neg": np.negative,
    "recip": lambda x: np.divide(1.0, x),
    "square": np.square,
    "pow": np.power,
    "sqrt": np.sqrt,
    "rsqrt": lambda x: np.divide(1.0, np.sqrt(x)),
    "sin": np.sin,
    "cos": np.cos,
    "tan": np.tan,
    "asin": np.arcsin,
    "acos": np.arccos,
    "atan": np.arctan,
    "atan2": np.arctan2,
    "exp": np.exp,
    "log": np.log,
    "abs": np.abs,
    "sign": np.sign,
    "floor": np.floor,
    "min": np.minimum,
    "max": np.maximum,
    "lt": np.less,
    "le": np.less_equal,
    "gt": np.greater,
    "ge": np.greater_equal,
    "eq": np.equal,
    "ne": np.not_equal,
    "and": np.logical_and,
    "or": np.logical_or,
    "not": np.logical_not,
    "isfinite": np.isfinite,
    "select": np.where,
}


def evaluate_op(op: str, *args: Any) -> Any:
    """One operation on numbers or arrays, with NumPy's (IEEE) semantics: the reference for every emitter."""
    with np.errstate(all="ignore"):
        result = _NUMPY[op](*args)
    if OPS[op][1] == "b":
        return np.asarray(result, dtype=bool)[()] if np.ndim(result) == 0 else result
    return np.float64(result) if np.ndim(result) == 0 else result


@dataclass(frozen=True)
class Node:
    op: str
    args: tuple[int, ...] = ()
    value: Any = None

    @property
    def dtype(self) -> str:
        return OPS[self.op][1]


@dataclass(frozen=True)
class Leaf:
    """One input or output array: its name, per-entry shape, node ids (row-major), and what it is."""

    name: str
    shape: tuple[int, ...]
    nodes: tuple[int, ...]
    kind: str = "array"  # "array" or "multivector"
    blades: tuple[str, ...] = ()  # the blade set of a multivector leaf
    algebra: Any = None
    dtype: str = "f"
    form: str | None = None  # the form a multivector leaf carries (cgalab.algebra.forms)


@dataclass
class Graph:
    """A traced algorithm: nodes, input and output leaves, and the multivector types seen while tracing."""

    nodes: list[Node]
    inputs: list[Leaf]
    outputs: list[Leaf]
    structure: Any = None  # how the output leaves nest (tuples, dicts, ...), for the compiled callable
    types: list[tuple[str, tuple[str, ...]]] = field(default_factory=list)
    name: str = "kernel"

    def output_nodes(self) -> list[int]:
        return [k for leaf in self.outputs for k in leaf.nodes]

    def with_nodes(self, nodes: list[Node], remap: list[int]) -> Graph:
        """The same interface over rebuilt nodes; ``remap[old] = new`` for the output ids."""
        outputs = [replace(o, nodes=tuple(remap[k] for k in o.nodes)) for o in self.outputs]
        inputs = [
            replace(i, nodes=tuple(remap[k] if remap[k] is not None else -1 for k in i.nodes)) for i in self.inputs
        ]
        return Graph(nodes, inputs, outputs, self.structure, self.types, self.name)

    def straight_line(
        self,
        load: Callable[[Leaf, tuple[int, ...], int], str],
        literal: Callable[[float], str],
        expression: Callable[[str, list[str]], str],
    ) -> list[str]:
        """The right-hand side computing each node, in order, for an emitter whose node ``k`` is ``t<k>``.

        ``load(leaf, index, flat)`` reads an input entry (``flat``: its row-major position in the entry),
        ``literal(value)`` writes a constant, ``expression(op, argument_names)`` any other operation.
        """
        inputs = {leaf.name: leaf for leaf in self.inputs}
        sides = []
        for node in self.nodes:
            if node.op == "input":
                name, index = node.value
                sides.append(load(inputs[name], index, flat_index(index, inputs[name].shape)))
            elif node.op == "const":
                sides.append(literal(node.value))
            else:
                sides.append(expression(node.op, [f"t{a}" for a in node.args]))
        return sides

    def evaluate(self, values: dict[str, np.ndarray]) -> list[Any]:
        """Run the graph node by node on arrays (the slow reference interpreter used by the tests)."""
        results: list[Any] = [None] * len(self.nodes)
        for k, node in enumerate(self.nodes):
            if node.op == "input":
                name, index = node.value
                results[k] = np.asarray(values[name], dtype=float)[(..., *index)]
            elif node.op == "const":
                results[k] = np.float64(node.value)
            else:
                results[k] = evaluate_op(node.op, *(results[a] for a in node.args))
        return [results[k] for k in self.output_nodes()]

    def __repr__(self) -> str:
        return (
            f"Graph({self.name!r}: {len(self.nodes)} nodes, inputs {[i.name for i in self.inputs]}, "
            f"outputs {[o.name for o in self.outputs]})"
        )


def flat_index(index: tuple[int, ...], shape: tuple[int, ...]) -> int:
    """The row-major position of ``index`` in an entry of ``shape``."""
    flat = 0
    for i, n in zip(index, shape):
        flat = flat * n + i
    return flat


def _const_key(value: float) -> tuple[str, tuple[()], str]:
    return ("const", (), float(value).hex() if not math.isnan(value) else "nan")


class Builder:
    """Appends nodes, with optional hash-consing (``share``), constant folding and identities."""

    def __init__(self, share: bool = True, fold: bool = True, identities: bool = True):
        self.nodes: list[Node] = []
        self.share, self.fold, self.identities = share, fold, identities
        self._index: dict[Any, int] = {}

    def _append(self, node: Node, key: Any) -> int:
        if self.share and key in self._index:
            return self._index[key]
        self.nodes.append(node)
        self._index[key] = len(self.nodes) - 1
        return len(self.nodes) - 1

    def const(self, value: float) -> int:
        value = float(value)
        return self._append(Node("const", (), value), _const_key(value))

    def input(self, name: str, index: tuple[int, ...]) -> int:
        return self._append(Node("input", (), (name, index)), ("input", name, index))

    def constant_value(self, k: int) -> float | None:
        node = self.nodes[k]
        return node.value if node.op == "const" else None

    def op(self, op: str, *args: int) -> int:
        """Node ``op(args)`` after the enabled simplifications."""
        if op not in OPS or OPS[op][0] != len(args):
            raise TracingError(f"unknown operation {op!r} with {len(args)} arguments")
        values = [self.constant_value(a) for a in args]
        if self.fold and all(v is not None for v in values) and op != "select":
            result = evaluate_op(op, *values)
            return self.const(float(result))
        if self.identities:
            simpler = self._identity(op, args, values)
            if simpler is not None:
                return simpler
        if op in COMMUTATIVE and args[0] > args[1]:
            args = (args[1], args[0])
        return self._append(Node(op, tuple(args)), (op, tuple(args)))

    def _identity(self, op: str, args: tuple[int, ...], values: list[float | None]) -> int | None:
        a = args[0]
        va = values[0]
        # a unary op has no b: -1 names no node, and only the binary ops below read b
        b, vb = (args[1], values[1]) if len(args) > 1 else (-1, None)
        if op == "add":
            if va == 0:
                return b
            if vb == 0:
                return a
        elif op == "sub":
            if vb == 0:
                return a
            if va == 0:
                return self.op("neg", b)
            if a == b:
                return self.const(0.0)
        elif op == "mul":
            for vx, other in ((va, b), (vb, a)):
                if vx == 0:
                    return self.const(0.0)
                if vx == 1:
                    return other
                if vx == -1:
                    return self.op("neg", other)
        elif op == "div":
            if vb == 1:
                return a
            if va == 0:
                return self.const(0.0)
        elif op == "neg":
            node = self.nodes[a]
            if node.op == "neg":
                return node.args[0]
        elif op == "select":
            vc = values[0]
            if vc is not None:
                return args[1] if vc else args[2]
            if args[1] == args[2]:
                return args[1]
        return None


class Traced(Symbolic):
    """A scalar node of a graph being traced; arithmetic and NumPy functions on it record new nodes (a
    :class:`~cgalab.algebra.numeric.Symbolic`, which is how the engine knows a traced value)."""

    __slots__ = ("builder", "index")

    def __init__(self, builder: Builder, index: int):
        self.builder, self.index = builder, index

    # -- plumbing ---------------------------------------------------------------------------------------
    def _node(self, other: Any) -> int:
        if isinstance(other, np.ndarray) and other.ndim == 0:
            other = other[()]  # a 0-d array (of a node, or a number)
        if isinstance(other, Traced):
            if other.builder is not self.builder:
                raise TracingError("values of two different traces were combined")
            return other.index
        if isinstance(other, (bool, np.bool_)):
            return self.builder.const(1.0 if other else 0.0)
        try:
            return self.builder.const(float(other))
        except CGAError:
            raise  # the library's own words (float() of a vector)
        except (TypeError, ValueError):
            raise TracingError(f"cannot combine a traced value with {type(other).__name__}") from None

    def _make(self, op: str, *others: Any) -> Any:
        if any(isinstance(o, np.ndarray) and o.ndim for o in others):
            return NotImplemented  # NumPy broadcasts this scalar over the array, entry by entry
        return Traced(self.builder, self.builder.op(op, self.index, *(self._node(o) for o in others)))

    def _rmake(self, op: str, other: Any) -> Any:
        if isinstance(other, np.ndarray) and other.ndim:
            return NotImplemented
        return Traced(self.builder, self.builder.op(op, self._node(other), self.index))

    #: as a 0-d array of nodes would say (its value type, "f" or "b", is the node's ``dtype``)
    dtype = np.dtype(object)

    def __repr__(self) -> str:
        node = self.builder.nodes[self.index]
        value = "" if node.value is None else " " + repr(node.value)
        return f"Traced(%{self.index} = {node.op}{node.args if node.args else ''}{value})"

    def __bool__(self) -> bool:
        raise TracingError(
            "a traced value has no truth value: a data-dependent branch in a compiled algorithm "
            "must use cgalab.algebra.numeric.where (a select node) or needs()"
        )

    def __float__(self) -> float:
        raise TracingError("a traced value has no numeric value while tracing")

    __hash__ = object.__hash__

    # a traced scalar behaves as a 0-d array where the algorithm indexes it (``reach[..., None]``)
    shape: tuple[int, ...] = ()
    ndim = 0

    def __array__(self, dtype: Any = None, copy: Any = None) -> np.ndarray:
        if dtype is not None and np.dtype(dtype) != object:
            raise TracingError(f"a traced value cannot become a {np.dtype(dtype)} array while tracing")
        holder = np.empty((), dtype=object)
        holder[()] = self
        return holder

    def __getitem__(self, key: Any) -> np.ndarray:
        return self.__array__()[key]

    # -- arithmetic -------------------------------------------------------------------------------------
    def __add__(self, o):
        return self._make("add", o)

    def __radd__(self, o):
        return self._rmake("add", o)

    def __sub__(self, o):
        return self._make("sub", o)

    def __rsub__(self, o):
        return self._rmake("sub", o)

    def __mul__(self, o):
        return self._make("mul", o)

    def __rmul__(self, o):
        return self._rmake("mul", o)

    def __truediv__(self, o):
        return self._make("div", o)

    def __rtruediv__(self, o):
        return self._rmake("div", o)

    def __neg__(self):
        return self._make("neg")

    def __pos__(self):
        return self

    def __abs__(self):
        return self._make("abs")

    def __pow__(self, o):
        if isinstance(o, (int, float, np.integer, np.floating)):
            if o == 2:
                return self._make("mul", self)
            if o == 0.5:
                return self._make("sqrt")
            if o == 1:
                return self
        return self._make("pow", o)

    def __rpow__(self, o):
        return self._rmake("pow", o)

    def __lt__(self, o):
        return self._make("lt", o)

    def __le__(self, o):
        return self._make("le", o)

    def __gt__(self, o):
        return self._make("gt", o)

    def __ge__(self, o):
        return self._make("ge", o)

    def __eq__(self, o):
        return self._make("eq", o)

    def __ne__(self, o):
        return self._make("ne", o)

    def __and__(self, o):
        return self._make("and", o)

    def __rand__(self, o):
        return self._rmake("and", o)

    def __or__(self, o):
        return self._make("or", o)

    def __ror__(self, o):
        return self._rmake("or", o)

    def __invert__(self):
        return self._make("not")

    # -- the methods NumPy's object loops call, and the protocol of cgalab.algebra.numeric --------------
    def sqrt(self):
        return self._make("sqrt")

    def sin(self):
        return self._make("sin")

    def cos(self):
        return self._make("cos")

    def tan(self):
        return self._make("tan")

    def arcsin(self):
        return self._make("asin")

    def arccos(self):
        return self._make("acos")

    def arctan(self):
        return self._make("atan")

    def arctan2(self, o):
        return self._make("atan2", o)

    def exp(self):
        return self._make("exp")

    def log(self):
        return self._make("log")

    def conjugate(self):
        return self

    def sign(self):
        return self._make("sign")

    def floor(self):
        return self._make("floor")

    def isfinite(self):
        return self._make("isfinite")

    def minimum(self, o):
        return self._make("min", o)

    def maximum(self, o):
        return self._make("max", o)

    def select(self, if_true: Any, if_false: Any) -> Traced:
        """``if_true`` where this (boolean) value holds, else ``if_false``: a branch-free select node."""
        return self._make("select", if_true, if_false)

    def __array_ufunc__(self, ufunc, method, *inputs, **kwargs):
        op = _UFUNCS.get(ufunc.__name__)
        if method != "__call__" or kwargs or op is None or any(isinstance(x, np.ndarray) for x in inputs):
            # let NumPy's object loop call our methods entry by entry
            inputs = [np.asarray(x, dtype=object) if isinstance(x, Traced) else x for x in inputs]
            if ufunc.__name__ in _COMPARISONS and method == "__call__":
                kwargs.setdefault("dtype", object)  # a comparison's entries stay nodes, not Python bools
            return getattr(ufunc, method)(*inputs, **kwargs)
        first = next(x for x in inputs if isinstance(x, Traced))
        return Traced(first.builder, first.builder.op(op, *(first._node(x) for x in inputs)))


_COMPARISONS = frozenset({"less", "less_equal", "greater", "greater_equal", "equal", "not_equal"})
_UFUNCS = {
    "add": "add",
    "subtract": "sub",
    "multiply": "mul",
    "divide": "div",
    "true_divide": "div",
    "negative": "neg",
    "sqrt": "sqrt",
    "sin": "sin",
    "cos": "cos",
    "tan": "tan",
    "arcsin": "asin",
    "arccos": "acos",
    "arctan": "atan",
    "arctan2": "atan2",
    "exp": "exp",
    "log": "log",
    "absolute": "abs",
    "power": "pow",
    "less": "lt",
    "less_equal": "le",
    "greater": "gt",
    "greater_equal": "ge",
    "equal": "eq",
    "not_equal": "ne",
    "logical_and": "and",
    "logical_or": "or",
    "logical_not": "not",
    "bitwise_and": "and",
    "bitwise_or": "or",
    "invert": "not",
    "sign": "sign",
    "floor": "floor",
    "isfinite": "isfinite",
    "minimum": "min",
    "maximum": "max",
}
