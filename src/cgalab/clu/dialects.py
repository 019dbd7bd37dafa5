"""The two dialects of CLUScript that cgalab reads: CLUCalc 4.3's (the default, the thesis's) and GAALOP's.

GAALOP (a compiler of geometric algebra scripts) reads CLUScripts with a few differences, which
``dialect="gaalop"`` (``cgalab run --dialect gaalop``) follows:

- ``#pragma`` lines (GAALOP's directives, e.g. ``#pragma output x``) are ignored, with or without ``//``;
- a statement may end at the end of its line without ``;`` (macro bodies written one statement a line, the last
  statement of a script);
- ``!x = e;`` is the assignment ``x = e;``: GAALOP's mark of a value it computes in full (``onlyEvaluate``),
  not an output (its tests: a macro's ``?k`` is an output, its ``!k`` is not);
- ``coefficient(m, blade)`` is the coefficient of a basis blade (``coefficient(X, e1^e2)``);
- the math functions ``abs acos asin atan ceil cos exp fact floor log sin sqrt tan`` and ``coefficient`` in any
  case (``COS(x)``, as GAALOP's ``Inliner`` matches its ``MathFunction`` names);
- the functions of GAALOP's cga ``macros.clu`` that CLUCalc lacks: ``createPoint(x, y, z)`` (VecN3's point) and
  ``Dual(X)`` (``*X``);
- macros are overloaded by the number of arguments: ``F = {... _P(2) ...}`` and ``F = {... _P(4) ...}`` are
  two macros, and a call takes the one whose highest ``_P(k)`` is its number of arguments;
- GAALOP's own meanings of CGA's built-ins where they differ from CLUCalc's: ``SphereN3`` is the dual sphere
  ``*(P - r^2/2 einf)``, ``Normalize(X)`` is ``-X/(X.einf)`` (a point with e0-coefficient 1, for GAALOP's
  orientation), and ``ExtractFirstPoint``/``ExtractSecondPoint`` take the point pair ``PP`` in its standard form
  (the meet of three spheres, ``*(P1^P2)``) and give ``(*PP +- sqrt(|PP.PP|)) / (einf.*PP)``, the first with
  ``+`` (P1 of ``*(P1^P2)``, with weight -1).

``dialect="auto"`` reads a script as GAALOP's where a line starts with ``#pragma`` or ``//#pragma``, else as
CLUCalc's.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from typing import Any

import numpy as np

from cgalab import cga
from cgalab.algebra import MultiVector
from cgalab.algebra.numeric import is_symbolic
from cgalab.clu.values import OperandError, describe, multivector, scalar, simplify

DIALECTS = ("clucalc", "gaalop")
_PRAGMA = re.compile(r"^[ \t]*(//[ \t]*)?#pragma\b", re.MULTILINE)
_BARE_PRAGMA = re.compile(r"^([ \t]*)#pragma\b", re.MULTILINE)


def detect(source: str) -> str:
    """The dialect of a script: "gaalop" where a line starts with ``#pragma`` or ``//#pragma``, else "clucalc"."""
    return "gaalop" if _PRAGMA.search(source) else "clucalc"


def resolve(source: str, dialect: str) -> str:
    """``dialect``, or the detected one for "auto"; a :class:`~cgalab.clu.ScriptError` for an unknown name."""
    if dialect == "auto":
        return detect(source)
    if dialect not in DIALECTS:
        from cgalab.clu.errors import ScriptError

        raise ScriptError(f"unknown dialect {dialect!r}: one of auto, {', '.join(DIALECTS)}")
    return dialect


def prepare(source: str, dialect: str) -> str:
    """The text the lexer reads: in GAALOP's dialect, a ``#pragma`` line becomes a comment (same line numbers)."""
    if dialect != "gaalop":
        return source
    return _BARE_PRAGMA.sub(lambda m: m.group(1) + "//#pragma", source)


# ------------------------------------------------------------------------------------------ GAALOP's meanings
def _sphere(*args: Any) -> Any:
    """GAALOP's SphereN3(P, r) or SphereN3(x, y, z, r): the dual sphere *(P - r^2/2 einf)."""
    if len(args) == 2:
        centre, radius = multivector(args[0], "SphereN3's centre"), scalar(args[1], "SphereN3's radius")
    else:
        x, y, z, radius = (scalar(a, "SphereN3's argument") for a in args)
        centre = cga.point(np.array([x, y, z], dtype=object if any(map(is_symbolic, (x, y, z))) else float))
    return simplify((centre - 0.5 * radius * radius * cga.einf).dual())


def _normalize(x: Any) -> Any:
    """GAALOP's Normalize(X) = -X / (X.einf): a point (or sphere) scaled to e0-coefficient 1."""
    x = multivector(x, "Normalize")
    weight = scalar(simplify(x.hestenes_inner(cga.einf)), "Normalize's X.einf")
    if not is_symbolic(weight) and weight == 0:
        raise OperandError("Normalize: X.einf is zero (X is at infinity or not a round)")
    return simplify(x * (-1.0 / weight))


def _extract(sign: float) -> Callable[[Any], Any]:
    """GAALOP's ExtractFirstPoint (sign +1) / ExtractSecondPoint (-1) of a standard point pair PP:
    (*PP +- sqrt(|PP.PP|)) / (einf . *PP)."""

    def extract(pair: Any) -> Any:
        pp = multivector(pair, "the point pair")
        dual = pp.dual()
        size = scalar(simplify(pp.hestenes_inner(pp)), "PP.PP")
        root = np.sqrt(abs(size)) if is_symbolic(size) else math.sqrt(abs(size))
        return simplify((dual + sign * root) * cga.einf.hestenes_inner(dual).inverse())

    return extract


def _coefficient(x: Any, blade: Any) -> Any:
    """GAALOP's coefficient(m, blade): m's coefficient of the basis blade ``blade`` (e.g. e1^e2; e2^e1 gives
    minus that of e1^e2)."""
    x, b = multivector(x, "coefficient"), multivector(blade, "coefficient's blade")
    named = [(n, c) for n, c in zip(b.type.names, np.atleast_1d(b.values)) if is_symbolic(c) or c != 0]
    if len(named) != 1 or is_symbolic(named[0][1]):
        raise OperandError(f"coefficient takes a basis blade such as e1^e2, got {describe(b)}")
    name, sign = named[0]
    own = x[name] if name in x.type.names else 0.0
    return simplify(own / float(sign)) if isinstance(own, MultiVector) else own / float(sign)


def _create_point(x: Any, y: Any, z: Any) -> Any:
    """GAALOP's createPoint(x, y, z) (its cga ``macros.clu``): the point x e1 + y e2 + z e3 + |x|^2/2 einf + e0,
    what VecN3 gives."""
    coordinates = [scalar(a, "createPoint's coordinate") for a in (x, y, z)]
    kind = object if any(map(is_symbolic, coordinates)) else float
    return simplify(cga.point(np.array(coordinates, dtype=kind)))


def _dual(x: Any) -> Any:
    """GAALOP's Dual(X) = X (-e1^e2^e3^einf^e0) (its cga ``macros.clu``; ``*X`` is the same macro), which is
    cgalab's dual X I^-1 (I = e1^e2^e3^einf^e0, I^2 = -1)."""
    return simplify(multivector(x, "Dual").dual())


#: GAALOP's functions where they differ from CLUCalc's (or CLUCalc lacks them)
_OWN: dict[str, tuple[Callable[..., Any], tuple[int, ...]]] = {
    "SphereN3": (_sphere, (2, 4)),
    "Normalize": (_normalize, (1,)),
    "ExtractFirstPoint": (_extract(1.0), (1,)),
    "ExtractSecondPoint": (_extract(-1.0), (1,)),
    "createPoint": (_create_point, (3,)),
    "Dual": (_dual, (1,)),
}
#: the names GAALOP reads whatever their case (its ``Inliner``): its ``MathFunction`` names and ``coefficient``;
#: lower-cased, each is the CLUCalc built-in of that name (``COS(x)`` is ``cos(x)``) or GAALOP's own
_ANY_CASE: frozenset[str] = frozenset(
    ("abs", "acos", "asin", "atan", "ceil", "cos", "exp", "fact", "floor", "log", "sin", "sqrt", "tan", "coefficient")
)


def gaalop_function(name: str) -> tuple[Callable[..., Any], tuple[int, ...]] | None:
    """GAALOP's meaning of the function ``name`` and its numbers of arguments where it has its own (else None:
    the CLUCalc built-in of that name): :data:`_OWN`, ``coefficient`` and the math functions in any case."""
    if name in _OWN:
        return _OWN[name]
    lower = name.lower()
    if lower not in _ANY_CASE:
        return None
    if lower == "coefficient":
        return _coefficient, (2,)
    if name == lower:
        return None  # the CLUCalc built-in itself
    from cgalab.clu import builtins

    builtin = builtins.FUNCTIONS[lower]
    return builtin.function, builtin.arities


class _Table:
    """A read-only view of :func:`gaalop_function` as the interpreter asks it: ``GAALOP_FUNCTIONS.get(name)``
    and ``GAALOP_ARITIES[name]``."""

    def __init__(self, part: int):
        self.part = part

    def get(self, name: str, default: Any = None) -> Any:
        found = gaalop_function(name)
        return default if found is None else found[self.part]

    def __getitem__(self, name: str) -> Any:
        found = gaalop_function(name)
        if found is None:
            raise KeyError(name)
        return found[self.part]

    def __contains__(self, name: object) -> bool:
        return isinstance(name, str) and gaalop_function(name) is not None


#: GAALOP's functions (name -> function) and their numbers of arguments (name -> arities)
GAALOP_FUNCTIONS = _Table(0)
GAALOP_ARITIES = _Table(1)
