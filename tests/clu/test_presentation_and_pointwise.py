"""CLUCalc built-ins of the corpus's last scripts: a presentation's script list, RotorN3 about a vector, and the
point-wise operators on matrices (values worked out by hand)."""

from __future__ import annotations

import math

import pytest

from cgalab import clu
from cgalab.clu.errors import ScriptError


def printed(source: str) -> dict[str, str]:
    return dict(clu.run(source).prints)


def test_a_presentations_script_list_is_a_setting_of_the_scene():
    result = clu.run('_ClearScriptList(); _AddScriptToList("Title", "intro.clu"); _AddScriptToList("Two", "b.clu");')
    (setting,) = [e for e in result.scene if e["kind"] == "setting"]
    assert setting["setting"] == "script_list"
    assert setting["arguments"] == [[["Title", "intro.clu"], ["Two", "b.clu"]]]
    cleared = clu.run('_AddScriptToList("a", "a.clu"); _ClearScriptList();')
    assert [e["arguments"] for e in cleared.scene if e["kind"] == "setting"] == [[[]]]
    with pytest.raises(ScriptError, match="title and a file name"):
        clu.run("_AddScriptToList(1, 2);")


def test_rotor_n3_about_a_vector_is_the_rotor_about_its_coordinates():
    # 90 degrees about e3: cos 45 - sin 45 e1^e2 (CLUCalc's RotorN3(x, y, z, angle)), from an N3 point or E3 vector
    values = printed("DefVarsN3(); ?A = RotorN3(VecN3(0, 0, 2), Pi/2); ?B = RotorN3(0, 0, 1, Pi/2);")
    assert values["A"] == values["B"] == f"{math.cos(math.pi / 4):g} - {math.sin(math.pi / 4):g}e1^e2"
    with pytest.raises(ScriptError, match="vector A as the axis"):
        clu.run("DefVarsN3(); R = RotorN3(e1^e2, 1);")


def test_point_wise_operators_of_matrices_work_entry_by_entry():
    values = printed("M = Matrix([[1, 2], [3, 4]]); ?P = M .* M; ?Q = M ./ M; ?S = M .+ 1; ?G = M * M;")
    assert values["P"] == "[[1, 4], [9, 16]]" and values["Q"] == "[[1, 1], [1, 1]]"
    assert values["S"] == "[[2, 3], [4, 5]]" and values["G"] == "[[7, 10], [15, 22]]"  # * stays the product
    with pytest.raises(ScriptError, match="division by zero"):
        clu.run("M = Matrix([[1, 0], [3, 4]]); P = M ./ M;")
    with pytest.raises(ScriptError, match="2 x 2 and a 1 x 2"):
        clu.run("A = Matrix([[1, 2], [3, 4]]); B = Matrix([[1, 2]]); P = A .* B;")
