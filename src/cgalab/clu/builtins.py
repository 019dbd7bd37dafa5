"""The predefined names and functions of CLUScript's conformal space N3 (CLUCalc's ``DefVarsN3()``).

Constants: ``e1 e2 e3 e0 einf`` (also ``e`` and ``n`` for einf, ``nb`` for e0), ``ep em`` (e+ and e-, with
einf = e- + e+ and e0 = (e- - e+)/2, eq. 2.14), ``I`` (the pseudoscalar), ``id`` (1), ``Pi``, ``RadPerDeg``,
``Time`` (the animation time in seconds), the colours (``Red``, ``Green``, ... and ``Color(r, g, b[, a])``), and
the drawing switches ``IPNS``, ``OPNS``, ``N3_IPNS``, ``N3_OPNS``, ``N3_SOLID``, ``N3_WIRE``, ``N3_SHOW_IMAG``,
``N3_HIDE_IMAG``.

Functions take numbers or multivectors: ``VecN3(x, y, z)`` the conformal point (eq. 2.20), ``SphereN3(x, y, z, r)``
or ``SphereN3(P, r)`` (eq. 2.24), ``RotorN3(x, y, z, angle)`` (a rotation by ``angle`` about the axis (x, y, z)
through the origin, right-handed), ``TranslatorN3(x, y, z)`` (eq. 2.38), ``DissectFirst(*Pp)``/``DissectSecond(*Pp)``
(the points of the point pair Pp, eq. 6.11, in the order of ``cga.dissect(Pp)``), ``abs`` (of a number, or the norm
sqrt(|<A ~A>_0|)), ``sqrt exp sin cos tan asin acos atan atan2`` (``exp`` of a multivector is the versor
exponential), ``Scalar`` (the scalar part), ``Grade(A, k)``, ``Normalize(A)`` (A / abs(A)), ``SetMode(...)``,
``DefVarsN3()``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from cgalab import cga
from cgalab.algebra import MultiVector
from cgalab.algebra.exponential import exp as mv_exp
from cgalab.algebra.numeric import is_symbolic
from cgalab.clu.values import (
    Colour,
    Mode,
    OperandError,
    describe,
    integer,
    multivector,
    scalar,
    simplify,
)

COLOURS = {
    "Red": Colour(1, 0, 0), "Green": Colour(0, 1, 0), "Blue": Colour(0, 0, 1), "Yellow": Colour(1, 1, 0),
    "Cyan": Colour(0, 1, 1), "Magenta": Colour(1, 0, 1), "Orange": Colour(1, 0.5, 0), "White": Colour(1, 1, 1),
    "Black": Colour(0, 0, 0), "Gray": Colour(0.5, 0.5, 0.5), "Grey": Colour(0.5, 0.5, 0.5),
    "DRed": Colour(0.5, 0, 0), "DGreen": Colour(0, 0.5, 0), "DBlue": Colour(0, 0, 0.5),
    "DYellow": Colour(0.5, 0.5, 0), "DCyan": Colour(0, 0.5, 0.5), "DMagenta": Colour(0.5, 0, 0.5),
    "DGray": Colour(0.25, 0.25, 0.25), "MRed": Colour(0.75, 0, 0), "MGreen": Colour(0, 0.75, 0),
    "MBlue": Colour(0, 0, 0.75), "MGray": Colour(0.75, 0.75, 0.75),
}

MODES = {"IPNS": Mode("IPNS"), "OPNS": Mode("OPNS"), "N3_IPNS": Mode("IPNS"), "N3_OPNS": Mode("OPNS"),
         "N3_SOLID": Mode("SOLID"), "N3_WIRE": Mode("WIRE"), "N3_SHOW_IMAG": Mode("SHOW_IMAG"),
         "N3_HIDE_IMAG": Mode("HIDE_IMAG")}


def _constants() -> dict[str, Any]:
    ep, em = 0.5 * cga.einf - cga.e0, 0.5 * cga.einf + cga.e0
    values: dict[str, Any] = {
        "e1": cga.e1, "e2": cga.e2, "e3": cga.e3, "e0": cga.e0, "einf": cga.einf, "e": cga.einf, "n": cga.einf,
        "nb": cga.e0, "ep": ep, "em": em, "I": cga.I, "id": 1.0, "Pi": math.pi, "RadPerDeg": math.pi / 180,
    }
    values.update(COLOURS)
    values.update(MODES)
    return values


CONSTANTS = _constants()


@dataclass(frozen=True)
class Builtin:
    function: Callable[..., Any]
    arities: tuple[int, ...]  # the numbers of arguments it takes

    def describe_arity(self) -> str:
        if len(self.arities) == 1:
            n = self.arities[0]
            return f"{n} argument{'s' * (n != 1)}"
        return " or ".join(map(str, self.arities)) + " arguments"


def _numbers(args: tuple[Any, ...], name: str) -> list[float]:
    return [scalar(a, f"{name}'s argument") for a in args]


def _vec(*args: Any) -> MultiVector:
    values = _numbers(args, "VecN3")
    return cga.point(np.array(values, dtype=object if any(is_symbolic(v) for v in values) else float))


def _sphere(*args: Any) -> MultiVector:
    """S = P - r^2/2 einf (eq. 2.24), P the centre: a conformal point, or three coordinates."""
    if len(args) == 2:
        center = multivector(args[0], "SphereN3's centre")
        if not center.grades <= {1}:
            raise OperandError(f"SphereN3's centre must be a point, got {describe(center)}")
        center = center if is_symbolic(center.values) else center / center["e0"]
        r = scalar(args[1], "SphereN3's radius")
    else:
        x, y, z, r = _numbers(args, "SphereN3")
        center = cga.point(np.array([x, y, z], dtype=object if any(is_symbolic(v) for v in (x, y, z)) else float))
    return center - 0.5 * r * r * cga.einf


def _rotor(*args: Any) -> MultiVector:
    x, y, z, angle = _numbers(args, "RotorN3")
    if x == y == z == 0:
        raise OperandError("RotorN3 needs a non-zero axis (x, y, z)")
    return cga.rotor([x, y, z], angle)


def _translator(*args: Any) -> MultiVector:
    values = _numbers(args, "TranslatorN3")
    return cga.translator(np.array(values, dtype=object if any(is_symbolic(v) for v in values) else float))


def _dissect(which: int) -> Callable[[Any], MultiVector]:
    """DissectFirst/DissectSecond(*Pp): the points of the standard point pair Pp given as its dual, the thesis's
    idiom (``p1 = DissectSecond(*Pp1)``, sec. 6.2.3); the same points, in the same order, as ``cga.dissect(Pp)``.
    """
    def dissect(pair: Any) -> MultiVector:
        pair = _blade(multivector(pair, "the point pair"), 2, "Dissect takes the dual *Pp of a point pair")
        return cga.dissect(-pair, "direct", strict=not is_symbolic(pair.values))[which]  # *Pp = -direct(Pp)

    return dissect


def _blade(x: MultiVector, grade: int, what: str) -> MultiVector:
    """The grade-``grade`` part of ``x``, where its other grades are rounding noise (a product V X ~V leaves some);
    else an :class:`OperandError`."""
    if x.grades <= {grade} or is_symbolic(x.values):
        return x.grade(grade)
    part = x.grade(grade)
    rest = float((x - part).coefficient_norm())
    if rest > 1e-10 * float(x.coefficient_norm()):
        raise OperandError(f"{what} (a blade of grade {grade}), got {describe(x)}")
    return part


def _abs(a: Any) -> Any:
    if isinstance(a, float) or is_symbolic(a):
        return abs(a)
    return simplify(abs(multivector(a, "abs")))


def _math(name: str, function: Callable[..., float], ufunc: Any) -> Callable[..., Any]:
    """A function of numbers; on numbers that depend on the inputs (compiling), the NumPy ufunc (a graph node)."""
    def apply(*args: Any) -> Any:
        values = _numbers(args, name)
        if any(is_symbolic(v) for v in values):
            return ufunc(*values)
        try:
            result = function(*values)
        except (ValueError, OverflowError):
            raise OperandError(f"{name}({', '.join(f'{v:g}' for v in values)}) is not defined") from None
        return float(result)

    return apply


def _exp(a: Any) -> Any:
    if isinstance(a, float) or is_symbolic(a):
        return _math("exp", math.exp, np.exp)(a)
    return simplify(mv_exp(multivector(a, "exp")))


def _colour(*args: Any) -> Colour:
    values = _numbers(args, "Color")
    if any(not 0 <= v <= 1 for v in values):
        raise OperandError("Color components must lie in [0, 1]")
    return Colour(*values)


def _grade(a: Any, k: Any) -> Any:
    return simplify(multivector(a, "Grade").grade(integer(k, "Grade's grade", 0, 5)))


def _normalize(a: Any) -> Any:
    a = multivector(a, "Normalize")
    size = float(abs(a))
    if size == 0:
        raise OperandError("Normalize: the multivector has norm zero (a null vector cannot be normalised)")
    return simplify(a / size)


FUNCTIONS: dict[str, Builtin] = {
    "VecN3": Builtin(_vec, (3,)),
    "SphereN3": Builtin(_sphere, (2, 4)),
    "RotorN3": Builtin(_rotor, (4,)),
    "TranslatorN3": Builtin(_translator, (3,)),
    "DissectFirst": Builtin(_dissect(0), (1,)),
    "DissectSecond": Builtin(_dissect(1), (1,)),
    "abs": Builtin(_abs, (1,)),
    "sqrt": Builtin(_math("sqrt", math.sqrt, np.sqrt), (1,)),
    "exp": Builtin(_exp, (1,)),
    "sin": Builtin(_math("sin", math.sin, np.sin), (1,)),
    "cos": Builtin(_math("cos", math.cos, np.cos), (1,)),
    "tan": Builtin(_math("tan", math.tan, np.tan), (1,)),
    "asin": Builtin(_math("asin", math.asin, np.arcsin), (1,)),
    "acos": Builtin(_math("acos", math.acos, np.arccos), (1,)),
    "atan": Builtin(_math("atan", math.atan, np.arctan), (1,)),
    "atan2": Builtin(_math("atan2", math.atan2, np.arctan2), (2,)),
    "Scalar": Builtin(lambda a: simplify(multivector(a, "Scalar").grade(0)) if not is_symbolic(a) else a, (1,)),
    "Grade": Builtin(_grade, (2,)),
    "Normalize": Builtin(_normalize, (1,)),
    "Color": Builtin(_colour, (3, 4)),
}

#: functions the interpreter handles itself (they read or change its state)
SPECIAL = ("DefVarsN3", "SetMode", "_P")

