"""What :func:`~cgalab.cga.classify.classify` reads off a blade: typed records of measures, and their readers.

Each reader takes a direct (OPNS) form X of grade k and computes, for every entry and without a branch (so that
it runs interpreted or as one compiled kernel), a record: :class:`Norms` (what the decisions compare with the
tolerance), :class:`Round`, :class:`Flat` and :class:`Direction` (each family's parameters), together a
:class:`Measures`. Which reader serves which grade is the table of :mod:`cgalab.cga.classify`. The formulas are
those of the thesis (sec. 2.8, 6.2.2, 6.3.4): the centre X einf X, rho^2 = <X Xhat>_0 / <(einf . X)^2>_0, the
points of a pair (eq. 6.11).
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

from cgalab.algebra import MultiVector
from cgalab.algebra.numeric import as_float, divide, isfinite, norm, where
from cgalab.cga.basis import TOLERANCE, coefficients, einf, euclidean_part


def round_center(x: MultiVector, k: int) -> MultiVector:
    """The vector part of X einf X for a k-blade X: the centre of a round, up to scale (sec. 6.3.4).

    With A = X einf (grades k - 1 and k + 1), <A X>_1 = <A>_{k-1} _| X + <A>_{k+1} |_ X, so only the vector
    part is ever computed.
    """
    a = x * einf
    return a.grade(k - 1).left_contraction(x) + a.grade(k + 1).right_contraction(x)


def size(x: MultiVector) -> np.ndarray:
    """The scale that tolerances are relative to: the norm of each entry's coefficients."""
    return x.coefficient_norm()


def unit(v: np.ndarray) -> np.ndarray:
    with np.errstate(all="ignore"):
        return divide(v, norm(v)[..., None])


def normal_of_bivector(b: np.ndarray) -> np.ndarray:
    """Unit normal of a Euclidean bivector with coefficients (b12, b13, b23): its dual (b23, -b13, b12)."""
    return unit(np.stack([b[..., 2], -b[..., 1], b[..., 0]], axis=-1))


def pair_points(x: MultiVector, tolerance: float = TOLERANCE) -> tuple[MultiVector, MultiVector, np.ndarray]:
    """Eq. 6.11 on a direct point pair x: the two points (normalised, NaN where imaginary) and whether real
    (its squared radius at least -``tolerance``).

    With w = (einf . X)^-1, (-+ sqrt(X . X) + X) w has the vector part X |_ w -+ sqrt(X . X) w (a bivector
    times a vector is its right contraction plus a trivector), which is all that is computed.
    """
    square = as_float(x.scalar_product(x).scalar())  # X . X for a bivector
    v = einf | x
    vv = as_float(v.scalar_product(v).scalar())
    # X . X / (einf . X)^2 is the squared radius: a pair of (numerically) coincident points is real, not imaginary
    real = square >= -tolerance * np.abs(vv)
    root = np.sqrt(where(square > 0, square, 0.0))
    with np.errstate(all="ignore"):
        w = v * divide(1.0, vv)  # (einf . X)^-1; infinite for a flat (einf . X = 0), masked by the caller
        middle = x.right_contraction(w)
        first, second = (
            p * divide(1.0, where(real, as_float(p["e0"]), np.nan)) for p in (middle - w * root, middle + w * root)
        )
    return first, second, real


def dissected(x: MultiVector) -> tuple[MultiVector, MultiVector, Any, Any]:
    """The kernel of :func:`dissect`: :func:`pair_points`, and whether both points are finite (a flat point's
    second point is at infinity), one test per entry on the sum of their coefficients (a NaN or inf propagates)."""
    first, second, real = pair_points(x)
    return first, second, real, isfinite(np.sum(first.values, axis=0) + np.sum(second.values, axis=0))


def standard_dissected(x: MultiVector) -> tuple[MultiVector, MultiVector, Any, Any]:
    return dissected(x.undual())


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
        found = {
            "center": self.center,
            "radius_squared": self.radius_squared,
            "radius": np.sqrt(np.abs(self.radius_squared)),
            "normal": self.normal,
            "direction": self.direction,
            "points": None if self.first is None else np.stack([self.first, self.second], axis=-2),
        }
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
            return {
                "direction": self.direction,
                "moment": self.moment,
                "support": np.cross(self.direction, self.moment),
            }
        return {} if self.center is None else {"center": self.center}


@dataclass(frozen=True)
class Direction:
    """The measures of a direction X (X ^ einf = 0 and einf . X = 0): for k = 2, X = u ^ einf and ``direction`` is
    the unit u; for k = 3, X = B ^ einf and ``normal`` is the unit normal of the Euclidean bivector B."""

    direction: Any = None
    normal: Any = None

    def parameters(self) -> dict[str, Any]:
        """The :class:`Classification` fields."""
        return {
            name: value for name, value in (("direction", self.direction), ("normal", self.normal)) if value is not None
        }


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
        return Measures(
            Norms(**outputs["norms"]),
            Round(**outputs["round"]),
            Flat(**outputs["flat"]),
            Direction(**outputs["direction"]),
        )


def computed_fields(record: Any) -> dict[str, Any]:
    """The fields of a record that are computed (not None), as a dict: what a traced function may return."""
    return {f.name: getattr(record, f.name) for f in fields(record) if getattr(record, f.name) is not None}


def read_norms(x: MultiVector, contraction: MultiVector, k: int) -> Norms:
    """The :class:`Norms` of a direct form x of grade k, with contraction = einf . x."""
    norms = Norms(size(x), size(x ^ einf), size(contraction))
    if k in (2, 3):
        two = x if k == 2 else x.dual()
        norms = replace(norms, wedge=size(two ^ two), two=size(two))
    return norms


def read_round(x: MultiVector, contraction: MultiVector, k: int) -> Round:
    """Centre X einf X (sec. 6.3.4) and rho^2 = <X Xhat>_0 / <(einf . X)^2>_0 of a direct round x of grade k."""
    center = round_center(x, k)
    return Round(
        divide(euclidean_part(center), as_float(center["e0"])[..., None]),
        divide(
            as_float(x.scalar_product(x.involution()).scalar()),
            as_float(contraction.scalar_product(contraction).scalar()),
        ),
    )


def read_circle(x: MultiVector, contraction: MultiVector) -> Round:
    """:func:`read_round`, and the unit normal n of the circle's carrier plane (X ^ einf)* = n + d einf."""
    return replace(read_round(x, contraction, 3), normal=unit(euclidean_part((x ^ einf).dual())))


def read_point_pair(x: MultiVector, contraction: MultiVector) -> Round:
    """:func:`read_round`, the unit direction -(einf . X) ^ einf and the two points of eq. 6.11."""
    first, second, real = pair_points(x)
    return replace(
        read_round(x, contraction, 2),
        direction=unit(coefficients(-(contraction ^ einf), ("e1^einf", "e2^einf", "e3^einf"))),
        first=euclidean_part(first),
        second=euclidean_part(second),
        real=real,
    )


def read_plane(x: MultiVector) -> Flat:
    """Normal n / |n| and distance d / |n| of the standard form X* = n + d einf of a direct plane x (eq. 2.26)."""
    dual_plane = x.dual()
    n = euclidean_part(dual_plane)
    length = norm(n)[..., None]
    return Flat(normal=divide(n, length), distance=divide(as_float(dual_plane["einf"]), length[..., 0]))


def read_line(x: MultiVector) -> Flat:
    """Direction u / |u| and moment m / |u| of a direct line X = u ^ einf ^ e0 + m* ^ einf (Pluecker, eq. 3.27)."""
    d = coefficients(x, ("e1^einf^e0", "e2^einf^e0", "e3^einf^e0"))
    moment = coefficients(x, ("e2^e3^einf", "e1^e3^einf", "e1^e2^einf")) * np.array([1.0, -1.0, 1.0])
    length = norm(d)[..., None]
    return Flat(direction=divide(d, length), moment=divide(moment, length))


def read_flat_point(x: MultiVector) -> Flat:
    """The location of a flat point X = P ^ einf: its e_i^einf coefficients over -<X>_{einf^e0}."""
    return Flat(center=divide(coefficients(x, ("e1^einf", "e2^einf", "e3^einf")), -as_float(x["einf^e0"])[..., None]))


def read_vector_direction(x: MultiVector) -> Direction:
    """The unit u of a free vector X = u ^ einf."""
    return Direction(direction=unit(coefficients(x, ("e1^einf", "e2^einf", "e3^einf"))))


def read_bivector_direction(x: MultiVector) -> Direction:
    """The unit normal of B for a free bivector X = B ^ einf."""
    return Direction(normal=normal_of_bivector(coefficients(x, ("e1^e2^einf", "e1^e3^einf", "e2^e3^einf"))))
