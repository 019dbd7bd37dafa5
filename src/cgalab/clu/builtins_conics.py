"""CLUCalc's built-ins of the conic space C2 (:data:`cgalab.algebra.C2`, the geometry in
:mod:`cgalab.clu.conics`), with CLUCalc 4.3's semantics (CLUParse's ``CLUCodeBase_GA.cpp``):

- ``DefVarsC2()`` (:func:`cgalab.clu.builtins_spaces.def_vars`): ``e1`` ... ``e6``, ``I`` = e1^...^e6 and ``id``
  are C2's from then on;
- ``VecC2(x, y)``, ``VecC2([x, y])``: the point (x, y); ``VecC2(X)`` of an E3, P3 or N3 point (its x and y) or of
  a C2 value (as is); ``VecC2(M)`` of a 3x3 matrix: the conic p^T M p = 0 (its upper triangle); ``VecC2(k)`` of
  a whole number k: mouse object k's (x, y) (CLUCalc reads the mouse's x and -z there; cgalab's mouse objects
  move in x and y, as ``VecE3(k)``'s); ``VecC2(L)`` of a list of such: the list;
- ``RotorC2(a)``: R with R X ~R the point or conic X turned by a about the origin; ``ReflectorC2(a)``: V with
  V X ~V reflected in the line through the origin at the angle a;
- ``AnalyzeMV(X)``: what the C2 blade X represents in the representation in effect, CLUCalc's list: ["point",
  ["pos", P]], ["pointset", ["pos", [P, ...]]], ["ellipse" | "hyperbola" | "line_pair", ["pos", centre],
  ["dir1", a], ["dir2", b]], ["line_pair_parallel", ["mag", m], ["pos1", P1], ["pos2", P2], ["dir", d]] (m half
  the lines' distance, negative where they are imaginary), ["line", ["mag", 100], ["pos", P], ["dir", d]],
  ["dir_1d", ["mag", m], ["dir", d]], ["space" | "scalar", ["value", v]] or ["unknown"], positions and
  directions as E3 vectors; cgalab adds ["parabola", ["pos", vertex], ["dir1", u], ["dir2", d]] (the points
  vertex + s u + s^2 d), which CLUCalc misreads. ``AnalyzeMV(X, 1)`` also draws X. Only C2 values are analysed
  yet (CLUCalc's analyses of E3, P3 and N3 values are not);
- ``FindAllDegConics(A, B)``: the real degenerate conics of the pencil of two conics (both vectors, or both
  5-blades: then the list holds 5-blades), each scaled to a largest matrix entry of 1;
- ``DegConic(C)``: [D, d]: the degenerate conic D nearest C in CLUCalc's sense (C's constant term shifted by d'
  so that the conic passes through its own centre, or for a parabola or parallel lines so that the pair meets
  in one line), d = |d'|; D in C's representation (CLUCalc returns a vector in both).

Drawing a C2 value with ``:`` is the scene's (:mod:`cgalab.clu.scene`): CLUCalc's C2 filter reads it as OPNS
unless the script said ``:IPNS``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from cgalab.algebra import C2, G3, MultiVector
from cgalab.algebra.numeric import is_symbolic
from cgalab.clu import conics
from cgalab.clu.builtins_matrices import Matrix
from cgalab.clu.builtins_session import number as scalar
from cgalab.clu.builtins_spaces import euclidean
from cgalab.clu.scene import State
from cgalab.clu.values import OperandError, describe, is_number


def representation(draws: list[Any]) -> str:
    """The representation C2 values are read in after the draws log ``draws``: the last ``:IPNS``/``:OPNS``
    (a :class:`~cgalab.clu.scene.State` with ``representation``), else OPNS, CLUCalc's default for C2."""
    for entry in reversed(draws):
        value = getattr(entry, "value", None)
        if isinstance(value, State) and "representation" in value.changes:
            return str(value.changes["representation"])
    return conics.DEFAULT_REPRESENTATION


# ------------------------------------------------------------------------------------------------ VecC2
def _matrix(x: Any) -> np.ndarray | None:
    """A 3x3 CLUScript matrix's entries, or None where ``x`` is no matrix."""
    if not isinstance(x, Matrix):
        return None
    array = x.array
    if array.shape != (3, 3):
        raise OperandError(f"VecC2 of a matrix needs a 3x3 matrix, got {array.shape[0]} x {array.shape[1]}")
    return array


def _cast(x: Any) -> MultiVector:
    """VecC2(X) of one value: a C2 value as is, a 3x3 matrix's conic, a point of another space."""
    if isinstance(x, MultiVector) and x.algebra is C2:
        return x
    matrix = _matrix(x)
    if matrix is not None:
        return conics.from_matrix(matrix)
    if not isinstance(x, MultiVector):
        raise OperandError(f"VecC2 needs numbers x, y, a point, a 3x3 matrix or a list, got {describe(x)}")
    xyz = euclidean(x, "VecC2")
    return conics.point(float(xyz[0]), float(xyz[1]))


def vec_c2(*args: Any, mouse: dict[int, Any] | None = None) -> Any:
    """VecC2(x, y), VecC2([x, y]), VecC2(X), VecC2(M), VecC2(k), VecC2(list): see the module."""
    if len(args) == 2:
        x, y = (scalar(a, "VecC2's coordinate") for a in args)
        return conics.point(x, y)
    (x,) = args
    if isinstance(x, list):
        if x and all(is_number(v) for v in x):
            if len(x) not in (1, 2):
                raise OperandError(f"VecC2 takes 2 coordinates, got {len(x)}")
            return vec_c2(*x, mouse=mouse)
        return [vec_c2(item, mouse=mouse) for item in x]
    if is_number(x):
        k = scalar(x, "VecC2")
        if is_symbolic(k) or not (float(k).is_integer() and 0 <= k <= 9):
            raise OperandError(f"VecC2(k) of one number is the position of mouse object k = 0 .. 9, got {k}")
        position = (mouse or {}).get(int(k)) or (0.0, 0.0, 0.0)
        return conics.point(float(position[0]), float(position[1]))
    return _cast(x)


# ------------------------------------------------------------------------------------------------ versors
def _angle(a: Any, name: str) -> float:
    angle = scalar(a, f"{name}'s angle")
    if is_symbolic(angle):
        raise OperandError(f"{name} needs a number, not a value that depends on the inputs")
    return float(angle)


def rotor_c2(angle: Any) -> MultiVector:
    """RotorC2(a): the rotor turning the plane by a about the origin (:func:`cgalab.clu.conics.rotor`)."""
    return conics.rotor(_angle(angle, "RotorC2")).prune(1e-15)


def reflector_c2(angle: Any) -> MultiVector:
    """ReflectorC2(a): the versor reflecting the plane in the line at the angle a (:func:`conics.reflector`)."""
    return conics.reflector(_angle(angle, "ReflectorC2")).prune(1e-15)


# ------------------------------------------------------------------------------------------------ analysis
def _c2(x: Any, name: str) -> MultiVector:
    if not isinstance(x, MultiVector) or x.algebra is not C2 or x.batch_shape != ():
        raise OperandError(
            f"{name} reads a multivector of C2, the conic space (VecC2, DefVarsC2), got "
            f"{describe(x)}"
            + ("" if not isinstance(x, MultiVector) else f" of {x.algebra.name} (only C2's analysis is supported yet)")
        )
    if is_symbolic(x.values):
        raise OperandError(f"{name} needs numbers, not a value that depends on the inputs")
    return x


def _e3(p: Any) -> MultiVector:
    return G3.vector(np.array([float(p[0]), float(p[1]), 0.0]))


def _pair(name: str, value: Any) -> list[Any]:
    return [name, value]


def analysis(found: conics.Conic) -> list[Any]:
    """CLUCalc's AnalyzeMV list of what a C2 blade represents (see the module)."""
    kind = found.kind
    if kind == "point":
        return ["point", _pair("pos", _e3(found.center))]
    if kind == "points":
        return ["pointset", _pair("pos", [_e3(p) for p in found.points])]
    if kind in ("ellipse", "hyperbola", "parabola"):
        a, b = found.axes
        return [kind, _pair("pos", _e3(found.center)), _pair("dir1", _e3(a)), _pair("dir2", _e3(b))]
    if kind == "line_pair":
        first, second = found.directions
        return ["line_pair", _pair("pos", _e3(found.center)), _pair("dir1", _e3(first)), _pair("dir2", _e3(second))]
    if kind == "parallel_lines":
        supports = found.supports if len(found.supports) == 2 else found.supports * 2
        half = float(np.linalg.norm(supports[0] - supports[1])) / 2
        return [
            "line_pair_parallel",
            _pair("mag", half if found.real else -half),
            _pair("pos1", _e3(supports[0])),
            _pair("pos2", _e3(supports[1])),
            _pair("dir", _e3(found.directions[0])),
        ]
    if kind == "line":
        return [
            "line",
            _pair("mag", 100.0),
            _pair("pos", _e3(found.supports[0])),
            _pair("dir", _e3(found.directions[0])),
        ]
    if kind == "direction":
        d = found.directions[0]
        return ["dir_1d", _pair("mag", float(np.linalg.norm(d))), _pair("dir", _e3(d))]
    if kind in ("space", "scalar"):
        return [kind, _pair("value", 0.0 if found.value is None else float(found.value))]
    return ["unknown"]


def analyze_mv(session: Any, x: Any, draw: Any = 0.0) -> list[Any]:
    """AnalyzeMV(X[, draw]): the analysis of the C2 blade X in the representation in effect (see the module);
    with draw = 1, X is drawn too."""
    x = _c2(x, "AnalyzeMV")
    reading = representation(session._log())
    if scalar(draw, "AnalyzeMV's draw flag"):
        session._draw(x, "AnalyzeMV")
    return analysis(conics.read(x, reading))


def _conic_vector(x: Any, name: str, which: str) -> tuple[MultiVector, bool]:
    """The conic of a C2 vector (IPNS) or 5-blade (OPNS, its dual), and whether it was the 5-blade."""
    x = _c2(x, name)
    grades = conics.grades(x)
    if grades == {1}:
        return x.grade(1), False
    if grades == {5}:
        return x.grade(5).dual(), True
    raise OperandError(f"{name}: the {which} multivector is no conic (a C2 vector or 5-blade), got {describe(x)}")


def find_all_deg_conics(a: Any, b: Any) -> list[MultiVector]:
    """FindAllDegConics(A, B): the real degenerate conics of the pencil of A and B (see the module)."""
    first, five = _conic_vector(a, "FindAllDegConics", "first")
    second, five_too = _conic_vector(b, "FindAllDegConics", "second")
    if five != five_too:
        raise OperandError("FindAllDegConics needs two vectors or two 5-blades, got one of each")
    members = conics.degenerate_members(conics.to_matrix(first), conics.to_matrix(second))
    found = [conics.from_matrix(m) for m in members]
    return [m.undual() for m in found] if five else found


def deg_conic(c: Any) -> list[Any]:
    """DegConic(C): [the nearest degenerate conic, the shift of its constant term] (see the module)."""
    vector, five = _conic_vector(c, "DegConic", "given")
    m = conics.to_matrix(vector)
    a, b, const = m[:2, :2], m[:2, 2], float(m[2, 2])
    w, v = np.linalg.eigh(a)
    top = float(np.max(np.abs(w))) if w.size else 0.0
    keep = np.abs(w) > conics.TOL * max(top, float(np.max(np.abs(m))))
    along = v.T @ b  # b in A's eigenbasis
    value = const - float(np.sum(along[keep] ** 2 / w[keep]))  # c - b^T A^+ b: the constant term's excess
    degenerate = m.copy()
    degenerate[2, 2] -= value
    result = conics.from_matrix(degenerate)
    return [result.undual() if five else result, abs(value) if math.isfinite(value) else 0.0]
