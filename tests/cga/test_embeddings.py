"""Complex numbers, quaternions, Pluecker coordinates and dual quaternions inside CGA (thesis ch. 3)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

from cgalab import cga
from cgalab.algebra import CGA
from cgalab.errors import BatchShapeError, CGAError, DegenerateError, ParameterError

RNG = np.random.default_rng(3)
I, J, K = (CGA.blade(b) for b in ("e3^e2", "e1^e3", "e2^e1"))


def hamilton(a, b):
    w1, x1, y1, z1 = np.moveaxis(a, -1, 0)
    w2, x2, y2, z2 = np.moveaxis(b, -1, 0)
    return np.stack([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2], axis=-1)


def random_quaternions(n):
    q = RNG.standard_normal((n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def test_complex_numbers_sec_3_1():
    z1, z2 = 1.5 - 2j, -0.5 + 0.25j
    assert cga.to_complex(cga.complex_number(z1) * cga.complex_number(z2)) == pytest.approx(z1 * z2)
    assert cga.to_complex(cga.complex_number(1j) * cga.complex_number(1j)) == pytest.approx(-1)


def test_origin_line_is_pure_quaternion_eq_3_10_3_11():
    v = RNG.standard_normal(3)
    v /= np.linalg.norm(v)
    line = (cga.e0 ^ cga.point(v) ^ cga.einf).dual()  # eq. 3.10
    assert line == v[0] * I + v[1] * J + v[2] * K  # eq. 3.11-3.12


def test_pure_quaternion_product_eq_3_16_3_17():
    v1, v2 = RNG.standard_normal((2, 3))
    q1, q2 = (v[0] * I + v[1] * J + v[2] * K for v in (v1, v2))
    product = q1 * q2
    assert product.scalar() == pytest.approx(-v1 @ v2)  # eq. 3.16
    cross = np.cross(v1, v2)
    np.testing.assert_allclose([product["e3^e2"], product["e1^e3"], product["e2^e1"]], cross, atol=1e-14)
    unit = v1 / np.linalg.norm(v1)
    assert (unit[0] * I + unit[1] * J + unit[2] * K) ** 2 == CGA.scalar(-1.0)  # eq. 3.18


def test_quaternion_conversions_round_trip_with_scipy():
    q = random_quaternions(50)
    versor = cga.quaternion(q)
    np.testing.assert_allclose(cga.to_quaternion(versor), q, atol=0)
    rotation = Rotation.from_quat(q, scalar_first=True)
    np.testing.assert_allclose(cga.to_matrix(versor), rotation.as_matrix(), atol=1e-14)
    back = cga.from_matrix(rotation.as_matrix())
    np.testing.assert_allclose(np.abs(np.sum(cga.to_quaternion(back) * q, axis=1)), 1, atol=1e-12)  # +-q
    np.testing.assert_allclose(cga.to_rotation(versor).as_matrix(), rotation.as_matrix(), atol=1e-14)
    np.testing.assert_allclose(cga.to_matrix(cga.from_rotation(rotation)), rotation.as_matrix(), atol=1e-14)
    x = RNG.standard_normal(3)  # Q X ~Q rotates like scipy
    for n in range(3):
        moved = cga.down(cga.apply(versor[n], cga.point(x)))
        np.testing.assert_allclose(moved, rotation[n].apply(x), atol=1e-13)
    # near 180 degrees Shepperd's method stays accurate
    flip = Rotation.from_rotvec([0, np.pi - 1e-9, 0]).as_matrix()
    np.testing.assert_allclose(cga.to_matrix(cga.from_matrix(flip)), flip, atol=1e-12)


def test_slerp_against_scipy():
    q = random_quaternions(2)
    times = np.linspace(0, 1, 7)
    ours = cga.to_matrix(cga.slerp(cga.quaternion(q[0]), cga.quaternion(q[1]), times))
    theirs = Slerp([0, 1], Rotation.from_quat(q, scalar_first=True))(times).as_matrix()
    np.testing.assert_allclose(ours, theirs, atol=1e-12)


def test_plucker_example_eq_3_31():
    a, b = [1, 0, 1], [1, 0, 0]
    line = cga.line_through(b, a)  # P(b) ^ P(a) ^ einf
    assert cga.standard(line) == -(cga.e1 ^ cga.e2) + (cga.e2 ^ cga.einf)
    np.testing.assert_allclose(cga.plucker(line), [0, 0, -1, 0, 1, 0], atol=0)
    assert cga.line_from_plucker([0, 0, -1, 0, 1, 0]) == cga.standard(line)
    a, b = RNG.standard_normal((2, 3))  # eq. 3.26: u = b - a, m = a x b
    np.testing.assert_allclose(cga.plucker(cga.line_through(b, a)), np.r_[b - a, np.cross(a, b)], atol=1e-14)
    with pytest.raises(CGAError, match="Klein"):
        cga.line_from_plucker([1, 0, 0, 1, 0, 0])
    with pytest.raises(DegenerateError):
        cga.line_from_plucker([0, 0, 0, 0, 1, 0])


def test_dual_numbers_and_translated_quaternion_eq_3_37_3_45():
    eps = cga.EPSILON
    assert eps * eps == CGA.scalar(0.0) * eps
    assert cga.dual_number(2.0, 3.0) * cga.dual_number(1.0, -1.0) == cga.dual_number(2.0, 1.0)
    q1 = cga.quaternion(random_quaternions(1)[0])
    t = RNG.standard_normal(3)
    translator = cga.translator(t)
    v1 = cga.to_quaternion(q1)[1:]
    v2 = np.cross(v1, t)
    q2 = v2[0] * I + v2[1] * J + v2[2] * K
    assert translator * q1 * ~translator == q1 + eps * q2  # eq. 3.40-3.45


def test_dual_quaternion_conversions():
    q = random_quaternions(20)
    t = RNG.standard_normal((20, 3))
    motor = cga.motor(cga.quaternion(q), cga.translator(t))
    dq = cga.to_dual_quaternion(motor)
    np.testing.assert_allclose(dq[:, :4], q, atol=1e-15)
    pure_t = np.concatenate([np.zeros((20, 1)), t], axis=1)
    np.testing.assert_allclose(dq[:, 4:], 0.5 * hamilton(pure_t, q), atol=1e-14)  # q_d = t q_r / 2
    assert cga.from_dual_quaternion(dq) == motor
    h = cga.to_matrix4(motor)
    np.testing.assert_allclose(h[:, :3, :3], Rotation.from_quat(q, scalar_first=True).as_matrix(), atol=1e-14)
    np.testing.assert_allclose(h[:, :3, 3], t, atol=1e-14)
    back = cga.from_matrix4(h)
    x = RNG.standard_normal(3)
    np.testing.assert_allclose(cga.down(cga.apply(back, cga.point(x))), (h[:, :3, :3] @ x) + t, atol=1e-12)
    with pytest.raises(BatchShapeError):
        cga.from_dual_quaternion(np.zeros(7))
    with pytest.raises(CGAError, match="not a motor"):
        cga.to_dual_quaternion(cga.rotor(cga.line_through([1, 0, 0], [1, 0, 1]), 0.3) + cga.e1)


def test_rotation_matrices_of_any_scale_and_none_of_zero():
    """to_matrix of 2 Q was 4 R, of 0 a zero matrix, both returned as rotations."""
    q = cga.quaternion(RNG.standard_normal(4))
    np.testing.assert_allclose(cga.to_matrix(q * 2.0), cga.to_matrix(q), atol=1e-14)
    np.testing.assert_allclose(np.linalg.det(cga.to_matrix(q)), 1.0)
    with pytest.raises(DegenerateError, match="zero quaternion"):
        cga.to_matrix(cga.quaternion([0, 0, 0, 0]))
    with pytest.raises(DegenerateError, match="zero quaternion"):
        cga.to_matrix4(cga.from_dual_quaternion(np.zeros(8)))
    motor = cga.translator([1.0, 2.0, 3.0]) * q
    np.testing.assert_allclose(cga.to_matrix4(motor * 3.0), cga.to_matrix4(motor), atol=1e-12)
    np.testing.assert_allclose(cga.to_matrix4(motor)[:3, 3], [1, 2, 3], atol=1e-12)


def test_half_angle_quaternion_takes_cosines_only():
    """A cosine of 2 was clipped to 1: the identity, returned as the answer."""
    with pytest.raises(ParameterError, match="cos_angle"):
        cga.half_angle_quaternion(2.0, I)
    assert cga.half_angle_quaternion(1.0 + 1e-12, I) == 1.0 + 0 * I  # round-off is clipped


@pytest.mark.parametrize("make, operand", [
    (lambda: cga.quaternion([1j, 0, 0, 0]), "wxyz"),
    (lambda: cga.from_matrix(np.eye(3) * (1 + 0j)), "matrix"),
    (lambda: cga.from_matrix4(np.eye(4).astype(complex)), "h"),
    (lambda: cga.from_dual_quaternion(np.r_[1, 0, 0, 0, 0, 1j, 0, 0]), "dq"),
    (lambda: cga.dual_number(1.0, 2j), "dual"),
    (lambda: cga.line_from_plucker([0, 0, 1, 1j, 0, 0]), "coordinates6"),
    (lambda: cga.slerp(cga.quaternion([1, 0, 0, 0]), cga.quaternion([0, 1, 0, 0]), 0.5j), "t"),
    (lambda: cga.complex_number("1+2j"), "z"),
])
def test_complex_input_is_rejected_naming_the_operand(make, operand):
    with pytest.raises(ParameterError, match=f"^{operand} "):
        make()
