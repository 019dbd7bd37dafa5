"""Distances and angles from inner products (thesis sec. 5.1, 6.1).

For a point P = x + x^2/2 einf + e0 and a plane pi = n + d einf with |n| = 1, the inner product of vectors
(eq. 5.10) gives: P . Q = -|x - y|^2 / 2 (eq. 5.11), P . pi = x . n - d (eq. 5.12), pi . S = n . s - d
(eq. 5.13), 2 S1 . S2 = r1^2 + r2^2 - |s2 - s1|^2 (eq. 5.14) and 2 P . S = r^2 - |s - x|^2 (eq. 5.15).
Every function normalises its inputs first (points and spheres to e0 coefficient 1, planes to unit normals),
so any scale of the inputs gives the same answer; spheres and planes are read in the form they carry (a direct
one, ``sphere_through`` or ``plane_through``, is measured through its standard form).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from cgalab.algebra import MultiVector
from cgalab.algebra.multivector import unwrap
from cgalab.cga.basis import TOLERANCE, VECTOR, einf, euclidean_part, parameter, require_cga, restrict
from cgalab.cga.entities import as_direct, as_point, as_standard, reading
from cgalab.errors import DegenerateError, GradeError, ParameterError


def _inner(a: MultiVector, b: MultiVector) -> np.ndarray:
    return np.asarray((a | b).scalar(), dtype=float)


def normalize_round(s: MultiVector, name: str = "sphere") -> MultiVector:
    """A point or sphere (vector) scaled to e0 coefficient 1, i.e. -S . einf = 1."""
    s = restrict(as_standard(s, name), VECTOR, f"{name} must be a vector (a point or a sphere)")
    weight = -_inner(s, einf)
    if np.any(np.abs(weight) <= TOLERANCE * s.coefficient_norm()):
        raise DegenerateError(f"{name} has no e0 part: it is a plane (or einf), not a point or sphere")
    return s / weight


def normalize_plane(p: MultiVector, name: str = "plane") -> MultiVector:
    """A plane n + d einf scaled to |n| = 1; a :class:`CGAError` for vectors with an e0 part (spheres)."""
    p = restrict(as_standard(p, name), VECTOR, f"{name} must be a plane vector n + d einf")
    length = np.linalg.norm(euclidean_part(p), axis=-1)
    if np.any(np.abs(np.asarray(p["e0"])) > TOLERANCE * np.maximum(length, 1e-300)) or np.any(length == 0):
        raise ParameterError(f"{name} is not a plane n + d einf (it has an e0 part or no normal)")
    return p / length


def distance(a: Any, b: Any) -> Any:
    """Euclidean distance of two points, sqrt(-2 P . Q) (eq. 5.11); points as coordinates or conformal points."""
    p, q = normalize_round(as_point(a, "a"), "a"), normalize_round(as_point(b, "b"), "b")
    return unwrap(np.sqrt(np.maximum(-2.0 * _inner(p, q), 0.0)))


def signed_distance(x: Any, plane: MultiVector) -> Any:
    """Signed distance P . pi = x . n - d of a point from a plane (eq. 5.12): positive on the normal's side."""
    return unwrap(_inner(normalize_round(as_point(x, "x"), "x"), normalize_plane(plane)))


def plane_sphere_distance(plane: MultiVector, sphere: MultiVector) -> Any:
    """pi . S = n . s - d (eq. 5.13): signed distance of the sphere's centre from the plane."""
    return unwrap(_inner(normalize_plane(plane), normalize_round(sphere)))


def sphere_product(s1: MultiVector, s2: MultiVector) -> Any:
    """S1 . S2 of normalised spheres: (r1^2 + r2^2 - |s2 - s1|^2) / 2 (eq. 5.14)."""
    return unwrap(_inner(normalize_round(s1, "s1"), normalize_round(s2, "s2")))


def side(x: Any, sphere: MultiVector, tolerance: float = TOLERANCE) -> Any:
    """+1 inside, 0 on, -1 outside the sphere: the sign of 2 P . S = r^2 - |s - x|^2 (eq. 5.15).

    "On" means within ``tolerance`` (>= 0) times (1 + r^2) of zero.
    """
    tolerance = parameter(tolerance, "tolerance", 0.0)
    s = normalize_round(sphere)
    value = 2.0 * _inner(normalize_round(as_point(x, "x"), "x"), s)
    r2 = np.asarray((s * s).scalar(), dtype=float)
    return unwrap(np.where(np.abs(value) <= tolerance * (1.0 + np.abs(r2)), 0, np.sign(value)).astype(int))


def inside(x: Any, sphere: MultiVector, tolerance: float = TOLERANCE) -> Any:
    """Is the point strictly inside the sphere (eq. 5.15)?"""
    return unwrap(np.asarray(side(x, sphere, tolerance)) > 0)


def angle(o1: MultiVector, o2: MultiVector) -> Any:
    """Angle between two lines or two planes, arccos(o1 . o2 / (|o1| |o2|)) (eq. 6.1-6.2), in [0, pi].

    Both are taken in one representation: where the forms they carry differ, o2 is converted to the form of o1
    (objects without forms must be given in one representation). |o| is the signed magnitude
    sign(o . o) sqrt(|o . o|), so that an object makes angle 0 with itself in either representation (the
    dual only switches between the two supplementary angles, as the thesis remarks after eq. 6.4).
    """
    a, b = require_cga(o1, "o1"), require_cga(o2, "o2")
    if reading(b) != reading(a):
        b = as_standard(b, "o2") if reading(a) == "standard" else as_direct(b, "o2")
    if a.grades != b.grades or len(a.grades) != 1:
        raise GradeError("angle needs two blades of one grade (two lines or two planes in the same representation)")
    aa, bb, ab = _inner(a, a), _inner(b, b), _inner(a, b)
    if np.any(aa == 0) or np.any(bb == 0):
        raise DegenerateError("angle: one of the objects has zero magnitude")
    cosine = ab / (np.sign(aa) * np.sqrt(np.abs(aa) * np.abs(bb)))
    return unwrap(np.arccos(np.clip(cosine, -1.0, 1.0)))
