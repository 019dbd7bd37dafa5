"""Inverse kinematics of a :class:`~cgalab.kinematics.Chain`: damped least squares (Levenberg-Marquardt), batched.

The error of the current tip pose (R, t) to the target (R*, t*) is the 6-vector e = (t* - t; r), r the rotation
vector of R* R^T (read from the quaternion q* ~q of the poses' rotors), both in the base frame's axes at the
tip's origin: the frame of the "local_world_aligned" Jacobian J (:meth:`Chain.jacobian`), so that e ~ J dq to
first order. (The motor logarithm log(M* ~M) would be a screw about the base origin whose linear part mixes the
position and orientation errors; the 6-vector keeps the two tolerances, metres and radians, separate.)

Each iteration proposes dq = J^T (J J^T + lambda I)^-1 e for every entry at once, projects q + dq into the joint
limits (clipping) and keeps it only where the error decreased; lambda falls on success and rises on failure.
A joint at a limit that the step would push outwards is dropped from that step (its column zeroed, the step
solved again), so that the projected step stays a descent direction for the other joints.
Entries that make no progress for :data:`PATIENCE` iterations, or reach ``max_iterations`` on one start, restart
from a random configuration within the limits (:meth:`Chain.random`), up to ``seeds`` times. Every entry keeps
the best configuration it has seen, so an unreachable target returns success False and that configuration.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from cgalab.algebra.numeric import as_float
from cgalab.cga.basis import coefficients
from cgalab.cga.dual_quaternions import from_matrix4
from cgalab.errors import BatchShapeError, ParameterError

if TYPE_CHECKING:
    from cgalab.kinematics.chain import Chain

PATIENCE = 6  # iterations without a 1 % decrease of a start's best error before it restarts
LAMBDA0, LAMBDA_MIN, LAMBDA_MAX = 1e-2, 1e-12, 1e8


@dataclass(frozen=True)
class IKResult:
    """Solutions of a batch of IK problems (batch shape ``...`` of the target)."""

    q: np.ndarray  #: (..., dof) the best configuration found, within the joint limits
    success: np.ndarray  #: (...) bool: both errors (or the position error alone) within the tolerance
    position_error: np.ndarray  #: (...) metres, |t* - t|
    orientation_error: np.ndarray  #: (...) radians, the angle of R* R^T
    iterations: np.ndarray  #: (...) int, iterations spent, all starts together


def _target(target: Any) -> tuple[np.ndarray, np.ndarray]:
    """(positions (..., 3), unit quaternions (..., 4)) of a target: matrices, a Pose or (position, quaternion)."""
    if hasattr(target, "motor") and hasattr(target, "quaternion"):  # a chain.Pose (not imported: no cycle)
        return _finite(target.position, "target position"), _finite(target.quaternion, "target quaternion")
    if isinstance(target, tuple):
        if len(target) != 2:
            raise ParameterError(f"a target tuple is (position, quaternion), got {len(target)} items")
        position = _finite(as_float(target[0], "target position"), "target position")
        quaternion = _finite(as_float(target[1], "target quaternion"), "target quaternion")
        if position.shape[-1:] != (3,) or quaternion.shape[-1:] != (4,):
            raise BatchShapeError(f"target position (..., 3) and quaternion (..., 4) expected, got "
                                  f"{position.shape} and {quaternion.shape}")
        if position.shape[:-1] != quaternion.shape[:-1]:
            raise BatchShapeError(f"target position {position.shape} and quaternion {quaternion.shape} "
                                  f"have different batch shapes")
        norm = np.linalg.norm(quaternion, axis=-1, keepdims=True)
        if not np.all(np.abs(norm - 1.0) <= 1e-6):
            raise ParameterError("the target quaternion is not a unit quaternion (within 1e-6)")
        return position, quaternion / norm
    matrix = _finite(as_float(target, "target"), "target")
    if matrix.ndim < 2 or matrix.shape[-2:] != (4, 4):
        raise BatchShapeError(f"a target matrix has shape (..., 4, 4), got {matrix.shape}")
    rotation = matrix[..., :3, :3]
    gram = np.swapaxes(rotation, -1, -2) @ rotation
    if (not np.all(np.abs(gram - np.eye(3)) <= 1e-6) or not np.all(np.abs(np.linalg.det(rotation) - 1) <= 1e-6)
            or not np.all(np.abs(matrix[..., 3, :] - [0, 0, 0, 1]) <= 1e-6)):
        raise ParameterError("the target matrix is not a rigid motion [[R, t], [0, 1]] with R a rotation "
                             "(within 1e-6)")
    # the rotor of the motor T R (as Pose.quaternion reads it): (w, x, y, z) on (1, e3^e2, e1^e3, e2^e1)
    quaternion = coefficients(from_matrix4(matrix), ("1", "e3^e2", "e1^e3", "e2^e1"))
    return matrix[..., :3, 3].copy(), quaternion / np.linalg.norm(quaternion, axis=-1, keepdims=True)


def _finite(x: np.ndarray, name: str) -> np.ndarray:
    if not np.all(np.isfinite(x)):
        raise ParameterError(f"{name} has non-finite entries")
    return np.asarray(x, dtype=float)


def _errors(chain: Chain, q: np.ndarray, position: np.ndarray, quaternion: np.ndarray,
            backend: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The 6-vectors e (n, 6), the position and the orientation errors (n,) of configurations q (n, dof)."""
    pose = chain.forward(q, backend)
    dp = position - pose.position
    w1, v1 = quaternion[:, 0], quaternion[:, 1:]
    current = pose.quaternion
    w2, v2 = current[:, 0], -current[:, 1:]  # conjugate
    w = w1 * w2 - np.sum(v1 * v2, axis=-1)  # q* ~q
    v = w1[:, None] * v2 + w2[:, None] * v1 + np.cross(v1, v2)
    sign = np.where(w < 0, -1.0, 1.0)
    w, v = w * sign, v * sign[:, None]
    s = np.linalg.norm(v, axis=-1)
    angle = 2 * np.arctan2(s, w)
    scale = np.where(s > 1e-300, angle / np.where(s > 1e-300, s, 1.0), 2.0)  # angle / sin(angle / 2) -> 2
    rotation = v * scale[:, None]
    return np.concatenate([dp, rotation], axis=-1), np.linalg.norm(dp, axis=-1), angle


def _step(jac: np.ndarray, e: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """dq = J^T (J J^T + lambda I)^-1 e, per entry."""
    jt = np.swapaxes(jac, -1, -2)
    a = jac @ jt + lam[:, None, None] * np.eye(jac.shape[-2])
    return (jt @ np.linalg.solve(a, e[..., None]))[..., 0]


def solve(chain: Chain, target: Any, q0: Any = None, *, position_only: bool = False, tolerance: float = 1e-10,
          seeds: int = 20, max_iterations: int = 100, rng: Any = None, backend: str = "auto") -> IKResult:
    """Joint values that put the chain's tip at ``target`` (module docstring); see :meth:`Chain.solve`."""
    position, quaternion = _target(target)
    batch = position.shape[:-1]
    n = int(np.prod(batch, dtype=np.int64))
    position, quaternion = position.reshape(n, 3), quaternion.reshape(n, 4)
    tolerance = float(as_float(tolerance, "tolerance"))
    if not tolerance > 0:
        raise ParameterError(f"tolerance must be positive, got {tolerance}")
    if int(seeds) < 0 or int(max_iterations) < 1:
        raise ParameterError(f"seeds >= 0 and max_iterations >= 1 expected, got {seeds}, {max_iterations}")
    rng = np.random.default_rng(rng)
    low, high = chain.limits[:, 0], chain.limits[:, 1]
    if q0 is None:
        q = chain.random(n, rng)
    else:
        q0 = as_float(q0, "q0")
        if q0.shape[-1:] != (chain.dof,):
            raise BatchShapeError(f"q0 must have shape (..., {chain.dof}), got {q0.shape}")
        if not np.all(np.isfinite(q0)):
            raise ParameterError("q0 has non-finite joint values")
        try:
            q = np.clip(np.broadcast_to(q0, batch + (chain.dof,)).reshape(n, chain.dof), low, high)
        except ValueError:
            raise BatchShapeError(f"q0 {q0.shape} does not broadcast to the target's batch {batch}") from None
    rows = slice(0, 3) if position_only else slice(0, 6)

    e, pe, oe = _errors(chain, q, position, quaternion, backend)
    cost = np.sum(e[:, rows] ** 2, axis=-1)
    best_q, best_cost, best_pe, best_oe = q.copy(), cost.copy(), pe.copy(), oe.copy()
    lam = np.full(n, LAMBDA0)
    start_best = cost.copy()  # this start's best cost, for the stall test
    stall = np.zeros(n, dtype=int)
    on_start = np.zeros(n, dtype=int)
    restarts = np.zeros(n, dtype=int)
    iterations = np.zeros(n, dtype=int)
    given_up = np.zeros(n, dtype=bool)

    def reached() -> np.ndarray:
        ok = best_pe <= tolerance
        return ok if position_only else ok & (best_oe <= tolerance)

    def keep_best(j: np.ndarray) -> None:
        j = j[cost[j] < best_cost[j]]
        best_q[j], best_cost[j], best_pe[j], best_oe[j] = q[j], cost[j], pe[j], oe[j]

    active = ~reached()
    while np.any(active):
        idx = np.flatnonzero(active)
        jac = chain.jacobian(q[idx], "local_world_aligned", backend)[:, rows]
        dq = _step(jac, e[idx, rows], lam[idx])
        # joints at a limit that the step pushes outwards leave the step (their columns dropped), then again
        blocked = ((q[idx] <= low) & (dq < 0)) | ((q[idx] >= high) & (dq > 0))
        if np.any(blocked):
            dq = _step(np.where(blocked[:, None, :], 0.0, jac), e[idx, rows], lam[idx])
        trial = np.clip(q[idx] + dq, low, high)
        te, tpe, toe = _errors(chain, trial, position[idx], quaternion[idx], backend)
        tcost = np.sum(te[:, rows] ** 2, axis=-1)
        iterations[idx] += 1
        on_start[idx] += 1
        better = tcost < cost[idx]
        take, refuse = idx[better], idx[~better]
        q[take], e[take], cost[take], pe[take], oe[take] = (trial[better], te[better], tcost[better],
                                                           tpe[better], toe[better])
        lam[take] = np.maximum(lam[take] * 0.3, LAMBDA_MIN)
        lam[refuse] = np.minimum(lam[refuse] * 10.0, LAMBDA_MAX)
        keep_best(take)
        progress = cost[idx] < 0.99 * start_best[idx]
        start_best[idx] = np.minimum(start_best[idx], cost[idx])
        stall[idx] = np.where(progress, 0, stall[idx] + 1)
        stuck = ~reached() & ~given_up & ((stall >= PATIENCE) | (on_start >= max_iterations))
        given_up |= stuck & (restarts >= seeds)
        j = np.flatnonzero(stuck & (restarts < seeds))
        if len(j):
            q[j] = chain.random(len(j), rng)
            e[j], pe[j], oe[j] = _errors(chain, q[j], position[j], quaternion[j], backend)
            cost[j] = np.sum(e[j][:, rows] ** 2, axis=-1)
            start_best[j], stall[j], on_start[j], lam[j] = cost[j], 0, 0, LAMBDA0
            restarts[j] += 1
            keep_best(j)
        active = ~reached() & ~given_up
    success = reached()
    return IKResult(best_q.reshape(batch + (chain.dof,)), success.reshape(batch), best_pe.reshape(batch),
                    best_oe.reshape(batch), iterations.reshape(batch))
