"""CLUScript's predefined names and built-in functions: one table, :data:`FUNCTIONS` (name -> :class:`Builtin`).

Constants (:data:`CONSTANTS`): the names of N3 (CLUCalc's ``DefVarsN3()``, the default): ``e1 e2 e3 e0 einf``
(also ``e``, ``n``, ``ni`` for einf, ``nb``, ``no`` for e0), ``ep em`` (e+ and e-, with einf = e- + e+ and e0 =
(e- - e+)/2, eq. 2.14), ``I`` (the pseudoscalar), ``id`` (1); ``DefVarsE3()`` and ``DefVarsP3()`` switch e1, e2,
... to E3's and P3's (:mod:`cgalab.clu.builtins_spaces`). ``Pi``, ``RadPerDeg``; CLUCalc's colours with their
values (``Red``, ``MRed`` (0.6), ``DRed`` (0.3) ... ``Orange`` (1, 0.7, 0), ``Alpha``/``MAlpha``/``DAlpha``: alpha
-0.2, -0.4, -0.7, to be added to a colour; cgalab's ``Gray``/``Grey`` too) and ``Color(r, g, b[, a])``; the
modes ``IPNS``, ``OPNS``, ``N3_IPNS``, ``N3_OPNS``, ``N3_SOLID``, ``N3_WIRE``, ``N3_SHOW_IMAG``, ``N3_HIDE_IMAG``
(:class:`~cgalab.clu.values.Mode`) and ``E3_DRAW_VEC_AS_LINE/ARROW/POINT``, ``E3_DRAW_PLANE_AS_DISK/RECT``,
``DRAW_POINT_AS_DOT/SPHERE`` (:class:`~cgalab.clu.scene.DrawMode`, drawn with ``:``); CLUCalc's numbers
``MVOP_GEO`` ... ``MVOP_INVOLUTE``, ``GA_E3`` ``GA_P3`` ``GA_N3`` ``GA_C2``, ``POINTS`` ``CONNECTED``, the
``FONT_...`` names and ``LinkData``. (``ExecMode``, the ``EM_`` flags, ``Time``, ``dTime``, ``ToolName``, ``true``
and ``false`` are the run's, :mod:`cgalab.clu.events`.)

The functions, by concern (each module states the CLUCalc semantics it follows):

- N3's constructors here: ``VecN3``, ``SphereN3(x, y, z, r)`` or ``SphereN3(P, r)`` (eq. 2.24), ``RotorN3(x, y, z,
  angle)`` (right-handed about the axis through the origin), ``TranslatorN3(x, y, z)`` (eq. 2.38),
  ``DissectFirst(*Pp)``/``DissectSecond(*Pp)`` (the points of the point pair Pp, eq. 6.11, in the order of
  ``cga.dissect(Pp)``), ``abs`` (of a number, or the norm sqrt(|<A ~A>_0|)), ``sqrt exp sin cos tan asin acos atan
  atan2`` (``exp`` of a multivector is the versor exponential; of a list or a matrix, every one of them entry by
  entry; ``atan(y, x)`` is atan2), ``Scalar``, ``Grade(A, k)``, ``Normalize(A)``, ``Color(r, g, b[, a])`` (the
  components as given, clamped to [0, 1] only when drawn) and ``Color(P)``;
- the spaces (:mod:`~cgalab.clu.builtins_spaces`): ``DefVarsE3``, ``DefVarsP3``, ``VecE3``, ``RotorE3``,
  ``VecP3``, ``DirVecP3``, ``AffineVecP3``, ``RotorP3``, ``DirVecN3``, ``DilatorN3``; the conic space C2
  (:mod:`~cgalab.clu.builtins_conics`): ``DefVarsC2``, ``VecC2``, ``RotorC2``, ``ReflectorC2``, ``AnalyzeMV``,
  ``FindAllDegConics``, ``DegConic``;
- lists, strings and numbers (:mod:`~cgalab.clu.builtins_lists`); matrices (:mod:`~cgalab.clu.builtins_matrices`);
  multivector operations (:mod:`~cgalab.clu.builtins_mv`); drawing (:mod:`~cgalab.clu.builtins_draw`); images
  (:mod:`~cgalab.clu.builtins_images`); data files next to the script (:mod:`~cgalab.clu.builtins_files`).

A name of CLUCalc's registry (:data:`CLUCALC_REGISTRY`) that is not implemented is in the table too: calling it
is the error "CLUCalc's X is not supported yet", with the nearest names that are (:func:`unknown_function` gives
the message for any other name). A built-in with ``needs_interpreter`` is called with the interpreter first (it
reads or changes the run's state, :mod:`cgalab.clu.builtins_session`).
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from cgalab import cga
from cgalab.algebra import CGA as CGA_ALGEBRA, MultiVector
from cgalab.algebra.exponential import exp as mv_exp
from cgalab.algebra.numeric import is_symbolic
from cgalab.clu import (
    builtins_conics as conics,
    builtins_draw as draw,
    builtins_files as files,
    builtins_images as images,
    builtins_lists as lists,
    builtins_matrices as matrices,
    builtins_mv as mv,
    builtins_session as session_builtins,
    builtins_spaces as spaces,
)
from cgalab.clu.builtins_session import is_interpreter, session_of, with_session
from cgalab.clu.builtins_spaces import SPACE_CONSTANTS
from cgalab.clu.limits import HeldList, HeldStr
from cgalab.clu.scene import DrawMode
from cgalab.clu.values import (
    Colour,
    Mode,
    OperandError,
    binary,
    describe,
    integer,
    multivector,
    scalar,
    simplify,
)


def _colours() -> dict[str, Colour]:
    """CLUCalc 4.3's colours (CLUParse's DefineColor): full, M (0.6) and D (0.3) shades, the Alpha offsets."""
    full = {
        "Red": (1, 0, 0),
        "Green": (0, 1, 0),
        "Blue": (0, 0, 1),
        "Cyan": (0, 1, 1),
        "Yellow": (1, 1, 0),
        "Magenta": (1, 0, 1),
    }
    colours = {name: Colour(*rgb) for name, rgb in full.items()}
    for prefix, level in (("M", 0.6), ("D", 0.3)):
        colours.update({prefix + name: Colour(*(level * c for c in rgb)) for name, rgb in full.items()})
        colours[prefix + "Gray"] = colours[prefix + "White"] = Colour(level, level, level)
    colours.update(
        Orange=Colour(1, 0.7, 0),
        MOrange=Colour(0.6, 0.1, 0),
        DOrange=Colour(0.3, 0.1, 0),
        White=Colour(1, 1, 1),
        Black=Colour(0, 0, 0),
        Gray=Colour(0.5, 0.5, 0.5),
        Grey=Colour(0.5, 0.5, 0.5),
        Alpha=Colour(0, 0, 0, -0.2),
        MAlpha=Colour(0, 0, 0, -0.4),
        DAlpha=Colour(0, 0, 0, -0.7),
    )
    return colours


COLOURS = _colours()

MODES = {
    "IPNS": Mode("IPNS"),
    "OPNS": Mode("OPNS"),
    "N3_IPNS": Mode("IPNS", "N3"),
    "N3_OPNS": Mode("OPNS", "N3"),
    "N3_SOLID": Mode("SOLID", "N3"),
    "N3_WIRE": Mode("WIRE", "N3"),
    "N3_SHOW_IMAG": Mode("SHOW_IMAG", "N3"),
    "N3_HIDE_IMAG": Mode("HIDE_IMAG", "N3"),
}

#: the drawing modes that the scene reads (drawn with ``:``)
DRAW_MODES = {
    "E3_DRAW_VEC_AS_LINE": DrawMode("E3_DRAW_VEC_AS_LINE", "e3_vector", "line"),
    "E3_DRAW_VEC_AS_ARROW": DrawMode("E3_DRAW_VEC_AS_ARROW", "e3_vector", "arrow"),
    "E3_DRAW_VEC_AS_POINT": DrawMode("E3_DRAW_VEC_AS_POINT", "e3_vector", "point"),
    "E3_DRAW_PLANE_AS_DISK": DrawMode("E3_DRAW_PLANE_AS_DISK", "e3_plane", "disk"),
    "E3_DRAW_PLANE_AS_RECT": DrawMode("E3_DRAW_PLANE_AS_RECT", "e3_plane", "rect"),
    "DRAW_POINT_AS_DOT": DrawMode("DRAW_POINT_AS_DOT", "point_as", "dot"),
    "DRAW_POINT_AS_SPHERE": DrawMode("DRAW_POINT_AS_SPHERE", "point_as", "sphere"),
}

#: CLUCalc's numeric constants (CLUParse's DefineInt; the ``GA_`` ids of its algebras, its font ids)
NUMBERS = {
    "MVOP_GEO": 0.0,
    "MVOP_INNER": 1.0,
    "MVOP_OUTER": 2.0,
    "MVOP_ADD": 3.0,
    "MVOP_SUB": 4.0,
    "MVOP_DUAL": 5.0,
    "MVOP_REVERSE": 6.0,
    "MVOP_INVOLUTE": 7.0,
    "MVOP_GP": 0.0,  # MVOP_GP: an older CLUCalc's name, in its scripts
    "GA_P3": 2.0,
    "GA_E3": 3.0,
    "GA_N3": 5.0,
    "GA_C2": 6.0,
    "POINTS": 1.0,
    "CONNECTED": 2.0,
    **{
        name: float(k)
        for k, name in enumerate(
            (
                "FONT_FixedSys_Std_9",
                "FONT_FixedSys_Bold_9",
                "FONT_Times_Std_12",
                "FONT_Sylfaen_Bold_24",
                "FONT_Symbol_Std_12",
                "FONT_Symbol_Bold_12",
                "FONT_Symbol_Std_24",
                "FONT_T2_Std_12",
                "FONT_T2_Std_24",
            )
        )
    },
}


def _constants() -> dict[str, Any]:
    values: dict[str, Any] = dict(SPACE_CONSTANTS["N3"])
    values.update(Pi=math.pi, RadPerDeg=math.pi / 180, LinkData=HeldStr("None"))
    values.update(COLOURS)
    values.update(MODES)
    values.update(DRAW_MODES)
    values.update(NUMBERS)
    return values


CONSTANTS = _constants()


@dataclass(frozen=True)
class Builtin:
    """A built-in: ``function`` of the evaluated arguments, the numbers of arguments it takes (``arities``, a
    tuple or a range), and whether the interpreter passes itself first (``needs_interpreter``)."""

    function: Callable[..., Any]
    arities: Any  # tuple[int, ...] or range: the numbers of arguments it takes
    needs_interpreter: bool = False

    def describe_arity(self) -> str:
        arities = self.arities
        if isinstance(arities, range):
            if arities.stop > 100:
                return f"{arities.start} or more arguments"
            if len(arities) > 3:
                return f"{arities.start} to {arities.stop - 1} arguments"
            arities = tuple(arities)
        if len(arities) == 1:
            n = arities[0]
            return f"{n} argument{'s' * (n != 1)}"
        return " or ".join(map(str, arities)) + " arguments"


def _numbers(args: tuple[Any, ...], name: str) -> list[float]:
    return [scalar(a, f"{name}'s argument") for a in args]


def _sphere(*args: Any) -> MultiVector:
    """S = P - r^2/2 einf (eq. 2.24), P the centre: a conformal point (an E3 or P3 point is cast to one), or three
    coordinates."""
    if len(args) == 2:
        center = args[0]
        if isinstance(center, MultiVector) and center.algebra is not CGA_ALGEBRA:
            center = cga.point(spaces.euclidean(center, "SphereN3's centre"))
        center = multivector(center, "SphereN3's centre")
        if not center.grades <= {1}:
            raise OperandError(f"SphereN3's centre must be a point, got {describe(center)}")
        center = center if is_symbolic(center.values) else center / center["e0"]
        r = scalar(args[1], "SphereN3's radius")
    else:
        x, y, z, r = _numbers(args, "SphereN3")
        center = cga.point(np.array([x, y, z], dtype=object if any(is_symbolic(v) for v in (x, y, z)) else float))
    return center - 0.5 * r * r * cga.einf


def _rotor(*args: Any) -> MultiVector:
    """RotorN3(x, y, z, angle), or RotorN3(A, angle) with A a vector (E3's, or an N3 point: its e1, e2, e3 part)
    as the axis, as CLUCalc's RotorN3Func takes it (CLUCodeBase_GA.cpp; its form with a plane, a bivector A, is
    not supported yet)."""
    if len(args) == 2 and isinstance(args[0], MultiVector):
        axis, (angle,) = args[0], _numbers(args[1:], "RotorN3")
        if axis.grades - {1}:
            raise OperandError(
                f"RotorN3(A, angle) takes a vector A as the axis (a plane A is not supported yet), got {describe(axis)}"
            )
        args = (*(float(axis[name]) if name in axis.type.names else 0.0 for name in ("e1", "e2", "e3")), angle)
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
    """abs of a number, the norm of a multivector, element-wise of a list (CLUCalc's)."""
    if isinstance(a, list):
        return HeldList([_abs(v) for v in a])
    if hasattr(a, "array") and hasattr(a, "map"):  # a Matrix: entry by entry (CLUCalc's AbsComps)
        return a.map(abs)
    if isinstance(a, float) or is_symbolic(a):
        return abs(a)
    return simplify(abs(multivector(a, "abs")))


def _math(name: str, function: Callable[..., float], ufunc: Any) -> Callable[..., Any]:
    """A function of numbers; on numbers that depend on the inputs (compiling), the NumPy ufunc (a graph node).
    Of a list, the list of its entries' values (nested lists too); of a matrix, the matrix of its entries'
    (CLUCalc's sqrt, exp, log, sin ... atan of a list or a matrix: CLUCodeBase_Math.cpp recurses into lists and
    applies the function to each matrix component; atan2's either argument may be the list)."""

    def apply(*args: Any) -> Any:
        for k, arg in enumerate(args):
            if isinstance(arg, list):
                return HeldList([apply(*args[:k], entry, *args[k + 1 :]) for entry in arg])
            if len(args) == 1 and hasattr(arg, "array") and hasattr(arg, "map"):  # a Matrix
                return arg.map(lambda v: apply(float(v)))
        values = _numbers(args, name)
        if any(is_symbolic(v) for v in values):
            return ufunc(*values)
        try:
            result = function(*values)
        except (ValueError, OverflowError):
            raise OperandError(f"{name}({', '.join(f'{v:g}' for v in values)}) is not defined") from None
        return float(result)

    return apply


#: CLUCalc's sensitivity (CLUCodeBase's m_fSensitivity): an argument this close outside a function's domain
#: is taken as the domain's end (sqrt of -1e-13 is 0, asin of 1 + 1e-13 is Pi/2: CLUCodeBase::IsInRange)
SENSITIVITY = 1e-12


def _near(x: float, low: float, high: float) -> float:
    if low - SENSITIVITY <= x < low:
        return low
    if high < x <= high + SENSITIVITY:
        return high
    return x


def _exp(a: Any) -> Any:
    """exp of a number, a list or a matrix (entry by entry, :func:`_math`), the versor exponential of a
    multivector."""
    if isinstance(a, float) or is_symbolic(a) or isinstance(a, list) or hasattr(a, "array"):
        return _math("exp", math.exp, np.exp)(a)
    return simplify(mv_exp(multivector(a, "exp")))


def _colour(*args: Any) -> Colour:
    """Color(r, g, b[, a]), its components as given (CLUCalc 4.3 keeps components outside [0, 1]: the clamping
    in CLUCodeBase::ColorFunc is commented out, and OpenGL clamps when it draws, as the scene does), or
    Color(P): the colour of a point's coordinates (an E3 vector, a P3 or N3 point)."""
    if len(args) == 1:
        if not isinstance(args[0], MultiVector):
            raise OperandError(f"Color(P) needs a point, got {describe(args[0])}")
        return Colour(*(float(v) for v in spaces.euclidean(args[0], "Color")))
    values = _numbers(args, "Color")
    if any(is_symbolic(v) for v in values):
        raise OperandError("Color needs numbers, not values that depend on the inputs")
    if not all(math.isfinite(v) for v in values):
        raise OperandError(f"Color needs finite components, got {', '.join(f'{v:g}' for v in values)}")
    return Colour(*values)


def _atan(*args: Any) -> Any:
    """atan(x), or atan(y, x) = atan2(y, x) (CLUCalc's two-argument atan: CLUCodeBase::Atan)."""
    if len(args) == 2:
        return _math("atan", math.atan2, np.arctan2)(*args)
    return _math("atan", math.atan, np.arctan)(*args)


def plot_surface(interpreter: Any, samples: list[list[Any]], scale: float) -> Any:
    """Plot's point surface over two ranges (the interpreter's Plot hands it its samples):
    :func:`cgalab.clu.builtins_draw.plot_surface` in the run's session."""
    return draw.plot_surface(session_of(interpreter), samples, scale)


def _grade(a: Any, k: Any) -> Any:
    return simplify(multivector(a, "Grade").grade(integer(k, "Grade's grade", 0, 5)))


def _normalize(a: Any) -> Any:
    a = multivector(a, "Normalize")
    size = float(abs(a))
    if size == 0:
        raise OperandError("Normalize: the multivector has norm zero (a null vector cannot be normalised)")
    return simplify(a / size)


def _ok(function: Callable[..., Any], name: str) -> Callable[..., Any]:
    """``function`` with NumPy's and Python's value errors (a singular matrix, a NaN where an integer is needed)
    as the :class:`OperandError` that names the built-in."""

    def call(*args: Any) -> Any:
        try:
            return function(*args)
        except (ValueError, OverflowError, np.linalg.LinAlgError) as error:
            raise OperandError(f"{name}: {error}") from None

    call.__doc__ = function.__doc__
    return call


def _pure(name: str, function: Callable[..., Any], arities: Any) -> Builtin:
    return Builtin(_ok(function, name), arities)


def _session(name: str, function: Callable[..., Any], arities: Any) -> Builtin:
    """A built-in of the run's session: ``function(session, *arguments)``."""
    return Builtin(_ok(with_session(name, function), name), arities, needs_interpreter=True)


def _mouse_aware(name: str, function: Callable[..., Any], arities: Any) -> Builtin:
    """VecE3/VecP3/VecN3/DirVecP3: ``function(*arguments, mouse=...)`` with the positions of the mouse objects
    (called without the interpreter first: with the mouse objects at rest)."""

    def call(*args: Any) -> Any:
        if args and is_interpreter(args[0]):
            return function(*args[1:], mouse=session_of(args[0]).mouse)
        return function(*args)

    return Builtin(_ok(call, name), arities, needs_interpreter=True)


ANY = range(0, 1 << 16)

FUNCTIONS: dict[str, Builtin] = {
    # N3 (CGA)
    "VecN3": _mouse_aware("VecN3", spaces.vec_n3, (1, 2, 3)),
    "SphereN3": _pure("SphereN3", _sphere, (2, 4)),
    "RotorN3": _pure("RotorN3", _rotor, (2, 4)),
    "TranslatorN3": _pure("TranslatorN3", _translator, (3,)),
    "DilatorN3": _pure("DilatorN3", spaces.dilator_n3, (1,)),
    "DirVecN3": _pure("DirVecN3", spaces.dir_vec_n3, (3,)),
    "DissectFirst": _pure("DissectFirst", _dissect(0), (1,)),
    "DissectSecond": _pure("DissectSecond", _dissect(1), (1,)),
    # E3 and P3
    "DefVarsE3": _session("DefVarsE3", spaces.def_vars("E3"), (0,)),
    "_ClearScriptList": _session("_ClearScriptList", session_builtins.clear_script_list, (0,)),
    "_AddScriptToList": _session("_AddScriptToList", session_builtins.add_script_to_list, (2,)),
    "DefVarsP3": _session("DefVarsP3", spaces.def_vars("P3"), (0,)),
    "DefVarsN3": _session("DefVarsN3", spaces.def_vars("N3"), (0,)),
    "VecE3": _mouse_aware("VecE3", spaces.vec_e3, (1, 2, 3)),
    "RotorE3": _pure("RotorE3", spaces.rotor_e3, (2, 4)),
    "VecP3": _mouse_aware("VecP3", spaces.vec_p3, (1, 2, 3, 4)),
    "DirVecP3": _mouse_aware("DirVecP3", spaces.dir_vec_p3, (1, 3)),
    "AffineVecP3": _pure("AffineVecP3", spaces.affine_vec_p3, range(1, 1 << 16)),
    "RotorP3": _pure("RotorP3", spaces.rotor_p3, (2, 4)),
    # C2, the conic space
    "DefVarsC2": _session("DefVarsC2", spaces.def_vars("C2"), (0,)),
    "VecC2": _mouse_aware("VecC2", conics.vec_c2, (1, 2)),
    "RotorC2": _pure("RotorC2", conics.rotor_c2, (1,)),
    "ReflectorC2": _pure("ReflectorC2", conics.reflector_c2, (1,)),
    "AnalyzeMV": _session("AnalyzeMV", conics.analyze_mv, (1, 2)),
    "FindAllDegConics": _pure("FindAllDegConics", conics.find_all_deg_conics, (2,)),
    "DegConic": _pure("DegConic", conics.deg_conic, (1,)),
    # numbers and functions of multivectors
    "abs": _pure("abs", _abs, (1,)),
    "sqrt": _pure("sqrt", _math("sqrt", lambda x: math.sqrt(_near(x, 0.0, math.inf)), np.sqrt), (1,)),
    "exp": _pure("exp", _exp, (1,)),
    "log": _pure("log", _math("log", math.log, np.log), (1,)),
    "sin": _pure("sin", _math("sin", math.sin, np.sin), (1,)),
    "cos": _pure("cos", _math("cos", math.cos, np.cos), (1,)),
    "tan": _pure("tan", _math("tan", math.tan, np.tan), (1,)),
    "asin": _pure("asin", _math("asin", lambda x: math.asin(_near(x, -1.0, 1.0)), np.arcsin), (1,)),
    "acos": _pure("acos", _math("acos", lambda x: math.acos(_near(x, -1.0, 1.0)), np.arccos), (1,)),
    "atan": _pure("atan", _atan, (1, 2)),
    "atan2": _pure("atan2", _math("atan2", math.atan2, np.arctan2), (2,)),
    "floor": _pure("floor", lists.elementwise("floor", math.floor), (1,)),
    "ceil": _pure("ceil", lists.elementwise("ceil", math.ceil), (1,)),
    "round": _pure("round", lists.rounded, (1, 2)),
    "sign": _pure("sign", lists.sign, (1,)),
    "pow": _pure("pow", lists.power, (2,)),
    "fact": _pure("fact", lists.factorial, (1,)),
    "Ran": _session("Ran", lists.ran, (0,)),
    "SetRanSeed": _session("SetRanSeed", lists.set_ran_seed, (1,)),
    "Gauss": _session("Gauss", lists.gauss, (0,)),
    "SetGaussPars": _session("SetGaussPars", lists.set_gauss_pars, (2,)),
    "Scalar": _pure("Scalar", lambda a: simplify(multivector(a, "Scalar").grade(0)) if not is_symbolic(a) else a, (1,)),
    "Grade": _pure("Grade", _grade, (2,)),
    "Normalize": _pure("Normalize", _normalize, (1,)),
    "Color": _pure("Color", _colour, (1, 3, 4)),
    "proj": _pure("proj", mv.proj, (2,)),
    "rej": _pure("rej", mv.rej, (2,)),
    "cp": _pure("cp", mv.commutator, (2,)),
    "acp": _pure("acp", mv.anticommutator, (2,)),
    "iprod": _pure("iprod", lambda a, b: binary(".", a, b), (2,)),
    "oprod": _pure("oprod", lambda a, b: binary("^", a, b), (2,)),
    "GradeList": _pure("GradeList", mv.grade_list, (1,)),
    "BladeIdxList": _pure("BladeIdxList", mv.blade_indices, (1,)),
    "MV2Mask": _pure("MV2Mask", mv.mask, (1,)),
    "FactorizeBlade": _pure("FactorizeBlade", mv.factorize_blade, (1,)),
    # lists and strings
    "Size": _pure("Size", lists.size, (1,)),
    "Len": _pure("Len", lists.length, (1,)),
    "List": _pure("List", lists.make_list, (1, 2)),
    "SubList": _pure("SubList", lists.sub_list, (2, 3)),
    "RemList": _pure("RemList", lists.rem_list, (2,)),
    "InsList": _session("InsList", lists.ins_list, (3,)),
    "sort": _session("sort", lists.sort_in_session, (1, 2, 3)),
    "PermIdxList": _session("PermIdxList", lists.perm_idx_list, (2,)),
    "CombIdxList": _session("CombIdxList", lists.comb_idx_list, (2,)),
    "sum": _pure("sum", lists.sum_list, (1,)),
    "sub": _pure("sub", mv.sub_list, (1,)),
    "prod": _pure("prod", lists.prod_list, (1,)),
    "min": _pure("min", lists.minimum, (1,)),
    "max": _pure("max", lists.maximum, (1,)),
    "argmin": _pure("argmin", lists.argmin, (1,)),
    "argmax": _pure("argmax", lists.argmax, (1,)),
    "argtrue": _pure("argtrue", lists.argtrue, (1, 2)),
    "Str": _pure("Str", lists.to_string, (1, 2)),
    "String": _pure("String", lists.to_string, (1, 2)),
    "Type": _pure("Type", lists.type_name, (1,)),
    # matrices
    "Matrix": _pure("Matrix", matrices.make_matrix, (1, 2)),
    "IdMatrix": _pure("IdMatrix", matrices.id_matrix, (1,)),
    "ReshapeMatrix": _pure("ReshapeMatrix", matrices.reshape_matrix, (3,)),
    "ResizeMatrix": _pure("ResizeMatrix", matrices.resize_matrix, (3,)),
    "AddRows": _pure("AddRows", matrices.add_rows, (2,)),
    "AddCols": _pure("AddCols", matrices.add_cols, (2,)),
    "GetRows": _pure("GetRows", matrices.get_rows, (3,)),
    "det": _pure("det", matrices.det, (1,)),
    "inv": _pure("inv", matrices.inverse, (1,)),
    "SVD": _pure("SVD", matrices.svd, (1,)),
    "Eigen": _pure("Eigen", matrices.eigen, (1,)),
    "EigenValues": _pure("EigenValues", matrices.eigen_values, (1,)),
    "DiagToRow": _pure("DiagToRow", matrices.diag_to_row, (1,)),
    "Diag2Row": _pure("Diag2Row", matrices.diag_to_row, (1,)),
    "RowToDiag": _pure("RowToDiag", matrices.row_to_diag, (1,)),
    "Row2Diag": _pure("Row2Diag", matrices.row_to_diag, (1,)),
    "MV2Matrix": _pure("MV2Matrix", matrices.mv_to_matrix, (1, 2)),
    "Matrix2MV": _pure("Matrix2MV", matrices.matrix_to_mv, (1, 2)),
    "GetMVProductMatrix": _pure("GetMVProductMatrix", matrices.mv_product_matrix, (2, 3, 4)),
    # drawing
    "DrawPoint": _session("DrawPoint", draw.draw_point, (1, 3)),
    "DrawLine": _session("DrawLine", draw.draw_line, (2, 6)),
    "DrawArrow": _session("DrawArrow", draw.draw_arrow, (2, 6)),
    "DrawPlane": _session("DrawPlane", draw.draw_plane, (3, 4, 9, 10)),
    "DrawBox": _session("DrawBox", draw.draw_box, (4, 5, 10)),
    "DrawTriangle": _session("DrawTriangle", draw.draw_triangle, (3, 9)),
    "DrawSphere": _session("DrawSphere", draw.draw_sphere, (2,)),
    "DrawCircle": _session("DrawCircle", draw.draw_circle, (3,)),
    "DrawCone": _session("DrawCone", draw.draw_cone, (3,)),
    "DrawCylinder": _session("DrawCylinder", draw.draw_cylinder, (3, 4, 5)),
    "DrawArc": _session("DrawArc", draw.draw_arc, (4, 5)),
    "DrawDisk": _session("DrawDisk", draw.draw_disk, (4, 5)),
    "DrawEllipse": _session("DrawEllipse", draw.draw_ellipse, (3,)),
    "DrawPointList": _session("DrawPointList", draw.draw_point_list, (1, 2, 3, 4, 5)),
    "Offset": _session("Offset", draw.offset, (2, 3)),
    "DrawCircleSurface": _session("DrawCircleSurface", draw.draw_circle_surface, (1, 2, 3)),
    "DrawPointSurface": _session("DrawPointSurface", draw.draw_point_surface, range(3, 10)),
    "DrawPointGrid": _session("DrawPointGrid", draw.draw_point_grid, range(3, 8)),
    "DrawText": _session("DrawText", draw.draw_text, (2, 4)),
    "DrawLatex": _session("DrawLatex", draw.draw_latex, (2, 3, 4, 5)),
    "SetLatexAlign": _session("SetLatexAlign", draw.set_latex_align, (2,)),
    "SetLatexMagStep": _session("SetLatexMagStep", draw.set_latex_mag_step, (1,)),
    "TranslateFrame": _session("TranslateFrame", draw.translate_frame, (1, 3)),
    "RotateFrame": _session("RotateFrame", draw.rotate_frame, (1,)),
    "PushFrame": _session("PushFrame", draw.push_frame, (0,)),
    "PopFrame": _session("PopFrame", draw.pop_frame, (0,)),
    "SetPointSize": _session("SetPointSize", draw.set_point_size, (1,)),
    "SetLineWidth": _session("SetLineWidth", draw.set_line_width, (1,)),
    "GetPointSize": _session("GetPointSize", draw.get_point_size, (0,)),
    "GetLineWidth": _session("GetLineWidth", draw.get_line_width, (0,)),
    "StartOverlay": _session("StartOverlay", draw.start_overlay, (0,)),
    "EndOverlay": _session("EndOverlay", draw.end_overlay, (0,)),
    **{name: _session(name, draw.recorded(name), arities) for name, arities in draw.SETTINGS.items()},
    # images
    "ReadImg": _session("ReadImg", images.read_img, (1,)),
    "DrawImg": _session("DrawImg", images.draw_img, (2, 4)),
    "SetImgPos": _session("SetImgPos", images.set_img_pos, (1, 3)),
    "SetImgAlign": _session("SetImgAlign", images.set_img_align, (2,)),
    "SetImgScale": _session("SetImgScale", images.set_img_scale, (1,)),
    "GetImgCoords": _session("GetImgCoords", images.get_img_coords, (1,)),
    "Image": _session("Image", images.new_image, (2, 3)),
    "CopyImg": _session("CopyImg", images.copy_img, (1,)),
    "ResizeImg": _session("ResizeImg", images.resize_img, (3,)),
    "ReshapeImg": _session("ReshapeImg", images.reshape_img, (3, 4)),
    "InsertImg": _session("InsertImg", images.insert_img, (4, 6)),
    "Img2Matrix": _session("Img2Matrix", images.img_to_matrix, (1, 2)),
    "Matrix2Img": _session("Matrix2Img", images.matrix_to_img, (1, 2)),
    "WriteImg": _session("WriteImg", images.write_img, (2,)),
    "GetLatexImg": _session("GetLatexImg", images.get_latex_img, (2,)),
    # data files next to the script (ReadVar: the interpreter, it stores into its second argument)
    "ReadData": _session("ReadData", files.read_data, (1, 2)),
    "WriteVar": _session("WriteVar", files.write_var, (2, 3)),
}

#: functions the interpreter handles itself (they read or change its state)
SPECIAL = ("SetMode", "_P")

#: CLUCalc 4.3's registry of built-in functions (CLUParse's AddFunc), 247 names
CLUCALC_REGISTRY = frozenset(
    """
AddCols AddFrameOrigin AddFrameRotor AddRows AffineVecP3 AnalyzeMV BladeIdxList Button CheckBox Choice Col2Sym
Color CombIdxList CopyImg DefVarsC2 DefVarsE3 DefVarsN3 DefVarsP3 DegConic Diag2Row DiagToRow DilatorN3 DirVecN3
DirVecP3 DrawArc DrawArrow DrawBox DrawCircle DrawCircleSurface DrawCone DrawCylinder DrawDisk DrawEllipse
DrawEllipsoid DrawIcosahedron DrawImg DrawLatex DrawLine DrawLineSurface DrawPlane DrawPoint DrawPointGrid
DrawPointList DrawPointSurface DrawQuantumFractal DrawSphere DrawText DrawTriangle EPCCVecN3 EPOp EPPrjVecN3ToE3
EPVecC2 EPVecN3 EPinv EPmul EPsqrt Eigen EigenValues EnableAbsTexCoords EnableAnimate EnableFog
EnableImgTransparency EnableLight EnableLightFixed EnableRenderLatex EnableSmoothLine EnableSmoothPoint
EnableSmoothPolygon EndOverlay EndView FactorizeBlade FileChooser FindAllDegConics FindMainNRows GAOpTensor Gauss
GetImgCoords GetLatexImg GetLineWidth GetMVProductMatrix GetMouseMode GetMouseSens GetMouseValue GetPointSize
GetRows GetTime GradeList IdMatrix Image Img2Matrix Input InputText InsList InsertImg IsSmoothLine IsSmoothPoint
IsSmoothPolygon Latex Len List MV2Mask MV2Matrix MV2Tensor Matrix Matrix2Img Matrix2MV Mouse Offset OpenSP
PermIdxList Plot PopFrame PushFrame Ran ReadData ReadImg ReadMatrix ReadSP ReadText ReadVar ReadXML ReflectorC2
RemList Repeat ResetLight ReshapeImg ReshapeMatrix ResizeImg ResizeMatrix RotateFrame RotateImg RotateView
RotorC2 RotorE3 RotorN3 RotorP3 Row2Diag RowSpace RowToDiag SVD SaveScreen Scalar SetAmbientLight
SetAnimateTimeStep SetArrowShape SetEvalPrec SetFogColor SetFogDensity SetFont SetFontScale SetFrameOrigin
SetFrameRotor SetGaussPars SetImgAlign SetImgPos SetImgScale SetImgTransparentColor SetInfoText SetInfoWidth
SetLatexAlign SetLatexMagStep SetLightAmbientCol SetLightAttenuation SetLightDiffuseCol SetLightPos
SetLightSpecularCol SetLightSpotCutOff SetLightSpotDir SetLightSpotExp SetLineWidth SetMode SetMouseMode
SetMouseSens SetMouseValue SetPlotMode SetPointSize SetRanSeed SetTextPrec SetTextSize SetTexture
SetTextureRepeat SetViewAngle SetVisPrec SetVisWinSize ShowFile Size Slider SphereN3 StartOverlay StartView
Stepper Str String SubList Sym2Col Tensor Tensor2MV TransList TranslateFrame TranslateView TranslatorN3 Type VecC2
VecE3 VecN3 VecP3 WriteData WriteImg WriteSP WriteText WriteVar _AddScriptToList _ClearScriptList abs acos acp
arg argmax argmin argtrue asin atan ceil cos cp det exp fact floor inv iprod log max min oprod pow prod proj rej
round sign sin sort sqrt sub sum tan
""".split()
)

#: names the interpreter or its tools implement (cgalab.clu.interpreter, cgalab.clu.widgets)
ELSEWHERE = frozenset(
    (
        "SetMode",
        "Slider",
        "Stepper",
        "CheckBox",
        "Button",
        "Choice",
        "Input",
        "InputText",
        "Mouse",
        "GetMouseValue",
        "SetMouseMode",
        "GetMouseMode",
        "SetMouseSens",
        "GetMouseSens",
        "SetMouseValue",
        "ReadVar",
    )
)

#: why some of CLUCalc's functions are left out (the rest: not yet)
REASONS = {
    name: "it reads or writes files, ports or the screen, which a script may not"
    for name in (
        "ReadMatrix",
        "ReadText",
        "ReadXML",
        "WriteData",
        "WriteText",
        "OpenSP",
        "ReadSP",
        "WriteSP",
        "FileChooser",
        "ShowFile",
        "SaveScreen",
    )
}


def nearest(name: str, count: int = 3) -> list[str]:
    """The implemented names nearest to ``name`` (difflib's ratio; those that differ in case only first)."""
    known = sorted(n for n, b in FUNCTIONS.items() if not getattr(b.function, "unsupported", False))
    lower = {n.lower(): n for n in known}
    found = [lower[n] for n in difflib.get_close_matches(name.lower(), list(lower), n=count, cutoff=0.8)]
    for n in difflib.get_close_matches(name, known, n=count, cutoff=0.6):
        if n not in found:
            found.append(n)
    return found[:count]


def _suggest(name: str) -> str:
    found = nearest(name)
    return f" (did you mean {', '.join(found)}?)" if found else ""


def unknown_function(name: str) -> str:
    """The error for calling ``name`` that is no built-in: CLUCalc's functions that cgalab lacks say so."""
    if name in CLUCALC_REGISTRY:
        reason = REASONS.get(name)
        if reason:
            return f"CLUCalc's {name} is not supported: {reason}{_suggest(name)}"
        return f"CLUCalc's {name} is not supported yet{_suggest(name)}"
    return f"unknown function {name!r}{_suggest(name)}"


def _unsupported(name: str) -> Builtin:
    def refuse(*args: Any) -> Any:
        raise OperandError(unknown_function(name))

    refuse.unsupported = True  # type: ignore[attr-defined]  # a mark on the function, read where the known names are listed (getattr)
    return Builtin(refuse, ANY)


FUNCTIONS.update({name: _unsupported(name) for name in sorted(CLUCALC_REGISTRY - set(FUNCTIONS) - ELSEWHERE)})
