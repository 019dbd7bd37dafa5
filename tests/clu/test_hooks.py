"""The interpreter's hooks for the built-ins (issue 18): DefVarsN3 after DefVarsE3, SetMode with a draw mode,
compiling a scene that draws E3 values."""

from __future__ import annotations

import json

import pytest

from cgalab import clu
from cgalab.algebra import CGA
from cgalab.clu.compile import compile_scene
from cgalab.clu.errors import ScriptError
from cgalab.errors import AlgebraMismatchError
from cgalab.viewer.server import _scene_kernel


def test_def_vars_n3_switches_the_names_back_to_cga():
    got = dict(clu.run("DefVarsE3(); DefVarsN3(); ?x = e1; ?y = einf;").values)
    assert got["x"].algebra is CGA and got["y"].algebra is CGA


def test_set_mode_takes_a_draw_mode_as_the_colon_does():
    def scene(source: str) -> str:
        return json.dumps(clu.run(source).scene, sort_keys=True)

    with_set_mode = scene("DefVarsE3(); SetMode(E3_DRAW_VEC_AS_POINT); :VecE3(1,0,0);")
    assert with_set_mode == scene("DefVarsE3(); :E3_DRAW_VEC_AS_POINT; :VecE3(1,0,0);")
    assert with_set_mode != scene("DefVarsE3(); :VecE3(1,0,0);")


def test_compile_scene_refuses_e3_draws_without_an_algebra_mismatch():
    with pytest.raises(ScriptError, match="only N3") as caught:  # not compiled: the viewer runs the script
        compile_scene("DefVarsE3(); :VecE3(1,0,0);")
    assert not isinstance(caught.value, AlgebraMismatchError)
    answer = _scene_kernel("DefVarsE3(); :VecE3(a,0,0);", (("a", 1.0),), 0.0, 10.0)
    assert answer["kernel"] is None and "only N3" in answer["why"]


def test_pointwise_logical_operators_of_numbers_and_lists():
    """``.&&`` / ``.||`` take both operands evaluated, pair by pair (a fuzzed ``_P.&&(4)`` reached an internal
    assertion that only the lazy ``&&`` and ``||`` may)."""
    from cgalab import clu

    result = clu.run("a = [1, 0, 1] .&& [1, 1, 0]; b = [0, 0, 1] .|| [0, 1, 0]; c = 2 .&& 0; d = 0 .|| 3;")
    variables = result.variables
    assert [float(v) for v in variables["a"]] == [1.0, 0.0, 0.0]
    assert [float(v) for v in variables["b"]] == [0.0, 1.0, 1.0]
    assert float(variables["c"]) == 0.0 and float(variables["d"]) == 1.0
