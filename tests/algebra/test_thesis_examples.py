"""The worked computations of thesis sec. 2.4-2.9 and the checks of CONVENTIONS.md, one test each."""

from __future__ import annotations

import numpy as np
import pytest

from cgalab.algebra import CGA, G3, P3


def point(x):
    """P = x + x^2/2 einf + e0 (eq. 2.20; Table 5.1 with the erratum's factor 1/2)."""
    x = np.asarray(x, dtype=float)
    return CGA.multivector(np.concatenate([x, [0.5 * x @ x, 1.0]]), blades=["e1", "e2", "e3", "einf", "e0"])


def test_outer_product_example_sec_2_4_1():
    e1, e2 = G3.e1, G3.e2
    assert (e1 + e2) ^ (e1 - e2) == -2 * (e1 ^ e2)
    assert repr((e1 + e2) ^ (e1 - e2)) == "-2e1^e2"


def test_bivector_product_example_sec_2_4_3():
    e1, e2, e3 = G3.e1, G3.e2, G3.e3
    u = e1 ^ e2
    v = (e1 + e2) ^ e3
    assert u * v == -(e2 ^ e3) + (e1 ^ e3)
    assert (e1 * e1).scalar() == 1.0
    assert e1.inverse() == e1 / (e1 | e1)


@pytest.mark.parametrize("seed", range(5))
def test_cross_product_identity_eq_2_5_to_2_8(seed):
    rng = np.random.default_rng(seed)
    u, v = rng.standard_normal(3), rng.standard_normal(3)
    gu, gv = G3.vector(u), G3.vector(v)
    cross = -(gu ^ gv) * G3.blade("e1^e2^e3")  # eq. 2.5
    np.testing.assert_allclose([cross["e1"], cross["e2"], cross["e3"]], np.cross(u, v), atol=1e-14)
    assert cross.grade(3).prune() == G3.scalar(0.0)
    wedge = gu ^ gv  # eq. 2.6
    np.testing.assert_allclose(
        [wedge["e1^e2"], wedge["e1^e3"], wedge["e2^e3"]],
        [u[0] * v[1] - u[1] * v[0], u[0] * v[2] - u[2] * v[0], u[1] * v[2] - u[2] * v[1]])


def test_blade_counts_tables_2_2_to_2_4():
    assert [G3.size, P3.size, CGA.size] == [8, 16, 32]
    assert [len(CGA.grade_set(k)) for k in range(6)] == [1, 5, 10, 10, 5, 1]
    assert G3.blade_names == ("1", "e1", "e2", "e3", "e1^e2", "e1^e3", "e2^e3", "e1^e2^e3")
    assert P3.blade_names[5:11] == ("e1^e2", "e1^e3", "e1^e0", "e2^e3", "e2^e0", "e3^e0")
    assert (P3.e0 * P3.e0).scalar() == 1.0


def test_cga_basis_order_of_conventions():
    expected = (
        "1 e1 e2 e3 einf e0 e1^e2 e1^e3 e1^einf e1^e0 e2^e3 e2^einf e2^e0 e3^einf e3^e0 einf^e0 "
        "e1^e2^e3 e1^e2^einf e1^e2^e0 e1^e3^einf e1^e3^e0 e1^einf^e0 e2^e3^einf e2^e3^e0 e2^einf^e0 "
        "e3^einf^e0 e1^e2^e3^einf e1^e2^e3^e0 e1^e2^einf^e0 e1^e3^einf^e0 e2^e3^einf^e0 e1^e2^e3^einf^e0"
    ).split()
    assert list(CGA.blade_names) == expected


def test_null_basis_eq_2_13_to_2_18():
    einf, e0 = CGA.einf, CGA.e0
    assert (e0 * e0).prune() == CGA.scalar(0.0)  # eq. 2.15
    assert (einf * einf).prune() == CGA.scalar(0.0)
    assert (einf | e0).scalar() == -1.0  # eq. 2.16
    assert einf * e0 == (einf ^ e0) - 1  # eq. 2.17
    assert e0 * einf == -(einf ^ e0) - 1  # eq. 2.18
    e_plus, e_minus = e0 * -1 + einf / 2, e0 + einf / 2  # inverse of eq. 2.14
    assert (e_plus * e_plus).scalar() == 1.0 and (e_minus * e_minus).scalar() == -1.0
    assert (e_plus ^ e_minus) == (einf ^ e0)  # E = einf ^ e0 = e+ ^ e-
    np.testing.assert_allclose(CGA.metric[3:, 3:], [[0, -1], [-1, 0]])


def test_pseudoscalar_and_dual_of_conventions():
    I = CGA.I
    assert (I * I).scalar() == -1.0
    assert CGA.blade("e1^e2^e3^e0^einf") == -I  # Table 2.4's order is -I
    a = CGA.e1 + 2 * (CGA.e2 ^ CGA.einf)
    assert a.dual() == -a * I
    assert a.dual().dual() == -a
    assert a.dual().undual() == a
    v = np.array([1.0, 2.0, 2.0]) / 3.0  # Fig. 3.1: dual(e0 ^ P(v) ^ einf) for a unit vector v
    line = (CGA.e0 ^ point(v) ^ CGA.einf).dual()
    expected = -v[0] * CGA.blade("e2^e3") + v[1] * CGA.blade("e1^e3") - v[2] * CGA.blade("e1^e2")
    assert line == expected


def test_point_and_sphere_eq_2_20_to_2_24():
    assert point([0, 0, 0]) == CGA.e0  # eq. 2.22
    assert point([0, 1, 0]) == CGA.e2 + 0.5 * CGA.einf + CGA.e0  # eq. 2.23
    p, q = point([1, 2, 3]), point([-1, 0, 2])
    assert (p | q).scalar() == pytest.approx(-0.5 * (4 + 4 + 1))  # P . Q = -d^2 / 2 (sec. 5.1)
    sphere = point([1, 2, 3]) - 0.5 * 4 * CGA.einf  # radius 2 (eq. 2.24)
    assert (point([1, 2, 5]) | sphere).scalar() == pytest.approx(0.0)


def test_sphere_translation_eq_2_40_to_2_45():
    e1, einf, e0 = CGA.e1, CGA.einf, CGA.e0
    sphere = -einf + e0
    translator = 1 - 2 * e1 * einf  # eq. 2.42
    assert ~translator == 1 + 2 * e1 * einf  # eq. 2.43
    moved = translator * sphere * ~translator  # eq. 2.44
    assert moved == 4 * e1 + 7 * einf + e0  # eq. 2.45
    assert repr(moved) == "4e1 + 7einf + e0"
    assert translator.sandwich(sphere) == moved


def test_rotor_and_quaternion_units_of_conventions():
    i, j, k = CGA.blade("e3^e2"), CGA.blade("e1^e3"), CGA.blade("e2^e1")
    for unit in (i, j, k):
        assert unit * unit == CGA.scalar(-1.0)
    assert i * j * k == CGA.scalar(-1.0)
    assert i * j == k and j * k == i and k * i == j
    angle = np.pi / 2  # Q = cos + sin k rotates (1,0,0) to (0,1,0) about e3
    q = np.cos(angle / 2) + np.sin(angle / 2) * k
    rotated = q.sandwich(point([1, 0, 0]))
    assert rotated == point([0, 1, 0])
    # the rotor of eq. 2.36, exp(-phi/2 L) with L = dual(e0 ^ P(e3) ^ einf), equals ~Q
    axis = (CGA.e0 ^ point([0, 0, 1]) ^ CGA.einf).dual()
    assert (-angle / 2 * axis).exp() == ~q


def test_translator_as_exponential_eq_2_39():
    t = np.array([1.0, -2.0, 0.5])
    bivector = -0.5 * CGA.vector([*t, 0, 0]) * CGA.einf
    translator = bivector.exp()
    assert translator == 1 - 0.5 * CGA.vector([*t, 0, 0]) * CGA.einf
    assert translator.sandwich(point([0, 0, 0])) == point(t)
    assert translator.log() == bivector.grade(2)


def test_rotor_to_translator_limit_eq_4_15_to_4_23():
    t = 0.7
    for s in (1e3, 1e5):
        line = -CGA.blade("e1^e2") + s * CGA.blade("e2^einf")
        half = np.arctan2(t, s)
        rotor = np.cos(half) - np.sin(half) * line
        assert rotor.isclose(1 - t * CGA.blade("e2^einf"), atol=10 / s)


def test_dual_quaternion_eq_3_37_to_3_45():
    rng = np.random.default_rng(1)
    eps = CGA.blade("e1^e2^e3^einf")
    i, j, k = CGA.blade("e3^e2"), CGA.blade("e1^e3"), CGA.blade("e2^e1")
    w, x, y, z = rng.standard_normal(4)
    q1 = w + x * i + y * j + z * k
    t = rng.standard_normal(3)
    translator = 1 - 0.5 * CGA.vector([*t, 0, 0]) * CGA.einf
    v1 = np.array([q1["e3^e2"], q1["e1^e3"], q1["e2^e1"]])
    v2 = np.cross(v1, t)
    q2 = v2[0] * i + v2[1] * j + v2[2] * k
    assert translator * q1 * ~translator == q1 + eps * q2


def test_plucker_line_eq_3_26_to_3_31():
    a, b = point([1, 0, 1]), point([1, 0, 0])
    line = (b ^ a ^ CGA.einf).dual()
    assert line == -CGA.blade("e1^e2") + CGA.blade("e2^einf")
