"""GAALOP's dialect of CLUScript: its syntax and the meanings where they differ from CLUCalc's (issue 18)."""

from __future__ import annotations

import pytest

from cgalab import cga, clu
from cgalab.clu import ScriptError, dialects

SCRIPT = """#pragma output x
// GAALOP's macros: one statement a line, overloaded by the number of arguments
Mid = {
  a = _P(1)
  b = _P(2)
  (a + b) / 2
}
Mid = {
  (_P(1) + _P(2) + _P(3)) / 3
}
S = SphereN3(VecN3(1, 0, 0), 2)
P = Normalize(3 * VecN3(1, 2, 3))
Pp = *(VecN3(1, 0, 0) ^ VecN3(0, 1, 0))
F = Normalize(ExtractFirstPoint(Pp))
G = Normalize(ExtractSecondPoint(Pp))
c = coefficient(P, e2) + coefficient(e1^e2 + 3*e2^e3, e3^e2)
!m2 = Mid(2, 4)
?m3 = Mid(1, 2, 6)
"""


def test_gaalop_scripts_are_detected_and_read_with_gaalops_meanings():
    assert dialects.detect(SCRIPT) == "gaalop" and dialects.detect("a = 1;") == "clucalc"
    result = clu.run(SCRIPT)  # auto: the #pragma line
    v = result.variables
    assert v["S"] == cga.sphere([1, 0, 0], 2.0).dual()  # the dual sphere
    assert v["P"] == cga.point([1, 2, 3])
    assert v["F"] == cga.point([1, 0, 0]) and v["G"] == cga.point([0, 1, 0])
    assert v["c"] == 2.0 - 3.0
    assert result.prints == [("m3", "3")]  # !m2 = ... computes m2 without printing it (GAALOP's onlyEvaluate)
    assert v["m2"] == 3.0


def test_the_clucalc_dialect_keeps_clucalcs_meanings():
    script = "S = SphereN3(VecN3(1, 0, 0), 2);"
    clucalc = clu.run(script, dialect="clucalc").variables
    gaalop = clu.run(script, dialect="gaalop").variables
    assert clucalc["S"] == cga.sphere([1, 0, 0], 2.0) and gaalop["S"] == cga.sphere([1, 0, 0], 2.0).dual()
    assert clu.run("P = Normalize(2*e1);", dialect="clucalc").variables["P"] == cga.e1
    with pytest.raises(ScriptError, match="expected ';'"):
        clu.run("a = 1\nb = 2", dialect="clucalc")
    assert clu.run("a = 1\nb = 2", dialect="gaalop").variables["b"] == 2.0
    with pytest.raises(ScriptError, match="unknown dialect"):
        clu.run("a = 1;", dialect="maple")


def test_gaalop_errors_are_located():
    with pytest.raises(ScriptError, match="coefficient takes a basis blade") as caught:
        clu.run("#pragma output x\nx = coefficient(e1, e1 + e2)")
    assert caught.value.line == 2
    with pytest.raises(ScriptError, match="Normalize: X.einf is zero"):
        clu.run("x = Normalize(einf)", dialect="gaalop")


def test_gaalops_math_functions_and_coefficient_are_read_in_any_case():
    result = clu.run("?a = COS(0)\n?b = SQRT(16)\n?c = Abs(-2)\n?d = Coefficient(3*e1 + e2, e1)\n?f = ATAN(1)",
                     dialect="gaalop")
    assert result.prints[:4] == [("a", "1"), ("b", "4"), ("c", "2"), ("d", "3")]
    assert result.variables["f"] == pytest.approx(0.25 * 3.141592653589793)
    with pytest.raises(ScriptError, match="unknown function 'COS'"):
        clu.run("a = COS(0);", dialect="clucalc")


def test_gaalops_cga_macros_create_point_and_dual():
    v = clu.run("P = createPoint(1, 2, 3)\nD = Dual(e1^e2)\nS = *(e1^e2)\nI = e1^e2^e3^einf^e0\n"
                "W = (e1^e2)*(-I)", dialect="gaalop").variables
    # x + |x|^2/2 einf + e0 with |x|^2 = 14
    assert v["P"] == cga.e1 + 2 * cga.e2 + 3 * cga.e3 + 7 * cga.einf + cga.e0
    assert v["D"] == v["S"] == v["W"]  # GAALOP's Dual is X(-e1^e2^e3^einf^e0), CLUCalc's *X
    assert v["D"] == cga.e3 ^ cga.einf ^ cga.e0


def test_a_macros_print_is_an_output_and_its_evaluate_mark_is_not():
    source = "Twice = {\n  ?t = 2*_P(1)\n  !u = 3*_P(1)\n  t + u\n}\n?r = Twice(b)"
    result = clu.run(source, inputs={"b": 2.0}, dialect="gaalop")
    assert result.prints == [("t", "4"), ("r", "10")]


def test_three_dual_spheres_meet_in_the_point_pair_gaalops_extract_splits():
    # spheres of radius 2 about (0,0,0), (2,0,0) and (0,2,0) meet in (1, 1, +-sqrt(2)): x^2+y^2+z^2 = 4,
    # (x-2)^2 = x^2 - 4x + 4 gives x = 1, likewise y = 1, so z^2 = 2
    source = ("S1 = SphereN3(0, 0, 0, 2)\nS2 = SphereN3(2, 0, 0, 2)\nS3 = SphereN3(0, 2, 0, 2)\n"
              "Pp = *S1 ^ *S2 ^ *S3\nA = Normalize(ExtractFirstPoint(Pp))\nB = Normalize(ExtractSecondPoint(Pp))")
    v = clu.run(source, dialect="gaalop").variables
    points = sorted([v["A"], v["B"]], key=lambda p: float(p["e3"]))
    for point, z in zip(points, (-2 ** 0.5, 2 ** 0.5)):
        assert point.isclose(cga.point([1.0, 1.0, z]))
