"""The geometric entities of CGA in their two representations (thesis sec. 2.8, Table 2.5).

=============  =================================  ==========================
entity         standard representation (IPNS)     direct representation (OPNS)
=============  =================================  ==========================
point          P = x + x^2/2 einf + e0 (2.20)
sphere         S = P - r^2/2 einf (2.24)           S* = P1^P2^P3^P4 (2.25)
plane          pi = n + d einf (2.26)              pi* = P1^P2^P3^einf (2.27)
circle         Z = S1 ^ S2 (2.28)                  Z* = P1^P2^P3 (2.29)
line           L = pi1 ^ pi2 (2.30)                L* = P1^P2^einf (2.31)
point pair     Pp = S1 ^ S2 ^ S3 (2.33)            Pp* = P1^P2 (2.34)
=============  =================================  ==========================

A point X lies on an entity when X . A = 0 (standard form A) or X ^ A* = 0 (direct form A*). The standard
form is the dual of the direct one, ``standard(A*) = dual(A*) = A* I^-1``, and ``direct`` is its inverse, so
the two conversions round-trip exactly. Constructors named after the thesis's formulas return the form the
formula gives: ``sphere`` a standard form, ``sphere_through`` a direct one, and the result remembers it
(``.form``, :mod:`cgalab.algebra.forms`): a point, whose two forms coincide, is "both". The functions that read
an entity (:func:`meet`, :func:`join`, ``classify``, ``dissect``, the measures) read the form it carries,
unless their ``representation`` says otherwise; an entity without a form is read as a standard one.

Points may be given as Euclidean coordinates (arrays of shape (..., 3)) or as conformal points; all functions
take NumPy batches, and the constructors, :func:`down`, :func:`standard` and :func:`direct` dask arrays too
(lazy results, :mod:`cgalab.cga.lazy`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from cgalab.algebra import CGA, MultiVector
from cgalab.algebra.forms import BOTH, DIRECT, STANDARD
from cgalab.algebra.multivector import to_rows
from cgalab.algebra.numeric import as_float, checks_apply, is_symbolic
from cgalab.cga import batch
from cgalab.cga.basis import (
    EUCLIDEAN,
    TOLERANCE,
    VECTOR,
    check_nonzero,
    check_positive,
    coordinates,
    einf,
    euclidean_part,
    require_cga,
    restrict,
    scalars,
)
from cgalab.cga.lazy import accepts_dask
from cgalab.errors import BatchShapeError, DegenerateError, GradeError, OperandTypeError, ParameterError

PointLike = Any  # (..., 3) coordinates or a conformal point


@accepts_dask({"x": 1})
def point(x: Any, *, out: MultiVector | None = None) -> MultiVector:
    """The conformal point P = x + (x^2/2) einf + e0 of Euclidean coordinates x (eq. 2.20, Table 5.1 erratum).

    Its form is "both": P is the standard form of Table 2.5 (a sphere of radius zero, X . P = 0 only at x) and
    also a direct form (X ^ P = 0 only at x), the one points are joined in (P1 ^ P2, eq. 2.34).

    Examples
    --------
    >>> point([0, 1, 0])   # eq. 2.23
    e2 + 0.5einf + e0 (both forms)

    ``out``: an earlier result of the same batch shape whose coefficients are overwritten and which is returned
    (every constructor here takes one: :func:`cgalab.cga.batch.into` checks its blades, shape and dtype).
    """
    return batch.into(out, _conformal_point(x, "x"), "point")


def _conformal_point(x: Any, name: str) -> MultiVector:
    """:func:`point` of the coordinates ``x``, which an error calls ``name``."""
    x = coordinates(x, name, check_finite=False)
    rows = np.empty((5,) + x.shape[:-1], dtype=x.dtype)  # (object: traced by the compiler)
    to_rows(x, rows[:3])
    np.einsum("i...,i...->...", rows[:3], rows[:3], out=rows[3:4].reshape(rows.shape[1:]))  # a view, even 0-d
    rows[3] *= 0.5
    rows[4] = 1.0
    if checks_apply(x) and not np.isfinite(
        rows[3].sum()
    ):  # one pass: the sum of x^2 is finite exactly when every coordinate is
        raise ParameterError(f"{name} contains non-finite values (NaN or infinity) or coordinates too large to square")
    return CGA.from_rows(rows, VECTOR).with_form(BOTH)


@accepts_dask()
def down(p: MultiVector, *, backend: str = "auto", out: np.ndarray | None = None) -> np.ndarray:
    """Euclidean coordinates (..., 3) of a conformal point of any scale: x = P_E / (-P . einf).

    For a sphere this is its centre. A vector with no e0 part (a plane, einf) has no finite location: a
    :class:`~cgalab.errors.CGAError`. ``backend``: see :mod:`cgalab.cga.batch`; ``out``: a float64 array
    (..., 3) written and returned.
    """
    p = require_cga(p, "down's argument")
    if not p.grades <= {1}:
        p = restrict(p, VECTOR, "down() takes a conformal point (a vector); use classify() for other entities")
    if is_symbolic(p.values):
        return _located(p)[0]
    x, weight, size = batch.run(_located, "down", {"p": p}, backend)
    if np.any(np.abs(weight) <= TOLERANCE * size):
        raise DegenerateError(
            "down() needs a finite point: this vector has no e0 part (a plane or the point at infinity)"
        )
    return batch.into(out, x, "down")


def _located(p: MultiVector) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """P_E / w with the weight w = -P . einf (the e0 coefficient in this basis), w, and the size of P."""
    weight = as_float(p["e0"])
    with np.errstate(all="ignore"):
        return euclidean_part(p) / weight[..., None], weight, p.coefficient_norm()


def as_point(p: PointLike, name: str = "point") -> MultiVector:
    """A conformal point from coordinates, or a conformal vector passed through."""
    if isinstance(p, MultiVector):
        p = require_cga(p, name)
        if not p.grades <= {1}:
            raise GradeError(f"{name} must be a point (a CGA vector) or coordinates, got grades {sorted(p.grades)}")
        return p
    return _conformal_point(p, name)


def _scale(*parts: MultiVector) -> np.ndarray:
    size = np.ones(())
    for part in parts:
        size = size * part.coefficient_norm()
    return size


@accepts_dask({"center": 1, "radius": 0, "radius_squared": 0})
def sphere(
    center: PointLike, radius: Any = None, *, radius_squared: Any = None, out: MultiVector | None = None
) -> MultiVector:
    """The sphere S = P - (r^2/2) einf of centre P and radius r (eq. 2.24), standard form.

    Give ``radius_squared`` instead of ``radius`` for an imaginary sphere (negative r^2).

    Examples
    --------
    >>> sphere([0, 0, 0], 1.0)   # the sphere of eq. 2.40
    -0.5einf + e0 (standard form)
    """
    if (radius is None) == (radius_squared is None):
        raise OperandTypeError("give exactly one of radius and radius_squared")
    if radius is not None:
        r = scalars(radius, "radius")
        if checks_apply(r) and np.any(r < 0):  # (a traced radius has no number to test)
            raise ParameterError("radius must be >= 0; use radius_squared < 0 for an imaginary sphere")
        r2 = r * r
    else:
        r2 = scalars(radius_squared, "radius_squared")
    p = as_point(center, "center")
    return batch.into(
        out,
        (p - einf * (0.5 * r2)).with_form(STANDARD),
        "sphere",  # (einf first: r2 may be a traced number)
    )


@accepts_dask({"normal": 1, "distance": 0})
def plane(normal: Any, distance: Any, *, out: MultiVector | None = None) -> MultiVector:
    """The plane pi = n + d einf with unit normal n (normalised here) and distance d from the origin (eq. 2.26),
    standard form.

    Examples
    --------
    >>> plane([0, 0, 2], 1.5)
    e3 + 1.5einf (standard form)
    """
    n = coordinates(normal, "normal")
    length = np.linalg.norm(n, axis=-1)
    if np.any(length == 0):
        raise DegenerateError("a plane needs a non-zero normal vector")
    n = n / length[..., None]
    d = scalars(distance, "distance")
    try:
        shape = np.broadcast_shapes(n.shape[:-1], d.shape)
    except ValueError:
        raise BatchShapeError(f"normal of shape {n.shape} and distance of shape {d.shape} do not broadcast") from None
    n, d = np.broadcast_to(n, shape + (3,)), np.broadcast_to(d, shape)
    values = np.concatenate([n, d[..., None]], axis=-1)
    return batch.into(out, CGA.multivector(values, blades=(*EUCLIDEAN, "einf")).with_form(STANDARD), "plane")


def _checked(
    fn: Any,
    arguments: dict[str, Any],
    backend: str,
    form: str,
    message: str,
    at_infinity: str = "",
    out: MultiVector | None = None,
) -> MultiVector:
    """Run a constructor and check its blade: ``fn`` returns the blade X and the scale of its parts, and for a
    meet of spheres and planes (``at_infinity``, the message) also the size of einf ^ X (:func:`_finite_size`).
    The result carries ``form``, the form of the constructor's equation; it is written into ``out`` where given
    (:func:`cgalab.cga.batch.into`)."""
    result, scale, *finite = batch.run(fn, fn.__name__.strip("_"), arguments, backend)
    if not np.all(np.isfinite(scale)):
        result, scale, *finite = fn(**arguments)  # interpreted, point() names the non-finite coordinates
    check_nonzero(result, scale, message)
    if finite:
        check_positive(finite[0], scale, at_infinity)
    return batch.into(out, result.with_form(form), fn.__name__.strip("_"))


def _finite_size(x: MultiVector) -> Any:
    """The size of einf ^ X for a meet X of spheres and planes: zero exactly where the meet lies at infinity.

    With normalised spheres S_i = c_i + e0 + (...) einf and planes n_i + d_i einf, einf ^ S_1 ^ ... keeps only
    their centres c_i + e0 and normals n_i: it vanishes where those are dependent (concentric spheres, parallel
    planes, spheres with collinear centres for a point pair), so that the meet is a blade at infinity, not a
    circle, line or point pair (its centre or point would be at infinity: classify reports it as "none").
    """
    return (x ^ einf).coefficient_norm()


def _points(*ps: PointLike) -> list[MultiVector]:
    return [as_point(p, f"p{i + 1}") for i, p in enumerate(ps)]


def _sphere_through(p1: PointLike, p2: PointLike, p3: PointLike, p4: PointLike) -> tuple[MultiVector, Any]:
    points = _points(p1, p2, p3, p4)
    return points[0] ^ points[1] ^ points[2] ^ points[3], _scale(*points)


@accepts_dask({"p1": 1, "p2": 1, "p3": 1, "p4": 1})
def sphere_through(
    p1: PointLike, p2: PointLike, p3: PointLike, p4: PointLike, *, backend: str = "auto", out: MultiVector | None = None
) -> MultiVector:
    """The sphere S* = P1 ^ P2 ^ P3 ^ P4 through four points, direct form (eq. 2.25).

    Four coplanar points give the plane through them (a sphere of infinite radius); coincident points or
    three collinear ones raise :class:`~cgalab.errors.DegenerateError`. ``backend``: see :mod:`cgalab.cga.batch`.
    """
    return _checked(
        _sphere_through,
        {"p1": p1, "p2": p2, "p3": p3, "p4": p4},
        backend,
        DIRECT,
        "sphere_through: the four points do not span a sphere or plane "
        "(two coincide, three are collinear or all four lie on one circle)",
        out=out,
    )


def _plane_through(p1: PointLike, p2: PointLike, p3: PointLike) -> tuple[MultiVector, Any]:
    points = _points(p1, p2, p3)
    return points[0] ^ points[1] ^ points[2] ^ einf, _scale(*points)


@accepts_dask({"p1": 1, "p2": 1, "p3": 1})
def plane_through(
    p1: PointLike, p2: PointLike, p3: PointLike, *, backend: str = "auto", out: MultiVector | None = None
) -> MultiVector:
    """The plane pi* = P1 ^ P2 ^ P3 ^ einf through three points, direct form (eq. 2.27)."""
    return _checked(
        _plane_through,
        {"p1": p1, "p2": p2, "p3": p3},
        backend,
        DIRECT,
        "plane_through: the three points are collinear or coincide",
        out=out,
    )


def _circle(s1: MultiVector, s2: MultiVector) -> tuple[MultiVector, Any, Any]:
    s1, s2 = require_cga(s1, "s1"), require_cga(s2, "s2")
    z = s1 ^ s2
    return z, _scale(s1, s2), _finite_size(z)


@accepts_dask()
def circle(s1: MultiVector, s2: MultiVector, *, backend: str = "auto", out: MultiVector | None = None) -> MultiVector:
    """The circle Z = S1 ^ S2 where two spheres (or a sphere and a plane) meet, standard form (eq. 2.28).

    Spheres that do not meet give an imaginary circle (see :func:`~cgalab.cga.classify`). Two planes give
    their line. The same sphere twice, concentric spheres or parallel planes (which meet only at infinity)
    raise :class:`~cgalab.errors.DegenerateError`. Spheres and planes in direct form are read as such (their
    standard forms are used).
    """
    s1, s2 = as_standard(s1, "s1"), as_standard(s2, "s2")
    return _checked(
        _circle,
        {"s1": s1, "s2": s2},
        backend,
        STANDARD,
        "circle: the two spheres are the same sphere",
        "circle: the two spheres are concentric (or the planes parallel): they meet only at infinity",
        out=out,
    )


def _circle_through(p1: PointLike, p2: PointLike, p3: PointLike) -> tuple[MultiVector, Any]:
    points = _points(p1, p2, p3)
    return points[0] ^ points[1] ^ points[2], _scale(*points)


@accepts_dask({"p1": 1, "p2": 1, "p3": 1})
def circle_through(
    p1: PointLike, p2: PointLike, p3: PointLike, *, backend: str = "auto", out: MultiVector | None = None
) -> MultiVector:
    """The circle Z* = P1 ^ P2 ^ P3 through three points, direct form (eq. 2.29).

    Three collinear points give the line through them (a circle of infinite radius).
    """
    return _checked(
        _circle_through,
        {"p1": p1, "p2": p2, "p3": p3},
        backend,
        DIRECT,
        "circle_through: two of the three points coincide",
        out=out,
    )


@accepts_dask()
def line(pi1: MultiVector, pi2: MultiVector, *, out: MultiVector | None = None) -> MultiVector:
    """The line L = pi1 ^ pi2 where two planes meet, standard form (eq. 2.30).

    Parallel planes meet only at infinity: :class:`~cgalab.errors.DegenerateError`. Planes in direct form are
    read as such.
    """
    pi1, pi2 = as_standard(pi1, "pi1"), as_standard(pi2, "pi2")
    result = (pi1 ^ pi2).with_form(STANDARD)
    # einf ^ L = einf ^ n1 ^ n2 carries the direction; it vanishes for parallel planes
    check_positive(
        _finite_size(result),
        _scale(pi1, pi2),
        "line: the two planes are parallel (or the same); they do not meet in a line",
    )
    return batch.into(out, result, "line")


def _line_through(p1: PointLike, p2: PointLike) -> tuple[MultiVector, Any]:
    a, b = _points(p1, p2)
    return a ^ b ^ einf, _scale(a, b)


@accepts_dask({"p1": 1, "p2": 1})
def line_through(p1: PointLike, p2: PointLike, *, backend: str = "auto", out: MultiVector | None = None) -> MultiVector:
    """The line L* = P1 ^ P2 ^ einf through two points, direct form (eq. 2.31), directed from p1 to p2."""
    return _checked(
        _line_through, {"p1": p1, "p2": p2}, backend, DIRECT, "line_through: the two points coincide", out=out
    )


def _point_pair(s1: MultiVector, s2: MultiVector, s3: MultiVector) -> tuple[MultiVector, Any, Any]:
    s1, s2, s3 = (require_cga(s, f"s{i + 1}") for i, s in enumerate((s1, s2, s3)))
    pair = s1 ^ s2 ^ s3
    return pair, _scale(s1, s2, s3), _finite_size(pair)


@accepts_dask()
def point_pair(
    s1: MultiVector, s2: MultiVector, s3: MultiVector, *, backend: str = "auto", out: MultiVector | None = None
) -> MultiVector:
    """The point pair Pp = S1 ^ S2 ^ S3 where three spheres or planes meet, standard form (eq. 2.33).

    Dependent spheres or planes (sharing a circle or a line) and those that meet only at infinity (spheres with
    collinear centres, planes whose normals are coplanar) raise :class:`~cgalab.errors.DegenerateError`. Spheres
    and planes in direct form are read as such.
    """
    s1, s2, s3 = (as_standard(s, f"s{i + 1}") for i, s in enumerate((s1, s2, s3)))
    return _checked(
        _point_pair,
        {"s1": s1, "s2": s2, "s3": s3},
        backend,
        STANDARD,
        "point_pair: the three spheres or planes are dependent (they share a circle or a line)",
        "point_pair: the spheres' centres are collinear (or the planes' normals coplanar): they meet "
        "in no point pair but at infinity",
        out=out,
    )


def _point_pair_of(p1: PointLike, p2: PointLike) -> tuple[MultiVector, Any]:
    a, b = _points(p1, p2)
    return a ^ b, _scale(a, b)


@accepts_dask({"p1": 1, "p2": 1})
def point_pair_of(
    p1: PointLike, p2: PointLike, *, backend: str = "auto", out: MultiVector | None = None
) -> MultiVector:
    """The point pair Pp* = P1 ^ P2 of two points, direct form (eq. 2.34)."""
    return _checked(
        _point_pair_of, {"p1": p1, "p2": p2}, backend, DIRECT, "point_pair_of: the two points coincide", out=out
    )


@accepts_dask()
def standard(x: MultiVector) -> MultiVector:
    """The standard (IPNS) form of an entity: its dual X* I^-1 for a direct form X* (Table 2.5).

    ``x`` itself where it already carries the standard form (or is a point, both forms at once), so that
    ``standard`` is idempotent; anything else, a multivector without a form included, is taken to be a direct
    form: asking for its standard form says so.

    Examples
    --------
    >>> line = standard(line_through([0, 0, 0], [0, 0, 1]))   # the z axis, eq. 3.10
    >>> line, standard(line) is line
    (-e1^e2 (standard form), True)
    """
    x = require_cga(x, "the direct form")
    return x if x.form in (STANDARD, BOTH) else x.dual().with_form(STANDARD)


@accepts_dask()
def direct(x: MultiVector) -> MultiVector:
    """The direct (OPNS) form of an entity: X I for a standard form X, the inverse of :func:`standard`.

    ``x`` itself where it already carries the direct form (or is a point); anything else, a multivector
    without a form included, is taken to be a standard form.
    """
    x = require_cga(x, "the standard form")
    return x if x.form in (DIRECT, BOTH) else x.undual().with_form(DIRECT)


def reading(x: MultiVector, representation: str | None = None) -> str:
    """How ``x`` is read, "standard" or "direct": ``representation`` where given, else the form ``x`` carries
    (a point, both forms at once, and a multivector without a form are read as standard forms, the thesis's
    default)."""
    if representation is None:
        return DIRECT if x.form == DIRECT else STANDARD
    if representation not in (STANDARD, DIRECT):
        raise ParameterError(f"representation must be 'standard' or 'direct', got {representation!r}")
    return representation


def as_standard(x: MultiVector, name: str, representation: str | None = None) -> MultiVector:
    """``x`` read as :func:`reading` says, as a standard form: x, or its dual where it is read as direct."""
    x = require_cga(x, name)
    return x if x.form == BOTH or reading(x, representation) == STANDARD else x.dual()


def as_direct(x: MultiVector, name: str, representation: str | None = None) -> MultiVector:
    """``x`` read as :func:`reading` says, as a direct form: x, or its undual where it is read as standard."""
    x = require_cga(x, name)
    return x if x.form == BOTH or reading(x, representation) == DIRECT else x.undual()


def meet(a: MultiVector, b: MultiVector, representation: str | None = None) -> MultiVector:
    """The intersection of two entities, standard(A) ^ standard(B) (Table 2.5), in the form of ``a``.

    Each argument is read in the form it carries (a multivector without one as a standard form), or in
    ``representation`` where given; the result is a standard form, or its direct form where ``a`` is read as
    direct. Two direct spheres give their circle in direct form; a direct sphere and a line their point pair.
    """
    result = as_standard(a, "a", representation) ^ as_standard(b, "b", representation)
    return result.undual().with_form(DIRECT) if reading(a, representation) == DIRECT else result.with_form(STANDARD)


def join(a: MultiVector, b: MultiVector, representation: str | None = None) -> MultiVector:
    """The smallest entity containing two disjoint ones, direct(A) ^ direct(B), a direct form (e.g. a point and
    a line -> their plane, P ^ L* = pi*). The arguments are read as in :func:`meet`."""
    return (as_direct(a, "a", representation) ^ as_direct(b, "b", representation)).with_form(DIRECT)
