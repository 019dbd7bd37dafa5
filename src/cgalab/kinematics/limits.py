"""Joint limits of the 7-DOF arm and the swivel angles that respect them (IKAN's question, thesis sec. 2.12).

For a reachable wrist target, the elbow angle is fixed by the distance alone and every other joint angle is a
smooth function of the swivel angle phi. :func:`feasible_swivel` returns the set of phi in [0, 2 pi) where all
joint angles lie within their limits, as intervals: the batched solver evaluates the limits on a grid of phi,
and each change of feasibility is then located by bisection to 1e-12 rad. (IKAN derives the boundaries in
closed form; the bracketing here finds the same boundaries, and only misses intervals narrower than the grid
step, 2 pi / samples.)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from cgalab.algebra.numeric import as_float
from cgalab.cga.basis import coordinates, count, scalars
from cgalab.errors import OperandTypeError, ParameterError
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
    for angles, bounds, name in ((arm7.euler_zyx(arm.shoulder), limits.shoulder, "shoulder"),
                                 (None if wrist_q is None else arm7.euler_zyx(wrist_q), limits.wrist, "wrist")):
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
        raise ParameterError(f"{name} must be (low, high) pairs with low <= high (infinite for no limit), got "
                             f"{b.tolist()}")
    return b


def feasible_swivel(wrist: Any, d1: float, d2: float, limits: JointLimits, hand: Any = None,
                    samples: int = 720) -> list[tuple[float, float]]:
    """The intervals [start, end] of swivel angles in [0, 2 pi) that respect ``limits`` for one wrist target.

    An interval that runs through 0 is reported as one interval with start > end (e.g. (5.9, 0.4)); the whole
    circle is [(0, 2 pi)], none is [].
    """
    phi = np.linspace(0.0, 2 * np.pi, count(samples, "samples", 1), endpoint=False)
    ok = within_limits(wrist, phi, d1, d2, limits, hand)
    if ok.all():
        return [(0.0, 2 * np.pi)]
    if not ok.any():
        return []
    changes = np.nonzero(ok != np.roll(ok, -1))[0]  # feasibility changes between phi[i] and phi[i + 1]
    low = phi[changes]
    high = low + 2 * np.pi / samples
    entering = ~ok[changes]  # False -> True: an interval starts
    for _ in range(60):  # bisection of every boundary at once
        middle = (low + high) / 2
        inside = within_limits(wrist, middle % (2 * np.pi), d1, d2, limits, hand)
        moves_low = inside != entering  # the boundary lies above the middle
        low, high = np.where(moves_low, middle, low), np.where(moves_low, high, middle)
        if np.max(high - low) < 1e-12:
            break
    boundary = ((low + high) / 2) % (2 * np.pi)
    starts = boundary[entering]
    ends = boundary[~entering]
    order = np.argsort(starts)
    starts = starts[order]
    intervals = []
    for start in starts:
        later = ends[ends > start]
        end = later.min() if len(later) else ends.min()  # wraps through 0
        intervals.append((float(start), float(end)))
    return intervals
