"""Grasping (thesis sec. 6.3): after the full motion the gripper circle is the grasping circle."""

from __future__ import annotations

import numpy as np
import pytest

from cgalab import cga
from cgalab.errors import CGAError, DegenerateError, ParameterError
from cgalab.kinematics import grasp


def random_object(rng):
    """A tall tetrahedron: a base triangle of circumradius ~1 and an apex ~3 above it, randomly placed."""
    angles = rng.uniform(0, 2 * np.pi, 3)
    base = np.stack([np.cos(angles), np.sin(angles), np.zeros(3)], axis=1)
    apex = np.array([*rng.uniform(-0.2, 0.2, 2), 3.0])
    rotation = cga.to_matrix(cga.quaternion(rng.standard_normal(4) / 2))
    rotation /= np.linalg.det(rotation) ** (1 / 3)
    shift = rng.uniform(-2, 2, 3)
    return np.vstack([base, apex]) @ rotation.T + shift


@pytest.mark.parametrize("seed", range(8))
def test_full_motion_puts_the_gripper_on_the_grasping_circle(seed):
    rng = np.random.default_rng(seed)
    points = random_object(rng)
    base = cga.classify(cga.circle_through(*points[:3]), "direct")
    center = rng.uniform(-5, 5, 3)
    a, b = center + rng.standard_normal(3), center + rng.standard_normal(3)
    plan = grasp.plan(points[[2, 3, 0, 1]], center, a, b, base.radius)  # the apex is found in any order
    np.testing.assert_allclose(plan.apex, points[3], atol=1e-12)
    target = cga.classify(plan.grasping_circle)
    height = np.dot(points[3] - base.center, base.normal)
    np.testing.assert_allclose(target.center, base.center + base.normal * height / 2, atol=1e-9)  # half-way
    assert target.radius == pytest.approx(base.radius)
    moved = cga.classify(cga.apply(plan.motor(), plan.gripper_circle))
    np.testing.assert_allclose(moved.center, target.center, atol=1e-9)
    assert moved.radius == pytest.approx(target.radius)
    assert abs(moved.normal @ target.normal) == pytest.approx(1.0, abs=1e-9)
    assert plan.distance == pytest.approx(np.linalg.norm(target.center - center))  # eq. 6.30
    steps = plan.steps(6)
    centers = cga.classify(steps).center  # the centre moves straight from P_h to P_t
    np.testing.assert_allclose(centers, center + np.linspace(0, 1, 6)[:, None] * plan.translation, atol=1e-9)


def test_bad_input():
    with pytest.raises(CGAError, match="four points"):
        grasp.plan(np.zeros((3, 3)), [0, 0, 0], [1, 0, 0], [0, 1, 0], 1.0)
    with pytest.raises(DegenerateError, match="coplanar"):
        grasp.plan([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0.0]], [0, 0, 5], [1, 0, 5], [0, 1, 5], 1.0)
    with pytest.raises(CGAError, match="positive"):
        grasp.plan([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 3.0]], [0, 0, 5], [1, 0, 5], [0, 1, 5], -1.0)
    with pytest.raises(CGAError, match="n >= 2"):
        grasp.plan([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 3.0]], [0, 0, 5], [1, 0, 5], [0, 1, 5], 1.0).steps(1)


OBJECT = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0.2, 0.2, 3.0]])


def test_degenerate_input_is_named_in_the_users_words():
    """Collinear gripper points raised 'plane_through: the three points are collinear' (an internal step)."""
    with pytest.raises(DegenerateError, match="gripper_center, gripper_a and gripper_b are collinear"):
        grasp.plan(OBJECT, [0, 0, 5], [1, 0, 5], [2, 0, 5], 1.0)
    with pytest.raises(DegenerateError, match="gripper_center, gripper_a and gripper_b"):
        grasp.plan(OBJECT, [0, 0, 5], [0, 0, 5], [0, 1, 5], 1.0)
    with pytest.raises(DegenerateError, match="object points"):  # two coincide
        grasp.plan(np.array([[0, 0, 0], [0, 0, 0], [0, 1, 0], [0.2, 0.2, 3.0]]), [0, 0, 5], [1, 0, 5], [0, 1, 5], 1.0)
    with pytest.raises(DegenerateError, match="object points"):  # three collinear
        grasp.plan(np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [0.2, 0.2, 3.0]]), [0, 0, 5], [1, 0, 5], [0, 1, 5], 1.0)


def test_parameters_are_checked():
    with pytest.raises(ParameterError, match="^gripper_a .*complex"):
        grasp.plan(OBJECT, [0, 0, 5], [1j, 0, 5], [0, 1, 5], 1.0)
    with pytest.raises(ParameterError, match="radius"):
        grasp.plan(OBJECT, [0, 0, 5], [1, 0, 5], [0, 1, 5], np.nan)
    with pytest.raises(ParameterError, match="radius must be one number"):
        grasp.plan(OBJECT, [0, 0, 5], [1, 0, 5], [0, 1, 5], [1.0, 2.0])
    with pytest.raises(ParameterError, match="integer"):
        grasp.plan(OBJECT, [0, 0, 5], [1, 0, 5], [0, 1, 5], 1.0).steps(2.5)
