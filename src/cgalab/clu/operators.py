"""CLUScript's operators: one table, symbol -> (level, arity, meaning), as CLUCalc 4.3's parser has them.

The level is the binding strength of CLUCalc's ``ParseBase.h`` (lower binds tighter); operators of one level bind
equally strong and are applied left to right, except those marked right-to-left (``=``, ``->``, the step list
``~`` and the prefix operators). :mod:`cgalab.clu.parser` is driven by this table, ``docs/clu.md`` shows it
(:func:`markdown`, checked by a test) and :mod:`cgalab.clu.values` gives each operator its meaning.

Point-wise operators (``.*``, ``.+`` ...) apply the plain operator between the entries of two lists of the same
length; the plain operators applied to lists work on every entry (``[1, 2] + 1`` is ``[2, 3]``; a list with a
list gives the nested table of every pair, ``[A, B] * [C, D]`` is ``[[A*C, B*C], [A*D, B*D]]``).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Operator:
    """One operator: ``symbol``, its ``level`` (lower binds tighter), ``arity`` ("prefix", "binary" or
    "statement" for the draw and print prefixes, "postfix" for the call), ``meaning`` and whether operators of
    its level group ``right_to_left``."""

    symbol: str
    level: int
    arity: str
    meaning: str
    right_to_left: bool = False


TABLE: tuple[Operator, ...] = (
    Operator("name(", 2, "postfix", "function or macro call, list index (chains: `L(2)(1)`)"),
    Operator("*", 5, "prefix", "dual X I^-1", True),
    Operator("!", 5, "prefix", "inverse", True),
    Operator("~", 5, "prefix", "reverse", True),
    Operator("'", 5, "prefix", "main involution (grade k times (-1)^k)", True),
    Operator("-", 5, "prefix", "negation", True),
    Operator("+", 5, "prefix", "no change (cgalab; not in CLUCalc)", True),
    Operator("%", 6, "binary", "modulo of numbers"),
    Operator("^^", 7, "binary", "power (a number, or a multivector to a whole power)"),
    Operator("^", 10, "binary", "outer product"),
    Operator(".^", 10, "binary", "point-wise outer product"),
    Operator(".", 13, "binary", "inner product (Hestenes: zero when either side is a number)"),
    Operator("..", 13, "binary", "point-wise inner product"),
    Operator("*", 15, "binary", "geometric product"),
    Operator(".*", 15, "binary", "point-wise geometric product"),
    Operator("/", 15, "binary", "division (by a number or an invertible multivector)"),
    Operator("./", 15, "binary", "point-wise division"),
    Operator("|", 17, "binary", "join of blades; bitwise or of whole numbers"),
    Operator("&", 17, "binary", "meet of blades; bitwise and of whole numbers (`ExecMode & EM_CHANGE`)"),
    Operator("-", 19, "binary", "subtraction"),
    Operator(".-", 19, "binary", "point-wise subtraction"),
    Operator("+", 20, "binary", "addition; a string with anything: concatenation"),
    Operator(".+", 20, "binary", "point-wise addition"),
    Operator("~", 30, "binary", "step list: `1 ~ 3` is `[[1], [2], [3]]` (an index list)", True),
    Operator("==", 50, "binary", "equal (1 or 0)"),
    Operator("!=", 50, "binary", "not equal"),
    Operator("<", 50, "binary", "less than"),
    Operator(">", 50, "binary", "greater than"),
    Operator("<=", 50, "binary", "less or equal"),
    Operator(">=", 50, "binary", "greater or equal"),
    Operator(".==", 50, "binary", "point-wise equal"),
    Operator(".!=", 50, "binary", "point-wise not equal"),
    Operator(".<", 50, "binary", "point-wise less than"),
    Operator(".>", 50, "binary", "point-wise greater than"),
    Operator(".<=", 50, "binary", "point-wise less or equal"),
    Operator(".>=", 50, "binary", "point-wise greater or equal"),
    Operator("!!", 51, "prefix", "logical not (`!!(1)` is 0)", True),
    Operator("&&", 52, "binary", "logical and (the right side only when the left is true)"),
    Operator(".&&", 52, "binary", "point-wise logical and"),
    Operator("||", 53, "binary", "logical or (the right side only when the left is false)"),
    Operator(".||", 53, "binary", "point-wise logical or"),
    Operator("<<", 70, "binary", "append to a list or string variable (`L << x << y`)"),
    Operator(".<<", 70, "binary", "point-wise append"),
    Operator("=", 100, "binary", "assignment (`a = b = 0`, `L(2) = v`, `[A, B] = [1, 2]`)", True),
    Operator("->", 100, "binary", "reference (`a -> _P(1)`: a names the caller's variable)", True),
    Operator(
        ":", 200, "statement", "draw (a colour or mode switches instead): `:X = e :Red;` sets Red, then draws", True
    ),
    Operator("?", 200, "statement", "print", True),
)

#: binary operator -> level
BINARY: dict[str, int] = {op.symbol: op.level for op in TABLE if op.arity == "binary"}
#: prefix operator -> level
PREFIX: dict[str, int] = {op.symbol: op.level for op in TABLE if op.arity == "prefix"}
#: the levels whose binary operators group right to left
RIGHT_TO_LEFT: frozenset[int] = frozenset(op.level for op in TABLE if op.arity == "binary" and op.right_to_left)
#: the assigning operators: their left side is a place (a variable, an entry, a list of places)
ASSIGNING = ("=", "->")
#: the point-wise operators -> the plain operator they apply entry by entry
POINTWISE: dict[str, str] = {
    op.symbol: op.symbol[1:]
    for op in TABLE
    if op.arity == "binary" and op.symbol.startswith(".") and len(op.symbol) > 1
}
#: the binary operators whose right side is evaluated only when needed
SHORT_CIRCUIT = ("&&", "||")


def markdown() -> str:
    """The table as ``docs/clu.md`` shows it: one row per level, its operators and their meanings."""
    rows = ["| level | operators | meaning |", "|---|---|---|"]
    by_level: dict[int, list[Operator]] = {}
    for op in TABLE:
        by_level.setdefault(op.level, []).append(op)
    for level, ops in sorted(by_level.items()):
        symbols = " ".join(f"`{o.symbol}`" for o in ops)
        kind = {"prefix": "prefix ", "statement": "statement prefix "}.get(ops[0].arity, "")
        meaning = "; ".join(f"`{o.symbol}` {o.meaning}" for o in ops) if len(ops) > 1 else ops[0].meaning
        grouping = " (right to left)" if ops[0].right_to_left and ops[0].arity == "binary" else ""
        cells = [str(level), kind + symbols, meaning + grouping]
        rows.append("| " + " | ".join(cell.replace("|", "\\|") for cell in cells) + " |")
    return "\n".join(rows)
