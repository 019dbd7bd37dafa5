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
    op: str  # "-", "+", "*" (dual), "~" (reverse), "!" (inverse)
    operand: Any


@dataclass(frozen=True)
class Binary(Node):
    op: str
    left: Any
    right: Any


@dataclass(frozen=True)
class Call(Node):
    name: str
    arguments: tuple[Any, ...]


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
