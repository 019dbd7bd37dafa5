"""The table of built-ins: CLUCalc's whole registry is there or refused by name, and unknown names get the
nearest known ones."""

from __future__ import annotations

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
    ("WriteVar(1);", "CLUCalc's WriteVar is not supported: it reads or writes files"),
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
