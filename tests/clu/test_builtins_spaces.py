"""DefVarsE3/DefVarsP3/DefVarsC2 and the E3, P3 and N3 constructors against the engine and closed forms (CLUCalc 4.3's
semantics: RotorE3(x, y, z, a) = cos(a/2) - sin(a/2) n I, VecP3's w = 1, DilatorN3's unnormalised form)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cgalab import cga, clu
from cgalab.algebra import C2, CGA, G3, P3
from cgalab.clu import ScriptError, conics
from cgalab.clu.builtins_spaces import euclidean


def values(source: str) -> dict:
    return dict(clu.run(source).values)


def coefficients(x, names):
    return np.array([float(x[n]) if n in x.type.names else 0.0 for n in names])


def test_def_vars_switch_the_names_to_each_space():
    got = values("DefVarsE3(); ?a = e1; ?b = I; DefVarsP3(); ?c = e4; ?d = I; ?f = e1;")
    assert got["a"].algebra is G3 and got["b"] == G3.I
    assert got["c"].algebra is P3 and coefficients(got["c"], ["e0"])[0] == 1
    assert got["d"] == P3.I and got["f"].algebra is P3


def test_without_def_vars_the_names_are_n3s():
    got = values("?a = e1; ?b = einf;")
    assert got["a"].algebra is CGA and got["b"] == cga.einf


def test_vec_e3_forms():
    got = values("?a = VecE3(1, 2, 3); ?b = VecE3(1, 2); ?c = VecE3([4, 5, 6]); ?d = VecE3(VecN3(1, -2, 3));"
                 "?f = VecE3(VecP3(2, 4, 6, 2)); ?g = VecE3([VecN3(1, 0, 0), VecN3(0, 0, 2)]); ?h = VecE3(0);")
    names = ["e1", "e2", "e3"]
    assert got["a"].algebra is G3
    np.testing.assert_allclose(coefficients(got["a"], names), [1, 2, 3])
    np.testing.assert_allclose(coefficients(got["b"], names), [1, 2, 0])
    np.testing.assert_allclose(coefficients(got["c"], names), [4, 5, 6])
    np.testing.assert_allclose(coefficients(got["d"], names), [1, -2, 3])
    np.testing.assert_allclose(coefficients(got["f"], names), [1, 2, 3])
    assert len(got["g"]) == 2
    np.testing.assert_allclose(coefficients(got["g"][1], names), [0, 0, 2])
    np.testing.assert_allclose(coefficients(got["h"], names), [0, 0, 0])  # mouse object 0: not moved


@pytest.mark.parametrize("axis, angle", [((0, 0, 1), math.pi / 2), ((1, 1, 0), 0.7), ((-1, 2, 0.5), -2.1)])
def test_rotor_e3_turns_right_handed_about_its_axis(axis, angle):
    """R X ~R against Rodrigues' formula; R = cos(a/2) - sin(a/2) n I."""
    (rotor,) = values(f"?R = RotorE3({axis[0]}, {axis[1]}, {axis[2]}, {angle});").values()
    n = np.array(axis, dtype=float) / np.linalg.norm(axis)
    expected = math.cos(angle / 2) - math.sin(angle / 2) * G3.vector(n) * G3.I
    np.testing.assert_allclose((rotor - expected).coefficient_norm(), 0, atol=1e-12)
    x = np.array([0.3, -1.2, 2.0])
    turned = rotor * G3.vector(x) * rotor.reverse()
    rodrigues = (x * math.cos(angle) + np.cross(n, x) * math.sin(angle) + n * np.dot(n, x) * (1 - math.cos(angle)))
    np.testing.assert_allclose(coefficients(turned, ["e1", "e2", "e3"]), rodrigues, atol=1e-12)


def test_rotor_e3_of_an_axis_or_a_plane():
    got = values("DefVarsE3(); ?a = RotorE3(e3, 1.2); ?b = RotorE3(e1^e2, 1.2); ?c = RotorE3(0, 0, 1, 1.2);")
    assert (got["a"] - got["c"]).coefficient_norm() < 1e-12
    assert (got["b"] - got["c"]).coefficient_norm() < 1e-12  # e1^e2 = e3 I


def test_vec_p3_dir_vec_p3_affine_vec_p3_and_rotor_p3():
    got = values("?a = VecP3(1, 2, 3); ?b = VecP3(1, 2, 3, 2); ?c = DirVecP3(1, 0, 0); ?d = AffineVecP3(b);"
                 "?f = VecP3(VecE3(1, 2, 3)); ?g = RotorP3(0, 0, 1, Pi/2); ?h = VecP3(1, 2);")
    names = ["e1", "e2", "e3", "e0"]
    np.testing.assert_allclose(coefficients(got["a"], names), [1, 2, 3, 1])
    np.testing.assert_allclose(coefficients(got["b"], names), [1, 2, 3, 2])
    np.testing.assert_allclose(coefficients(got["c"], names), [1, 0, 0, 0])
    np.testing.assert_allclose(coefficients(got["d"][0], names), [0.5, 1, 1.5, 1])
    np.testing.assert_allclose(coefficients(got["f"], names), [1, 2, 3, 1])
    np.testing.assert_allclose(coefficients(got["h"], names), [1, 2, 0, 1])
    turned = got["g"] * got["a"] * got["g"].reverse()
    np.testing.assert_allclose(coefficients(turned, names), [-2, 1, 3, 1], atol=1e-12)


def test_n3_extras_dilator_and_direction():
    got = values("?D = DilatorN3(2); ?d = DirVecN3(1, 2, 3); ?P = VecN3(VecE3(1, 2, 3)); ?Q = VecN3([1, 0, 0]);")
    np.testing.assert_allclose(cga.down(cga.apply(got["D"], cga.point([1.0, 2.0, 3.0]))), [2, 4, 6])
    assert (got["d"] - (cga.e1 + 2 * cga.e2 + 3 * cga.e3)).coefficient_norm() < 1e-15
    assert (got["P"] - cga.point([1.0, 2.0, 3.0])).coefficient_norm() < 1e-12
    assert (got["Q"] - cga.point([1.0, 0.0, 0.0])).coefficient_norm() < 1e-12


def test_euclidean_cast_of_each_space():
    np.testing.assert_allclose(euclidean(3 * cga.point([1.0, 2.0, 3.0]), "t"), [1, 2, 3])
    np.testing.assert_allclose(euclidean(P3.vector([2.0, 4, 6, 2]), "t"), [1, 2, 3])
    np.testing.assert_allclose(euclidean(P3.vector([2.0, 4, 6, 0]), "t"), [2, 4, 6])  # a direction as is
    np.testing.assert_allclose(euclidean(cga.e1 + 2 * cga.e2, "t"), [1, 2, 0])
    np.testing.assert_allclose(euclidean(3 * conics.point(1.0, -2.0), "t"), [1, -2, 0])  # a C2 point, any weight


def test_def_vars_c2_names_the_conic_space():
    got = values("DefVarsC2(); ?a = e5; ?b = I; ?c = id; DefVarsE3(); ?d = e1;")
    assert got["a"] == C2.e5 and got["b"] == C2.blade("e1^e2^e3^e4^e5^e6") and got["c"] == 1
    assert got["d"].algebra is G3


@pytest.mark.parametrize("source, words", [
    ("RotorE3(0, 0, 0, 1);", "non-zero axis"),
    ("VecE3(12);", "mouse object"),
    ("VecE3(\"a\");", "VecE3"),
    ("VecP3([1, 2, 3, 4, 5]);", "coordinates"),
    ("AffineVecP3(VecE3(1, 2, 3));", "P3 vectors"),
])
def test_wrong_arguments_are_script_errors(source, words):
    with pytest.raises(ScriptError, match=words):
        clu.run(source)
