"""The two dialects of CLUScript that cgalab reads: CLUCalc 4.3's (the default, the thesis's) and GAALOP's.

GAALOP (a compiler of geometric algebra scripts) reads CLUScripts with a few differences, which
``dialect="gaalop"`` (``cgalab run --dialect gaalop``) follows:

- ``#pragma`` lines (GAALOP's directives, e.g. ``#pragma output x``) are ignored, with or without ``//``;
- a statement may end at the end of its line without ``;`` (macro bodies written one statement a line, the last
  statement of a script);
- ``!x = e;`` marks an output as ``?x = e;`` does;
- ``coefficient(m, blade)`` is the coefficient of a basis blade (``coefficient(X, e1^e2)``);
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


#: GAALOP's functions where they differ from CLUCalc's (or CLUCalc lacks them), and their numbers of arguments
GAALOP_FUNCTIONS: dict[str, Callable[..., Any]] = {
    "SphereN3": _sphere, "Normalize": _normalize, "ExtractFirstPoint": _extract(1.0),
    "ExtractSecondPoint": _extract(-1.0), "coefficient": _coefficient,
}
GAALOP_ARITIES: dict[str, tuple[int, ...]] = {
    "SphereN3": (2, 4), "Normalize": (1,), "ExtractFirstPoint": (1,), "ExtractSecondPoint": (1,),
    "coefficient": (2,),
}
