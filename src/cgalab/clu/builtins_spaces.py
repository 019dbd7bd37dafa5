"""CLUCalc's vector spaces: ``DefVarsE3()``, ``DefVarsP3()``, ``DefVarsN3()``, ``DefVarsC2()`` and the constructors
of each (C2's, the conic space's, in :mod:`cgalab.clu.builtins_conics`).

CLUCalc keeps its spaces side by side: ``VecE3`` makes a vector of E3 (cgalab's G3) whatever space is
current, ``VecN3`` a conformal point of N3 (CGA). ``DefVars...()`` only chooses what the names ``e1``, ``e2``,
``I``, ... mean from then on (:data:`SPACE_CONSTANTS`; CLUCalc deletes the other space's names, so ``einf`` is
unknown after ``DefVarsE3()``).

- E3 (G3): ``e1 e2 e3``, ``I`` = e1^e2^e3, ``id`` = 1.
- P3 (P3, e4^2 = 1 the homogeneous dimension; cgalab calls it ``e0``): ``e1 e2 e3 e4``, ``I``, ``id``.
- N3 (CGA): ``e1 e2 e3 e0 einf``, ``e``/``n``/``ni`` (einf), ``nb``/``no`` (e0), ``ep em``, ``I``, ``id``.
- C2 (C2, the conic space, :mod:`cgalab.clu.conics`): ``e1 e2 e3 e4 e5 e6``, ``I`` = e1^...^e6, ``id``.

Constructors (CLUCalc 4.3's semantics, angles in radians):

- ``VecE3(x, y[, z])``, ``VecE3([x, y, z])``, ``VecE3(X)`` (X of E3, P3 (x / x4), N3 (its Euclidean part divided by
  -X.einf) or C2 (a point's (x, y, 0))), ``VecE3(L)`` of a list of such (a list), ``VecE3(k)`` of a whole number
  k: the position of mouse object k, the origin until the viewer moves it.
- ``RotorE3(x, y, z, a)`` = cos(a/2) - sin(a/2) n I with n the unit axis (x, y, z): ``R * X * ~R`` turns X by a,
  right-handed about n; ``RotorE3(A, a)`` with A a vector (the axis) or a bivector (the plane).
- ``VecP3(x, y[, z[, w]])`` = x e1 + y e2 + z e3 + w e4 (w = 1 by default), ``VecP3(X)`` (from E3: w = 1; from N3:
  w = 1, or 0 for a direction), ``DirVecP3(x, y, z)`` (w = 0), ``AffineVecP3(X, ...)``: the list of the X / x4.
- ``RotorP3`` as ``RotorE3`` on P3's e1, e2, e3.
- ``VecN3(x, y[, z])``, ``VecN3(X)`` of an E3 or P3 vector, ``DirVecN3(x, y, z)`` = x e1 + y e2 + z e3,
  ``DilatorN3(r)`` = (1 + r)/2 + (1 - r)/2 einf^e0 (``D X ~D`` scales about the origin by r).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from cgalab import cga
from cgalab.algebra import C2, CGA, G3, P3, MultiVector
from cgalab.algebra.numeric import is_symbolic
from cgalab.clu import conics
from cgalab.clu.builtins_session import number as scalar
from cgalab.clu.values import OperandError, describe, is_number

E4 = P3.vector([0, 0, 0, 1])


def _n3_constants() -> dict[str, Any]:
    ep, em = 0.5 * cga.einf - cga.e0, 0.5 * cga.einf + cga.e0
    return {
        "e1": cga.e1,
        "e2": cga.e2,
        "e3": cga.e3,
        "e0": cga.e0,
        "einf": cga.einf,
        "e": cga.einf,
        "n": cga.einf,
        "ni": cga.einf,
        "nb": cga.e0,
        "no": cga.e0,
        "ep": ep,
        "em": em,
        "I": cga.I,
        "id": 1.0,
    }


#: what each space's names mean
SPACE_CONSTANTS: dict[str, dict[str, Any]] = {
    "N3": _n3_constants(),
    "E3": {"e1": G3.e1, "e2": G3.e2, "e3": G3.e3, "I": G3.I, "id": 1.0},
    "P3": {
        "e1": P3.vector([1, 0, 0, 0]),
        "e2": P3.vector([0, 1, 0, 0]),
        "e3": P3.vector([0, 0, 1, 0]),
        "e4": E4,
        "I": P3.I,
        "id": 1.0,
    },
    "C2": {**{name: C2.blade(name) for name in C2.vector_names}, "I": C2.I, "id": 1.0},
}
#: every name some space defines
SPACE_NAMES = frozenset(name for names in SPACE_CONSTANTS.values() for name in names)


def def_vars(space: str) -> Callable[..., None]:
    """The built-in ``DefVars{space}()``: from now on the names e1, e2, ..., I, id mean ``space``'s (the run's
    predefined names, which the interpreter looks up before the global constants)."""

    def define(session: Any) -> None:
        session.space = space
        predefined = getattr(session.interpreter, "predefined", None)
        if predefined is not None:
            for name in SPACE_NAMES:
                predefined.pop(name, None)
            predefined.update(SPACE_CONSTANTS[space])
        return None

    define.__doc__ = f"DefVars{space}(): the names e1, e2, ..., I, id mean {space}'s from now on."
    return define


def _coordinates(args: tuple[Any, ...], name: str) -> list[Any]:
    return [scalar(a, f"{name}'s coordinate") for a in args]


def _array(values: list[Any]) -> np.ndarray:
    return np.array(values, dtype=object if any(is_symbolic(v) for v in values) else float)


def _is_list(value: Any) -> bool:
    return isinstance(value, list)


def euclidean(x: Any, name: str) -> np.ndarray:
    """The Euclidean point or vector (x, y, z) of a value of any space, as CLUCalc casts to E3: an E3 vector's
    coefficients, a P3 vector divided by its e4 (as is where e4 = 0), an N3 vector's e1..e3 divided by -X.einf
    (as is where that is 0: a direction), a C2 point's (x, y, 0) (CLUCalc: what the C2 filter reads as a point;
    cgalab reads a C2 vector as a point whatever the representation)."""
    if isinstance(x, list) and len(x) in (2, 3) and all(is_number(v) for v in x):
        return np.array([*map(float, x), 0.0][:3])
    if not isinstance(x, MultiVector) or x.batch_shape != ():
        raise OperandError(f"{name} needs a vector of E3, P3, N3 or C2, got {describe(x)}")

    def coefficient(n: str) -> float:
        return float(x[n]) if n in x.type.names else 0.0

    xyz = np.array([coefficient("e1"), coefficient("e2"), coefficient("e3")])
    if x.algebra is G3:
        return xyz
    if x.algebra is P3:
        w = coefficient("e0")
        return xyz / w if w != 0 else xyz
    if x.algebra is CGA:
        weight = -float(x.hestenes_inner(cga.einf).scalar()) if x.grades & {1} else 0.0
        return xyz / weight if abs(weight) > 1e-12 else xyz
    if x.algebra is C2:
        found = conics.point_of(conics.to_matrix(x)) if conics.grades(x) <= {1} else conics.NOTHING
        if found.kind != "point":
            raise OperandError(f"{name} of a C2 value needs a point (VecC2(x, y)), got {describe(x)}")
        assert found.center is not None  # (a point fills its centre)
        return np.array([*found.center, 0.0])
    raise OperandError(f"{name} needs a vector of E3, P3, N3 or C2, got an element of {x.algebra.name}")


def _mouse(k: int, mouse: dict[int, Any] | None) -> np.ndarray:
    offset = (mouse or {}).get(k)
    return np.array(offset if offset is not None else (0.0, 0.0, 0.0), dtype=float)


def _vector_from(
    args: tuple[Any, ...],
    name: str,
    make: Any,
    convert: Any,
    lengths: tuple[int, ...],
    mouse: dict[int, Any] | None = None,
) -> Any:
    """The argument forms CLUCalc's VecE3/VecP3/VecN3 share: numbers, a list of numbers, a list of values (a
    list of vectors), a value of another space, a whole number (a mouse object's position)."""
    if len(args) == 1:
        (x,) = args
        if _is_list(x):
            if x and all(is_number(v) for v in x):  # the list's numbers as the arguments (one: a mouse object)
                if len(x) != 1 and len(x) not in lengths:
                    raise OperandError(f"{name} takes {' or '.join(map(str, lengths))} coordinates, got {len(x)}")
                return _vector_from(tuple(x), name, make, convert, lengths, mouse)
            return [_vector_from((item,), name, make, convert, lengths, mouse) for item in x]
        if is_number(x):
            k = scalar(x, name)
            if is_symbolic(k) or not (float(k).is_integer() and 0 <= k <= 9):
                raise OperandError(f"{name}(k) of one number is the position of mouse object k = 0 .. 9, got {k}")
            return make(list(_mouse(int(k), mouse)))
        return convert(x)
    return make(_coordinates(args, name))


def _e3(values: list[Any]) -> MultiVector:
    return G3.vector(_array([*values, 0.0][:3]))


def vec_e3(*args: Any, mouse: dict[int, Any] | None = None) -> Any:
    """VecE3(x, y[, z]), VecE3([x, y, z]), VecE3(X) of any space, VecE3(list), VecE3(k): see the module."""

    def convert(x: Any) -> MultiVector:
        if isinstance(x, MultiVector) and x.algebra is G3:
            return x
        return G3.vector(euclidean(x, "VecE3"))

    return _vector_from(args, "VecE3", _e3, convert, (2, 3), mouse)


def _p3(values: list[Any]) -> MultiVector:
    values = list(values)
    if len(values) == 2:
        values.append(0.0)
    if len(values) == 3:
        values.append(1.0)
    return P3.vector(_array(values))


def vec_p3(*args: Any, mouse: dict[int, Any] | None = None) -> Any:
    """VecP3(x, y[, z[, w]]) (w = 1 by default), VecP3(X) of E3 (w = 1) or N3 (w = 1, a direction w = 0)."""

    def convert(x: Any) -> MultiVector:
        if isinstance(x, MultiVector) and x.algebra is P3:
            return x
        if isinstance(x, MultiVector) and x.algebra is CGA and x.grades & {1}:
            weight = -float(x.hestenes_inner(cga.einf).scalar())
            return P3.vector(np.append(euclidean(x, "VecP3"), 1.0 if abs(weight) > 1e-12 else 0.0))
        return P3.vector(np.append(euclidean(x, "VecP3"), 1.0))

    return _vector_from(args, "VecP3", _p3, convert, (2, 3, 4), mouse)


def dir_vec_p3(*args: Any, mouse: dict[int, Any] | None = None) -> Any:
    """DirVecP3(x, y, z) = x e1 + y e2 + z e3 (a direction, e4 = 0); DirVecP3(X) of E3/N3/P3 or a list."""

    def make(values: list[Any]) -> MultiVector:
        return P3.vector(_array([*values, 0.0, 0.0][:3] + [0.0]))

    return _vector_from(args, "DirVecP3", make, lambda x: make(list(euclidean(x, "DirVecP3"))), (3,), mouse)


def affine_vec_p3(*args: Any) -> list[Any]:
    """AffineVecP3(X, ...): the list of the P3 vectors X / x4 (each as is where x4 = 0), as CLUCalc returns it;
    one list argument: its entries."""
    if len(args) == 1 and _is_list(args[0]):
        args = tuple(args[0])
    result = []
    for x in args:
        if not isinstance(x, MultiVector) or x.algebra is not P3:
            raise OperandError(f"AffineVecP3 needs P3 vectors, got {describe(x)}")
        w = float(x["e0"]) if "e0" in x.type.names else 0.0
        result.append(x / w if w != 0 else x)
    return result


def _rotor(algebra: Any, name: str, args: tuple[Any, ...]) -> MultiVector:
    """cos(a/2) - sin(a/2) U, U the unit rotation plane: n I for an axis n (in P3, n e1^e2^e3)."""
    spatial = G3.I if algebra is G3 else P3.blade("e1^e2^e3")
    if len(args) == 4:
        x, y, z, angle = (scalar(a, f"{name}'s argument") for a in args)
        size = math.sqrt(float(x * x + y * y + z * z)) if not any(is_symbolic(v) for v in (x, y, z)) else None
        if size == 0:
            raise OperandError(f"{name} needs a non-zero axis (x, y, z)")
        axis = algebra.vector(_array([x, y, z] + ([0.0] if algebra is P3 else [])))
        plane = axis * spatial / (size if size is not None else (x * x + y * y + z * z) ** 0.5)
    else:
        given, angle = args[0], scalar(args[1], f"{name}'s angle")
        if not isinstance(given, MultiVector):
            raise OperandError(f"{name}(A, angle) needs a vector or bivector A, got {describe(given)}")
        if given.algebra is not algebra:
            given = (
                G3.vector(euclidean(given, name))
                if algebra is G3
                else P3.vector(np.append(euclidean(given, name), 0.0))
            )
        if given.grade(2).coefficient_norm() > 0:  # CLUCalc: a bivector part means the plane
            plane = given.grade(2)
            size = math.sqrt(abs(float((plane * plane.reverse()).scalar())))
        else:
            xyz = np.array([float(given[n]) if n in given.type.names else 0.0 for n in ("e1", "e2", "e3")])
            size = float(np.linalg.norm(xyz))
            plane = algebra.vector(np.append(xyz, 0.0) if algebra is P3 else xyz) * spatial
        if size == 0:
            return algebra.scalar(1.0)
        plane = plane / size
    half = angle / 2
    cos, sin = (np.cos(half), np.sin(half)) if is_symbolic(half) else (math.cos(half), math.sin(half))
    return (cos - sin * plane).prune(1e-15) if not is_symbolic(half) else cos - sin * plane


def rotor_e3(*args: Any) -> MultiVector:
    """RotorE3(x, y, z, angle), RotorE3(A, angle): see the module."""
    return _rotor(G3, "RotorE3", args)


def rotor_p3(*args: Any) -> MultiVector:
    """RotorP3(x, y, z, angle), RotorP3(A, angle): RotorE3 on P3's e1, e2, e3."""
    return _rotor(P3, "RotorP3", args)


def vec_n3(*args: Any, mouse: dict[int, Any] | None = None) -> Any:
    """VecN3(x, y[, z]) the conformal point (eq. 2.20); VecN3(X) of an E3/P3 vector, a list, or mouse object k."""

    def make(values: list[Any]) -> MultiVector:
        return cga.point(_array([*values, 0.0][:3]))

    def convert(x: Any) -> MultiVector:
        if isinstance(x, MultiVector) and x.algebra is CGA:
            return x
        return cga.point(euclidean(x, "VecN3"))

    return _vector_from(args, "VecN3", make, convert, (2, 3), mouse)


def dir_vec_n3(*args: Any) -> MultiVector:
    """DirVecN3(x, y, z) = x e1 + y e2 + z e3 in N3 (no e0, einf part)."""
    x, y, z = _coordinates(args, "DirVecN3")
    return x * cga.e1 + y * cga.e2 + z * cga.e3


def dilator_n3(r: Any) -> MultiVector:
    """DilatorN3(r) = (1 + r)/2 + (1 - r)/2 einf^e0: ``D X ~D`` is X scaled by r about the origin (CLUCalc's
    unnormalised form, D ~D = r)."""
    r = scalar(r, "DilatorN3's factor")
    return (1 + r) / 2 + (1 - r) / 2 * (cga.einf ^ cga.e0)
