"""Joint limits of the 7-DOF arm and the swivel angles that respect them (IKAN's question, thesis sec. 2.12).

For a reachable wrist target, the elbow angle is fixed by the distance alone and every other joint angle is a
smooth function of the swivel angle phi. :func:`feasible_swivel` returns the set of phi in [0, 2 pi) where all
joint angles lie within their limits, as intervals, in closed form: the arm as an SRS chain and the interval
boundaries of :mod:`cgalab.kinematics.swivel` (IKAN's and Shimizu et al.'s question, answered exactly).
:func:`within_limits` tests given swivel angles one by one through :func:`~cgalab.kinematics.arm7.solve`.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

import numpy as np

from cgalab.algebra.numeric import as_float
from cgalab.cga.basis import coordinates, scalars
from cgalab.errors import BatchShapeError, OperandTypeError, ParameterError
from cgalab.kinematics import arm7


@dataclass(frozen=True)
class JointLimits:
    """Limits in radians. ``shoulder`` and ``wrist`` are (3, 2) arrays of (low, high) for the z-y-x Euler angles
    of :func:`~cgalab.kinematics.arm7.euler_zyx`; ``elbow`` is (low, high) for the elbow angle. None: no limit."""

    shoulder: Any = None
    elbow: Any = None
    wrist: Any = None


def within_limits(wrist: Any, swivel: Any, d1: float, d2: float, limits: JointLimits, hand: Any = None) -> Any:
    """Whether the solution for each swivel angle respects the limits (False where the target is unreachable)."""
    if limits.wrist is not None and hand is None:
        raise OperandTypeError("wrist limits need the hand orientation (hand=...)")
    phi = scalars(swivel, "swivel")
    target = np.broadcast_to(coordinates(wrist, "wrist"), phi.shape + (3,))
    if hand is not None:
        arm, wrist_q = arm7.solve_pose(target, np.broadcast_to(hand, phi.shape + (4,)), phi, d1, d2)
    else:
        arm, wrist_q = arm7.solve(target, phi, d1, d2), None
    ok = np.asarray(arm.valid, dtype=bool).copy()
    for angles, bounds, name in (
        (arm7.euler_zyx(arm.shoulder), limits.shoulder, "shoulder"),
        (None if wrist_q is None else arm7.euler_zyx(wrist_q), limits.wrist, "wrist"),
    ):
        if bounds is not None:
            b = _bounds(bounds, f"limits.{name}", (3, 2))
            ok &= np.all((angles >= b[:, 0]) & (angles <= b[:, 1]), axis=-1)
    if limits.elbow is not None:
        low, high = _bounds(limits.elbow, "limits.elbow", (2,))
        ok &= (np.asarray(arm.elbow_angle) >= low) & (np.asarray(arm.elbow_angle) <= high)
    return ok


def _bounds(bounds: Any, name: str, shape: tuple[int, ...]) -> np.ndarray:
    """(low, high) limits as a float array of ``shape``: real, not NaN (infinite: no limit on that side),
    low <= high; else a :class:`~cgalab.errors.ParameterError` naming them."""
    b = as_float(bounds, name)
    if b.shape != shape:
        raise ParameterError(f"{name} must have shape {shape} (low, high pairs), got {b.shape}")
    if np.any(np.isnan(b)) or np.any(b[..., 0] > b[..., 1]):
        raise ParameterError(
            f"{name} must be (low, high) pairs with low <= high (infinite for no limit), got {b.tolist()}"
        )
    return b


def feasible_swivel(
    wrist: Any, d1: float, d2: float, limits: JointLimits, hand: Any = None
) -> list[tuple[float, float]]:
    """The intervals [start, end] of swivel angles in [0, 2 pi) that respect ``limits`` for one wrist target.

    An interval that runs through 0 is reported as one interval with start > end (e.g. (5.9, 0.4)); the whole
    circle is [(0, 2 pi)], none is []. In closed form: the arm is the SRS chain :meth:`Chain.human_arm` and these are
    its swivel intervals (:mod:`cgalab.kinematics.swivel`: every boundary a root of a closed-form function, no
    grid, so no interval is missed however narrow). The z-y-x Euler angles of the shoulder and wrist
    (:func:`arm7.euler_zyx`, pitch in [-pi/2, pi/2]) are the chain's joint angles on the branches whose middle
    joint is in [-pi/2, pi/2], and arm7's elbow angle theta4 is -q4 on the branches with e = 0; so the limits
    become the chain's (intersected with those ranges and [-pi, pi]) and the result is the union over the
    shoulder and wrist branches with e = 0.
    """
    from cgalab.kinematics import swivel

    if limits.wrist is not None and hand is None:
        raise OperandTypeError("wrist limits need the hand orientation (hand=...)")
    target = coordinates(wrist, "wrist")
    if target.shape != (3,):
        raise BatchShapeError(f"feasible_swivel takes one wrist target (3,), got shape {target.shape}")
    bounds = np.tile([-np.pi, np.pi], (7, 1))
    bounds[[1, 5]] = [-np.pi / 2, np.pi / 2]  # euler_zyx's pitch
    for name, rows in (("shoulder", slice(0, 3)), ("wrist", slice(4, 7))):
        given = getattr(limits, name)
        if given is not None:
            b = _bounds(given, f"limits.{name}", (3, 2))
            bounds[rows] = np.column_stack([np.maximum(bounds[rows, 0], b[:, 0]), np.minimum(bounds[rows, 1], b[:, 1])])
    if limits.elbow is not None:
        low, high = _bounds(limits.elbow, "limits.elbow", (2,))
        bounds[3] = [max(-high, -np.pi), min(-low, 0.0)]  # q4 = -theta4 on the e = 0 branches
    else:
        bounds[3] = [-np.pi, 0.0]
    if np.any(bounds[:, 0] > bounds[:, 1]):
        return []
    turn = np.array([1.0, 0.0, 0.0, 0.0]) if hand is None else arm7._unit_quaternion(hand, "hand")
    if turn.shape != (4,):
        raise BatchShapeError(f"hand must be one quaternion (4,), got shape {turn.shape}")
    per_branch = swivel.intervals(_human_arm(float(d1), float(d2)), (target, turn), limits=bounds)
    return swivel.union([per_branch[k] for k in range(len(per_branch)) if (k // 2) % 2 == 0])


@functools.lru_cache(maxsize=16)
def _human_arm(d1: float, d2: float) -> Any:
    """The arm as a chain (:meth:`Chain.human_arm`; a cache: its kernels are traced once per arm and process)."""
    from cgalab.kinematics.chain import Chain

    return Chain.human_arm(d1, d2)
