"""Which analytic solver a chain admits, read from its joint lines at the zero configuration (never from a name).

In the product-of-exponentials form of a chain (:mod:`cgalab.kinematics.chain`), M(q) = J_1(q_1) ... J_n(q_n)
M(0), each J_k(q) = cos(q/2) + sin(q/2) L_k about joint k's line L_k in the base frame at q = 0 (a normalised
standard-form line). Two normalised lines have L_i L_j = -cos(a) + ... - d sin(a) I_4 + ...: the scalar part gives
the angle a between them, the 4-vector part d sin(a), d their distance. So, in CGA:

* parallel:  1 - |L_i . L_j| below the tolerance (|cos a| = 1);
* meeting:   not parallel and |<L_i L_j>_4| / sin(a) = d below the tolerance (relative to the arm's size).

The families (:data:`FAMILIES`), all of revolute joints:

* ``"srs"``: 7 joints, lines 1, 2, 3 meet in a shoulder point S and 5, 6, 7 in a wrist point W (S != W), joint 4
  the elbow between them (neither S nor W on its line; lines 1 and 3 may coincide, as the iiwa's do at q = 0):
  the KUKA LBR iiwa, the thesis's ch. 7 arm;
* ``"spherical_wrist"``: 6 joints, lines 4, 5, 6 meet in a wrist point W, lines 2 and 3 parallel and line 1 not
  parallel to them (PUMA 560, KUKA KR, ABB IRB 140);
* ``"ur"``: 6 joints, lines 2, 3, 4 parallel, line 1 not parallel to them, lines 5 and 6 meet (in W), line 5 not
  parallel to line 4, and no spherical wrist (UR3/5/10, e-series).

:func:`geometry` returns the :class:`Geometry` record the solvers are built from, or None.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from cgalab.algebra import CGA, MultiVector
from cgalab.algebra.numeric import as_float
from cgalab.cga.entities import point
from cgalab.cga.versors import axis_line
from cgalab.kinematics.products import MOTOR, forward_kernel

if TYPE_CHECKING:
    from cgalab.kinematics.chain import Chain

FAMILIES = ("srs", "spherical_wrist", "ur")
#: lines are parallel, or meet, within this tolerance (angles in radians, distances relative to the arm's size)
TOLERANCE = 1e-9


@dataclass(frozen=True, eq=False)
class Geometry:
    """A chain's joint lines at q = 0 and the points its analytic solver turns about.

    ``lines``: each joint's normalised standard-form line L_k in the base frame; ``points`` (dof, 3) a point of
    each line and ``directions`` (dof, 3) its unit direction; ``home``: the tip's motor M(0) (coefficients on
    :data:`~cgalab.kinematics.products.MOTOR`); ``scale``: the arm's size (the largest distance of a joint
    point or the tip from the base origin, at least 1e-3 of a unit), the unit of every tolerance;
    ``shoulder``/``wrist``: where lines meet (3,) (the shoulder only for "srs").
    """

    family: str
    lines: tuple[MultiVector, ...]
    points: np.ndarray
    directions: np.ndarray
    home: np.ndarray
    scale: float
    wrist: np.ndarray
    shoulder: np.ndarray | None = None


def zero_lines(chain: Chain) -> tuple[list[MultiVector], np.ndarray, np.ndarray, np.ndarray]:
    """(lines L_k, their points, their directions, the tip's motor) of the chain at q = 0."""
    motors = forward_kernel(chain, [0.0] * chain.dof, frames=True)
    lines, points, directions = [], [], []
    for k, m in enumerate(motors[:-1]):
        frame = m  # the partial product O_0 J_0 ... O_k J_k at q = 0: joint k's frame
        origin = point(np.zeros(3))
        lines.append(frame.sandwich(axis_line(chain.directions[k])).grade(2))
        points.append(_coordinates(frame.sandwich(origin).grade(1)))
        tip = frame.sandwich(point(chain.directions[k])).grade(1)
        directions.append(_coordinates(tip) - points[-1])
    home = np.array([float(as_float(motors[-1][b])) for b in MOTOR])
    return lines, np.array(points).reshape(-1, 3), np.array(directions).reshape(-1, 3), home


def _coordinates(p: MultiVector) -> np.ndarray:
    w = float(as_float(p["e0"]))
    return np.array([float(as_float(p[b])) for b in ("e1", "e2", "e3")]) / w


def parallel(a: MultiVector, b: MultiVector) -> bool:
    """Whether two normalised lines are parallel (either orientation): sin(a) <= TOLERANCE (:func:`_sine`)."""
    return _sine(a, b) <= TOLERANCE


def meet(a: MultiVector, b: MultiVector, scale: float) -> bool:
    """Whether two normalised lines meet in one point: not parallel and their distance |<L_a L_b>_4| / sin(a) is
    at most TOLERANCE * scale."""
    if parallel(a, b):
        return False
    product = (a * b).grade(4)
    return float(np.abs(np.asarray(product.values, dtype=float)).max(initial=0.0)) / _sine(a, b) <= TOLERANCE * scale


def _sine(a: MultiVector, b: MultiVector) -> float:
    """sin of the angle between two normalised lines: the Euclidean part of <L_a L_b>_2 is the commutator of their
    directions' bivectors, of size sin(a) (read directly: 1 - cos(a)^2 would lose the digits of small angles)."""
    part = (a * b).grade(2)
    return float(np.sqrt(sum(float(as_float(part[blade])) ** 2 for blade in ("e1^e2", "e1^e3", "e2^e3"))))


def distance(line: MultiVector, x: np.ndarray) -> float:
    """The distance of the point x from a normalised line: |P . L| (the plane through both, whose square is the
    squared distance)."""
    plane = (point(x) | line).grade(1)
    return float(np.sqrt(max(0.0, float(as_float(plane.scalar_product(plane).scalar())))))


def common_point(points: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """The point nearest to lines that meet (least squares: sum_k (I - u_k u_k^T) (x - p_k) = 0)."""
    projectors = np.eye(3) - directions[:, :, None] * directions[:, None, :]
    return np.linalg.solve(projectors.sum(axis=0), np.einsum("kij,kj->i", projectors, points))


def geometry(chain: Chain) -> Geometry | None:
    """The chain's :class:`Geometry` when it belongs to one of :data:`FAMILIES`, else None (module docstring)."""
    dof = chain.dof
    if dof not in (6, 7) or any(kind == "prismatic" for kind in chain.kinds):
        return None
    lines, points, directions, home = zero_lines(chain)
    tip = _coordinates(CGA.from_rows(list(home), MOTOR).sandwich(point(np.zeros(3))).grade(1))
    scale = max(1e-3, float(np.max(np.linalg.norm(np.vstack([points, tip]), axis=-1))))

    def meeting(*k: int) -> np.ndarray | None:
        """The point where the lines k pass through (consecutive ones meet, all pass within the tolerance of one
        point: at q = 0 the iiwa's lines 1 and 3 coincide), or None."""
        if not all(meet(lines[i], lines[j], scale) for i, j in zip(k, k[1:])):
            return None
        at = common_point(points[list(k)], directions[list(k)])
        return at if max(distance(lines[i], at) for i in k) <= TOLERANCE * scale else None

    def record(family: str, wrist: np.ndarray, shoulder: np.ndarray | None = None) -> Geometry:
        return Geometry(family, tuple(lines), points, directions, home, scale, wrist, shoulder)

    if dof == 7:
        shoulder, wrist = meeting(0, 1, 2), meeting(4, 5, 6)
        if shoulder is None or wrist is None or np.linalg.norm(wrist - shoulder) <= TOLERANCE * scale:
            return None
        off = [distance(lines[3], x) > TOLERANCE * scale for x in (shoulder, wrist)]
        return record("srs", wrist, shoulder) if all(off) else None
    wrist = meeting(3, 4, 5)
    if wrist is not None:
        if parallel(lines[1], lines[2]) and not parallel(lines[0], lines[1]):
            return record("spherical_wrist", wrist)
        return None
    plane_arm = parallel(lines[1], lines[2]) and parallel(lines[2], lines[3]) and not parallel(lines[0], lines[1])
    wrist = meeting(4, 5)
    if plane_arm and wrist is not None and not parallel(lines[3], lines[4]):
        return record("ur", wrist)
    return None


def describe(chain: Chain) -> str:
    """Why a chain has no analytic solver, in words (for the error of the analytic API)."""
    kinds = ", ".join(sorted(set(chain.kinds)))
    return (
        f"the chain {chain.name!r} ({chain.dof} joints: {kinds}) belongs to none of the analytic families "
        f"{FAMILIES}: 'srs' needs 7 revolute joints whose lines 1-3 and 5-7 meet in points, 'spherical_wrist' "
        "6 whose lines 4-6 meet and 2, 3 are parallel, 'ur' 6 whose lines 2-4 are parallel and 5, 6 meet "
        "(within a tolerance of 1e-9); use the numeric chain.solve"
    )
