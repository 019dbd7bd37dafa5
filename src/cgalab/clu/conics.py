"""The geometry of CLUCalc's conic space C2 (:data:`cgalab.algebra.C2`): points and conics as vectors of a
6D Euclidean space, what a blade of it represents, and the curves the scene draws for it.

C. Perwass's conic space (*Geometric Algebra with Applications in Engineering*, ch. 4; CLU's ``El2GA``,
``el2ga.cxx``, whose semantics this follows, read from CLUCalc 4.3's source): a symmetric 3x3 matrix M, the
conic p^T M p = 0 of the homogeneous points p = (x, y, 1), is the vector

    X = M13 e1 + M23 e2 + M33/sqrt2 e3 + M11/sqrt2 e4 + M22/sqrt2 e5 + M12 e6        (:func:`from_matrix`)

and the point (x, y) is the matrix p p^T, the vector x e1 + y e2 + (e3 + x^2 e4 + y^2 e5)/sqrt2 + xy e6
(:func:`point`). The metric is Euclidean, X . Y = tr(M N)/2, so a point P lies on a conic X where
P . X = p^T M p / 2 = 0. A vector is therefore a conic in its inner product null space (IPNS), and the outer
product of five points is the conic through them in its outer product null space (OPNS): its dual is the one
conic orthogonal to all five.

What a blade represents (:func:`read`) depends on the representation, CLUCalc's ``:OPNS``/``:IPNS`` (OPNS is
CLUCalc's default for C2): with g the grade read as OPNS, or 6 - g as IPNS, grade 1 is a point (a vector of the
form s p p^T; a point at infinity where p3 = 0), grade 5 a conic (its dual read as a conic), grade 4 the
intersection points of two conics (its dual is a 2-blade, the pencil of conics through them), grade 6 the
whole plane ("space") and grade 0 a number ("scalar"); other grades represent nothing drawable.

A conic matrix M = [[A, b], [b^T, c]] is classified from the eigen decomposition of A (numpy's ``eigh``;
CLUCalc uses an SVD) into an ellipse (real or imaginary), hyperbola, parabola (which CLUCalc 4.3 misreads as
a pair of parallel lines; cgalab draws it), pair of crossing lines, pair of parallel lines (real, coincident
or imaginary), line or point (:func:`conic`). Two conics are intersected through the degenerate conics of
their pencil, det(s M1 + t M2) = 0, split into lines (:func:`intersection`). The conic is scaled to
max |M_ij| = 1 first; a quantity below :data:`TOL` is zero.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from cgalab.algebra import C2, MultiVector
from cgalab.algebra.subspaces import span

SQRT2 = math.sqrt(2.0)

#: the representation CLUCalc's C2 filter reads a value in until a script says ``:IPNS`` or ``:OPNS``
DEFAULT_REPRESENTATION = "OPNS"

#: below this (relative to the conic scaled to max |M_ij| = 1) an eigenvalue, coefficient or discriminant is zero
TOL = 1e-9

#: coefficients below this, relative to the largest, are rounding noise when the grade of a blade is read
NOISE = 1e-10

#: how far (in scene units, from the centre or vertex) the open curves (hyperbola, parabola) are sampled
REACH = 100.0

#: vertices of a sampled ellipse, and of each sampled branch of a hyperbola or parabola
ELLIPSE_STEPS, BRANCH_STEPS = 96, 97


# ------------------------------------------------------------------------------------------------ embedding
def point(x: Any, y: Any) -> MultiVector:
    """The point (x, y) of the plane: the matrix p p^T of p = (x, y, 1) as a C2 vector (CLUCalc's ``VecC2``)."""
    h = 1 / SQRT2
    values = [x, y, h, h * x * x, h * y * y, x * y]
    symbolic = any(not isinstance(v, (int, float)) for v in values)
    return C2.vector(np.array(values, dtype=object if symbolic else float))


def from_matrix(m: Any) -> MultiVector:
    """The conic p^T M p = 0 of a 3x3 matrix (its upper triangle is read, as CLUCalc's ``VecC2(M)``)."""
    m = np.asarray(m, dtype=float)
    return C2.vector([m[0, 2], m[1, 2], m[2, 2] / SQRT2, m[0, 0] / SQRT2, m[1, 1] / SQRT2, m[0, 1]])


def to_matrix(x: MultiVector) -> np.ndarray:
    """The symmetric 3x3 matrix of a C2 vector (its other grades ignored): the inverse of :func:`from_matrix`."""
    v = np.array([float(x[n]) if n in x.type.names else 0.0 for n in C2.vector_names])
    return np.array([[SQRT2 * v[3], v[5], v[0]], [v[5], SQRT2 * v[4], v[1]], [v[0], v[1], SQRT2 * v[2]]])


def rotor(angle: float) -> MultiVector:
    """The rotor of C2 that turns the plane by ``angle`` about the origin (CLUCalc's ``RotorC2``): R P ~R is
    the point turned counter-clockwise. The linear part (e1, e2) turns by the angle, the quadratic part
    ((e4 - e5)/sqrt2, e6), the coordinates ((x^2 - y^2)/2, xy), by twice the angle; e3 and e4 + e5 stay."""
    half, whole = angle / 2, angle
    linear = math.cos(half) + math.sin(half) * (C2.e2 ^ C2.e1)
    quadratic = math.cos(whole) + math.sin(whole) / SQRT2 * ((C2.e5 - C2.e4) ^ C2.e6)
    return linear * quadratic


def reflector(angle: float) -> MultiVector:
    """The versor of C2 that reflects the plane in the line through the origin at ``angle`` to the x axis
    (CLUCalc's ``ReflectorC2``): V P ~V is the reflected point. It is the product of the reflections of the
    linear part in that line (normal -sin(a) e1 + cos(a) e2) and of the quadratic part in the line at twice the
    angle of the plane ((e4 - e5)/sqrt2, e6)."""
    linear = math.cos(angle) * C2.e2 - math.sin(angle) * C2.e1
    quadratic = -math.cos(2 * angle) * C2.e6 + math.sin(2 * angle) / SQRT2 * (C2.e4 - C2.e5)
    return linear * quadratic


# ------------------------------------------------------------------------------------------------ reading
@dataclass(frozen=True)
class Conic:
    """What a C2 blade represents, in plane coordinates (2-vectors).

    ``kind`` and what it fills:

    - "ellipse": ``center``, ``axes`` (a, b): the points center + cos(t) a + sin(t) b (``real`` False for an
      imaginary ellipse, p^T M p = 0 with no real point: the ellipse of the same axes with the sign flipped);
    - "hyperbola": ``center``, ``axes`` (a, b): the branches center +- (cosh(t) a + sinh(t) b);
    - "parabola": ``center`` (the vertex), ``axes`` (u, d): the points vertex + s u + s^2 d;
    - "line_pair": ``center`` (the crossing), ``directions`` (two unit vectors);
    - "parallel_lines": ``supports`` (a point of each line, the one nearest the origin's projection; one for a
      double line), ``directions`` (the unit direction), ``real`` False where the lines are imaginary (the
      supports then those of x^2 = -d^2 read as x^2 = d^2);
    - "line": ``supports`` (its point nearest the origin), ``directions``;
    - "point": ``center``; "points": ``points`` (intersections); "direction": ``directions`` (a point at
      infinity); "space", "scalar": ``value``; "none": nothing.
    """

    kind: str
    real: bool = True
    center: np.ndarray | None = None
    axes: tuple[np.ndarray, ...] = ()
    directions: tuple[np.ndarray, ...] = ()
    supports: tuple[np.ndarray, ...] = ()
    points: tuple[np.ndarray, ...] = ()
    value: float | None = None
    matrix: np.ndarray | None = field(default=None, repr=False)


NOTHING = Conic("none")


def grades(x: MultiVector) -> set[int]:
    """The grades of ``x`` with coefficients beyond rounding noise (relative to the largest)."""
    values = np.abs(np.asarray(x.values, dtype=float))
    if values.size == 0 or not np.all(np.isfinite(values)) or float(values.max()) == 0:
        return set()
    top = float(values.max())
    return {C2.grade_of_index[i] for i, v in zip(x.type.indices, values) if v > NOISE * top}


def read(x: MultiVector, representation: str = "OPNS") -> Conic:
    """What the C2 multivector ``x`` represents, read as ``representation`` ("OPNS" or "IPNS"): see the
    module's description. A multivector of several grades (a versor) represents nothing here."""
    present = grades(x)
    if len(present) != 1:
        return NOTHING
    (grade,) = present
    blade = x.grade(grade)
    inner = grade if representation == "IPNS" else 6 - grade  # the grade as IPNS: 1 a conic, 5 a point
    if inner == 1:
        return conic(to_matrix(blade if representation == "IPNS" else blade.dual()))
    if inner == 5:
        return point_of(to_matrix(blade if representation == "OPNS" else blade.dual()))
    if inner == 2:
        pencil = blade if representation == "IPNS" else blade.dual()
        basis = span(pencil)
        if basis.shape[1] != 2:
            return NOTHING
        first, second = (to_matrix(C2.vector(basis[:, k])) for k in range(2))
        return Conic("points", points=tuple(intersection(first, second)))
    if inner in (0, 6):
        size = float(np.asarray(blade.values, dtype=float)[0])
        return Conic("space" if inner == 0 else "scalar", value=size)
    return NOTHING


def point_of(m: np.ndarray) -> Conic:
    """The point of a vector whose matrix is s p p^T (rank 1): (p1, p2)/p3, or the direction (p1, p2) where
    p3 = 0; else nothing."""
    w, v = np.linalg.eigh(m)
    top = int(np.argmax(np.abs(w)))
    if abs(w[top]) == 0 or np.sum(np.abs(w) > TOL * abs(w[top])) != 1:
        return NOTHING
    p = v[:, top]
    if abs(p[2]) > TOL * float(np.linalg.norm(p)):
        return Conic("point", center=p[:2] / p[2])
    return Conic("direction", directions=(p[:2] / float(np.linalg.norm(p[:2])),))


def conic(m: Any) -> Conic:
    """The conic p^T M p = 0 of a symmetric 3x3 matrix: see :class:`Conic` for the kinds."""
    m = np.asarray(m, dtype=float)
    m = (m + m.T) / 2
    scale = float(np.max(np.abs(m)))
    if scale == 0 or not math.isfinite(scale):
        return NOTHING
    m = m / scale
    a, b, c = m[:2, :2], m[:2, 2], float(m[2, 2])
    w, v = np.linalg.eigh(a)
    zero = np.abs(w) <= TOL
    if not zero.any():
        return _central(m, a, b, c, w, v)
    if zero.all():
        size = float(np.linalg.norm(b))
        if size <= TOL:
            return NOTHING  # c = 0 only: no point of the plane (or, where c = 0 too, the zero vector)
        normal = b / size  # 2 b.x + c = 0
        return Conic(
            "line", supports=(-c / (2 * size) * normal,), directions=(np.array([-normal[1], normal[0]]),), matrix=m
        )
    k = int(np.argmax(np.abs(w)))
    lam, along, across = float(w[k]), v[:, k], v[:, 1 - k]  # lam (along . x)^2 + 2 b.x + c = 0
    beta, gamma = float(b @ along), float(b @ across)
    if abs(gamma) > TOL:  # the parabola across . x = -(lam s^2 + 2 beta s + c) / (2 gamma), s = along . x
        s0 = -beta / lam
        r0 = -(lam * s0 * s0 + 2 * beta * s0 + c) / (2 * gamma)
        q = -lam / (2 * gamma)
        return Conic("parabola", center=s0 * along + r0 * across, axes=(along, q * across), matrix=m)
    disc = beta * beta - lam * c  # lam s^2 + 2 beta s + c = 0
    if abs(disc) <= TOL:
        return Conic("parallel_lines", supports=(-beta / lam * along,), directions=(across,), matrix=m)
    root = math.sqrt(abs(disc)) / abs(lam)
    middle = -beta / lam
    supports = ((middle + root) * along, (middle - root) * along)
    return Conic("parallel_lines", real=bool(disc > 0), supports=supports, directions=(across,), matrix=m)


def _central(m: np.ndarray, a: np.ndarray, b: np.ndarray, c: float, w: np.ndarray, v: np.ndarray) -> Conic:
    """A conic with an invertible A: (x - m)^T A (x - m) + k = 0 about its centre m = -A^-1 b, k = c + b.m."""
    center = -np.linalg.solve(a, b)
    k = c + float(b @ center)
    same_sign = w[0] * w[1] > 0
    if abs(k) <= TOL:
        if same_sign:
            return Conic("point", center=center, matrix=m)
        # w0 u^2 + w1 t^2 = 0: t/u = +- sqrt(-w0/w1) in the eigenbasis
        first, second = (math.sqrt(abs(w[1])) * v[:, 0] + sign * math.sqrt(abs(w[0])) * v[:, 1] for sign in (1, -1))
        return Conic(
            "line_pair",
            center=center,
            directions=(first / np.linalg.norm(first), second / np.linalg.norm(second)),
            matrix=m,
        )
    if same_sign:
        axes = tuple(math.sqrt(abs(k / w[i])) * v[:, i] for i in range(2))
        return Conic("ellipse", real=bool(k * w[0] < 0), center=center, axes=axes, matrix=m)
    # w0 < 0 < w1 (eigh's order): the vertices lie on the eigenvector whose eigenvalue has the sign of -k
    vertex, conjugate = (1, 0) if -k * w[1] > 0 else (0, 1)
    axes = (math.sqrt(abs(k / w[vertex])) * v[:, vertex], math.sqrt(abs(k / w[conjugate])) * v[:, conjugate])
    return Conic("hyperbola", center=center, axes=axes, matrix=m)


# ------------------------------------------------------------------------------------------------ two conics
def degenerate_members(m1: Any, m2: Any) -> list[np.ndarray]:
    """The real degenerate conics s M1 + t M2 of the pencil of two conics, det(s M1 + t M2) = 0 (one to three;
    none where the two conics are one): CLUCalc's ``FindAllDegConics``, each scaled to max |D_ij| = 1."""
    m1, m2 = (np.asarray(m, dtype=float) for m in (m1, m2))
    m1, m2 = m1 / max(float(np.max(np.abs(m1))), 1e-300), m2 / max(float(np.max(np.abs(m2))), 1e-300)

    def det(s: float, t: float) -> float:
        return float(np.linalg.det(s * m1 + t * m2))

    # the homogeneous cubic a s^3 + b s^2 t + c s t^2 + d t^3 from four of its values
    a, d = det(1, 0), det(0, 1)
    plus, minus = det(1, 1) - a - d, det(1, -1) - a + d  # b + c, c - b
    coefficients = np.array([a, (plus - minus) / 2, (plus + minus) / 2, d])
    size = float(np.max(np.abs(coefficients)))
    members: list[np.ndarray] = []
    if size <= TOL:
        return members  # every member degenerate: the conics coincide (or are both degenerate alike)
    if abs(a) <= TOL * size:
        members.append(m1)  # t = 0 is a root
    for root in np.roots(np.trim_zeros(coefficients / size, "f")):
        if abs(root.imag) <= 1e-7 * (1 + abs(root.real)):
            members.append(float(root.real) * m1 + m2)
    return [member / float(np.max(np.abs(member))) for member in members if np.max(np.abs(member)) > 0]


def _lines(d: np.ndarray) -> list[np.ndarray]:
    """The real lines (homogeneous 3-vectors l, l . p = 0) of a degenerate conic D (rank 2: two lines, real
    where its two non-zero eigenvalues differ in sign; rank 1: one double line)."""
    w, v = np.linalg.eigh(d)
    order = np.argsort(-np.abs(w))
    w, v = w[order], v[:, order]
    if abs(w[1]) <= 1e-6 * abs(w[0]):
        return [v[:, 0]]
    if w[0] * w[1] > 0:
        return []  # two complex lines: their one real point is tested by the caller
    return [math.sqrt(abs(w[0])) * v[:, 0] + sign * math.sqrt(abs(w[1])) * v[:, 1] for sign in (1, -1)]


def _meet_line(line: np.ndarray, m: np.ndarray) -> list[np.ndarray]:
    """The finite real points where the line l . p = 0 meets the conic p^T M p = 0 (none where the line lies in
    the conic)."""
    _, _, vt = np.linalg.svd(line.reshape(1, 3))
    a, b = vt[1], vt[2]  # p = u a + v b spans the line
    qa, qb, qc = float(a @ m @ a), float(a @ m @ b), float(b @ m @ b)
    size = max(abs(qa), abs(qb), abs(qc))
    if size <= TOL:
        return []
    disc = qb * qb - qa * qc
    if disc < -TOL * size * size:
        return []
    root = math.sqrt(max(disc, 0.0))
    if abs(qa) >= abs(qc):
        found = [((-qb + sign * root) / qa) * a + b for sign in (1, -1)]
    else:
        found = [a + ((-qb + sign * root) / qc) * b for sign in (1, -1)]
    return [p[:2] / p[2] for p in found if abs(p[2]) > TOL * float(np.linalg.norm(p))]


def _on(m: np.ndarray, xy: np.ndarray) -> bool:
    p = np.array([xy[0], xy[1], 1.0])
    return abs(float(p @ m @ p)) <= 1e-7 * float(np.max(np.abs(m))) * float(p @ p)


def intersection(m1: Any, m2: Any) -> list[np.ndarray]:
    """The real points common to the conics p^T M1 p = 0 and p^T M2 p = 0 (up to four), sorted by x then y:
    each degenerate conic of their pencil split into lines, each line met with both conics, the points
    that lie on both kept (CLUCalc's ``IntersectConics`` takes one line pair of the pencil the same way)."""
    m1, m2 = (np.asarray(m, dtype=float) for m in (m1, m2))
    m1, m2 = m1 / max(float(np.max(np.abs(m1))), 1e-300), m2 / max(float(np.max(np.abs(m2))), 1e-300)
    found: list[np.ndarray] = []
    for member in degenerate_members(m1, m2):
        lines = _lines(member)
        candidates = [p for line in lines for m in (m1, m2) for p in _meet_line(line, m)]
        if not lines:  # two complex lines meeting in one real point, which may lie on both conics
            w, v = np.linalg.eigh(member)
            p = v[:, int(np.argmin(np.abs(w)))]
            if abs(p[2]) > TOL:
                candidates.append(p[:2] / p[2])
        for p in candidates:
            if _on(m1, p) and _on(m2, p) and all(np.linalg.norm(p - q) > 1e-6 * (1 + np.linalg.norm(q)) for q in found):
                found.append(p)
    return sorted(found, key=lambda p: (round(float(p[0]), 9), round(float(p[1]), 9)))


# ------------------------------------------------------------------------------------------------ drawing
def _xyz(p: np.ndarray) -> list[float]:
    return [float(p[0]), float(p[1]), 0.0]


def _line(support: np.ndarray, direction: np.ndarray) -> tuple[str, dict[str, Any]]:
    s, d = np.array(_xyz(support)), np.array(_xyz(direction))
    return "line", {"support": s, "direction": d, "moment": np.cross(s, d)}


def shapes(found: Conic) -> list[tuple[str, dict[str, Any]]]:
    """The scene entries (kind, parameters) of what a C2 blade represents, in the plane z = 0: a point, the
    points of an intersection, a line (the scene's ``line``: support, direction, moment), a line pair, and the
    curves sampled as ``polyline`` entries (an ellipse closed; each branch of a hyperbola, and a parabola, out
    to :data:`REACH` from its centre or vertex). An imaginary ellipse or pair of lines carries ``real`` False."""
    kind = found.kind
    center = np.zeros(2) if found.center is None else found.center  # (every kind below that reads it fills it)
    if kind == "point":
        return [("point", {"center": _xyz(center)})]
    if kind == "points":
        return [("point", {"center": _xyz(p)}) for p in found.points]
    if kind == "line":
        return [_line(found.supports[0], found.directions[0])]
    if kind == "line_pair":
        return [_line(center, d) for d in found.directions]
    if kind == "parallel_lines":
        lines = [_line(s, found.directions[0]) for s in found.supports]
        return [(k, {**p, "real": found.real}) for k, p in lines]
    if kind == "ellipse":
        t = np.linspace(0, 2 * math.pi, ELLIPSE_STEPS, endpoint=False)
        a, b = found.axes
        vertices = center + np.outer(np.cos(t), a) + np.outer(np.sin(t), b)
        return [("polyline", {"vertices": [_xyz(p) for p in vertices], "closed": True, "real": found.real})]
    if kind == "hyperbola":
        a, b = found.axes
        top = math.atan(REACH / float(np.linalg.norm(b)))  # center +- (sec(t) a + tan(t) b), |tan(t) b| <= REACH
        t = np.linspace(-top, top, BRANCH_STEPS)
        branch = np.outer(1 / np.cos(t), a) + np.outer(np.tan(t), b)
        return [
            ("polyline", {"vertices": [_xyz(center + side * p) for p in branch], "closed": False}) for side in (1, -1)
        ]
    if kind == "parabola":
        u, d = found.axes
        top = min(math.sqrt(REACH / float(np.linalg.norm(d))), REACH)
        s = np.linspace(-1, 1, BRANCH_STEPS)
        s = top * s * np.abs(s)  # denser near the vertex
        vertices = center + np.outer(s, u) + np.outer(s * s, d)
        return [("polyline", {"vertices": [_xyz(p) for p in vertices], "closed": False})]
    return []
