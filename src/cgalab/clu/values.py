"""The values of a running script and the operators on them: numbers, multivectors, strings, lists, colours.

Numbers stay Python floats while they meet only numbers; any operation with a multivector works in CGA. The
operators follow CLUCalc: ``*`` geometric product, ``^`` outer, ``.`` the Hestenes inner product (zero when either
side is a scalar), ``/`` division by a scalar or by an invertible multivector, unary ``*`` the dual X I^-1,
``~`` the reverse, ``!`` the inverse; ``%`` and ``^^`` take scalars.
"""

from __future__ import annotations

import math
import operator
import sys
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from cgalab.algebra import CGA, MultiVector
from cgalab.algebra.numeric import as_float, is_symbolic
from cgalab.clu.limits import HeldList, HeldStr
from cgalab.errors import CGAError


@dataclass(frozen=True)
class Colour:
    """An RGBA colour, components in [0, 1]."""

    red: float
    green: float
    blue: float
    alpha: float = 1.0

    def rgba(self) -> list[float]:
        return [float(self.red), float(self.green), float(self.blue), float(self.alpha)]


@dataclass(frozen=True)
class Mode:
    """A drawing switch: ``IPNS``/``OPNS`` (the representation), ``SOLID``/``WIRE``, ``SHOW_IMAG``/``HIDE_IMAG``;
    ``scope`` the filters it switches in CLUCalc: "all" (``IPNS``, ``OPNS``) or "N3" (``N3_IPNS`` ...: N3's
    only, so that C2 values stay OPNS, :mod:`cgalab.clu.conics`)."""

    name: str
    scope: str = "all"


@dataclass(frozen=True, eq=False)
class Macro:
    """A macro as a value (``f = { ... }``, passed to another macro, kept in a list): its ``name`` (the one it
    was defined with, "" for a literal), its ``body`` and, in GAALOP's dialect, the number of arguments it reads
    (its highest ``_P(k)``, for overloading)."""

    name: str
    body: tuple[Any, ...]
    arity: int = -1


class OperandError(CGAError):
    """An operator met values it is not defined on (the interpreter adds the position)."""


def is_number(value: Any) -> bool:
    """A number: a float, or (compiling, :func:`cgalab.clu.compile_script`) one that depends on the inputs."""
    return isinstance(value, float) or is_symbolic(value)


def describe(value: Any) -> str:
    if is_symbolic(value):
        return "a number that depends on the inputs"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, float):
        return "a number"
    if isinstance(value, MultiVector):
        grades = sorted(value.grades)
        return "a scalar multivector" if grades in ([], [0]) else f"a multivector of grade {grades}"
    if isinstance(value, Colour):
        return "a colour"
    if isinstance(value, Mode):
        return f"the mode {value.name}"
    if isinstance(value, Macro):
        return f"the macro {value.name}" if value.name else "a macro"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "a list"
    return type(value).__name__


def number(value: Any, what: str) -> float:
    """A real number from Python or NumPy (int, float, their NumPy kinds), or an :class:`OperandError` saying
    what ``what`` got: an int beyond the float range, a complex number, a string ...; the one conversion of
    numbers that come from outside a script (inputs, Time)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise OperandError(f"{what} must be a real number, got {describe(value)}")
    try:
        return float(value)
    except OverflowError:
        digits = int(int(value).bit_length() * math.log10(2))
        raise OperandError(f"{what} is too large for a number (about 10^{digits})") from None


def integer(value: Any, what: str, low: int, high: int) -> int:
    """A whole number in ``low .. high`` (a grade, a list index) from a script value, or an :class:`OperandError`
    naming ``what`` and the value (also for inf and NaN)."""
    x = scalar(value, what)
    if is_symbolic(x) or not (math.isfinite(x) and x.is_integer() and low <= x <= high):
        raise OperandError(f"{what} must be a whole number {low} .. {high}, got {as_text(x)}")
    return int(x)


def scalar(value: Any, what: str = "this operation") -> float:
    """A number, or a multivector that is a scalar (its scalar part), else an :class:`OperandError`."""
    if isinstance(value, bool):
        return float(value)
    if is_number(value):
        return value
    if isinstance(value, MultiVector) and value.batch_shape == () and is_symbolic(value.values):
        # compiling: the other grades cannot be checked for zero (the interpreted run checks them, and a sandwich
        # V X ~V leaves structurally present, numerically zero grades): the scalar part
        return as_float(value.scalar())
    if isinstance(value, MultiVector) and value.batch_shape == () and not is_symbolic(value.values):
        rest = value - value.scalar()
        if rest.coefficient_norm() <= 1e-12 * max(1.0, float(value.coefficient_norm())):
            return float(value.scalar())
    raise OperandError(f"{what} needs a number, got {describe(value)}")


def multivector(value: Any, what: str, algebra: Any = CGA) -> MultiVector:
    """``value`` as a multivector: a number becomes a scalar of ``algebra`` (CGA unless said)."""
    if isinstance(value, MultiVector):
        return value
    if isinstance(value, (float, bool)):
        return algebra.scalar(float(value))
    if is_symbolic(value):
        return algebra.scalar(value)
    raise OperandError(f"{what} needs a number or a multivector, got {describe(value)}")


def pair(a: Any, b: Any, what: str) -> tuple[MultiVector, MultiVector]:
    """Both operands as multivectors of one algebra: a number joins the algebra of the other side (E3, P3, N3)."""
    algebra = a.algebra if isinstance(a, MultiVector) else b.algebra if isinstance(b, MultiVector) else CGA
    return multivector(a, what, algebra), multivector(b, what, algebra)


def simplify(value: Any) -> Any:
    """A multivector that is a plain scalar becomes a float again (so that comparisons and printing are simple)."""
    if isinstance(value, MultiVector) and value.batch_shape == () and value.grades <= {0}:
        return as_float(value.scalar()) if is_symbolic(value.values) else float(value.scalar())
    return value


def _numbers(a: Any, b: Any) -> bool:
    return is_number(a) and is_number(b)


def _logical(op: str, a: Any, b: Any) -> float:
    """``a && b``, ``a || b`` of two evaluated operands (1 or 0): what the point-wise ``.&&`` and ``.||`` do on
    each pair of entries. The plain ``&&`` and ``||`` never come here: the interpreter evaluates them lazily."""
    return float(truth(a) and truth(b)) if op == "&&" else float(truth(a) or truth(b))


_COMPARISONS = {
    "==": operator.eq,
    "!=": operator.ne,
    "<": operator.lt,
    ">": operator.gt,
    "<=": operator.le,
    ">=": operator.ge,
}


def _equal(a: Any, b: Any) -> bool | None:
    """Whether two values that are not both numbers are equal (strings, multivectors, colours ...); None where
    they are numbers (the comparison of numbers decides)."""
    if _numbers(a, b) or (is_symbolic(a) or is_symbolic(b)):
        return None
    if isinstance(a, MultiVector) or isinstance(b, MultiVector):
        if isinstance(a, str) or isinstance(b, str):
            return False
        try:
            x, y = pair(a, b, "==")
        except OperandError:
            return False
        if is_symbolic(x.values) or is_symbolic(y.values):
            return None
        difference = float((x - y).coefficient_norm())
        return difference <= 1e-12 * max(1.0, float(x.coefficient_norm()), float(y.coefficient_norm()))
    if isinstance(a, (float, bool)) or isinstance(b, (float, bool)):
        return False if type(a) is not type(b) else None
    return bool(a == b)


def _compare(op: str, a: Any, b: Any) -> Any:
    """1.0 or 0.0; compiling, a comparison node (for an if's select)."""
    if op in ("==", "!="):
        same = _equal(a, b)
        if same is not None:
            return float(same == (op == "=="))
    x, y = scalar(a, f"the comparison {op}"), scalar(b, f"the comparison {op}")
    result = _COMPARISONS[op](x, y)
    return result if is_symbolic(x) or is_symbolic(y) else float(result)


def _modulo(op: str, a: Any, b: Any) -> Any:
    x, y = scalar(a, "the modulo %"), scalar(b, "the modulo %")
    if is_symbolic(y):
        raise OperandError("% by a value that depends on the inputs cannot be compiled")
    if y == 0:
        raise OperandError("modulo by zero")
    if not math.isfinite(y) or not (is_symbolic(x) or math.isfinite(x)):
        raise OperandError(f"the modulo % needs finite numbers, got {as_text(x)} % {as_text(y)}")
    if is_symbolic(x):
        return x - y * np.floor(x / y)  # the same as below for either sign of x
    return math.fmod(x, y) if x >= 0 else x - y * math.floor(x / y)


def _power(op: str, a: Any, b: Any) -> Any:
    if isinstance(a, MultiVector) and not (a.grades <= {0}):
        k = integer(b, "the power of a multivector ^^", -64, 64)
        base = a if k >= 0 else a.inverse()
        result = a.algebra.scalar(1.0)
        for _ in range(abs(k)):
            result = result * base
        return simplify(result)
    x, y = scalar(a, "the power ^^"), scalar(b, "the power ^^")
    if is_symbolic(x) or is_symbolic(y):
        return x**y
    try:
        result = x**y
    except (OverflowError, ZeroDivisionError):
        raise OperandError(f"{x:g} ^^ {y:g} is not a finite number") from None
    if isinstance(result, complex) or not math.isfinite(result):
        raise OperandError(f"{x:g} ^^ {y:g} is not a finite real number")
    return float(result)


_ADDITIVE = {"+": operator.add, "-": operator.sub}


def _add(op: str, a: Any, b: Any) -> Any:
    """``+`` and ``-``: of numbers, of multivectors; ``+`` with a string on either side joins the texts."""
    if isinstance(a, str) or isinstance(b, str):
        if op == "+":
            return _concatenate(a if isinstance(a, str) else as_text(a), b if isinstance(b, str) else as_text(b))
        raise OperandError(f"cannot subtract {describe(a)} and {describe(b)}")
    combine = _ADDITIVE[op]
    if _numbers(a, b):
        return combine(a, b)
    x, y = pair(a, b, f"the {op}")
    return simplify(combine(x, y))


#: the products: what an error calls each, and the multivector operator
_PRODUCTS = {"*": ("the geometric product *", operator.mul), "^": ("the outer product ^", operator.xor)}


def _product(op: str, a: Any, b: Any) -> Any:
    """The geometric and the outer product; of two numbers, both are their product."""
    if _numbers(a, b):
        return a * b
    what, product = _PRODUCTS[op]
    return simplify(product(*pair(a, b, what)))


def _divide(op: str, a: Any, b: Any) -> Any:
    """Division by a number (a scalar multivector counts as one) or by an invertible multivector."""
    if is_number(b) or (isinstance(b, MultiVector) and b.grades <= {0}):
        divisor = scalar(b, "the division /")
        if is_symbolic(divisor):
            return a / divisor if is_number(a) else simplify(multivector(a, "the division /") * (1.0 / divisor))
        if divisor == 0:
            raise OperandError("division by zero")
        return a / divisor if is_number(a) else simplify(multivector(a, "the division /") / divisor)
    x, y = pair(a, b, "the division /")
    return simplify(x / y)


def _inner(op: str, a: Any, b: Any) -> Any:
    if is_number(a) or is_number(b):
        multivector(a, "the inner product ."), multivector(b, "the inner product .")
        return 0.0  # the Hestenes inner product is zero when either side is a scalar
    return simplify(multivector(a, "the inner product .").hestenes_inner(multivector(b, "the inner product .")))


def _whole(value: Any) -> bool:
    return isinstance(value, float) and value.is_integer() and abs(value) < 2**53


def _subspace(op: str, a: Any, b: Any) -> Any:
    """``&`` and ``|``: bitwise and, or of two whole numbers (``ExecMode & EM_CHANGE``); else the meet and the
    join of two blades (:mod:`cgalab.algebra.subspaces`)."""
    from cgalab.algebra import subspaces

    if _whole(a) and _whole(b):
        return float(int(a) & int(b) if op == "&" else int(a) | int(b))
    what = "the meet &" if op == "&" else "the join |"
    x, y = pair(a, b, what)
    if is_symbolic(x.values) or is_symbolic(y.values):
        raise OperandError(f"{what} of values that depend on the inputs cannot be compiled")
    if x.algebra is not y.algebra:
        raise OperandError(f"{what} of multivectors of two algebras")
    return simplify((subspaces.meet if op == "&" else subspaces.join)(x, y))


#: the most entries of a step list a ~ b
MAX_STEPS_LIST = 10_000_000


def _steps(op: str, a: Any, b: Any) -> Any:
    """``a ~ b``: the index list [[a], [a + 1], ..., [b]] of whole numbers (empty where b < a)."""
    first, last = integer(a, "the step list ~", -(2**53), 2**53), integer(b, "the step list ~", -(2**53), 2**53)
    if last - first >= MAX_STEPS_LIST:
        raise OperandError(f"the step list {first} ~ {last} has more than {MAX_STEPS_LIST} entries")
    return HeldList(HeldList([float(k)]) for k in range(first, last + 1))


#: the binary operators of CLUScript: operator -> function(op, a, b) (on entries: lists are taken apart first)
BINARY: dict[str, Callable[[str, Any, Any], Any]] = {
    "&&": _logical,
    "||": _logical,
    "==": _compare,
    "!=": _compare,
    "<": _compare,
    ">": _compare,
    "<=": _compare,
    ">=": _compare,
    "%": _modulo,
    "^^": _power,
    "+": _add,
    "-": _add,
    "*": _product,
    "^": _product,
    "/": _divide,
    ".": _inner,
    "&": _subspace,
    "|": _subspace,
    "~": _steps,
}
#: the operators the interpreter applies itself (they need the variable on the left, or evaluate lazily)
INTERPRETED = ("=", "->", "<<", ".<<")


def binary(op: str, a: Any, b: Any) -> Any:
    """``a op b`` for the binary operators of CLUScript (:data:`BINARY`, their point-wise forms, on lists entry
    by entry)."""
    from cgalab.clu.operators import POINTWISE

    if op in POINTWISE and op not in INTERPRETED:
        matrices = _matrices()
        if matrices is not None and (isinstance(a, matrices.Matrix) or isinstance(b, matrices.Matrix)):
            return matrices.binary(op if op in matrices.ENTRYWISE else POINTWISE[op], a, b)  # (no list)
        plain = POINTWISE[op]
        if isinstance(a, list) and isinstance(b, list):
            if len(a) != len(b):
                raise OperandError(f"the point-wise {op} needs two lists of one length, got {len(a)} and {len(b)}")
            return HeldList(binary(plain, x, y) for x, y in zip(a, b))
        return binary(plain, a, b)
    function = BINARY.get(op)
    if function is None:
        raise OperandError(f"unknown operator {op!r}")
    matrices = _matrices()
    if matrices is not None and (isinstance(a, matrices.Matrix) or isinstance(b, matrices.Matrix)):
        return matrices.binary(op, a, b)
    if isinstance(a, Colour) or isinstance(b, Colour):
        return _colour(op, a, b)
    if op != "~" and (isinstance(a, list) or isinstance(b, list)):
        if isinstance(a, list) and isinstance(b, list):
            return HeldList(HeldList(binary(op, x, y) for x in a) for y in b)
        if isinstance(a, list):
            return HeldList(binary(op, x, b) for x in a)
        return HeldList(binary(op, a, y) for y in b)
    return function(op, a, b)


def _matrices() -> Any:
    """The module of the matrix values (:mod:`cgalab.clu.builtins_matrices`) where it is loaded (a matrix exists
    only then), else None: found, not imported, as the built-ins import this module."""
    module = sys.modules.get("cgalab.clu.builtins_matrices")
    return module if hasattr(module, "Matrix") else None


def _colour(op: str, a: Any, b: Any) -> Colour | float:
    """Colours add and subtract component by component (``Red + Alpha``) and scale by numbers."""
    if isinstance(a, Colour) and isinstance(b, Colour) and op in ("+", "-"):
        sign = 1.0 if op == "+" else -1.0
        return Colour(*(x + sign * y for x, y in zip(a.rgba(), b.rgba())))
    if op in ("*", "/") and (is_number(a) or is_number(b)):
        colour, factor = (a, b) if isinstance(a, Colour) else (b, a)
        if op == "/" and colour is b:
            raise OperandError("a number cannot be divided by a colour")
        factor = 1.0 / factor if op == "/" else factor
        return Colour(*(x * factor for x in colour.rgba()))
    if op in ("==", "!="):
        return float((a == b) == (op == "=="))
    raise OperandError(f"the operator {op} is not defined on {describe(a)} and {describe(b)}")


def list_size(op: str, a: Any, b: Any) -> int:
    """The bytes of the list ``a op b`` builds (what the interpreter reserves before building it)."""
    from cgalab.clu.operators import POINTWISE

    if op == "~" and is_number(a) and is_number(b) and not (is_symbolic(a) or is_symbolic(b)):
        span = b - a + 1
        return int(16 * min(max(span, 0), 2 * MAX_STEPS_LIST)) if math.isfinite(span) else 0
    left, right = len(a) if isinstance(a, list) else 1, len(b) if isinstance(b, list) else 1
    if op in POINTWISE:
        return 8 * max(left, right)
    return 8 * (left * right + right) if isinstance(a, list) or isinstance(b, list) else 0


def append(a: Any, b: Any) -> Any:
    """``a << b``: ``b`` (the entries of a list ``b``) appended to the list ``a`` in place; to a string ``a``, the
    text of ``b`` (a new string); to any other value, the new list ``[a, b]``. Returns the list or the string."""
    if isinstance(a, list):
        if isinstance(b, list):
            a.extend(b)
        else:
            a.append(b)
        return a
    if isinstance(a, str):
        return _concatenate(a, b if isinstance(b, str) else as_text(b))
    return HeldList([a, *b] if isinstance(b, list) else [a, b])  # a value: the list of it and b


def append_pointwise(a: Any, b: Any) -> Any:
    """``a .<< b``: two lists of lists of one length joined entry by entry; other lists joined end to end."""
    if not (isinstance(a, list) and isinstance(b, list)):
        raise OperandError(f".<< joins two lists, got {describe(a)} and {describe(b)}")
    if len(a) == len(b) and all(isinstance(x, list) for x in a) and all(isinstance(y, list) for y in b):
        return HeldList(HeldList([*x, *y]) for x, y in zip(a, b))
    return _concatenate(a, b)


def _concatenate(a: Any, b: Any) -> Any:
    """``a + b`` of two lists or two strings, built as the kind a :class:`~cgalab.clu.limits.Budget` can count
    (without a second copy: a list of 10^7 entries is made once)."""
    if isinstance(a, str):
        return HeldStr(str.__add__(a, b))
    joined = HeldList(a)
    joined.extend(b)
    return joined


def _negate(a: Any) -> Any:
    return -a if is_number(a) else -multivector(a, "the negation -")


def _plus(a: Any) -> Any:
    multivector(a, "the sign +")
    return a


def _dual(a: Any) -> Any:
    return simplify(multivector(a, "the dual *").dual())


def _reverse(a: Any) -> Any:
    return a if is_number(a) else multivector(a, "the reverse ~").reverse()


def _involute(a: Any) -> Any:
    return a if is_number(a) else multivector(a, "the involution '").involution()


def _not(a: Any) -> Any:
    return 0.0 if truth(a) else 1.0


def _invert(a: Any) -> Any:
    if is_symbolic(a):
        return 1.0 / a
    if isinstance(a, float):
        if a == 0:
            raise OperandError("the inverse of zero")
        return 1.0 / a
    return simplify(multivector(a, "the inverse !").inverse())


#: the prefix operators: operator -> function(a)
UNARY: dict[str, Callable[[Any], Any]] = {
    "-": _negate,
    "+": _plus,
    "*": _dual,
    "~": _reverse,
    "!": _invert,
    "'": _involute,
    "!!": _not,
}


def unary(op: str, a: Any) -> Any:
    """``op a`` for the prefix operators (:data:`UNARY`; on a list, on every entry)."""
    function = UNARY.get(op)
    if function is None:
        raise OperandError(f"unknown operator {op!r}")
    if isinstance(a, list):
        return HeldList(unary(op, x) for x in a)
    matrices = _matrices()
    if matrices is not None and isinstance(a, matrices.Matrix) and op in ("-", "~", "!", "!!"):
        return matrices.unary(op, a)
    return function(a)


def truth(value: Any) -> bool:
    """A condition: a number (or scalar multivector) that is not zero."""
    return scalar(value, "a condition") != 0


#: the characters of one printed value; a longer text ends in " ..."
MAX_TEXT = 100_000
#: lists nested deeper than this print as "[...]"
MAX_TEXT_DEPTH = 32


class _Full(Exception):
    pass


def as_text(value: Any, budget: Any = None) -> str:
    """A value as the output pane prints it (multivectors in cgalab's notation, ``4e1 + 7einf + e0``).

    Lists print their entries, up to :data:`MAX_TEXT` characters in all and :data:`MAX_TEXT_DEPTH` levels of
    nesting; ``budget`` (a :class:`cgalab.clu.limits.Budget`) is paced for every entry, so that printing a
    large value keeps to the run's deadline.
    """
    parts: list[str] = []
    length = 0

    def write(text: str) -> None:
        nonlocal length
        parts.append(text)
        length += len(text)
        if length > MAX_TEXT:
            raise _Full

    def walk(item: Any, depth: int) -> None:
        if budget is not None:
            budget.pace()
        if not isinstance(item, list):
            write(_atom_text(item))
        elif depth >= MAX_TEXT_DEPTH:
            write("[...]")
        else:
            write("[")
            for k, entry in enumerate(item):
                if k:
                    write(", ")
                walk(entry, depth + 1)
            write("]")

    try:
        walk(value, 0)
    except _Full:
        return "".join(parts)[:MAX_TEXT] + " ..."
    return "".join(parts)


def _atom_text(value: Any) -> str:
    if isinstance(value, bool):
        return str(int(value))
    if is_symbolic(value) or (isinstance(value, MultiVector) and is_symbolic(value.values)):
        return "(depends on the inputs)"
    if isinstance(value, float):
        return f"{value:.6g}" if value != 0 else "0"
    if isinstance(value, MultiVector):
        pruned = value.prune(1e-12)
        return str(pruned) if len(pruned.type) else "0"
    if isinstance(value, Colour):
        return f"Color({value.red:g}, {value.green:g}, {value.blue:g}, {value.alpha:g})"
    if isinstance(value, Mode):
        return value.name
    if isinstance(value, Macro):
        return f"{{macro {value.name}}}" if value.name else "{macro}"
    if isinstance(value, str):
        return value
    return repr(value)
