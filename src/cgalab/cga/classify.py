"""What a blade represents, and its Euclidean parameters (thesis sec. 2.8, 6.2.2, 6.3.4).

Every blade is analysed in its direct (OPNS) form X of grade k (a standard form is converted with
:func:`~cgalab.cga.direct` first). With einf the point at infinity, the families are (Dorst et al.,
*Geometric Algebra for Computer Science*, ch. 14):

* flats contain einf: X ^ einf = 0 and einf . X != 0 -- flat point (k = 2), line (3), plane (4);
* directions: X ^ einf = 0 and einf . X = 0 -- free vectors and bivectors times einf;
* rounds: X ^ einf != 0 and einf . X != 0, with squared radius rho^2 = <X Xhat>_0 / <(einf . X)^2>_0 -- point
  pair (2), circle (3), sphere (4); imaginary when rho^2 < 0 (a blade with X ^ einf != 0 but einf . X = 0 would
  be a round of infinite radius centred at infinity, e.g. the meet einf ^ e0 of concentric spheres: "none");
* tangents: rounds of zero radius -- a point (k = 1 or 4) or a tangent (k = 2, 3).

The centre of a round is the point X einf X (the thesis's P = Z einf Z of sec. 6.3.4); the two points of a point
pair are P = (-+ sqrt(X . X) + X) / (einf . X) (eq. 6.11), the first with the minus sign; the axis of a circle
is Z ^ einf for its standard form Z (eq. 6.31-6.32).

How it is read: one table, :data:`_GRADES` (by the grade of the direct form; :data:`_TABLE` by a blade's grade
and the form it is read in), names the kinds of each family and their readers. The readers compute, for every
entry and without a branch (so that they run as one compiled kernel per grade and form), typed records:
:class:`Norms` for the decisions and :class:`Round`, :class:`Flat`, :class:`Direction` for the parameters,
together a :class:`Measures`. :func:`classify` turns the norms into masks and merges each family's parameters
where its mask holds; :meth:`Classification.blade` rebuilds the entity from them by the table's builders.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np

from cgalab.algebra import CGA, MultiVector
from cgalab.algebra.forms import BOTH, DIRECT, STANDARD
from cgalab.algebra.numeric import as_float, divide, is_symbolic, isfinite, mask_nan, norm, where
from cgalab.cga import batch
from cgalab.cga.basis import TOLERANCE, coefficients, einf, euclidean_part, parameter, require_cga
from cgalab.cga.entities import reading
from cgalab.errors import DegenerateError, GradeError, ImaginaryError, ParameterError, batch_entries

KINDS = ("point", "sphere", "plane", "circle", "line", "point_pair", "flat_point", "tangent", "direction", "none")

_CODE = {kind: code for code, kind in enumerate(KINDS)}


@dataclass(frozen=True)
class Classification:
    """The result of :func:`classify`. Parameters that do not apply are None (NaN inside a mixed batch).

    Attributes
    ----------
    kind : str or ndarray of str
        One of :data:`KINDS`.
    real : bool or ndarray of bool
        False for imaginary spheres, circles and point pairs (negative squared radius) and for "none".
    representation : str
        The representation the blade was read in: "standard" (IPNS) or "direct" (OPNS).
    grade : int
        Grade of the blade as given.
    center : (..., 3)
        Centre of a round, location of a tangent, point or flat point.
    radius, radius_squared : (...)
        Radius sqrt(|rho^2|) and the signed rho^2 of a round.
    normal : (..., 3)
        Unit normal of a plane, of a circle's plane, of a tangent or direction bivector.
    distance : (...)
        Signed distance of a plane from the origin: the plane is x . normal = distance.
    direction : (..., 3)
        Unit direction of a line (from its first to its second point), of a point pair, a tangent, a direction.
    moment : (..., 3)
        Moment of a line, support x direction (Pluecker).
    support : (..., 3)
        Point of a line or plane closest to the origin.
    points : (..., 2, 3)
        The two points of a real point pair (eq. 6.11), NaN where imaginary.
    axis : MultiVector
        Axis of a circle as a direct line, Z ^ einf (eq. 6.31), carrying the direct form.
    """

    kind: Any
    real: Any
    representation: str
    grade: int
    center: Any = None
    radius: Any = None
    radius_squared: Any = None
    normal: Any = None
    distance: Any = None
    direction: Any = None
    moment: Any = None
    support: Any = None
    points: Any = None
    axis: Any = field(default=None, repr=False)

    def blade(self) -> MultiVector:
        """The entity rebuilt from its parameters, in the form it was read in (``representation``).

        Each kind is made by the equation of its parameters (the builders of :data:`_GRADES`): a sphere
        P - rho^2/2 einf (eq. 2.24, imaginary for rho^2 < 0), a plane n + d einf (eq. 2.26), a circle S ^ pi
        (eq. 2.28), a point pair S ^ L through its centre (eq. 2.33), a line P1 ^ P2 ^ einf (eq. 2.31), a flat
        point P ^ einf, tangents as rounds of radius zero (P ^ pi, P ^ L), directions u ^ einf and B ^ einf;
        a standard form is the dual of a direct one (Table 2.5). The result equals the classified blade up to a
        non-zero scalar factor and carries the form ``representation`` (a point or einf as a vector: both forms,
        eq. 2.20). A batch gives a batch, each entry by its kind.

        Raises :class:`~cgalab.errors.ParameterError` where the kind is "none" (nothing to rebuild).

        Examples
        --------
        >>> from cgalab.cga import line_through, sphere
        >>> classify(sphere([1, 2, 3], 2.0)).blade()     # P - r^2/2 einf (eq. 2.24)
        e1 + 2e2 + 3e3 + 5einf + e0 (standard form)
        >>> classify(line_through([0, 0, 0], [0, 0, 2])).blade()    # P1 ^ P2 ^ einf (eq. 2.31), up to scale
        e3^einf^e0 (direct form)
        """
        kinds = np.asarray(self.kind)
        if np.any(kinds == "none"):
            raise ParameterError("blade: the classified element is no entity (kind 'none')"
                                 f"{batch_entries(kinds == 'none')}; there are no parameters to rebuild it from")
        row = _TABLE[self.grade, self.representation]
        dense = None
        for kind in np.unique(kinds).tolist():
            entity, form = row.builders[kind](self)
            if form != self.representation:  # standard = dual(direct), direct = undual(standard)
                entity = entity.undual() if self.representation == DIRECT else entity.dual()
            values = entity.grade(self.grade).to_dense()
            dense = values if dense is None else np.where((kinds == kind)[..., None], values, dense)
        null_vector = self.grade == 1 and bool(np.all((kinds == "point") | (kinds == "direction")))
        return (CGA.from_dense(np.broadcast_to(dense, kinds.shape + dense.shape[-1:])).grade(self.grade)
                .with_form(BOTH if null_vector else self.representation))


def _round_center(x: MultiVector, k: int) -> MultiVector:
    """The vector part of X einf X for a k-blade X: the centre of a round, up to scale (sec. 6.3.4).

    With A = X einf (grades k - 1 and k + 1), <A X>_1 = <A>_{k-1} _| X + <A>_{k+1} |_ X, so only the vector
    part is ever computed.
    """
    a = x * einf
    return a.grade(k - 1).left_contraction(x) + a.grade(k + 1).right_contraction(x)


def _size(x: MultiVector) -> np.ndarray:
    """The scale that tolerances are relative to: the norm of each entry's coefficients."""
    return x.coefficient_norm()


def _unit(v: np.ndarray) -> np.ndarray:
    with np.errstate(all="ignore"):
        return divide(v, norm(v)[..., None])


def _normal_of_bivector(b: np.ndarray) -> np.ndarray:
    """Unit normal of a Euclidean bivector with coefficients (b12, b13, b23): its dual (b23, -b13, b12)."""
    return _unit(np.stack([b[..., 2], -b[..., 1], b[..., 0]], axis=-1))


def _pair_points(x: MultiVector) -> tuple[MultiVector, MultiVector, np.ndarray]:
    """Eq. 6.11 on a direct point pair x: the two points (normalised, NaN where imaginary) and whether real.

    With w = (einf . X)^-1, (-+ sqrt(X . X) + X) w has the vector part X |_ w -+ sqrt(X . X) w (a bivector
    times a vector is its right contraction plus a trivector), which is all that is computed.
    """
    square = as_float(x.scalar_product(x).scalar())  # X . X for a bivector
    v = einf | x
    vv = as_float(v.scalar_product(v).scalar())
    # X . X / (einf . X)^2 is the squared radius: a pair of (numerically) coincident points is real, not imaginary
    real = square >= -TOLERANCE * np.abs(vv)
    root = np.sqrt(where(square > 0, square, 0.0))
    with np.errstate(all="ignore"):
        w = v * divide(1.0, vv)  # (einf . X)^-1; infinite for a flat (einf . X = 0), masked by the caller
        middle = x.right_contraction(w)
        first, second = (p * divide(1.0, where(real, as_float(p["e0"]), np.nan))
                         for p in (middle - w * root, middle + w * root))
    return first, second, real


def _dissected(x: MultiVector) -> tuple[MultiVector, MultiVector, Any, Any]:
    """The kernel of :func:`dissect`: :func:`_pair_points`, and whether both points are finite (a flat point's
    second point is at infinity), one test per entry on the sum of their coefficients (a NaN or inf propagates)."""
    first, second, real = _pair_points(x)
    return first, second, real, isfinite(np.sum(first.values, axis=0) + np.sum(second.values, axis=0))


def _standard_dissected(x: MultiVector) -> tuple[MultiVector, MultiVector, Any, Any]:
    return _dissected(x.undual())


@dataclass(frozen=True)
class Norms:
    """The norms :func:`classify`'s decisions compare with its tolerance, for a direct form X of grade k.

    ``size`` |X|; ``with_inf`` |X ^ einf|, zero for flats and directions; ``contraction`` |einf . X|, zero for
    directions. For k = 2, 3 ``wedge`` |B ^ B| and ``two`` |B| of the 2-vector B (X, or its dual): B is a blade iff
    B ^ B = 0; vectors and 4-vectors of a 5D algebra always are blades, so for k = 1, 4 these are None.
    """

    size: Any
    with_inf: Any
    contraction: Any
    wedge: Any = None
    two: Any = None


@dataclass(frozen=True)
class Round:
    """The measures of a round (or a tangent, a round of radius zero) X of grade k, for every entry.

    ``center`` the point X einf X (sec. 6.3.4), ``radius_squared`` rho^2 = <X Xhat>_0 / <(einf . X)^2>_0, and by
    grade: a circle's (k = 3) ``normal``, the unit normal of its carrier plane (X ^ einf)* = n + d einf; a point
    pair's (k = 2) ``direction``, the unit -(einf . X) ^ einf, and its two points ``first``, ``second`` of
    eq. 6.11 with ``real`` where they exist.
    """

    center: Any
    radius_squared: Any
    normal: Any = None
    direction: Any = None
    first: Any = None
    second: Any = None
    real: Any = None

    def parameters(self) -> dict[str, Any]:
        """The :class:`Classification` fields: these, with radius = sqrt(|rho^2|) and points = (first, second)."""
        found = {"center": self.center, "radius_squared": self.radius_squared,
                 "radius": np.sqrt(np.abs(self.radius_squared)), "normal": self.normal, "direction": self.direction,
                 "points": None if self.first is None else np.stack([self.first, self.second], axis=-2)}
        return {name: value for name, value in found.items() if value is not None}


@dataclass(frozen=True)
class Flat:
    """The measures of a flat X of grade k (X ^ einf = 0), for every entry.

    A plane (k = 4): the unit ``normal`` n and ``distance`` d of its standard form X* = n + d einf (eq. 2.26); a line
    (k = 3): the unit ``direction`` u and ``moment`` m of X = u ^ einf ^ e0 + m* ^ einf (the e_i^einf^e0 and the
    dual e_jk^einf coefficients over |u|); a flat point (k = 2): its location ``center``, the e_i^einf coefficients
    over -<X>_{einf^e0}.
    """

    center: Any = None
    normal: Any = None
    distance: Any = None
    direction: Any = None
    moment: Any = None

    def parameters(self) -> dict[str, Any]:
        """The :class:`Classification` fields: these, with the support d n of a plane, u x m of a line."""
        if self.normal is not None:
            return {"normal": self.normal, "distance": self.distance, "support": self.normal * self.distance[..., None]}
        if self.direction is not None:
            return {"direction": self.direction, "moment": self.moment,
                    "support": np.cross(self.direction, self.moment)}
        return {} if self.center is None else {"center": self.center}


@dataclass(frozen=True)
class Direction:
    """The measures of a direction X (X ^ einf = 0 and einf . X = 0): for k = 2, X = u ^ einf and ``direction`` is
    the unit u; for k = 3, X = B ^ einf and ``normal`` is the unit normal of the Euclidean bivector B."""

    direction: Any = None
    normal: Any = None

    def parameters(self) -> dict[str, Any]:
        """The :class:`Classification` fields."""
        return {name: value for name, value in (("direction", self.direction), ("normal", self.normal))
                if value is not None}


@dataclass(frozen=True)
class Measures:
    """Everything :func:`classify` reads off a direct form of grade k: its norms and each family's measures,
    computed for every entry (the decisions choose afterwards)."""

    norms: Norms
    round: Round
    flat: Flat
    direction: Direction

    @staticmethod
    def of(outputs: dict[str, dict[str, Any]]) -> Measures:
        """The records from the output of :func:`_measures` (a dict per record: what the compiler returns)."""
        return Measures(Norms(**outputs["norms"]), Round(**outputs["round"]), Flat(**outputs["flat"]),
                        Direction(**outputs["direction"]))


def _fields(record: Any) -> dict[str, Any]:
    """The fields of a record that are computed (not None), as a dict: what a traced function may return."""
    return {f.name: getattr(record, f.name) for f in fields(record) if getattr(record, f.name) is not None}


def _read_norms(x: MultiVector, contraction: MultiVector, k: int) -> Norms:
    """The :class:`Norms` of a direct form x of grade k, with contraction = einf . x."""
    norms = Norms(_size(x), _size(x ^ einf), _size(contraction))
    if k in (2, 3):
        two = x if k == 2 else x.dual()
        norms = replace(norms, wedge=_size(two ^ two), two=_size(two))
    return norms


def _read_round(x: MultiVector, contraction: MultiVector, k: int) -> Round:
    """Centre X einf X (sec. 6.3.4) and rho^2 = <X Xhat>_0 / <(einf . X)^2>_0 of a direct round x of grade k."""
    center = _round_center(x, k)
    return Round(divide(euclidean_part(center), as_float(center["e0"])[..., None]),
                 divide(as_float(x.scalar_product(x.involution()).scalar()),
                        as_float(contraction.scalar_product(contraction).scalar())))


def _read_circle(x: MultiVector, contraction: MultiVector) -> Round:
    """:func:`_read_round`, and the unit normal n of the circle's carrier plane (X ^ einf)* = n + d einf."""
    return replace(_read_round(x, contraction, 3), normal=_unit(euclidean_part((x ^ einf).dual())))


def _read_point_pair(x: MultiVector, contraction: MultiVector) -> Round:
    """:func:`_read_round`, the unit direction -(einf . X) ^ einf and the two points of eq. 6.11."""
    first, second, real = _pair_points(x)
    return replace(_read_round(x, contraction, 2),
                   direction=_unit(coefficients(-(contraction ^ einf), ("e1^einf", "e2^einf", "e3^einf"))),
                   first=euclidean_part(first), second=euclidean_part(second), real=real)


def _read_plane(x: MultiVector) -> Flat:
    """Normal n / |n| and distance d / |n| of the standard form X* = n + d einf of a direct plane x (eq. 2.26)."""
    dual_plane = x.dual()
    n = euclidean_part(dual_plane)
    length = norm(n)[..., None]
    return Flat(normal=divide(n, length), distance=divide(as_float(dual_plane["einf"]), length[..., 0]))


def _read_line(x: MultiVector) -> Flat:
    """Direction u / |u| and moment m / |u| of a direct line X = u ^ einf ^ e0 + m* ^ einf (Pluecker, eq. 3.27)."""
    d = coefficients(x, ("e1^einf^e0", "e2^einf^e0", "e3^einf^e0"))
    moment = coefficients(x, ("e2^e3^einf", "e1^e3^einf", "e1^e2^einf")) * np.array([1.0, -1.0, 1.0])
    length = norm(d)[..., None]
    return Flat(direction=divide(d, length), moment=divide(moment, length))


def _read_flat_point(x: MultiVector) -> Flat:
    """The location of a flat point X = P ^ einf: its e_i^einf coefficients over -<X>_{einf^e0}."""
    return Flat(center=divide(coefficients(x, ("e1^einf", "e2^einf", "e3^einf")), -as_float(x["einf^e0"])[..., None]))


def _read_vector_direction(x: MultiVector) -> Direction:
    """The unit u of a free vector X = u ^ einf."""
    return Direction(direction=_unit(coefficients(x, ("e1^einf", "e2^einf", "e3^einf"))))


def _read_bivector_direction(x: MultiVector) -> Direction:
    """The unit normal of B for a free bivector X = B ^ einf."""
    return Direction(normal=_normal_of_bivector(coefficients(x, ("e1^e2^einf", "e1^e3^einf", "e2^e3^einf"))))


def _measures(x: MultiVector, k: int, standard: bool) -> dict[str, dict[str, Any]]:
    """Every number :func:`classify` reads off a blade whose direct form has grade k, for all entries: the
    :class:`Measures` as one dict per record (:meth:`Measures.of` builds them), which the compiler can return.

    Branch-free (each family's parameters are computed for every entry, the choice is made afterwards), so
    that it runs interpreted or as one compiled kernel per grade and representation.
    """
    row = _GRADES[k]
    opns = x.undual() if standard else x
    contraction = einf | opns
    with np.errstate(all="ignore"):
        records = {"norms": _read_norms(opns, contraction, k), "round": row.read_round(opns, contraction),
                   "flat": row.read_flat(opns), "direction": row.read_direction(opns)}
    return {name: _fields(record) for name, record in records.items()}


# ---------------------------------------------------------------------------------------- rebuilding a blade
def _up(x: Any) -> MultiVector:
    """The conformal point x + x^2/2 einf + e0 (eq. 2.20) of coordinates (..., 3), unchecked (NaN passes)."""
    x = np.asarray(x, dtype=float)
    return CGA.vector(np.concatenate([x, 0.5 * np.sum(x * x, axis=-1, keepdims=True), np.ones(x.shape[:-1] + (1,))],
                                     axis=-1))


def _sphere_of(c: Classification) -> MultiVector:
    """S = P - rho^2/2 einf (eq. 2.24) of a round's centre and signed rho^2, standard form."""
    center = np.asarray(c.center, dtype=float)
    rho2 = np.asarray(c.radius_squared, dtype=float)[..., None]
    return CGA.vector(np.concatenate([center, 0.5 * (np.sum(center * center, axis=-1, keepdims=True) - rho2),
                                      np.ones_like(rho2)], axis=-1))


def _plane_of(normal: Any, distance: Any) -> MultiVector:
    """pi = n + d einf (eq. 2.26), standard form."""
    normal, distance = np.asarray(normal, dtype=float), np.asarray(distance, dtype=float)[..., None]
    return CGA.vector(np.concatenate([normal, distance, np.zeros_like(distance)], axis=-1))


def _line_of(support: Any, direction: Any) -> MultiVector:
    """L* = P(s) ^ P(s + u) ^ einf (eq. 2.31), direct form, directed along u."""
    support = np.asarray(support, dtype=float)
    return _up(support) ^ _up(support + np.asarray(direction, dtype=float)) ^ einf


def _build_point(c: Classification) -> tuple[MultiVector, str]:
    return _up(c.center), DIRECT


def _build_sphere(c: Classification) -> tuple[MultiVector, str]:
    return _sphere_of(c), STANDARD  # rho^2 = 0: the point P itself (a tangent of grade 4)


def _build_circle(c: Classification) -> tuple[MultiVector, str]:
    """Z = S ^ pi (eq. 2.28): the sphere of the circle's centre and rho^2 meets the plane through the centre."""
    normal = np.asarray(c.normal, dtype=float)
    return _sphere_of(c) ^ _plane_of(normal, np.sum(normal * np.asarray(c.center, dtype=float), axis=-1)), STANDARD


def _build_point_pair(c: Classification) -> tuple[MultiVector, str]:
    """Pp = S ^ L (eq. 2.33): the sphere of the pair's centre and rho^2 meets the line through it along the pair."""
    return _sphere_of(c) ^ _line_of(c.center, c.direction).dual(), STANDARD


def _build_plane(c: Classification) -> tuple[MultiVector, str]:
    return _plane_of(c.normal, c.distance), STANDARD


def _build_line(c: Classification) -> tuple[MultiVector, str]:
    return _line_of(c.support, c.direction), DIRECT


def _build_flat_point(c: Classification) -> tuple[MultiVector, str]:
    return _up(c.center) ^ einf, DIRECT


def _build_infinity(c: Classification) -> tuple[MultiVector, str]:
    return einf, DIRECT  # a vector X with X ^ einf = 0 is a multiple of einf


def _build_vector_direction(c: Classification) -> tuple[MultiVector, str]:
    return CGA.multivector(np.asarray(c.direction, dtype=float), blades=("e1", "e2", "e3")) ^ einf, DIRECT


def _build_bivector_direction(c: Classification) -> tuple[MultiVector, str]:
    """B ^ einf with B = n1 e2^e3 - n2 e1^e3 + n3 e1^e2, the bivector of normal n (:func:`_normal_of_bivector`)."""
    n = np.asarray(c.normal, dtype=float)
    b = np.stack([n[..., 2], -n[..., 1], n[..., 0]], axis=-1)
    return CGA.multivector(b, blades=("e1^e2", "e1^e3", "e2^e3")) ^ einf, DIRECT


def _build_trivector_direction(c: Classification) -> tuple[MultiVector, str]:
    return CGA.blade("e1^e2^e3^einf"), DIRECT  # a 4-vector X with X ^ einf = 0 = einf . X: the plane at infinity


@dataclass(frozen=True)
class _Grade:
    """What a direct form of grade k can be: the kinds of its families (a round, a round of radius zero, a flat;
    any grade may be a direction), how each family's measures are read off it, and how each kind is rebuilt."""

    k: int
    round: str
    tangent: str
    flat: str
    read_round: Callable[[MultiVector, MultiVector], Round]
    read_flat: Callable[[MultiVector], Flat]
    read_direction: Callable[[MultiVector], Direction]
    builders: dict[str, Callable[[Classification], tuple[MultiVector, str]]]


#: the table of classify: a direct form's grade -> its kinds, readers and builders
_GRADES = {row.k: row for row in (
    _Grade(1, "none", "point", "direction", functools.partial(_read_round, k=1), lambda x: Flat(),
           lambda x: Direction(), {"point": _build_point, "direction": _build_infinity}),
    _Grade(2, "point_pair", "tangent", "flat_point", _read_point_pair, _read_flat_point, _read_vector_direction,
           {"point_pair": _build_point_pair, "tangent": _build_point_pair, "flat_point": _build_flat_point,
            "direction": _build_vector_direction}),
    _Grade(3, "circle", "tangent", "line", _read_circle, _read_line, _read_bivector_direction,
           {"circle": _build_circle, "tangent": _build_circle, "line": _build_line,
            "direction": _build_bivector_direction}),
    _Grade(4, "sphere", "point", "plane", functools.partial(_read_round, k=4), _read_plane, lambda x: Direction(),
           {"sphere": _build_sphere, "point": _build_sphere, "plane": _build_plane,
            "direction": _build_trivector_direction}),
)}
#: a blade's grade and the form it is read in -> the row of its direct form (a standard form of grade g is the
#: dual of a direct one of grade 5 - g)
_TABLE = {(grade, form): _GRADES[5 - grade if form == STANDARD else grade]
          for grade in (1, 2, 3, 4) for form in (STANDARD, DIRECT)}
#: the measures of each grade and form, as module-level functions (compiled once per blade set)
_MEASURES = {(grade, form): functools.partial(_measures, k=row.k, standard=form == STANDARD)
             for (grade, form), row in _TABLE.items()}

_FAMILY = {**{kind: "round" for kind in ("sphere", "circle", "point_pair", "none")},
           **{kind: "tangent" for kind in ("point", "tangent")},
           **{kind: "flat" for kind in ("plane", "line", "flat_point")}, "direction": "direction"}


def parameters(x: MultiVector, kind: str, grade: int, representation: str | None = None) -> dict[str, Any]:
    """The parameters :func:`classify` gives a blade of known ``kind`` and ``grade``, without its decisions.

    Branch-free, so that it can be traced (the viewer compiles a script's scene with it): where an algorithm
    keeps a blade's kind (a sphere that moves stays a sphere), its parameters are functions of the inputs.
    The parameters are those of ``classify(x, representation)`` for blades of that kind (up to rounding).
    """
    if kind not in _FAMILY or representation not in ("standard", "direct", None) or grade not in (1, 2, 3, 4):
        raise ParameterError(f"parameters: unknown kind {kind!r}, grade {grade!r} or representation "
                             f"{representation!r}")
    representation = reading(x, representation)
    row = _TABLE[grade, representation]
    m = Measures.of(_measures(x.grade(grade), row.k, representation == STANDARD))
    family = _FAMILY[kind]
    if family == "tangent":
        found = replace(m.round, radius_squared=0.0 * m.round.radius_squared).parameters()
        return {name: value for name, value in found.items() if name != "points"}
    return getattr(m, family).parameters()


def classify(x: MultiVector, representation: str | None = None, tolerance: float = TOLERANCE, *,
             backend: str = "auto") -> Classification:
    """What the blade ``x`` represents, in which representation, with its Euclidean parameters.

    Parameters
    ----------
    x : MultiVector
        A blade of CGA (or a batch of blades of one grade).
    representation : {"standard", "direct"}, optional
        How to read ``x``: as a standard (IPNS) or direct (OPNS) form. By default, the form ``x`` carries (a
        multivector without one, or a point, is read as a standard form, the thesis's default).
    tolerance : float
        Relative tolerance for "zero" decisions (zero radius, einf in the blade...).
    backend : str
        How the measures of a batch are computed: see :mod:`cgalab.cga.batch`.

    Examples
    --------
    >>> from cgalab.cga import point, sphere
    >>> c = classify(sphere([1, 2, 3], 2.0))
    >>> c.kind, c.real, c.center.tolist(), c.radius
    ('sphere', True, [1.0, 2.0, 3.0], 2.0)
    >>> from cgalab.cga import line_through
    >>> classify(line_through([0, 0, 0], [1, 1, 1])).kind     # a direct form, read as one
    'line'
    """
    x = require_cga(x, "classify's argument")
    representation = reading(x, representation)
    tolerance = parameter(tolerance, "tolerance", 0.0)
    batch_shape = x.batch_shape
    size = _size(x)
    present = sorted(x.grades) if len(x.grades) == 1 and np.any(size > 0) else [
        g for g in sorted(x.grades) if np.any(_size(x.grade(g)) > tolerance * size)]
    if len(present) != 1:
        if batch_shape and len(present) > 1:
            raise GradeError(f"classify a batch of one grade at a time; this one mixes grades {present}")
        return _nothing(batch_shape, representation, present[0] if present else 0)
    grade = present[0]
    if (grade, representation) not in _TABLE:  # a scalar or a pseudoscalar
        return _nothing(batch_shape, representation, grade)
    row = _TABLE[grade, representation]
    blade = x.grade(grade)
    m = Measures.of(batch.run(_MEASURES[grade, representation], f"classify{row.k}{representation[0]}", {"x": blade},
                              backend))
    norms = m.norms
    is_blade = (np.ones(batch_shape, dtype=bool) if norms.wedge is None else
                norms.wedge <= tolerance * np.maximum(norms.two ** 2, 1e-300))
    flatlike = norms.with_inf <= tolerance * norms.size
    no_contraction = norms.contraction <= tolerance * norms.size
    is_direction = flatlike & no_contraction
    is_flat = flatlike & ~is_direction
    roundlike = ~flatlike & ~no_contraction  # the rest ("none") would have its centre at infinity

    params: dict[str, Any] = {}
    kind = np.full(batch_shape, _CODE["none"], dtype=np.int8)  # codes into KINDS; strings only at the end
    real = np.zeros(batch_shape, dtype=bool)

    if np.any(roundlike):
        rho2, center = m.round.radius_squared, m.round.center
        noise = tolerance * (1.0 + np.sum(np.where(np.isfinite(center), center, 0.0) ** 2, axis=-1))
        tangent = roundlike & (np.abs(rho2) <= noise)
        round_ = roundlike & ~tangent
        rho2 = np.where(tangent, 0.0, rho2)
        kind = np.where(tangent, _CODE[row.tangent], kind)
        kind = np.where(round_, _CODE[row.round], kind)
        real = np.where(tangent, True, real)
        real = np.where(round_, (rho2 > 0) & (row.round != "none"), real)
        for name, value in replace(m.round, radius_squared=rho2).parameters().items():
            params[name] = _masked(value, round_ & m.round.real if name == "points" else roundlike)
        if row.k == 3:
            params["axis"] = ((blade.dual() if representation == "direct" else blade) ^ einf).with_form(DIRECT)

    for record, mask, code in ((m.flat, is_flat, row.flat), (m.direction, is_direction, "direction")):
        if np.any(mask):
            kind = np.where(mask, _CODE[code], kind)
            real = np.where(mask, True, real)
            for name, value in record.parameters().items():
                params[name] = _merge(params.get(name), value, mask)

    kind = np.asarray(KINDS)[np.where(is_blade, kind, _CODE["none"])]
    real = np.where(is_blade, real, False)
    if not batch_shape:
        params = {name: (_scalarise(value) if not isinstance(value, MultiVector) else value)
                  for name, value in params.items()}
        if str(kind) == "none":
            params = {}
        return Classification(str(kind), bool(real[()]), representation, grade, **params)
    return Classification(kind, real.astype(bool), representation, grade, **params)


def _masked(value: np.ndarray, mask: np.ndarray) -> np.ndarray:
    return mask_nan(np.asarray(value, dtype=float), mask)


def _merge(old: Any, value: np.ndarray, mask: np.ndarray) -> np.ndarray:
    new = _masked(value, mask)
    if old is None:
        return new
    return np.where(np.isnan(new), old, new)


def _scalarise(value: Any) -> Any:
    array = np.asarray(value, dtype=float)
    if array.ndim == 0:
        return float(array)
    return array


def _nothing(batch: tuple[int, ...], representation: str, grade: int) -> Classification:
    if batch:
        return Classification(np.full(batch, "none"), np.zeros(batch, dtype=bool), representation, grade)
    return Classification("none", False, representation, grade)


def dissect(point_pair: MultiVector, representation: str | None = None, strict: bool = True, *,
            backend: str = "auto") -> tuple[MultiVector, MultiVector]:
    """The two points of a point pair, P = (-+ sqrt(Pp* . Pp*) + Pp*) / (einf . Pp*) (eq. 6.11).

    ``Pp*`` is the direct form (``direct(point_pair)`` for a standard one); ``point_pair`` is read in the form
    it carries (without one: as a standard form), or in ``representation`` where given. Returns normalised
    conformal points (e0 coefficient 1, both forms), the first with the minus sign: for
    ``point_pair_of(a, b)`` that is ``(a, b)``.
    An imaginary pair (spheres that do not meet) raises :class:`~cgalab.errors.ImaginaryError`, and a blade
    whose points are not both finite (a flat point, whose second point is at infinity, or a zero blade) a
    :class:`~cgalab.errors.DegenerateError`; with ``strict=False`` those entries are NaN instead (check
    ``classify(pp).real``).
    """

    pp = require_cga(point_pair, "point_pair")
    representation = reading(pp, representation)
    wanted = 3 if representation == "standard" else 2
    if not pp.grades <= {wanted}:
        raise GradeError(f"a {representation} point pair has grade {wanted}, got grades {sorted(pp.grades)}")
    if is_symbolic(pp.values):
        first, second, real = _pair_points(pp.undual() if representation == "standard" else pp)
    else:
        kernel = _standard_dissected if representation == "standard" else _dissected
        first, second, real, finite = batch.run(kernel, "dissect", {"x": pp}, backend)
        if strict and np.all(real) and not np.all(finite):
            raise DegenerateError(f"dissect: the blade has no two finite points{batch_entries(~finite)} (a flat "
                                  "point, whose second point is at infinity, or zero)")
        if not strict and not np.all(finite):
            first, second = (_nan_where(p, ~finite) for p in (first, second))
    if strict and not np.all(real):
        raise ImaginaryError(f"dissect: the point pair is imaginary{batch_entries(~real)}; its spheres do not meet "
                             "(pass strict=False for NaN entries instead)")
    return first.with_form(BOTH), second.with_form(BOTH)


def _nan_where(p: MultiVector, bad: np.ndarray) -> MultiVector:
    """``p`` with NaN coefficients in the batch entries ``bad``."""
    return MultiVector(p.algebra, p.type, np.where(bad, np.nan, p.values))
