"""The swivel angles at which an SRS chain (the iiwa, the thesis's ch. 7 arm) reaches a pose within its joint
limits, in closed form (the question of Shimizu et al., IEEE T-RO 2008, for the analytic solver of
:mod:`cgalab.kinematics.analytic`).

For a pose the elbow joint q4 is fixed by the wrist centre's distance from the shoulder, and the shoulder rotation
is N(phi) = Rot(u, phi) N(0): the swivel turns the arm about the shoulder-wrist direction u. The wrist's rotation
is then R4(q4)^T N(phi)^T R* (R* the target's rotation without the tip's home orientation). Every entry of both
is an affine function of (cos(phi), sin(phi)).

A joint of a spherical triple (lines a, b, c meeting in a point, rotation N = R_a R_b R_c) reaches a value v
only where one of these affine functions vanishes (the rotations about a line keep the components along it):

    q_a = v:   u_b . (R_a(-v) N u_c) - u_b . u_c = 0,
    q_b = v:   u_a . N u_c - u_a . (R_b(v) u_c) = 0,
    q_c = v:   u_b . (R_c(v) N^T u_a) - u_b . u_a = 0,

each of the form alpha cos(phi) + beta sin(phi) + gamma = 0, with the roots phi = atan2(beta, alpha) +-
acos(-gamma / hypot(alpha, beta)) (the coefficients are read exactly from three angles, phi = 0, pi/2, pi). The
candidates are these roots for every swivel-dependent joint (1, 2, 3, 5, 6, 7) and the values v in its limits,
+-pi (where an angle wraps) and the middle joint's singular values (lines a and c aligned: there the branches
of the outer joints swap). Between two consecutive candidates no joint meets a limit, so one solve at each
midpoint decides a whole interval: the boundaries are exact, and no interval is missed however narrow
(``limits.feasible_swivel``, the human arm's question in arm7's Euler angles, is these intervals on
:meth:`Chain.human_arm`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from cgalab.errors import BatchShapeError
from cgalab.kinematics import analytic

if TYPE_CHECKING:
    from cgalab.kinematics.chain import Chain

TWO_PI = 2 * np.pi


def rotation(u: np.ndarray, angle: float) -> np.ndarray:
    """The rotation matrix by ``angle`` about the unit axis u, right-handed (Rodrigues)."""
    k = np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * (k @ k)


def roots(coefficients: np.ndarray) -> list[float]:
    """The angles in [0, 2 pi) where alpha cos(phi) + beta sin(phi) + gamma = 0 (none for a constant function)."""
    alpha, beta, gamma = coefficients
    size = np.hypot(alpha, beta)
    if size <= 1e-14 or abs(gamma) > size * (1 + 1e-12):
        return []
    base, spread = np.arctan2(beta, alpha), np.arccos(np.clip(-gamma / size, -1.0, 1.0))
    return [float(np.mod(base + spread, TWO_PI)), float(np.mod(base - spread, TWO_PI))]


def affine(f: Any) -> np.ndarray:
    """(alpha, beta, gamma) of f(phi) = alpha cos(phi) + beta sin(phi) + gamma, read at 0, pi/2 and pi."""
    f0, f1, f2 = f(0.0), f(0.5 * np.pi), f(np.pi)
    return np.array([(f0 - f2) / 2, f1 - (f0 + f2) / 2, (f0 + f2) / 2])


def conditions(u: np.ndarray, rotation_at: Any, values: list[list[float]]) -> list[float]:
    """Candidate swivel angles for the joints a, b, c (directions ``u`` (3, 3)) of a spherical triple whose
    rotation is ``rotation_at(phi)``: where joint j takes one of ``values[j]``."""
    ua, ub, uc = u
    tests = [
        lambda v: lambda phi: ub @ (rotation(ua, -v) @ rotation_at(phi) @ uc) - ub @ uc,
        lambda v: lambda phi: ua @ rotation_at(phi) @ uc - ua @ (rotation(ub, v) @ uc),
        lambda v: lambda phi: ub @ (rotation(uc, v) @ rotation_at(phi).T @ ua) - ub @ ua,
    ]
    found: list[float] = []
    for test, wanted in zip(tests, values):
        for v in wanted:
            found += roots(affine(test(v)))
    return found


def singular(u: np.ndarray) -> list[float]:
    """The middle joint's angles where the outer lines align: u_a . R_b(v) u_c = +-1."""
    ua, ub, uc = u
    out: list[float] = []
    for side in (1.0, -1.0):
        out += roots(affine(lambda v: ua @ rotation(ub, v) @ uc) - np.array([0.0, 0.0, side]))
    return out


def intervals(chain: Chain, target: Any, limits: Any = None) -> list[list[tuple[float, float]]]:
    """The feasible swivel intervals of each branch for one pose (see :meth:`Chain.swivel_intervals`), under
    ``limits`` (dof, 2) instead of the chain's where given."""
    shape = analytic._srs_shape(chain)
    matrix = analytic.target_matrix(target)
    if matrix.shape != (4, 4):
        raise BatchShapeError(f"swivel_intervals takes one pose, got a batch of shape {matrix.shape[:-2]}")
    bounds = chain.limits if limits is None else np.asarray(limits, dtype=float)
    at_zero = analytic.solve_all(chain, matrix, 0.0, limits=bounds)  # (raises for a matrix that is no pose)
    u = shape.directions
    goal = matrix[:3, :3] @ _home_rotation(shape).T  # R*: the rotation of J_1 ... J_7
    wrist_dir = analytic.elbow_circle(chain, matrix).normal
    candidates = [0.0]
    for e in (0, 1):
        q = at_zero.q[2 * e]
        if not at_zero.reachable[2 * e]:
            continue
        n0 = rotation(u[0], q[0]) @ rotation(u[1], q[1]) @ rotation(u[2], q[2])
        r4 = rotation(u[3], q[3])

        def shoulder(phi: float, n0: np.ndarray = n0) -> np.ndarray:
            return rotation(wrist_dir, phi) @ n0

        def wrist(phi: float, n0: np.ndarray = n0, r4: np.ndarray = r4) -> np.ndarray:
            return r4.T @ shoulder(phi, n0).T @ goal

        for joints, rotation_at in (((0, 1, 2), shoulder), ((4, 5, 6), wrist)):
            values = [_values(bounds, k) for k in joints]
            values[1] = values[1] + singular(u[list(joints)])
            candidates += conditions(u[list(joints)], rotation_at, values)
    cuts = np.unique(np.mod(np.array(candidates), TWO_PI))
    ends = np.append(cuts[1:], cuts[0] + TWO_PI)
    middles = np.mod((cuts + ends) / 2, TWO_PI)
    solved = analytic.solve_all(chain, np.broadcast_to(matrix, middles.shape + (4, 4)), middles, limits=bounds)
    return [
        union([[(float(a), float(b)) for a, b, ok in zip(cuts, ends, solved.valid[:, k]) if ok]])
        for k in range(len(analytic.BRANCHES))
    ]


def _values(limits: np.ndarray, k: int) -> list[float]:
    """The values where joint k's feasibility or representation can change: its finite limits and +-pi."""
    return [float(v) for v in limits[k] if np.isfinite(v)] + [np.pi]


def union(lists: list[list[tuple[float, float]]]) -> list[tuple[float, float]]:
    """The union of interval lists on the circle (intervals (start, end) in [0, 2 pi], start > end through 0), as
    sorted disjoint intervals in the same form."""
    pieces = []
    for start, end in (interval for found in lists for interval in found):
        pieces += [(start, TWO_PI), (0.0, end)] if start > end else [(start, end)]
    if not pieces:
        return []
    pieces.sort()
    merged = [list(pieces[0])]
    for start, end in pieces[1:]:
        if start <= merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], end)
        else:
            merged.append([start, end])
    if len(merged) == 1 and merged[0][0] <= 0.0 and merged[0][1] >= TWO_PI:
        return [(0.0, TWO_PI)]
    if len(merged) > 1 and merged[0][0] <= 0.0 and merged[-1][1] >= TWO_PI:
        first = merged.pop(0)
        merged[-1][1] = first[1]
    return [(float(a), float(b)) for a, b in merged]


def _home_rotation(shape: Any) -> np.ndarray:
    from cgalab.kinematics.products import pose_matrix

    return np.array(pose_matrix(list(shape.home)))[:3, :3]
