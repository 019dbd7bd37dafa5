"""How :meth:`~cgalab.cga.classify.Classification.blade` rebuilds an entity from its parameters, kind by kind.

Each builder takes a :class:`~cgalab.cga.classify.Classification` and returns the blade and the form it is
built in (a standard form is the dual of a direct one; ``blade()`` converts to the form the blade was read in):
S = P - rho^2/2 einf (eq. 2.24), pi = n + d einf (eq. 2.26), Z = S ^ pi (eq. 2.28), Pp = S ^ L (eq. 2.33),
L* = P1 ^ P2 ^ einf (eq. 2.31), a flat point P ^ einf, tangents as rounds of radius zero, directions u ^ einf
and B ^ einf.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from cgalab.algebra import CGA, MultiVector
from cgalab.algebra.forms import DIRECT, STANDARD
from cgalab.cga.basis import einf

if TYPE_CHECKING:
    from cgalab.cga.classify import Classification


def up(x: Any) -> MultiVector:
    """The conformal point x + x^2/2 einf + e0 (eq. 2.20) of coordinates (..., 3), unchecked (NaN passes)."""
    x = np.asarray(x, dtype=float)
    return CGA.vector(
        np.concatenate([x, 0.5 * np.sum(x * x, axis=-1, keepdims=True), np.ones(x.shape[:-1] + (1,))], axis=-1)
    )


def sphere_of(c: Classification) -> MultiVector:
    """S = P - rho^2/2 einf (eq. 2.24) of a round's centre and signed rho^2, standard form."""
    center = np.asarray(c.center, dtype=float)
    rho2 = np.asarray(c.radius_squared, dtype=float)[..., None]
    return CGA.vector(
        np.concatenate(
            [center, 0.5 * (np.sum(center * center, axis=-1, keepdims=True) - rho2), np.ones_like(rho2)], axis=-1
        )
    )


def plane_of(normal: Any, distance: Any) -> MultiVector:
    """pi = n + d einf (eq. 2.26), standard form."""
    normal, distance = np.asarray(normal, dtype=float), np.asarray(distance, dtype=float)[..., None]
    return CGA.vector(np.concatenate([normal, distance, np.zeros_like(distance)], axis=-1))


def line_of(support: Any, direction: Any) -> MultiVector:
    """L* = P(s) ^ P(s + u) ^ einf (eq. 2.31), direct form, directed along u."""
    support = np.asarray(support, dtype=float)
    return up(support) ^ up(support + np.asarray(direction, dtype=float)) ^ einf


def build_point(c: Classification) -> tuple[MultiVector, str]:
    return up(c.center), DIRECT


def build_sphere(c: Classification) -> tuple[MultiVector, str]:
    return sphere_of(c), STANDARD  # rho^2 = 0: the point P itself (a tangent of grade 4)


def build_circle(c: Classification) -> tuple[MultiVector, str]:
    """Z = S ^ pi (eq. 2.28): the sphere of the circle's centre and rho^2 meets the plane through the centre."""
    normal = np.asarray(c.normal, dtype=float)
    return sphere_of(c) ^ plane_of(normal, np.sum(normal * np.asarray(c.center, dtype=float), axis=-1)), STANDARD


def build_point_pair(c: Classification) -> tuple[MultiVector, str]:
    """Pp = S ^ L (eq. 2.33): the sphere of the pair's centre and rho^2 meets the line through it along the pair."""
    return sphere_of(c) ^ line_of(c.center, c.direction).dual(), STANDARD


def build_plane(c: Classification) -> tuple[MultiVector, str]:
    return plane_of(c.normal, c.distance), STANDARD


def build_line(c: Classification) -> tuple[MultiVector, str]:
    return line_of(c.support, c.direction), DIRECT


def build_flat_point(c: Classification) -> tuple[MultiVector, str]:
    return up(c.center) ^ einf, DIRECT


def build_infinity(c: Classification) -> tuple[MultiVector, str]:
    return einf, DIRECT  # a vector X with X ^ einf = 0 is a multiple of einf


def build_vector_direction(c: Classification) -> tuple[MultiVector, str]:
    return CGA.multivector(np.asarray(c.direction, dtype=float), blades=("e1", "e2", "e3")) ^ einf, DIRECT


def build_bivector_direction(c: Classification) -> tuple[MultiVector, str]:
    """B ^ einf with B = n1 e2^e3 - n2 e1^e3 + n3 e1^e2, the bivector of normal n (as classify reads it)."""
    n = np.asarray(c.normal, dtype=float)
    b = np.stack([n[..., 2], -n[..., 1], n[..., 0]], axis=-1)
    return CGA.multivector(b, blades=("e1^e2", "e1^e3", "e2^e3")) ^ einf, DIRECT


def build_trivector_direction(c: Classification) -> tuple[MultiVector, str]:
    return CGA.blade("e1^e2^e3^einf"), DIRECT  # a 4-vector X with X ^ einf = 0 = einf . X: the plane at infinity
