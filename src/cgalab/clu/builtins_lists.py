"""CLUCalc's built-ins of lists, strings and numbers, with CLUCalc 4.3's semantics (indices count from 1).

Lists: ``Size(x)`` (entries of a list, characters of a string, blades of a multivector's algebra, ``[rows, cols]``
of a matrix, ``[width, height]`` of an image, 1 for a number), ``Len(x)`` (entries or characters; 1 otherwise),
``List(n)`` (n zeros), ``List(n, v)`` (n copies of v), ``List(X)`` (a multivector's coefficients over all blades,
a matrix's rows), ``SubList(L, [i, j, ...])`` (those entries; an entry of the index list that is a list indexes
into nested lists),
``SubList(L, first, count)``, ``RemList(L, i)`` / ``RemList(L, [i, ...])`` and ``InsList(L, pos, n | list)``
(change L itself, as CLUCalc does, and give no value), ``sort(L[, ascending])`` (sorts L itself, returns the index
list ``[[i1], [i2], ...]`` of where each entry came from; ``ascending`` 0 sorts descending), ``sum(L)`` and
``prod(L)`` (the sum and geometric product of the entries; of a list of lists, one per list), ``min``/``max(L)``
(of a list of numbers; one per sub-list of a list of lists), ``argmin``/``argmax(L)`` and ``argtrue(L)`` (the
index lists ``[[k]]``, ``[[i, k], ...]`` of the extreme entry, or of every entry that is not 0).

Strings: ``Str(x)`` and ``String(x)`` (the value as the output pane prints it), ``String(L, delimiter)`` (the
entries joined), ``Type(x)`` (CLUCalc's type name: "counter" for whole numbers, "scalar", "multivector",
"string", "list", "matrix", "color").

Numbers: ``floor``, ``ceil`` (of numbers, element-wise of lists), ``round(x[, n])`` (to n decimals; CLUCalc's
default precision is 10^-12, which only clears rounding noise), ``sign`` (1 for x >= 0, else -1), ``pow(x, y)``,
``fact(n)`` (n = 0 .. 170), ``log``, ``Ran()`` (uniform in [0, 1), from the run's generator: the same numbers
for the same seed; 0 at the start of each run), ``SetRanSeed(n)`` (restarts it; returns n), ``Gauss()`` and
``SetGaussPars(mean, variance)``.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from typing import Any

from cgalab.algebra import MultiVector
from cgalab.algebra.numeric import is_symbolic
from cgalab.clu import builtins_session
from cgalab.clu.builtins_session import number
from cgalab.clu.limits import HeldList, HeldStr
from cgalab.clu.scene import Image
from cgalab.clu.values import (
    Colour,
    Macro,
    OperandError,
    as_text,
    binary,
    describe,
    integer,
    is_number,
    simplify,
)


def _list(value: Any, name: str) -> list[Any]:
    if not isinstance(value, list):
        raise OperandError(f"{name} needs a list, got {describe(value)}")
    return value


def _index(value: Any, what: str, count: int) -> int:
    return integer(value, what, 1, max(count, 1)) if count else integer(value, what, 1, 0)


def _new_list(items: list[Any]) -> HeldList:
    return HeldList(items)


def size(x: Any) -> Any:
    """Size(x): see the module."""
    if isinstance(x, (str, list)):
        return float(len(x))
    if isinstance(x, MultiVector):
        return float(x.algebra.size)
    shape = getattr(x, "shape", None)
    if shape is not None and hasattr(x, "array"):  # a Matrix
        return _new_list([float(shape[0]), float(shape[1])])
    if isinstance(x, Image):  # CLUCalc's SizeFunc: [width, height] in pixels
        return _new_list([float(x.width), float(x.height)])
    return 1.0


def length(x: Any) -> float:
    """Len(x): the entries of a list or characters of a string; 1 for anything else."""
    return float(len(x)) if isinstance(x, (str, list)) else 1.0


def make_list(*args: Any) -> Any:
    """List(n), List(n, v), List(X), List(M): see the module."""
    first = args[0]
    if is_number(first) and not isinstance(first, bool):
        count = integer(first, "List's length", 0, builtins_session.MAX_ENTRIES)
        fill = args[1] if len(args) == 2 else 0.0
        return _new_list([fill] * count)
    if len(args) != 1:
        raise OperandError(f"List(n, value) needs a length n, got {describe(first)}")
    if isinstance(first, MultiVector):
        return _new_list([float(first[n]) if n in first.type.names else 0.0 for n in first.algebra.blade_names])
    if isinstance(first, str):
        return _new_list([HeldStr(c) for c in first])
    if isinstance(first, list):
        return _new_list(list(first))
    if hasattr(first, "array"):
        return _new_list([_new_list([float(v) for v in row]) for row in first.array])
    raise OperandError(f"List takes a length, a multivector, a matrix or a string, got {describe(first)}")


def sub_list(items: Any, *args: Any) -> Any:
    """SubList(L, [i, ...]) or SubList(L, first, count)."""
    items = _list(items, "SubList")
    if len(args) == 2:
        first = _index(args[0], "SubList's first index", len(items))
        count = integer(args[1], "SubList's count", 0, len(items) - first + 1)
        return _new_list(items[first - 1 : first - 1 + count])
    indices = _list(args[0], "SubList's index list")
    result = []
    for k, index in enumerate(indices, 1):
        if isinstance(index, list):
            entry: Any = items
            for level in index:
                entry = _list(entry, f"SubList's nested index at position {k}")
                entry = entry[_index(level, f"SubList's index at position {k}", len(entry)) - 1]
            result.append(entry)
        else:
            result.append(items[_index(index, f"SubList's index at position {k}", len(items)) - 1])
    return _new_list(result)


def rem_list(items: Any, which: Any) -> None:
    """RemList(L, i) or RemList(L, [i, ...]): removes those entries from L itself."""
    items = _list(items, "RemList")
    indices = which if isinstance(which, list) else [which]
    positions = sorted({_index(i, "RemList's index", len(items)) for i in indices}, reverse=True)
    for position in positions:
        del items[position - 1]
    return None


def ins_list(session: Any, items: Any, position: Any, what: Any) -> None:
    """InsList(L, pos, n) inserts n zeros before entry pos (pos = Len(L) + 1 appends); InsList(L, pos, list)
    inserts the list's entries. Changes L itself (the run's size budget counts what it adds)."""
    items = _list(items, "InsList")
    at = integer(position, "InsList's position", 1, len(items) + 1) - 1
    if isinstance(what, list):
        if what is items:
            raise OperandError("InsList cannot insert a list into itself")
        new = list(what)
    else:
        count = integer(what, "InsList's count", 0, builtins_session.MAX_ENTRIES)
        session.reserve(count, "InsList")
        new = [0.0] * count
    session.reserve(len(new), "InsList")
    budget = getattr(session.interpreter, "budget", None)
    if budget is not None:
        budget.held += 8 * len(new)  # L grows in place: counted until the run ends
    items[at:at] = new
    return None


def _key(value: Any, what: str) -> float:
    result = number(value, what)
    if is_symbolic(result):
        raise OperandError(f"{what} cannot compare values that depend on the inputs")
    return float(result)


def _sort_rank(value: Any) -> tuple[Any, ...]:
    """Where CLUCalc's sort puts a value (CLUCodeBase::ListSortCompare): numbers (scalar multivectors too) by
    value first, then strings in byte order, then lists by their first entry where that is a string; the rest
    (which CLUCalc leaves unordered among themselves) last, in their order."""
    if isinstance(value, str):
        return (1, value.encode("latin-1", "replace"))
    if isinstance(value, list):
        first = value[0] if value else None
        return (2, first.encode("latin-1", "replace")) if isinstance(first, str) else (3,)
    try:
        return (0, _key(value, "sort's entry"))
    except OperandError:
        if is_symbolic(value) or (isinstance(value, MultiVector) and is_symbolic(value.values)):
            raise
        return (3,)


class _MacroOrder:
    """An entry under sort's comparison macro: ``a < b`` is the macro's value on (a, b), not 0 (CLUCalc's
    ``sort(L, less)``: the macro gets the two entries as _P(1) and _P(2) and says whether the first goes
    first)."""

    __slots__ = ("value", "less")

    def __init__(self, value: Any, less: Callable[[Any, Any], bool]):
        self.value, self.less = value, less

    def __lt__(self, other: _MacroOrder) -> bool:
        return self.less(self.value, other.value)


def _macro_less(session: Any, macro: Any) -> Callable[[Any, Any], bool]:
    interpreter = getattr(session, "interpreter", None)
    if interpreter is None or not hasattr(interpreter, "call_macro"):
        raise OperandError("sort by a macro needs the running interpreter")
    budget = getattr(interpreter, "budget", None)
    line, column = int(getattr(budget, "line", 0) or 0), int(getattr(budget, "column", 0) or 0)

    def less(a: Any, b: Any) -> bool:
        result = interpreter.call_macro(macro, [a, b], line, column)
        if result is None or not is_number(result) and not isinstance(result, MultiVector):
            raise OperandError(f"sort's comparison macro must give a number, got {describe(result)}")
        return _key(result, "the value of sort's comparison macro") != 0

    return less


def sort_list(items: Any, ascending: Any = 1.0, execute: Any = 1.0, session: Any = None) -> Any:
    """sort(L[, order[, execute]]): sorts L itself (not where execute is 0) and returns [[i1], [i2], ...], where
    each entry of the sorted list came from (CLUCodeBase::SortFunc). ``order`` is 1 (ascending, in CLUCalc's
    order of values: :func:`_sort_rank`), 0 (descending) or a macro ``less(a, b)`` (called through the run's
    interpreter, ``session.interpreter.call_macro``: its steps count against the run's budget). Equal entries
    keep their order."""
    items = _list(items, "sort")
    if isinstance(ascending, Macro):
        less = _macro_less(session, ascending)
        order = sorted(range(len(items)), key=lambda k: _MacroOrder(items[k], less))
    else:
        if not is_number(ascending):
            raise OperandError(f"sort(L, order): the order is 1, 0 or a macro, got {describe(ascending)}")
        up = number(ascending, "sort's order") > 0
        ranks = [_sort_rank(v) for v in items]
        order = sorted(range(len(items)), key=lambda k: ranks[k], reverse=not up)  # (stable both ways)
    if number(execute, "sort's execute") != 0:
        items[:] = [items[k] for k in order]
    return _new_list([_new_list([float(k + 1)]) for k in order])


def sort_in_session(session: Any, items: Any, ascending: Any = 1.0, execute: Any = 1.0) -> Any:
    """sort as the built-in calls it (with the run's session, for a comparison macro): :func:`sort_list`."""
    return sort_list(items, ascending, execute, session)


def _index_lists(choices: list[tuple[int, ...]]) -> HeldList:
    return _new_list([_new_list([_new_list([float(i)]) for i in choice]) for choice in choices])


def _choose(session: Any, count: Any, choose: Any, name: str, permuted: bool) -> HeldList:
    n = integer(count, f"{name}'s number of elements", 1, 50)
    k = integer(choose, f"{name}'s number to choose", 1, n)
    total = math.perm(n, k) if permuted else math.comb(n, k)
    if session is not None:
        session.reserve(total * (k + 1), name)
    elif total * (k + 1) > builtins_session.MAX_ENTRIES:
        raise OperandError(f"{name}({n}, {k}): {total} index lists is more than a built-in may make")
    if permuted:
        return _index_lists([p for c in itertools.combinations(range(1, n + 1), k) for p in itertools.permutations(c)])
    return _index_lists(list(itertools.combinations(range(1, n + 1), k)))


def comb_idx_list(session: Any, count: Any, choose: Any) -> HeldList:
    """CombIdxList(n, k): every choice of k of the indices 1 .. n, in increasing order within and between
    them, each as an index list [[i1], [i2], ...] (CLUCodeBase::CombinationIndexListFunc; n at most 50)."""
    return _choose(session, count, choose, "CombIdxList", permuted=False)


def perm_idx_list(session: Any, count: Any, choose: Any) -> HeldList:
    """PermIdxList(n, k): every ordered choice of k of the indices 1 .. n: the permutations of each choice of
    CombIdxList in turn, each in CLUCalc's order (the first index taken first, then the rest permuted:
    CLUCodeBase::PermutationIndexListFunc), as index lists [[i1], [i2], ...]; n at most 50."""
    return _choose(session, count, choose, "PermIdxList", permuted=True)


def _fold(name: str, combine: Callable[[Any, Any], Any]) -> Callable[[Any], Any]:
    def fold(items: Any) -> Any:
        if hasattr(items, "array"):  # a matrix: one per row, as a column matrix
            return items.fold_rows(name)
        items = _list(items, name)
        if not items:
            return 1.0 if name == "prod" else 0.0
        if isinstance(items[0], list):
            return _new_list([fold(item) for item in items])
        result = items[0]
        for item in items[1:]:
            result = combine(result, item)
        return result

    fold.__doc__ = (
        f"{name}(L): the {name} of L's entries (one per sub-list of a list of lists; one per row of a matrix)."
    )
    return fold


sum_list = _fold("sum", lambda a, b: binary("+", a, b))
prod_list = _fold("prod", lambda a, b: binary("*", a, b))


def _extreme(name: str, better: Callable[[float, float], bool]) -> Callable[[Any], Any]:
    def extreme(items: Any) -> Any:
        if hasattr(items, "array"):
            return items.fold_rows(name)
        items = _list(items, name)
        if not items:
            raise OperandError(f"{name} of an empty list")
        if isinstance(items[0], list):
            return _new_list([extreme(item) for item in items])
        best = _key(items[0], f"{name}'s entry 1")
        for k, item in enumerate(items[1:], 2):
            value = _key(item, f"{name}'s entry {k}")
            best = value if better(value, best) else best
        return best

    extreme.__doc__ = f"{name}(L): the {name}imum of a list of numbers (one per sub-list of a list of lists)."
    return extreme


minimum = _extreme("min", lambda a, b: a < b)
maximum = _extreme("max", lambda a, b: a > b)


def _arg(name: str, better: Callable[[float, float], bool]) -> Callable[[Any], Any]:
    def indices(items: list[Any], prefix: list[float]) -> list[Any]:
        if items and isinstance(items[0], list):
            found = []
            for i, item in enumerate(items, 1):
                found.extend(indices(_list(item, name), [*prefix, float(i)]))
            return found
        if not items:
            return []
        best, at = _key(items[0], f"{name}'s entry 1"), 1
        for k, item in enumerate(items[1:], 2):
            value = _key(item, f"{name}'s entry {k}")
            if better(value, best):
                best, at = value, k
        return [_new_list([*prefix, float(at)])]

    def arg(items: Any) -> Any:
        return _new_list(indices(_list(items, name), []))

    arg.__doc__ = f"{name}(L): the index list [[k]] of the {name[3:]}imal entry (of each sub-list: [[i, k], ...])."
    return arg


argmin = _arg("argmin", lambda a, b: a < b)
argmax = _arg("argmax", lambda a, b: a > b)


def argtrue(items: Any, keep_structure: Any = 0.0) -> Any:
    """argtrue(L): the index lists [[k], ...] (nested lists: [[i, k], ...]) of the entries that are not 0."""
    found: list[Any] = []

    def walk(entries: list[Any], prefix: list[float]) -> None:
        for k, entry in enumerate(entries, 1):
            if isinstance(entry, list):
                walk(entry, [*prefix, float(k)])
            elif _key(entry, "argtrue's entry") != 0:
                found.append(_new_list([*prefix, float(k)]))

    if hasattr(items, "array"):
        return _new_list(
            [
                _new_list([float(r + 1), float(c + 1)])
                for r, row in enumerate(items.array)
                for c, v in enumerate(row)
                if v != 0
            ]
        )
    walk(_list(items, "argtrue"), [])
    return _new_list(found)


def to_string(value: Any, delimiter: Any = None) -> str:
    """Str(x)/String(x): the value as text; String(L, delimiter): L's entries as text, joined."""
    if delimiter is None:
        return HeldStr(value) if isinstance(value, str) else HeldStr(as_text(value))
    if not isinstance(value, list) or not isinstance(delimiter, str):
        raise OperandError("String(L, delimiter) needs a list and a string")
    return HeldStr(delimiter.join(v if isinstance(v, str) else as_text(v) for v in value))


def type_name(value: Any) -> str:
    """Type(x): CLUCalc's name of the value's type."""
    if isinstance(value, bool) or (isinstance(value, float) and value.is_integer()):
        return HeldStr("counter")
    if is_number(value):
        return HeldStr("scalar")
    if isinstance(value, MultiVector):
        return HeldStr("multivector")
    if isinstance(value, str):
        return HeldStr("string")
    if isinstance(value, list):
        return HeldStr("list")
    if isinstance(value, Colour):
        return HeldStr("color")
    if hasattr(value, "array"):
        return HeldStr("matrix")
    return HeldStr(type(value).__name__.lower())


# -------------------------------------------------------------------------------------------------- numbers
def elementwise(name: str, function: Callable[[float], float]) -> Callable[..., Any]:
    """A function of a number applied to a number, each entry of a (nested) list, or each coefficient of a
    multivector or matrix."""

    def apply(value: Any) -> Any:
        if isinstance(value, list):
            return _new_list([apply(v) for v in value])
        if isinstance(value, MultiVector) and value.batch_shape == () and not is_symbolic(value.values):
            rows = [function(float(value[n])) for n in value.type.names]
            return simplify(value.algebra.from_rows(rows, list(value.type.names)))
        if hasattr(value, "array"):
            return value.map(function)
        x = number(value, f"{name}'s argument")
        if is_symbolic(x):
            raise OperandError(f"{name} of a value that depends on the inputs cannot be compiled")
        try:
            return float(function(float(x)))
        except (ValueError, OverflowError):
            raise OperandError(f"{name}({x:g}) is not defined") from None

    apply.__doc__ = f"{name}(x) of a number, element-wise of lists, coefficient-wise of multivectors and matrices."
    return apply


def rounded(value: Any, digits: Any = None) -> Any:
    """round(x[, n]): x to n decimals (CLUCalc's rule: half away from zero; without n to 10^-12)."""
    precision = 1e-12 if digits is None else 0.1 ** integer(digits, "round's digits", -300, 300)

    def to(x: float) -> float:
        if not math.isfinite(x):
            return x
        if x < 0:
            return math.ceil(x / precision - 0.500001) * precision
        return math.floor(x / precision + 0.500001) * precision

    return elementwise("round", to)(value)


def sign(value: Any) -> float:
    """sign(x): 1 for x >= 0, else -1 (CLUCalc's)."""
    return 1.0 if _key(value, "sign's argument") >= 0 else -1.0


def power(base: Any, exponent: Any) -> Any:
    """pow(x, y) = x ^^ y (of numbers; element-wise of a list), the integer power of a multivector, the power of
    each entry of a matrix (CLUCodeBase::Pow: a list of exponents first gives the list of powers)."""
    if isinstance(exponent, list):
        return _new_list([power(base, e) for e in exponent])
    if isinstance(base, list):
        return _new_list([power(b, exponent) for b in base])
    if hasattr(base, "array") and hasattr(base, "map"):  # a Matrix
        y = number(exponent, "pow's exponent")
        return base.map(lambda v: binary("^^", v, y))
    if isinstance(base, MultiVector):
        n = integer(exponent, "pow's exponent of a multivector", 0, 1000)
        result: Any = base.algebra.scalar(1.0)
        for _ in range(n):
            result = result * base
        return simplify(result)
    return binary("^^", number(base, "pow's base"), number(exponent, "pow's exponent"))


def factorial(n: Any) -> float:
    """fact(n) = n! for n = 0 .. 170."""
    return float(math.factorial(integer(n, "fact's argument", 0, 170)))


def ran(session: Any) -> float:
    """Ran(): a uniform random number in [0, 1), the same sequence for the same seed (0 at the start of a run)."""
    return float(session.rng.random())


def set_ran_seed(session: Any, seed: Any) -> float:
    """SetRanSeed(n): restarts the random numbers from seed n (n >= 0; CLUCalc's negative seed, the clock, is
    refused: runs are reproducible); returns n."""
    n = integer(seed, "SetRanSeed's seed", 0, 2**53)
    session.rng.seed(n)
    return float(n)


def gauss(session: Any) -> float:
    """Gauss(): a normal random number with SetGaussPars' mean and variance (0 and 1 by default)."""
    mean, variance = session.gauss
    return float(session.rng.gauss(mean, math.sqrt(variance)))


def set_gauss_pars(session: Any, mean: Any, variance: Any) -> None:
    """SetGaussPars(mean, variance) for Gauss()."""
    m, v = _key(mean, "SetGaussPars' mean"), _key(variance, "SetGaussPars' variance")
    if v < 0:
        raise OperandError("SetGaussPars' variance must not be negative")
    session.gauss = (m, v)
    return None
