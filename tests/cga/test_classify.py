"""classify on the kinds that constructors do not make directly, on mixed batches, and on non-blades."""

from __future__ import annotations

import numpy as np
import pytest

from cgalab import cga
from cgalab.algebra import CGA
from cgalab.errors import CGAError


def test_flat_points_directions_and_tangents():
    flat = cga.classify(cga.point([1, 2, 3]) ^ cga.einf, "direct")
    assert flat.kind == "flat_point" and flat.center.tolist() == [1, 2, 3]
    direction = cga.classify(CGA.vector([0, 3, 0, 0, 0]) ^ cga.einf, "direct")
    assert direction.kind == "direction" and direction.direction.tolist() == [0, 1, 0]
    bivector_direction = cga.classify(cga.e1 ^ cga.e2 ^ cga.einf, "direct")
    assert bivector_direction.kind == "direction" and bivector_direction.normal.tolist() == [0, 0, 1]
    # a tangent vector: a point pair whose two points coincide, P ^ (P . (t ^ einf))... built as the limit
    p = cga.point([1, 0, 0])
    tangent = p ^ (p | (cga.e2 ^ cga.einf))  # the tangent vector e2 at (1, 0, 0) (Dorst, sec. 14.2)
    t = cga.classify(tangent, "direct")
    assert t.kind == "tangent" and t.center == pytest.approx([1, 0, 0]) and abs(t.direction[1]) == pytest.approx(1)
    assert cga.classify(cga.point([1, 2, 3]), "direct").kind == "point"
    assert cga.classify(cga.standard(cga.point([1, 2, 3]))).kind == "point"  # the point as a 4-blade


def test_none_for_non_geometric_elements():
    assert cga.classify(CGA.scalar(2.0)).kind == "none"
    assert cga.classify(cga.I).kind == "none"
    assert cga.classify(cga.e1 + (cga.e1 ^ cga.e2)).kind == "none"  # mixed grades
    non_blade = (cga.e1 ^ cga.e2) + (cga.e3 ^ cga.einf) + (cga.e3 ^ cga.e0)
    assert cga.classify(non_blade, "direct").kind == "none"  # B ^ B != 0
    assert cga.classify(cga.e1 * 0).kind == "none"


def test_mixed_batches_give_arrays_of_kinds():
    radii_squared = np.array([1.0, 0.0, -1.0])
    spheres = cga.sphere(np.zeros((3, 3)), radius_squared=radii_squared)
    result = cga.classify(spheres)
    assert result.kind.tolist() == ["sphere", "point", "sphere"]
    assert result.real.tolist() == [True, True, False]
    np.testing.assert_allclose(result.radius_squared, radii_squared, atol=1e-12)
    planes_and_spheres = CGA.vector(np.array([[0, 0, 1, 2, 0], [0, 0, 0, -0.5, 1]], dtype=float))
    mixed = cga.classify(planes_and_spheres)
    assert mixed.kind.tolist() == ["plane", "sphere"]
    assert np.isnan(mixed.distance[1]) and mixed.distance[0] == 2
    assert np.isnan(mixed.center[0]).all() and mixed.center[1].tolist() == [0, 0, 0]
    with pytest.raises(CGAError, match="one grade at a time"):
        cga.classify(CGA.from_dense(np.eye(32)[[1, 6]]))


def test_representation_argument():
    z = cga.circle_through([1, 0, 0], [0, 1, 0], [-1, 0, 0])
    assert cga.classify(z, "direct").kind == "circle"
    assert cga.classify(z).kind == "point_pair"  # the same trivector read as a standard form
    with pytest.raises(CGAError, match="representation"):
        cga.classify(z, "ipns")
