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
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from cgalab.algebra import MultiVector
from cgalab.algebra.forms import BOTH, DIRECT
from cgalab.algebra.numeric import as_float, divide, is_symbolic, isfinite, mask_nan, norm, where
from cgalab.cga import batch
from cgalab.cga.basis import TOLERANCE, coefficients, einf, euclidean_part, parameter, require_cga
from cgalab.cga.entities import reading
from cgalab.errors import DegenerateError, GradeError, ImaginaryError, ParameterError, batch_entries

KINDS = ("point", "sphere", "plane", "circle", "line", "point_pair", "flat_point", "tangent", "direction", "none")

_ROUND_KINDS = {1: "none", 2: "point_pair", 3: "circle", 4: "sphere"}
_TANGENT_KINDS = {1: "point", 2: "tangent", 3: "tangent", 4: "point"}
_FLAT_KINDS = {1: "direction", 2: "flat_point", 3: "line", 4: "plane"}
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


def _measures(x: MultiVector, k: int, standard: bool) -> dict[str, Any]:
    """Every number :func:`classify` reads off a blade whose direct form has grade k, for all entries.

    Branch-free (each family's parameters are computed for every entry, the choice is made afterwards), so
    that it runs interpreted or as one compiled kernel per grade and representation.
    """
    opns = x.undual() if standard else x
    contraction = einf | opns
    m: dict[str, Any] = {"size": _size(opns), "with_inf": _size(opns ^ einf), "contraction": _size(contraction)}
    if k in (2, 3):  # a 2-vector B is a blade iff B ^ B = 0 (vectors and 4-vectors of a 5D algebra always are)
        two = opns if k == 2 else opns.dual()
        m["wedge"], m["two"] = _size(two ^ two), _size(two)
    with np.errstate(all="ignore"):
        # rounds: rho^2 = <X Xhat>_0 / <(einf . X)^2>_0 and the centre X einf X
        m["rho2"] = divide(as_float(opns.scalar_product(opns.involution()).scalar()),
                           as_float(contraction.scalar_product(contraction).scalar()))
        center = _round_center(opns, k)
        m["center"] = divide(euclidean_part(center), as_float(center["e0"])[..., None])
        if k == 3:
            m["circle_normal"] = _unit(euclidean_part((opns ^ einf).dual()))  # of the carrier n + d einf
        if k == 2:
            m["pair_direction"] = _unit(coefficients(-(contraction ^ einf), ("e1^einf", "e2^einf", "e3^einf")))
            first, second, real = _pair_points(opns)
            m["first"], m["second"], m["pair_real"] = euclidean_part(first), euclidean_part(second), real
        # flats and directions
        if k == 4:
            dual_plane = opns.dual()
            n = euclidean_part(dual_plane)
            length = norm(n)[..., None]
            m["plane_normal"] = divide(n, length)
            m["distance"] = divide(as_float(dual_plane["einf"]), length[..., 0])
        elif k == 3:
            d = coefficients(opns, ("e1^einf^e0", "e2^einf^e0", "e3^einf^e0"))
            moment = coefficients(opns, ("e2^e3^einf", "e1^e3^einf", "e1^e2^einf")) * np.array([1.0, -1.0, 1.0])
            length = norm(d)[..., None]
            m["line_direction"], m["moment"] = divide(d, length), divide(moment, length)
            b = coefficients(opns, ("e1^e2^einf", "e1^e3^einf", "e2^e3^einf"))
            m["bivector_normal"] = _normal_of_bivector(b)
        elif k == 2:
            m["location"] = divide(coefficients(opns, ("e1^einf", "e2^einf", "e3^einf")),
                                   -as_float(opns["einf^e0"])[..., None])
            m["free_direction"] = _unit(coefficients(opns, ("e1^einf", "e2^einf", "e3^einf")))
    return m


def _family_parameters(m: dict[str, Any], k: int, family: str) -> dict[str, Any]:
    """The Euclidean parameters of a family ("round", "flat" or "direction") read off the measures ``m`` of a
    direct form of grade k, for every entry (the caller masks the entries of other families)."""
    if family == "round":
        found = {"center": m["center"], "radius_squared": m["rho2"], "radius": np.sqrt(np.abs(m["rho2"]))}
        if k == 3:
            found["normal"] = m["circle_normal"]
        if k == 2:
            found["direction"] = m["pair_direction"]
            found["points"] = np.stack([m["first"], m["second"]], axis=-2)
        return found
    if family == "flat":
        if k == 4:
            normal, distance = m["plane_normal"], m["distance"]
            return {"normal": normal, "distance": distance, "support": normal * distance[..., None]}
        if k == 3:
            direction, moment = m["line_direction"], m["moment"]
            return {"direction": direction, "moment": moment, "support": np.cross(direction, moment)}
        if k == 2:
            return {"center": m["location"]}
        return {}
    if k == 2:
        return {"direction": m["free_direction"]}
    if k == 3:
        return {"normal": m["bivector_normal"]}
    return {}


_FAMILY = {**{kind: "round" for kind in ("sphere", "circle", "point_pair", "none")},
           **{kind: "tangent" for kind in ("point", "tangent")},
           **{kind: "flat" for kind in ("plane", "line", "flat_point")}, "direction": "direction"}


def parameters(x: MultiVector, kind: str, grade: int, representation: str | None = None) -> dict[str, Any]:
    """The parameters :func:`classify` gives a blade of known ``kind`` and ``grade``, without its decisions.

    Branch-free, so that it can be traced (the viewer compiles a script's scene with it): where an algorithm
    keeps a blade's kind (a sphere that moves stays a sphere), its parameters are functions of the inputs.
    The parameters are those of ``classify(x, representation)`` for blades of that kind (up to rounding).
    """
    if kind not in _FAMILY or representation not in ("standard", "direct", None):
        raise ParameterError(f"parameters: unknown kind {kind!r} or representation {representation!r}")
    representation = reading(x, representation)
    k = 5 - grade if representation == "standard" else grade
    m = _measures(x.grade(grade), k, representation == "standard")
    family = _FAMILY[kind]
    if family == "tangent":
        found = _family_parameters(dict(m, rho2=0.0 * m["rho2"]), k, "round")
        return {name: value for name, value in found.items() if name != "points"}
    return _family_parameters(m, k, family)


#: the measures of each grade and representation, as module-level functions (compiled once per blade set)
_MEASURES = {(k, standard): functools.partial(_measures, k=k, standard=standard)
             for k in (1, 2, 3, 4) for standard in (False, True)}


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
    k = 5 - grade if representation == "standard" else grade
    if k in (0, 5):
        return _nothing(batch_shape, representation, grade)
    blade = x.grade(grade)
    m = batch.run(_MEASURES[k, representation == "standard"], f"classify{k}{representation[0]}", {"x": blade},
                  backend)
    size = m["size"]
    is_blade = (np.ones(batch_shape, dtype=bool) if k in (1, 4) else
                m["wedge"] <= tolerance * np.maximum(m["two"] ** 2, 1e-300))
    flatlike = m["with_inf"] <= tolerance * size
    no_contraction = m["contraction"] <= tolerance * size
    is_direction = flatlike & no_contraction
    is_flat = flatlike & ~is_direction
    roundlike = ~flatlike & ~no_contraction  # the rest ("none") would have its centre at infinity

    params: dict[str, Any] = {}
    kind = np.full(batch_shape, _CODE["none"], dtype=np.int8)  # codes into KINDS; strings only at the end
    real = np.zeros(batch_shape, dtype=bool)

    if np.any(roundlike):
        rho2, center = m["rho2"], m["center"]
        noise = tolerance * (1.0 + np.sum(np.where(np.isfinite(center), center, 0.0) ** 2, axis=-1))
        tangent = roundlike & (np.abs(rho2) <= noise)
        round_ = roundlike & ~tangent
        rho2 = np.where(tangent, 0.0, rho2)
        kind = np.where(tangent, _CODE[_TANGENT_KINDS[k]], kind)
        kind = np.where(round_, _CODE[_ROUND_KINDS[k]], kind)
        real = np.where(tangent, True, real)
        real = np.where(round_, (rho2 > 0) & (_ROUND_KINDS[k] != "none"), real)
        for name, value in _family_parameters(dict(m, rho2=rho2), k, "round").items():
            params[name] = _masked(value, round_ & m["pair_real"] if name == "points" else roundlike)
        if k == 3:
            params["axis"] = ((blade.dual() if representation == "direct" else blade) ^ einf).with_form(DIRECT)

    for family, mask, code in (("flat", is_flat, _FLAT_KINDS[k]), ("direction", is_direction, "direction")):
        if np.any(mask):
            kind = np.where(mask, _CODE[code], kind)
            real = np.where(mask, True, real)
            for name, value in _family_parameters(m, k, family).items():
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
