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
    assert result.prints == [("m2", "3"), ("m3", "3")]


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
