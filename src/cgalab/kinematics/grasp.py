"""Grasping an object described by four points with a gripper described by a circle (thesis sec. 6.3).

1. Assign points (6.3.1): the apex x_a is the point farthest from the plane of the other three, the base points
   are the rest.
2. Grasping circle (6.3.2): the base circle Z_b* = x_b1 ^ x_b2 ^ x_b3 (eq. 6.24) moved half-way towards the apex,
   Z_t = T Z_b ~T with T = 1 - (d_a/4) n einf, i.e. a translation by d_a/2 along the base's unit normal n towards
   the apex (eq. 6.25-6.26 with the erratum of CONVENTIONS.md).
3. Gripper circle (6.3.3): Z_h = S_h ^ pi_h with S_h = P_h - r^2/2 einf and pi_h* = P_h ^ a ^ b ^ einf
   (eq. 6.27-6.29).
4. Motion (6.3.4): the centres P = Z einf Z give the translation axis l_T* = P_h ^ P_t ^ einf and distance
   d = |l_T*| (eq. 6.30); the circles' axes L* = Z ^ einf (eq. 6.31-6.32) give the angle of eq. 6.35 and the
   rotation axis through P_h perpendicular to both (eq. 6.33-6.34). The gripper turns about that axis, then moves
   along l_T: M = T R (eq. 6.36-6.38); ``steps(n)`` gives the intermediate gripper circles.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from cgalab.algebra import MultiVector
from cgalab.cga import (
    angle,
    apply,
    circle_through,
    classify,
    einf,
    line_through,
    plane_through,
    point,
    rotor,
    signed_distance,
    sphere,
    standard,
    translator,
)
from cgalab.cga.basis import TOLERANCE, coordinates, count, parameter, scalars
from cgalab.errors import BatchShapeError, DegenerateError


@dataclass(frozen=True)
class GraspPlan:
    """The circles, axes and the motion that takes the gripper circle onto the grasping circle."""

    apex: np.ndarray  #: (3,) the object point farthest from the plane of the others
    base: np.ndarray  #: (3, 3) the other three points
    grasping_circle: MultiVector  #: Z_t, standard form
    gripper_circle: MultiVector  #: Z_h, standard form
    translation: np.ndarray  #: (3,) from the gripper centre to the grasping centre
    distance: float  #: d = |l_T*| (eq. 6.30)
    rotation_axis: MultiVector  #: direct line through the gripper centre (eq. 6.34)
    angle: float  #: between the circles' axes (eq. 6.35)

    def motor(self, fraction: Any = 1.0) -> MultiVector:
        """T R for a fraction of the motion (batched over fractions): rotate about the axis, then translate."""
        s = scalars(fraction, "fraction")
        return translator(self.translation * s[..., None]) * rotor(self.rotation_axis, self.angle * s)

    def steps(self, n: int) -> MultiVector:
        """The gripper circle at n evenly spaced stages of the motion, from Z_h to the grasping circle (eq. 6.38)."""
        n = count(n, "n", 2)  # (the start and the end)
        return apply(self.motor(np.linspace(0.0, 1.0, n)), self.gripper_circle)


def _check_spans(points: np.ndarray, message: str) -> None:
    """DegenerateError(message) unless the k + 1 points (k = 2: a plane, k = 3: a solid) span k dimensions.

    The k x k Gram determinant of their edges from the first point is the squared k-volume; it must exceed
    TOLERANCE times the k-th power of the squared size of the points (the largest squared edge).
    """
    edges = points[1:] - points[0]
    gram = edges @ edges.T
    size2 = float(np.max(np.diag(gram)))
    if not np.linalg.det(gram) > TOLERANCE * size2 ** len(edges):
        raise DegenerateError(message)


def plan(object_points: Any, gripper_center: Any, gripper_a: Any, gripper_b: Any, radius: float) -> GraspPlan:
    """Plan the grasp of the object given by four points with the gripper circle of centre ``gripper_center``,
    radius ``radius``, in the plane through the centre and the two tracked points ``gripper_a``, ``gripper_b``."""
    pts = coordinates(object_points, "object_points")
    if pts.shape != (4, 3):
        raise BatchShapeError(f"the object is given by four points of shape (4, 3), got {pts.shape}")
    _check_spans(pts, "the four object points are coplanar (or three are collinear, or two coincide): there is no apex")
    r = parameter(radius, "radius", 0.0, closed=False)  # the gripper radius
    p_h = coordinates(gripper_center, "gripper_center")
    a, b = coordinates(gripper_a, "gripper_a"), coordinates(gripper_b, "gripper_b")
    _check_spans(
        np.stack([p_h, a, b]),
        "gripper_center, gripper_a and gripper_b are collinear (or two coincide): they span no gripper plane",
    )
    # 6.3.1 apex: the point with the greatest distance from the plane of the other three
    distances = []
    for k in range(4):
        others = np.delete(pts, k, axis=0)
        carrier = standard(plane_through(*others))
        distances.append(signed_distance(pts[k], carrier / abs(carrier)))
    k = int(np.argmax(np.abs(distances)))
    apex, base = pts[k], np.delete(pts, k, axis=0)
    d_a = abs(distances[k])
    # 6.3.2 the grasping circle: the base circle moved by d_a / 2 towards the apex
    base_circle = circle_through(*base)  # eq. 6.24
    normal = classify(base_circle, "direct").normal
    normal = normal * np.sign(np.dot(apex - base[0], normal))
    grasping = standard(apply(translator(0.5 * d_a * normal), base_circle))  # eq. 6.25-6.26
    # 6.3.3 the gripper circle
    gripper_plane = standard(plane_through(p_h, a, b))  # eq. 6.28
    gripper = sphere(p_h, r) ^ gripper_plane  # eq. 6.27, 6.29
    # 6.3.4 translation and rotation
    target = classify(grasping)
    p_t = target.center
    l_t = point(p_h) ^ point(p_t) ^ einf  # eq. 6.30
    distance = float(abs(l_t))
    axis_t, axis_h = grasping ^ einf, gripper ^ einf  # eq. 6.31-6.32: the circles' axes, direct lines
    theta = float(angle(axis_t, axis_h))  # eq. 6.35
    u_h, u_t = classify(axis_h, "direct").direction, classify(axis_t, "direct").direction
    turn = np.cross(u_h, u_t)  # the rotation axis direction, perpendicular to both axes (eq. 6.33-6.34)
    if np.linalg.norm(turn) < 1e-12:  # parallel axes: the circles are already parallel (a circle of the
        theta, turn = 0.0, np.cross(u_h, [1.0, 0, 0] if abs(u_h[0]) < 0.9 else [0, 1.0, 0])  # reverse sense too)
    rotation_axis = line_through(p_h, p_h + turn / np.linalg.norm(turn))  # through P_h
    return GraspPlan(apex, base, grasping, gripper, p_t - p_h, distance, rotation_axis, theta)
