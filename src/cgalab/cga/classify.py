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
and the form it is read in), names the kinds of each family and their readers. The readers
(:mod:`cgalab.cga.readers`) compute, for every entry and without a branch (so that they run as one compiled
kernel per grade and form), typed records: ``Norms`` for the decisions and ``Round``, ``Flat``, ``Direction`` for
the parameters, together ``Measures``. :func:`classify` turns the norms into masks and merges each family's
parameters where its mask holds; :meth:`Classification.blade` rebuilds the entity from them by the table's
builders (:mod:`cgalab.cga.builders`).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np

from cgalab.algebra import CGA, MultiVector
from cgalab.algebra.forms import BOTH, DIRECT, STANDARD
from cgalab.algebra.numeric import is_symbolic, mask_nan
from cgalab.cga import batch, builders, lazy, readers
from cgalab.cga.basis import TOLERANCE, einf, parameter, require_cga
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
            raise ParameterError(
                "blade: the classified element is no entity (kind 'none')"
                f"{batch_entries(kinds == 'none')}; there are no parameters to rebuild it from"
            )
        row = _TABLE[self.grade, self.representation]
        dense = None
        for kind in np.unique(kinds).tolist():
            entity, form = row.builders[kind](self)
            if form != self.representation:  # standard = dual(direct), direct = undual(standard)
                entity = entity.undual() if self.representation == DIRECT else entity.dual()
            values = entity.grade(self.grade).to_dense()
            dense = values if dense is None else np.where((kinds == kind)[..., None], values, dense)
        assert dense is not None  # a classified batch has at least one kind
        null_vector = self.grade == 1 and bool(np.all((kinds == "point") | (kinds == "direction")))
        return (
            CGA.from_dense(np.broadcast_to(dense, kinds.shape + dense.shape[-1:]))
            .grade(self.grade)
            .with_form(BOTH if null_vector else self.representation)
        )


def _measures(x: MultiVector, k: int, standard: bool) -> dict[str, dict[str, Any]]:
    """Every number :func:`classify` reads off a blade whose direct form has grade k, for all entries: the
    ``Measures`` as one dict per record (``readers.Measures.of`` builds them), which the compiler can return.

    Branch-free (each family's parameters are computed for every entry, the choice is made afterwards), so
    that it runs interpreted or as one compiled kernel per grade and representation.
    """
    row = _GRADES[k]
    opns = x.undual() if standard else x
    contraction = einf | opns
    with np.errstate(all="ignore"):
        records = {
            "norms": readers.read_norms(opns, contraction, k),
            "round": row.read_round(opns, contraction),
            "flat": row.read_flat(opns),
            "direction": row.read_direction(opns),
        }
    return {name: readers.computed_fields(record) for name, record in records.items()}


@dataclass(frozen=True)
class _Grade:
    """What a direct form of grade k can be: the kinds of its families (a round, a round of radius zero, a flat;
    any grade may be a direction), how each family's measures are read off it, and how each kind is rebuilt."""

    k: int
    round: str
    tangent: str
    flat: str
    read_round: Callable[[MultiVector, MultiVector], readers.Round]
    read_flat: Callable[[MultiVector], readers.Flat]
    read_direction: Callable[[MultiVector], readers.Direction]
    builders: dict[str, Callable[[Classification], tuple[MultiVector, str]]]


#: the table of classify: a direct form's grade -> its kinds, readers and builders
_GRADES = {
    row.k: row
    for row in (
        _Grade(
            1,
            "none",
            "point",
            "direction",
            functools.partial(readers.read_round, k=1),
            lambda x: readers.Flat(),
            lambda x: readers.Direction(),
            {"point": builders.build_point, "direction": builders.build_infinity},
        ),
        _Grade(
            2,
            "point_pair",
            "tangent",
            "flat_point",
            readers.read_point_pair,
            readers.read_flat_point,
            readers.read_vector_direction,
            {
                "point_pair": builders.build_point_pair,
                "tangent": builders.build_point_pair,
                "flat_point": builders.build_flat_point,
                "direction": builders.build_vector_direction,
            },
        ),
        _Grade(
            3,
            "circle",
            "tangent",
            "line",
            readers.read_circle,
            readers.read_line,
            readers.read_bivector_direction,
            {
                "circle": builders.build_circle,
                "tangent": builders.build_circle,
                "line": builders.build_line,
                "direction": builders.build_bivector_direction,
            },
        ),
        _Grade(
            4,
            "sphere",
            "point",
            "plane",
            functools.partial(readers.read_round, k=4),
            readers.read_plane,
            lambda x: readers.Direction(),
            {
                "sphere": builders.build_sphere,
                "point": builders.build_sphere,
                "plane": builders.build_plane,
                "direction": builders.build_trivector_direction,
            },
        ),
    )
}
#: a blade's grade and the form it is read in -> the row of its direct form (a standard form of grade g is the
#: dual of a direct one of grade 5 - g)
_TABLE = {
    (grade, form): _GRADES[5 - grade if form == STANDARD else grade]
    for grade in (1, 2, 3, 4)
    for form in (STANDARD, DIRECT)
}
#: the measures of each grade and form, as module-level functions (compiled once per blade set)
_MEASURES = {
    (grade, form): functools.partial(_measures, k=row.k, standard=form == STANDARD)
    for (grade, form), row in _TABLE.items()
}

_FAMILY = {
    **{kind: "round" for kind in ("sphere", "circle", "point_pair", "none")},
    **{kind: "tangent" for kind in ("point", "tangent")},
    **{kind: "flat" for kind in ("plane", "line", "flat_point")},
    "direction": "direction",
}


def parameters(x: MultiVector, kind: str, grade: int, representation: str | None = None) -> dict[str, Any]:
    """The parameters :func:`classify` gives a blade of known ``kind`` and ``grade``, without its decisions.

    Branch-free, so that it can be traced (the viewer compiles a script's scene with it): where an algorithm
    keeps a blade's kind (a sphere that moves stays a sphere), its parameters are functions of the inputs.
    The parameters are those of ``classify(x, representation)`` for blades of that kind (up to rounding).
    """
    if kind not in _FAMILY or representation not in ("standard", "direct", None) or grade not in (1, 2, 3, 4):
        raise ParameterError(f"parameters: unknown kind {kind!r}, grade {grade!r} or representation {representation!r}")
    representation = reading(x, representation)
    row = _TABLE[grade, representation]
    m = readers.Measures.of(_measures(x.grade(grade), row.k, representation == STANDARD))
    family = _FAMILY[kind]
    if family == "tangent":
        found = replace(m.round, radius_squared=0.0 * m.round.radius_squared).parameters()
        return {name: value for name, value in found.items() if name != "points"}
    return getattr(m, family).parameters()


def classify(
    x: MultiVector,
    representation: str | None = None,
    tolerance: float = TOLERANCE,
    *,
    backend: str = "auto",
    out: Classification | None = None,
) -> Classification:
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
    out : Classification, optional
        An earlier classification of a batch of the same shape, grade and representation, with the same
        parameters (a batch of the same kinds, say): its arrays are overwritten (a parameter the new one lacks
        with NaN) and it is returned (:func:`cgalab.cga.batch.into`).

    A multivector of dask arrays (:mod:`cgalab.cga.lazy`), of one grade, gives a Classification of dask arrays,
    each chunk classified on its own: every parameter that a blade of its grade can have is a dask array (NaN
    where it does not apply, all NaN where the in-memory result has None), ``axis`` (a circle's) a lazy
    multivector for every entry; ``cga.compute`` computes them all at once.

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
    if out is not None:
        if lazy.is_lazy(x) or not x.batch_shape:
            raise ParameterError("classify(out=...) writes a batch in memory: x must hold NumPy arrays of a batch")
        return batch.into(out, classify(x, representation, tolerance, backend=backend), "classify")
    if lazy.is_lazy(x):
        return _lazy_classification(x, representation, tolerance, backend)
    batch_shape = x.batch_shape
    size = readers.size(x)
    present = (
        sorted(x.grades)
        if len(x.grades) == 1 and np.any(size > 0)
        else [g for g in sorted(x.grades) if np.any(readers.size(x.grade(g)) > tolerance * size)]
    )
    if len(present) != 1:
        if batch_shape and len(present) > 1:
            raise GradeError(f"classify a batch of one grade at a time; this one mixes grades {present}")
        return _nothing(batch_shape, representation, present[0] if present else 0)
    grade = present[0]
    if (grade, representation) not in _TABLE:  # a scalar or a pseudoscalar
        return _nothing(batch_shape, representation, grade)
    row = _TABLE[grade, representation]
    blade = x.grade(grade)
    name = f"classify{row.k}{representation[0]}"
    m = readers.Measures.of(batch.run(_MEASURES[grade, representation], name, {"x": blade}, backend))
    norms = m.norms
    is_blade = (
        np.ones(batch_shape, dtype=bool)
        if norms.wedge is None
        else norms.wedge <= tolerance * np.maximum(norms.two**2, 1e-300)
    )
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
        params = {
            name: (_scalarise(value) if not isinstance(value, MultiVector) else value) for name, value in params.items()
        }
        if str(kind) == "none":
            params = {}
        return Classification(str(kind), bool(real[()]), representation, grade, **params)
    return Classification(kind, real.astype(bool), representation, grade, **params)


def _lazy_classification(x: MultiVector, representation: str, tolerance: float, backend: str) -> Classification:
    """:func:`classify` of a multivector of dask arrays: :func:`_fields` chunk by chunk (:func:`lazy.call`)."""
    if len(x.grades) != 1:
        raise GradeError(
            f"classify of a dask multivector takes one grade; this one's blades have grades "
            f"{sorted(x.grades)} (classify x.grade(k))"
        )
    grade = next(iter(x.grades))
    found = lazy.call(
        _fields, {"x": x}, {}, representation=representation, tolerance=tolerance, backend=backend, grade=grade
    )
    kind = found.pop("kind").map_blocks(_kind_names, dtype=np.asarray(KINDS).dtype)
    return Classification(kind, found.pop("real"), representation, grade, **found)


def _fields(x: MultiVector, representation: str, tolerance: float, backend: str, grade: int) -> dict[str, Any]:
    """The fields of ``classify(x)`` for a batch of blades of ``grade``, each there (NaN where it does not
    apply), the kind as its code in :data:`KINDS`: what a chunk of a lazy classification computes."""
    c = classify(x, representation, tolerance, backend=backend)
    batch_shape = x.batch_shape
    names, codes = np.unique(np.asarray(c.kind), return_inverse=True)
    found: dict[str, Any] = {
        "kind": np.array([_CODE[str(n)] for n in names], dtype=float)[codes].reshape(batch_shape),
        "real": np.broadcast_to(c.real, batch_shape),
    }
    for name, entry in _field_shapes(grade, representation):
        value = getattr(c, name) if c.grade == grade else None
        found[name] = (
            np.full(batch_shape + entry, np.nan) if value is None else np.broadcast_to(value, batch_shape + entry)
        )
    if (grade, representation) in _TABLE and _TABLE[grade, representation].k == 3:
        found["axis"] = ((x.dual() if representation == "direct" else x) ^ einf).with_form(DIRECT)
    return found


@functools.lru_cache(maxsize=None)
def _field_shapes(grade: int, representation: str) -> tuple[tuple[str, tuple[int, ...]], ...]:
    """The parameters a blade of ``grade`` read in ``representation`` can have, with their entry shapes."""
    if (grade, representation) not in _TABLE:
        return ()
    row = _TABLE[grade, representation]
    blades = CGA.grade_set(grade)
    sample = CGA.from_rows(np.ones((len(blades), 1)), blades)
    m = readers.Measures.of(_measures(sample, row.k, representation == STANDARD))
    shapes = {
        name: np.shape(value)[1:]
        for record in (m.round, m.flat, m.direction)
        for name, value in record.parameters().items()
    }
    return tuple((f.name, shapes[f.name]) for f in fields(Classification) if f.name in shapes)


def _kind_names(codes: np.ndarray) -> np.ndarray:
    """The kinds (strings of :data:`KINDS`) of their codes."""
    return np.asarray(KINDS)[codes.astype(int)]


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


@lazy.accepts_dask(probe={"strict": False})
def dissect(
    point_pair: MultiVector,
    representation: str | None = None,
    strict: bool = True,
    *,
    backend: str = "auto",
    out: tuple[MultiVector, MultiVector] | None = None,
) -> tuple[MultiVector, MultiVector]:
    """The two points of a point pair, P = (-+ sqrt(Pp* . Pp*) + Pp*) / (einf . Pp*) (eq. 6.11).

    ``Pp*`` is the direct form (``direct(point_pair)`` for a standard one); ``point_pair`` is read in the form
    it carries (without one: as a standard form), or in ``representation`` where given. Returns normalised
    conformal points (e0 coefficient 1, both forms), the first with the minus sign: for
    ``point_pair_of(a, b)`` that is ``(a, b)``.
    An imaginary pair (spheres that do not meet) raises :class:`~cgalab.errors.ImaginaryError`, and a blade
    whose points are not both finite (a flat point, whose second point is at infinity, or a zero blade) a
    :class:`~cgalab.errors.DegenerateError`; with ``strict=False`` those entries are NaN instead (check
    ``classify(pp).real``). ``out``: two earlier points of the batch's shape, overwritten and returned.
    """

    pp = require_cga(point_pair, "point_pair")
    representation = reading(pp, representation)
    wanted = 3 if representation == "standard" else 2
    if not pp.grades <= {wanted}:
        raise GradeError(f"a {representation} point pair has grade {wanted}, got grades {sorted(pp.grades)}")
    if is_symbolic(pp.values):
        first, second, real = readers.pair_points(pp.undual() if representation == "standard" else pp)
    else:
        kernel = readers.standard_dissected if representation == "standard" else readers.dissected
        first, second, real, finite = batch.run(kernel, "dissect", {"x": pp}, backend)
        if strict and np.all(real) and not np.all(finite):
            raise DegenerateError(
                f"dissect: the blade has no two finite points{batch_entries(~finite)} (a flat "
                "point, whose second point is at infinity, or zero)"
            )
        if not strict and not np.all(finite):
            first, second = (_nan_where(p, ~finite) for p in (first, second))
    if strict and not np.all(real):
        raise ImaginaryError(
            f"dissect: the point pair is imaginary{batch_entries(~real)}; its spheres do not meet "
            "(pass strict=False for NaN entries instead)"
        )
    return batch.into(out, (first.with_form(BOTH), second.with_form(BOTH)), "dissect")


def _nan_where(p: MultiVector, bad: np.ndarray) -> MultiVector:
    """``p`` with NaN coefficients in the batch entries ``bad``."""
    return MultiVector(p.algebra, p.type, np.where(bad, np.nan, p.values))
