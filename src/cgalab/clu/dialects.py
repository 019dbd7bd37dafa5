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
  orientation), and ``ExtractFirstPoint``/``ExtractSecondPoint`` take the point pair ``PP`` in its direct form
  and give ``(*PP +- sqrt(|PP.PP|)) / (einf.*PP)``, the first with ``+``.

``dialect="auto"`` reads a script as GAALOP's where a line starts with ``#pragma`` or ``//#pragma``, else as
CLUCalc's.
"""

from __future__ import annotations

import re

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
