"""The geometric subproblems of analytic inverse kinematics, in CGA: turning a point about a joint's line, the
circle it sweeps, and the point pairs where such circles meet spheres and planes (thesis sec. 6.2, 7.2).

A revolute joint's axis is a normalised standard-form line L (L^2 = -1), its motor J(q) = cos(q/2) + sin(q/2) L
(:mod:`cgalab.kinematics.chain`). These are the Paden-Kahan subproblems of screw theory written with CGA's
objects instead of vector algebra:

* :func:`turned` (subproblem 1): the angle q about L that takes a point A to a point B at the same distance from L,
  read from the two planes through L and each point, pi_A = A . L and pi_B = B . L (a point's inner product with
  a line is the plane through both). J turns pi_A into pi_B = J pi_A ~J = J^2 pi_A (a plane through L
  anticommutes with L), so pi_B pi_A = |pi_A| |pi_B| (cos q + sin q L) and

      q = atan2(-(pi_B ^ pi_A) * L, pi_B * pi_A);

* :func:`orbit` the circle a point P sweeps about L: the plane through P orthogonal to L, P . (u ^ einf) for L's
  direction u, meets the sphere about a point C of L through P, P . (C ^ einf);
* :func:`pair` the two points of the meet of three rounds or planes s1 ^ s2 ^ s3 (eq. 6.11), which subproblems 2
  (two joints whose lines meet, :func:`spherical`) and 3 (a joint that brings a point to a distance from
  another) reduce to, with whether they are real.

Everything here runs on NumPy arrays and on the compiler's traced values alike (one source for the interpreted
and the compiled solvers). Degenerate cases are decided by a squared distance against ``tiny`` (a squared
length): a point on the line has no plane through it and the line (:func:`turned` then answers 0).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from cgalab.algebra import CGA, MultiVector
from cgalab.algebra.multivector import unwrap
from cgalab.algebra.numeric import as_float, where
from cgalab.cga.basis import euclidean
from cgalab.cga.readers import pair_points

EINF = CGA.einf

#: a point pair is real when its squared radius is above -PAIR_SLACK (in units of the arm's size squared): points
#: that coincide up to rounding (a stretched elbow, a wrist at its singularity) are one double point, not imaginary
PAIR_SLACK = 1e-12


def plane_through(line: MultiVector, p: MultiVector) -> MultiVector:
    """The plane (standard form) through the line and the point: P . L; zero where P is on L."""
    return (p | line).grade(1)


def across(direction: np.ndarray, p: MultiVector) -> MultiVector:
    """The plane (standard form) through P orthogonal to ``direction`` (3,): P . (u ^ einf) = u + (p . u) einf."""
    return (p | (euclidean(direction) ^ EINF)).grade(1)


def sphere_about(center: MultiVector, p: MultiVector) -> MultiVector:
    """The sphere (standard form) about ``center`` through P: P . (C ^ einf) = C - |p - c|^2 / 2 einf."""
    return (p | (center ^ EINF)).grade(1)


def sphere(center: MultiVector, radius: float) -> MultiVector:
    """The sphere (standard form) about a point with a constant radius, C - r^2 / 2 einf (eq. 7.15)."""
    return center - EINF * (0.5 * radius * radius)


def orbit(direction: np.ndarray, center: MultiVector, p: MultiVector) -> MultiVector:
    """The circle (standard form) that P sweeps about the line through ``center`` along ``direction``."""
    return across(direction, p) ^ sphere_about(center, p)


def pair(rounds: MultiVector, scale: float) -> tuple[MultiVector, MultiVector, Any]:
    """The two points of a standard-form point pair (the meet s1 ^ s2 ^ s3) and whether they are real.

    Eq. 6.11 (:func:`cgalab.cga.readers.pair_points`) with the tolerance :data:`PAIR_SLACK` relative to
    ``scale ** 2`` (the arm's size): a pair whose squared radius is within it of zero is read as its one double
    point. The points' order is the pair's orientation (the first has the minus sign of eq. 6.11), which moves
    continuously with its three objects: it labels the branches of a solver.
    """
    return pair_points(rounds.undual(), tolerance=PAIR_SLACK * scale * scale)


class Turn(NamedTuple):
    """A joint's angle and its motor J = cos(q/2) + sin(q/2) L (up to sign: the same motion)."""

    angle: Any
    motor: MultiVector


def turned(line: MultiVector, a: MultiVector, b: MultiVector, tiny: float) -> Turn:
    """The angle q in (-pi, pi] with J(q) A ~J(q) = B for the joint motor J(q) = cos(q/2) + sin(q/2) L (module
    docstring), and that motor; 0 (and J = 1) where A lies within sqrt(``tiny``) of the line (any angle would do).

    The motor comes from the cosine and sine without trigonometry (the thesis's half angles, eq. 7.8-7.9, taken
    on the side where they are accurate): cos(q/2) = sqrt((1 + c) / 2), sin(q/2) = s / (2 cos(q/2)) for c >= 0,
    else sin(q/2) = sqrt((1 - c) / 2), cos(q/2) = s / (2 sin(q/2)) (which may be -J: the same motion).
    """
    pa, pb = plane_through(line, a), plane_through(line, b)
    cosine = as_float(pb.scalar_product(pa).scalar())
    sine = -as_float((pb ^ pa).scalar_product(line).scalar())
    off = as_float(pa.scalar_product(pa).scalar()) > tiny  # |pi_A|^2 is A's squared distance from L
    size = np.sqrt(cosine * cosine + sine * sine)
    c = unwrap(where(off, cosine / where(off, size, 1.0), 1.0))  # (a traced 0-d array compares as booleans)
    s = unwrap(where(off, sine / where(off, size, 1.0), 0.0))
    upper = c >= 0
    big = np.sqrt(0.5 * (1.0 + where(upper, c, -c)))  # cos(q/2) where c >= 0, else |sin(q/2)|
    small = s / (2.0 * big)
    half_cos, half_sin = where(upper, big, small), where(upper, small, big)
    return Turn(where(off, np.arctan2(sine, cosine), 0.0), line * half_sin + half_cos)


def moved(m: MultiVector, p: MultiVector) -> MultiVector:
    """The point M P ~M (grade 1 kept: a versor's other grades are zero)."""
    return m.sandwich(p).grade(1)


def spherical(
    first: Any, second: Any, p: MultiVector, q: MultiVector, center: MultiVector, scale: float, tiny: float
) -> list[tuple[Turn, Turn, Any, MultiVector]]:
    """Subproblem 2: the turns (a, b) of two joints whose lines meet at ``center`` with J_a(a) J_b(b) P = Q
    (|P - center| = |Q - center|), both solutions, each as (turn a, turn b, real, X).

    ``first``/``second``: (line, direction) of the joints. J_b P ~J_b = ~J_a Q J_a = X lies on the circle P sweeps
    about the second line and on the one Q sweeps about the first, both on the sphere about the centre through P:
    X is a point of the pair across_b(P) ^ across_a(Q) ^ sphere (two circles on one sphere meet twice), then
    b = turn(L_b, P, X) and a = turn(L_a, X, Q). Where Q lies on the first line (its circle is a point: the
    joints' singularity) a = 0 (:func:`turned`).
    """
    (line_a, u_a), (line_b, u_b) = first, second
    x1, x2, real = pair(across(u_b, p) ^ across(u_a, q) ^ sphere_about(center, p), scale)
    return [(turned(line_a, x, q, tiny), turned(line_b, p, x, tiny), real, x) for x in (x1, x2)]
