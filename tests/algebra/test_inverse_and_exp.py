"""Inverses, exponentials and logarithms: closed forms against direct formulas, and their failure modes."""

from __future__ import annotations

import numpy as np
import pytest
from oracle import NONDEGENERATE, PGA, algebra_ids, random_blades

from cgalab.algebra import CGA, G3, Algebra
from cgalab.errors import CGAError, GradeError, NotInvertibleError

E12, E13, E23 = CGA.blade("e1^e2"), CGA.blade("e1^e3"), CGA.blade("e2^e3")


@pytest.mark.parametrize("alg", NONDEGENERATE + [PGA, Algebra(2, 1), Algebra(3, 3)], ids=algebra_ids)
def test_general_inverse_of_random_elements(alg):
    rng = np.random.default_rng(0)
    a = random_blades(alg, range(alg.dimension + 1), rng, batch=(20,))
    product = (a * a.inverse()).to_dense()
    expected = np.zeros(alg.size)
    expected[0] = 1
    np.testing.assert_allclose(product, np.broadcast_to(expected, product.shape), atol=1e-8)


def test_versor_inverse_keeps_the_type():
    rotor = (0.4 * E12 + 0.1 * E23).exp()
    assert rotor.inverse().type is rotor.type
    assert rotor.inverse() == ~rotor
    motor = rotor * (1 - 0.5 * CGA.e1 * CGA.einf)
    assert motor.versor_inverse() * motor == CGA.scalar(1.0)


@pytest.mark.parametrize("null", [CGA.einf, CGA.e0, CGA.e1 + 0.5 * CGA.einf + CGA.e0, CGA.e1 ^ CGA.einf])
def test_inverse_of_null_elements_raises(null):
    with pytest.raises(NotInvertibleError, match="null element"):
        null.inverse()
    with pytest.raises(ZeroDivisionError):
        1 / null
    with pytest.raises(NotInvertibleError):
        null.normalized()


def test_inverse_of_zero_divisor_raises():
    with pytest.raises(NotInvertibleError, match="zero divisor"):
        (1 + G3.e1).inverse()
    with pytest.raises(NotInvertibleError, match="1 of 2 batch entries"):
        G3.multivector(np.array([[1.0, 1.0], [1.0, 0.5]]), blades=["1", "e1"]).inverse()


def test_exp_of_rotor_is_closed_form():
    for angle in (0.0, 1e-9, 0.3, np.pi, 5.0):
        rotor = (-angle / 2 * E12).exp()
        assert rotor == np.cos(angle / 2) - np.sin(angle / 2) * E12
    batch = (-np.linspace(0, 6, 7) / 2 * E12).exp()
    np.testing.assert_allclose(batch["1"], np.cos(np.linspace(0, 6, 7) / 2), atol=1e-15)


def test_exp_of_boost_and_scalar():
    boost = (0.8 * (CGA.einf ^ CGA.e0)).exp()  # E^2 = +1: cosh + sinh E
    assert boost == np.cosh(0.8) + np.sinh(0.8) * (CGA.einf ^ CGA.e0)
    assert (2.0 + 0.3 * E12).exp() == np.exp(2.0) * (0.3 * E12).exp()


def test_exp_of_screw_eq_2_48():
    """A screw about the e3 axis: angle theta and displacement d along it, M = exp(-theta/2 e1^e2 - d/2 e3 einf)."""
    theta, d = 1.2, 0.8
    screw = (-theta / 2 * E12 - d / 2 * (CGA.e3 ^ CGA.einf)).exp()
    rotor = np.cos(theta / 2) - np.sin(theta / 2) * E12
    translator = 1 - d / 2 * CGA.e3 * CGA.einf
    assert screw == rotor * translator
    assert screw == translator * rotor  # the parts commute: the translation is along the axis


def test_exp_in_isoclinic_case_and_high_dimensions():
    e4 = Algebra(4)
    b = 0.7 * e4.blade("e1^e2") + 0.7 * e4.blade("e3^e4")  # equal rotations in two planes
    expected = (0.7 * e4.blade("e1^e2")).exp() * (0.7 * e4.blade("e3^e4")).exp()
    assert b.exp() == expected
    e6 = Algebra(6)
    b = 0.5 * e6.blade("e1^e2") + 0.2 * e6.blade("e3^e4") + 0.1 * e6.blade("e5^e6")
    parts = [(c * e6.blade(n)).exp() for c, n in ((0.5, "e1^e2"), (0.2, "e3^e4"), (0.1, "e5^e6"))]
    assert b.exp() == parts[0] * parts[1] * parts[2]


def test_log_inverts_exp_within_principal_range():
    rng = np.random.default_rng(3)
    rotation = rng.uniform(-1, 1, (50, 3))
    translation = rng.uniform(-3, 3, (50, 3))
    blades = ["e1^e2", "e1^e3", "e2^e3", "e1^einf", "e2^einf", "e3^einf"]
    bivector = CGA.multivector(np.concatenate([rotation, translation], axis=1), blades=blades)
    motor = bivector.exp()
    log = motor.log()
    np.testing.assert_allclose(log.embed(bivector.type).to_array(), bivector.to_array(), atol=1e-10)
    assert (-0.25 * E12).exp().log() == -0.25 * E12


def test_exp_and_log_reject_bad_input():
    with pytest.raises(GradeError, match="bivectors"):
        CGA.e1.exp()
    with pytest.raises(GradeError, match="rotors and motors"):
        CGA.e1.log()
    with pytest.raises(NotInvertibleError):
        (CGA.e1 ^ CGA.einf).log()  # a null bivector is not a motor
    e4 = Algebra(4)
    with pytest.raises(CGAError, match="not unique"):
        (0.7 * e4.blade("e1^e2") + 0.7 * e4.blade("e3^e4")).exp().log()


def test_numerically_singular_element_is_rejected():
    """Found by hypothesis: equal coefficients on these 22 blades give a singular element whose determinant
    rounds to a small non-zero number; the inverse must refuse it, not return garbage."""
    names = ("1 e1 e2 e3 einf e0 e1^e2 e1^e3 e1^e0 e2^einf e2^e0 e3^einf e1^e2^einf e1^e2^e0 e1^e3^einf "
             "e2^e3^einf e2^e3^e0 e3^einf^e0 e1^e2^e3^e0 e1^e3^einf^e0 e2^e3^einf^e0 e1^e2^e3^einf^e0").split()
    element = CGA.multivector({name: 1.765625 for name in names})
    with pytest.raises(NotInvertibleError):
        element.inverse()
