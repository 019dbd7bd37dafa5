"""Inverse kinematics of the 5-DOF robot of thesis sec. 6.2, in CGA.

The robot stands on the origin with the y axis up (the thesis's convention: P0 = d1 e2, eq. 6.7). Joint 1 turns
the arm plane about the y axis; joints 2, 3, 4 bend within the arm plane; joint 5 turns the gripper, which the
thesis keeps parallel to the ground (theta5 = 0, eq. 6.23). Links: d1 from the base to P0, d2 from P0 to P1,
d3 from P1 to P2, d4 from P2 to the gripper point P_t, horizontal.

Signed angles (so that ``forward(solve(x)) == x``): theta1 turns e1 right-handedly about e2 onto the arm's
horizontal direction h; link k leaves its joint at the angle a_k from the vertical towards h, with
a2 = theta2, a3 = theta2 + theta3 and a4 = theta2 + theta3 + theta4 = pi/2 (the gripper is horizontal).
The magnitudes are the thesis's angles between planes and lines (eq. 6.19-6.22, measured with eq. 6.2); the
signs come from the side the next link turns to.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from cgalab.algebra.multivector import unwrap
from cgalab.algebra.numeric import finite_entries
from cgalab.cga import angle, dissect, down, e0, einf, line_through, plane, point
from cgalab.cga.basis import coordinates, scalars
from cgalab.errors import BatchShapeError, DegenerateError, ImaginaryError, ParameterError, batch_entries


@dataclass(frozen=True)
class RobotSolution:
    """Joint angles (..., 5) and joint points of one elbow configuration."""

    angles: np.ndarray  #: (..., 5) theta1 .. theta5
    p0: np.ndarray  #: (..., 3) shoulder joint
    p1: np.ndarray  #: (..., 3) elbow joint
    p2: np.ndarray  #: (..., 3) wrist joint
    valid: Any  #: False where the target is out of reach (entries NaN)


def _lengths(lengths: Any) -> tuple[np.ndarray, ...]:
    d = scalars(lengths, "lengths")
    if d.shape[-1:] != (4,) or np.any(d <= 0):
        raise ParameterError("lengths must be four positive link lengths (d1, d2, d3, d4)")
    return tuple(d[..., k] for k in range(4))


def forward(angles: Any, lengths: Any) -> np.ndarray:
    """The gripper point (..., 3) of joint angles (..., 5) (theta5 turns the gripper about its own axis)."""
    theta = scalars(angles, "angles")
    if theta.shape[-1:] != (5,):
        raise BatchShapeError("angles must have shape (..., 5)")
    d1, d2, d3, d4 = _lengths(lengths)
    t1, t2, t3, t4 = (theta[..., k] for k in range(4))
    h = np.stack([np.cos(t1), np.zeros_like(t1), -np.sin(t1)], axis=-1)  # e1 turned about e2 by theta1
    up = np.array([0.0, 1.0, 0.0])

    def link(a):
        return np.cos(a)[..., None] * up + np.sin(a)[..., None] * h

    a2, a3, a4 = t2, t2 + t3, t2 + t3 + t4
    return d1[..., None] * up + d2[..., None] * link(a2) + d3[..., None] * link(a3) + d4[..., None] * link(a4)


def solve(target: Any, lengths: Any, elbow: str = "up", strict: bool = False) -> RobotSolution:
    """Joint angles reaching ``target`` (..., 3) with a horizontal gripper (sec. 6.2.1-6.2.4).

    ``elbow`` picks the configuration of the point pair of eq. 6.14: "up" (the elbow above the line from P0 to
    P2) or "down". Unreachable targets raise a :class:`CGAError` with ``strict=True``, else give NaN and
    ``valid=False``: ``valid`` is True exactly where every output of the entry is finite.
    """
    if elbow not in ("up", "down"):
        raise ParameterError(f"elbow must be 'up' or 'down', got {elbow!r}")
    t = coordinates(target, "target")
    d1, d2, d3, d4 = _lengths(lengths)
    # the angles do not depend on the unit of length: solve in units of the longest link (no square over- or
    # underflows), with a placeholder for targets beyond the links' total length (they are out of reach)
    unit = np.maximum(np.maximum(d1, d2), np.maximum(d3, d4))
    d1, d2, d3, d4 = d1 / unit, d2 / unit, d3 / unit, d4 / unit
    with np.errstate(over="ignore"):  # (an infinity is out of reach)
        t = t / unit[..., None]
        within = np.linalg.norm(t, axis=-1) <= d1 + d2 + d3 + d4
    if strict and not np.all(within):
        raise ImaginaryError("target out of reach: it is further from the base than the links' total length")
    t = np.where(within[..., None], t, np.array([1.0, 0.0, 0.0]))
    horizontal = np.hypot(t[..., 0], t[..., 2])
    if np.any(horizontal < 1e-12):
        raise DegenerateError("the target lies on the robot's vertical axis: the arm plane (eq. 6.5) is undefined")
    p_t, p_y = point(t), point([0.0, 1.0, 0.0])
    arm_plane = (e0 ^ p_y ^ p_t ^ einf).dual()  # eq. 6.5
    gripper_plane = plane([0.0, 1.0, 0.0], t[..., 1])  # eq. 6.6: e2 + t_y einf
    base = np.broadcast_to(np.stack([np.zeros_like(d1), d1, np.zeros_like(d1)], axis=-1), t.shape)
    p0 = point(base)  # eq. 6.7
    # P2 on the sphere of radius d4 about P_t, in the gripper plane and the arm plane (eq. 6.8-6.10)
    pair2 = (p_t - einf * (0.5 * d4 * d4)) ^ gripper_plane ^ arm_plane
    h = np.stack([t[..., 0], np.zeros_like(horizontal), t[..., 2]], axis=-1) / horizontal[..., None]
    a, b = (down(p) for p in dissect(pair2))
    p2 = np.where((np.sum((a - t) * h, axis=-1) < 0)[..., None], a, b)  # the gripper points away from the base
    # P1 where the spheres about P0 (radius d2) and P2 (radius d3) meet the arm plane (eq. 6.12-6.14)
    pair1 = (p0 - einf * (0.5 * d2 * d2)) ^ (point(p2) - einf * (0.5 * d3 * d3)) ^ arm_plane
    first, second = dissect(pair1, strict=False)
    first, second = down(first), down(second)
    reachable = within & np.isfinite(first).all(axis=-1)
    if strict and not np.all(reachable):
        raise ImaginaryError("target out of reach: the spheres about P0 and P2 (radii d2, d3) do not meet (eq. 6.14)")
    # "up": the elbow on the side of the line P0 -> P2 that the vertical points to (within the arm plane)
    reach = p2 - base
    upward = np.array([0.0, 1.0, 0.0]) - reach * (reach[..., 1] / np.sum(reach * reach, axis=-1))[..., None]
    side = np.sum((first - base) * upward, axis=-1)
    pick_first = (side >= 0) if elbow == "up" else (side < 0)
    p1 = np.where(pick_first[..., None], first, second)
    safe = np.where(reachable[..., None], p1, base + np.array([0.0, 1.0, 0.0]) * d2[..., None])
    angles = _joint_angles(base, safe, p2, t, h)
    # valid: reachable and every output finite, the contract that arm7.solve shares
    result = finite_entries({"angles": angles, "p0": base, "p1": p1, "p2": p2}, reachable)
    if strict and not np.all(result["valid"]):
        raise ParameterError(
            f"no finite solution{batch_entries(~result['valid'])}: the lengths and the target are too "
            "far apart in size for floating point"
        )
    scale = unit[..., None]  # back from units of the longest link
    return RobotSolution(
        result["angles"], result["p0"] * scale, result["p1"] * scale, result["p2"] * scale, unwrap(result["valid"])
    )


def _joint_angles(p0, p1, p2, t, h):
    """Eq. 6.19-6.23 with signs: unsigned angles of planes and lines (eq. 6.2), signs from the arm plane."""
    theta1 = np.arctan2(-h[..., 2], h[..., 0])  # the thesis's angle(pi1, pi2 = e3), eq. 6.19, made signed
    l_y = line_through(np.zeros(p0.shape), np.zeros(p0.shape) + [0.0, 1.0, 0.0])
    l1, l2, l3 = line_through(p0, p1), line_through(p1, p2), line_through(p2, t)  # eq. 6.16-6.18
    up = np.array([0.0, 1.0, 0.0])

    def turn(u, v):  # +1 when v is turned from u towards h (within the arm plane), -1 otherwise
        cross = np.sum(u * h, axis=-1) * np.sum(v * up, axis=-1) - np.sum(u * up, axis=-1) * np.sum(v * h, axis=-1)
        return np.where(cross <= 0, 1.0, -1.0)

    u1, u2, u3 = p1 - p0, p2 - p1, t - p2
    theta2 = angle(l1, l_y) * turn(up, u1)  # eq. 6.20
    theta3 = angle(l1, l2) * turn(u1, u2)  # eq. 6.21
    theta4 = angle(l2, l3) * turn(u2, u3)  # eq. 6.22
    return np.stack([theta1, theta2, theta3, theta4, np.zeros_like(theta1)], axis=-1)  # eq. 6.23: theta5 = 0
