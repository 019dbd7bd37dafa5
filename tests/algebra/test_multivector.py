"""Construction, coefficient access, dense conversion, printing and comparison of multivectors."""

from __future__ import annotations

import numpy as np
import pytest
from oracle import CGA_PERMUTED

from cgalab.algebra import CGA, G3, P3
from cgalab.errors import AlgebraMismatchError, BatchShapeError, CGAError, UnknownBladeError


def test_types_are_sparse():
    point = CGA.multivector(e1=1.0, e2=2.0, e3=3.0, einf=7.0, e0=1.0)
    assert point.blades == ("e1", "e2", "e3", "einf", "e0")
    assert point.values.shape == (5,)
    rotor = np.cos(0.3) + np.sin(0.3) * (CGA.e1 ^ CGA.e2)
    assert rotor.blades == ("1", "e1^e2")
    assert len((point ^ point).type) == 10  # bivectors only: 22 structurally zero blades never touched
    t = CGA.multivector([1, 2, 3], blades=["e1", "e2", "e3"])
    translator = 1 - 0.5 * t * CGA.einf
    assert translator.blades == ("1", "e1^einf", "e2^einf", "e3^einf")
    # a type is structural: explicit zero coefficients on einf and e0 keep their blades (and einf^e0 appears)
    assert "einf^e0" in (1 - 0.5 * CGA.vector([1, 2, 3, 0, 0]) * CGA.einf).blades
    general_rotor = (0.1 * CGA.blade("e1^e2") + 0.2 * CGA.blade("e1^e3") + 0.3 * CGA.blade("e2^e3")).exp()
    assert general_rotor.blades == ("1", "e1^e2", "e1^e3", "e2^e3")
    motor = general_rotor * translator  # 1, 3 rotation planes, 3 translation planes, e1^e2^e3^einf
    assert motor.blades == ("1", "e1^e2", "e1^e3", "e1^einf", "e2^e3", "e2^einf", "e3^einf", "e1^e2^e3^einf")


def test_coefficients_by_name_with_sign():
    a = CGA.multivector({"e1^einf": 2.0, "e0": 1.0})
    assert a["e1^einf"] == 2.0
    assert a["einf^e1"] == -2.0
    assert a["e2"] == 0.0
    assert a.scalar() == 0.0
    assert CGA.blade("einf^e1") == -CGA.blade("e1^einf")
    assert a.coefficients() == {"e1^einf": 2.0, "e0": 1.0}


def test_dense_round_trip_and_order():
    rng = np.random.default_rng(0)
    dense = rng.standard_normal((4, 3, 32))
    mv = CGA.from_dense(dense)
    assert mv.batch_shape == (4, 3)
    np.testing.assert_array_equal(mv.to_dense(), dense)
    assert CGA.from_dense(np.eye(32)[8]) == CGA.blade("e1^einf")  # index 8 in the CONVENTIONS order
    assert CGA.from_dense(np.eye(32)[15]) == CGA.blade("einf^e0")
    assert CGA.from_dense(np.eye(32)[31]) == CGA.I


def test_repr_in_thesis_notation():
    assert repr(4 * CGA.e1 + 7 * CGA.einf + CGA.e0) == "4e1 + 7einf + e0"
    assert repr(-CGA.e1 + 0.5 * CGA.blade("e1^einf")) == "-e1 + 0.5e1^einf"
    assert repr(CGA.scalar(2.0) - CGA.I) == "2 - e1^e2^e3^einf^e0"
    assert repr(CGA.e1 * 0) == "0"
    assert "batch_shape=(3,)" in repr(CGA.vector(np.ones((3, 5))))
    assert f"{CGA.e1 / 3:.3f}" == "0.333e1"


def test_scalars_mix_freely():
    a = CGA.e1 + CGA.e2
    assert 2 * a + 1 == CGA.multivector({"1": 1, "e1": 2, "e2": 2})
    assert 1 - a == -(a - 1)
    assert a / 2 == 0.5 * a
    assert 2 / CGA.e1 == 2 * CGA.e1
    assert (a ^ 3) == 3 * a
    assert float(CGA.scalar(2.5)) == 2.5


def test_batches_broadcast_like_numpy():
    rng = np.random.default_rng(1)
    points = CGA.vector(rng.standard_normal((1000, 5)))
    rotor = np.cos(0.2) + np.sin(0.2) * (CGA.e1 ^ CGA.e2)
    moved = rotor.sandwich(points)
    assert moved.batch_shape == (1000,)
    for n in (0, 500, 999):
        single = CGA.vector(points.to_array()[n])
        assert CGA.vector(moved.to_array()[n]) == rotor * single * ~rotor
    scales = np.arange(1000.0)
    assert (scales * points).to_array()[7, 2] == 7 * points.to_array()[7, 2]
    assert points.values.shape == (5, 1000)  # stored blade-first: one contiguous row per blade
    grid = CGA.vector(rng.standard_normal((2, 1, 5))) ^ CGA.vector(rng.standard_normal((3, 5)))
    assert grid.batch_shape == (2, 3)


def test_symbolic_coefficients_run_through_the_same_kernels():
    sympy = pytest.importorskip("sympy")
    x1, x2, x3, y1, y2, y3 = sympy.symbols("x1 x2 x3 y1 y2 y3")
    u = G3.vector(np.array([x1, x2, x3], dtype=object))
    v = G3.vector(np.array([y1, y2, y3], dtype=object))
    wedge = u ^ v
    assert sympy.expand(wedge["e1^e2"] - (x1 * y2 - x2 * y1)) == 0
    cross = -(u ^ v) * G3.blade("e1^e2^e3")  # eq. 2.5 symbolically
    assert sympy.expand(cross["e1"] - (x2 * y3 - x3 * y2)) == 0
    phi = sympy.Symbol("phi")
    rotor = CGA.multivector(np.array([sympy.cos(phi / 2), -sympy.sin(phi / 2)], dtype=object),
                            blades=["1", "e1^e2"])
    moved = rotor.sandwich(CGA.e1)
    assert sympy.simplify(moved["e1"] - sympy.cos(phi)) == 0
    assert sympy.simplify(moved["e2"] - sympy.sin(phi)) == 0


def test_permuted_basis_gives_the_same_geometry():
    """CGA with its vectors in another order: named coefficients agree for every product."""
    rng = np.random.default_rng(4)
    names = ["e1", "e2", "e3", "einf", "e0", "e1^einf", "e2^e0", "einf^e0", "e1^e2^e3"]
    for _ in range(5):
        coefficients = dict(zip(names, rng.standard_normal(len(names))))
        other = dict(zip(names, rng.standard_normal(len(names))))
        a, b = CGA.multivector(coefficients), CGA.multivector(other)
        pa, pb = CGA_PERMUTED.multivector(coefficients), CGA_PERMUTED.multivector(other)
        for op in ("__mul__", "__xor__", "__or__", "commutator", "hestenes_inner"):
            ours, permuted = getattr(a, op)(b), getattr(pa, op)(pb)
            for blade in CGA.blade_names:
                assert permuted[blade] == pytest.approx(ours[blade], abs=1e-12), (op, blade)
        for blade in CGA.blade_names:
            assert pa.dual()[blade] == pytest.approx(a.dual()[blade], abs=1e-12)


def test_equality_within_tolerance():
    a = CGA.e1 + CGA.e2
    assert a == a + 1e-14
    assert a != a + 1e-6
    assert a.isclose(a + 1e-6, atol=1e-5)
    batch = CGA.vector(np.zeros((3, 5)))
    np.testing.assert_array_equal(batch.isclose(CGA.e1 * 0), [True, True, True])
    assert (CGA.e1 == G3.e1) is False


def test_errors_name_the_problem():
    with pytest.raises(AlgebraMismatchError, match="CGA and one of G3"):
        CGA.e1 * G3.e1
    with pytest.raises(UnknownBladeError, match="'e4' is not one of its vectors"):
        CGA.blade("e1^e4")
    with pytest.raises(UnknownBladeError, match="repeats the vector 'e1'"):
        CGA.multivector({"e1^e1": 1.0})
    with pytest.raises(KeyError):  # UnknownBladeError is a KeyError too
        CGA.e1["e7"]
    with pytest.raises(BatchShapeError, match=r"\(3,\) and \(4,\)"):
        CGA.vector(np.ones((3, 5))) * CGA.vector(np.ones((4, 5)))
    with pytest.raises(BatchShapeError, match=r"\(3,\) and \(4,\)"):
        CGA.vector(np.ones((3, 5))) + CGA.scalar(np.ones(4))
    with pytest.raises(BatchShapeError, match="shape \\(..., 32\\)"):
        CGA.from_dense(np.ones(16))
    with pytest.raises(BatchShapeError, match="5 blades"):
        CGA.vector([1, 2, 3])
    with pytest.raises(CGAError, match="ambiguous"):
        bool(CGA.e1)
    with pytest.raises(CGAError, match="by blade name"):
        CGA.e1[0]
    with pytest.raises(CGAError, match="cannot multiply a multivector and a str"):
        CGA.e1 * "e2"
    with pytest.raises(ValueError):  # BatchShapeError is a ValueError too
        P3.vector(np.ones((2, 3)))


def test_batch_indexing_like_numpy():
    values = np.arange(20.0).reshape(4, 5)
    points = CGA.vector(values)
    assert points[2] == CGA.vector(values[2])
    assert points[1:3].batch_shape == (2,)
    assert points[np.array([True, False, True, False])].batch_shape == (2,)
    with pytest.raises(CGAError, match="batch axes only"):
        points[1, 2]
    with pytest.raises(CGAError, match="by blade name"):
        CGA.e1[0]


def test_constructors_copy_their_input():
    values = np.ones(5)
    v = CGA.vector(values)
    values[0] = 7.0
    assert v["e1"] == 1.0


def test_conformal_models_of_other_dimensions():
    from cgalab.algebra import Algebra

    cga2 = Algebra.conformal(2)
    assert cga2.vector_names == ("e1", "e2", "einf", "e0")
    assert (cga2.einf | cga2.e0).scalar() == -1.0
    np.testing.assert_array_equal(Algebra.conformal(3).metric, CGA.metric)


def test_integer_powers():
    a = CGA.e1 + 2 * CGA.blade("e2^e3") + 0.5
    assert a**0 == CGA.scalar(1.0)
    assert a**3 == a * a * a
    assert a**-2 == (a * a).inverse()
    with pytest.raises(CGAError, match="integer exponent"):
        a**0.5


def test_complex_coefficients_print_whole():
    # a complex coefficient carries its sign inside its parentheses; the terms are joined with +
    x = CGA.vector(np.array([1 + 2j, -1j, 0, 0, 0]))
    assert str(x) == "(1+2j)e1 + (-0-1j)e2"
    assert str(CGA.vector(np.array([1j, 0, 0, 0, 0]))) == "(0+1j)e1"
