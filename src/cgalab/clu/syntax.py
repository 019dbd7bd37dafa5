"""The syntax tree of a CLUScript: expressions and statements, each with the position of its first token."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class Node:
    line: int
    column: int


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


@dataclass(frozen=True)
class Binary(Node):
    op: str
    left: Any
    right: Any


@dataclass(frozen=True)
class Call(Node):
    """``name(arguments)``: a built-in, a macro, or an entry of a variable (``L(2)``); ``::name(...)`` the
    script's."""

    name: str
    arguments: tuple[Any, ...]
    is_global: bool = False


@dataclass(frozen=True)
class Index(Node):
    """``target(arguments)`` on a value: ``L(2)(1)``, ``_P(1)("key")``, ``C("print")(C)``."""

    target: Any
    arguments: tuple[Any, ...]


@dataclass(frozen=True)
class Store(Node):
    """An assignment inside an expression, ``op`` "=" or "->" (a reference): ``a = b = 0``, ``L(2) = v``,
    ``[A, B] = [1, 2]``; ``target`` is a :class:`Name`, a :class:`Call` or :class:`Index` of entries, or a
    :class:`ListLiteral` of such."""

    op: str
    target: Any
    value: Any


@dataclass(frozen=True)
class MacroLiteral(Node):
    """``{ ... }`` as a value (``L(2) = { ... }``): a macro without a name."""

    body: tuple[Any, ...]


@dataclass(frozen=True)
class ListLiteral(Node):
    items: tuple[Any, ...]


# ---------------------------------------------------------------------------------------------------- statements
@dataclass(frozen=True)
class Assign(Node):
    name: str
    value: Any
    is_global: bool = False


@dataclass(frozen=True)
class MacroDefinition(Node):
    name: str
    body: tuple[Any, ...]


@dataclass(frozen=True)
class Show(Node):
    """A statement with a prefix: ``:`` draws its value, ``?`` prints it.

    ``statement`` is an :class:`Assign` or an :class:`ExpressionStatement`.
    """

    mode: str  # ":" or "?"
    statement: Any


@dataclass(frozen=True)
class Sequence(Node):
    """Statements joined by their draw and print prefixes, ``:X = e :Red;`` or ``?A ?B;``: run from the last to
    the first (CLUCalc's right-to-left ``:`` and ``?``), so the colour is set before X is drawn."""

    parts: tuple[Any, ...]


@dataclass(frozen=True)
class If(Node):
    condition: Any
    then: tuple[Any, ...]
    otherwise: tuple[Any, ...] = field(default=())


@dataclass(frozen=True)
class Loop(Node):
    body: tuple[Any, ...]


@dataclass(frozen=True)
class Break(Node):
    pass


@dataclass(frozen=True)
class ExpressionStatement(Node):
    expression: Any


def children(node: Any) -> list[Any]:
    """The nodes directly below ``node``, in the order of the source."""
    found: list[Any] = []
    for name in getattr(node, "__dataclass_fields__", {}):
        if name in ("line", "column"):
            continue
        item = getattr(node, name)
        if isinstance(item, Node):
            found.append(item)
        elif isinstance(item, tuple):
            found.extend(x for x in item if isinstance(x, Node))
    return found
