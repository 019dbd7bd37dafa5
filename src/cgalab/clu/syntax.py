"""The syntax tree of a CLUScript: expressions and statements, each with the position of its first token."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class Node:
    line: int
    column: int

    def children(self) -> tuple[Any, ...]:
        """The nodes directly below this one, in the order of the source (none for a leaf)."""
        return ()


# ---------------------------------------------------------------------------------------------------- expressions
@dataclass(frozen=True)
class Number(Node):
    value: float
    length: int = 0  # characters of its text in the source (the viewer rewrites a dragged number in place)


@dataclass(frozen=True)
class String(Node):
    value: str


@dataclass(frozen=True)
class Name(Node):
    name: str
    is_global: bool = False  # ::name: the script's variable, from inside a macro


@dataclass(frozen=True)
class Unary(Node):
    op: str  # "-", "+", "*" (dual), "~" (reverse), "!" (inverse), "'" (involution), "!!" (not)
    operand: Any

    def children(self) -> tuple[Any, ...]:
        return (self.operand,)


@dataclass(frozen=True)
class Binary(Node):
    op: str
    left: Any
    right: Any

    def children(self) -> tuple[Any, ...]:
        return (self.left, self.right)


@dataclass(frozen=True)
class Call(Node):
    """``name(arguments)``: a built-in, a macro, or an entry of a variable (``L(2)``); ``::name(...)`` the
    script's."""

    name: str
    arguments: tuple[Any, ...]
    is_global: bool = False

    def children(self) -> tuple[Any, ...]:
        return self.arguments


@dataclass(frozen=True)
class Index(Node):
    """``target(arguments)`` on a value: ``L(2)(1)``, ``_P(1)("key")``, ``C("print")(C)``."""

    target: Any
    arguments: tuple[Any, ...]

    def children(self) -> tuple[Any, ...]:
        return (self.target, *self.arguments)


@dataclass(frozen=True)
class Store(Node):
    """An assignment inside an expression, ``op`` "=" or "->" (a reference): ``a = b = 0``, ``L(2) = v``,
    ``[A, B] = [1, 2]``; ``target`` is a :class:`Name`, a :class:`Call` or :class:`Index` of entries, or a
    :class:`ListLiteral` of such."""

    op: str
    target: Any
    value: Any

    def children(self) -> tuple[Any, ...]:
        return (self.target, self.value)


@dataclass(frozen=True)
class Juxtaposed(Node):
    """Values written side by side without an operator between, ``[a] [b]`` or ``"text" DefVarsE3()``.

    CLUCalc runs a statement as a stack machine (``CCodeElementList::Apply`` pushes each operand, an operator pops
    its operands off the top, ``CCodeCreateVarList`` gathers what its brackets pushed): juxtaposed values are
    separate values on the stack. In a list or an argument list each is an entry of its own (the parser splits
    them); elsewhere the operators take the values on top (:class:`Stacked`)."""

    items: tuple[Any, ...]

    def children(self) -> tuple[Any, ...]:
        return self.items


@dataclass(frozen=True)
class Stacked(Node):
    """An expression with juxtaposed values under an operator (``_u = _P [1]`` assigns [1] to _P, as CLUCalc's
    stack machine does): run on a stack of values, its value is the top one (None when nothing is left)."""

    expression: Any

    def children(self) -> tuple[Any, ...]:
        return (self.expression,)


@dataclass(frozen=True)
class MacroLiteral(Node):
    """``{ ... }`` as a value (``L(2) = { ... }``): a macro without a name."""

    body: tuple[Any, ...]

    def children(self) -> tuple[Any, ...]:
        return self.body


@dataclass(frozen=True)
class ListLiteral(Node):
    items: tuple[Any, ...]

    def children(self) -> tuple[Any, ...]:
        return self.items


# ---------------------------------------------------------------------------------------------------- statements
@dataclass(frozen=True)
class Assign(Node):
    name: str
    value: Any
    is_global: bool = False

    def children(self) -> tuple[Any, ...]:
        return (self.value,)


@dataclass(frozen=True)
class MacroDefinition(Node):
    name: str
    body: tuple[Any, ...]

    def children(self) -> tuple[Any, ...]:
        return self.body


@dataclass(frozen=True)
class Show(Node):
    """A statement with a prefix: ``:`` draws its value, ``?`` prints it.

    ``statement`` is an :class:`Assign` or an :class:`ExpressionStatement`.
    """

    mode: str  # ":" or "?"
    statement: Any

    def children(self) -> tuple[Any, ...]:
        return (self.statement,)


@dataclass(frozen=True)
class Sequence(Node):
    """Statements joined by their draw and print prefixes, ``:X = e :Red;`` or ``?A ?B;``: run from the last to
    the first (CLUCalc's right-to-left ``:`` and ``?``), so the colour is set before X is drawn."""

    parts: tuple[Any, ...]

    def children(self) -> tuple[Any, ...]:
        return self.parts


@dataclass(frozen=True)
class If(Node):
    condition: Any
    then: tuple[Any, ...]
    otherwise: tuple[Any, ...] = field(default=())

    def children(self) -> tuple[Any, ...]:
        return (self.condition, *self.then, *self.otherwise)


@dataclass(frozen=True)
class Loop(Node):
    body: tuple[Any, ...]

    def children(self) -> tuple[Any, ...]:
        return self.body


@dataclass(frozen=True)
class Break(Node):
    pass


@dataclass(frozen=True)
class ExpressionStatement(Node):
    expression: Any

    def children(self) -> tuple[Any, ...]:
        return (self.expression,)


def spreads(node: Any) -> bool:
    """Whether ``node`` has a :class:`Juxtaposed` under its operators only (not inside a list, call, index or
    macro, which are read on their own): it then stands for several of CLUCalc's stack values."""
    pending = [node]
    while pending:
        item = pending.pop()
        if isinstance(item, Juxtaposed):
            return True
        if isinstance(item, (Binary, Store, Unary)):
            pending += item.children()
    return False


def children(node: Any) -> tuple[Any, ...]:
    """The nodes directly below ``node``, in the order of the source (:meth:`Node.children`; none for what is no
    node)."""
    return node.children() if isinstance(node, Node) else ()
