"""The table of built-ins: CLUCalc's whole registry is there or refused by name, and unknown names get the
nearest known ones; Color and the functions of numbers on lists and matrices as CLUCalc has them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cgalab import clu
from cgalab.clu import ScriptError, builtins


def test_every_name_of_clucalcs_registry_is_implemented_refused_or_elsewhere():
    assert len(builtins.CLUCALC_REGISTRY) == 247
    missing = builtins.CLUCALC_REGISTRY - set(builtins.FUNCTIONS) - builtins.ELSEWHERE
    assert not missing
    implemented = [n for n, b in builtins.FUNCTIONS.items() if not getattr(b.function, "unsupported", False)]
    assert len(implemented) > 150


def test_every_predefined_name_of_clucalc_is_there():
    names = ("Alpha Black Blue CONNECTED Cyan DAlpha DBlue DCyan DGray DGreen DMagenta DOrange DRAW_POINT_AS_DOT "
             "DRAW_POINT_AS_SPHERE DRed DWhite DYellow E3_DRAW_PLANE_AS_DISK E3_DRAW_PLANE_AS_RECT E3_DRAW_VEC_AS_ARROW "
             "E3_DRAW_VEC_AS_LINE E3_DRAW_VEC_AS_POINT FONT_FixedSys_Bold_9 FONT_FixedSys_Std_9 FONT_Sylfaen_Bold_24 "
             "FONT_Symbol_Bold_12 FONT_Symbol_Std_12 FONT_Symbol_Std_24 FONT_T2_Std_12 FONT_T2_Std_24 FONT_Times_Std_12 "
             "GA_C2 GA_E3 GA_N3 GA_P3 Green IPNS LinkData MAlpha MBlue MCyan MGray MGreen MMagenta MOrange MRed "
             "MVOP_ADD MVOP_DUAL MVOP_GEO MVOP_INNER MVOP_INVOLUTE MVOP_OUTER MVOP_REVERSE MVOP_SUB MWhite MYellow "
             "Magenta N3_HIDE_IMAG N3_IPNS N3_OPNS N3_SHOW_IMAG N3_SOLID N3_WIRE OPNS Orange POINTS Pi RadPerDeg Red "
             "White Yellow").split()
    assert not [n for n in names if n not in builtins.CONSTANTS]
    # the run's own names (cgalab.clu.events): ExecMode, EM_..., Time, dTime, ToolName, true, false
    got = dict(clu.run("?a = ExecMode; ?b = EM_CHANGE; ?c = dTime; ?d = true;").values)
    assert set(got) == {"a", "b", "c", "d"}


@pytest.mark.parametrize("source, message", [
    ("DrawEllipsoid(1, 2, 3, 4);", "CLUCalc's DrawEllipsoid is not supported yet (did you mean DrawEllipse"),
    ("OpenSP(1);", "CLUCalc's OpenSP is not supported: it reads or writes files"),
    ("DrawPoints(1);", "unknown function 'DrawPoints' (did you mean DrawPoint"),
    ("vece3(1, 2, 3);", "unknown function 'vece3' (did you mean VecE3"),
    ("Zebra(1);", "unknown function 'Zebra'"),
])
def test_unknown_and_unsupported_functions_say_so(source, message):
    with pytest.raises(ScriptError) as caught:
        clu.run(source)
    assert message in caught.value.message


def test_arities_are_described():
    assert builtins.FUNCTIONS["DrawLine"].describe_arity() == "2 or 6 arguments"
    assert builtins.FUNCTIONS["SetLightPos"].describe_arity() == "0 to 16 arguments"
    assert builtins.FUNCTIONS["AffineVecP3"].describe_arity() == "1 or more arguments"
    assert builtins.FUNCTIONS["det"].describe_arity() == "1 argument"


def test_colours_keep_components_outside_0_1_and_draw_clamped():
    # CLUCalc 4.3's ColorFunc keeps the components as given (its clamping is commented out); OpenGL clamps
    result = clu.run("c = Color(1.5, -0.5, 0.25); ?c; :c; :VecN3(0, 0, 0); :Color(VecE3(0.1, 0.2, 0.3)); ?d = Red * 2;")
    printed = dict(result.prints)
    assert printed["c"] == "Color(1.5, -0.5, 0.25, 1)" and printed["d"] == "Color(2, 0, 0, 2)"
    assert result.scene[0]["color"] == [1, 0, 0.25, 1]
    assert result.variables["c"].rgba() == [1.5, -0.5, 0.25, 1.0]
    with pytest.raises(ScriptError, match="finite"):
        clu.run("Color(10^^300 * 10^^300, 0, 0);")


@pytest.mark.parametrize("name, function", [
    ("exp", math.exp), ("sqrt", math.sqrt), ("log", math.log), ("sin", math.sin), ("cos", math.cos),
    ("tan", math.tan), ("atan", math.atan), ("asin", lambda x: math.asin(x / 4)), ("acos", lambda x: math.acos(x / 4)),
    ("abs", abs),
])
def test_functions_of_numbers_apply_to_lists_and_matrices_entry_by_entry(name, function):
    # CLUCodeBase_Math.cpp: each recurses into (nested) lists and applies itself to each matrix component
    argument = "x / 4" if name in ("asin", "acos") else "x"
    got = dict(clu.run(f"x = [1, [2, 3]]; ?L = {name}({argument}); M = Matrix([[1, 2], [3, 0.5]]);"
                       f"?N = {name}({'M / 4' if argument != 'x' else 'M'});").values)
    assert got["L"][0] == pytest.approx(function(1)) and got["L"][1] == pytest.approx([function(2), function(3)])
    np.testing.assert_allclose(got["N"].array, [[function(1), function(2)], [function(3), function(0.5)]])


def test_atan_of_two_arguments_and_the_domain_edges():
    got = dict(clu.run("?a = atan(1, -1); ?b = atan([1, -1], 1); ?s = sqrt(-1e-13); ?c = asin(1 + 1e-13);").values)
    assert got["a"] == pytest.approx(3 * math.pi / 4) and got["b"] == pytest.approx([math.pi / 4, -math.pi / 4])
    assert got["s"] == 0 and got["c"] == pytest.approx(math.pi / 2)  # within CLUCalc's sensitivity 1e-12
    with pytest.raises(ScriptError, match="not defined"):
        clu.run("sqrt(-1e-6);")
