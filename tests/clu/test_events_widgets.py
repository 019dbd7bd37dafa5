"""The event model (ExecMode, Time, dTime, ToolName, variables kept between runs) and the tools (issue 18)."""

from __future__ import annotations

import json

import pytest

from cgalab import clu
from cgalab.cli import main
from cgalab.clu import ScriptError, events

SCRIPT = """
if (ExecMode & EM_NEW) { ?first = 1; }
if (ExecMode & EM_TOOL) { ?tool = ToolName; }
count = count + 1;
r = Slider("Radius", 0, 2, 0.1, 1, "the radius");
show = CheckBox("Show sphere", 1);
k = Choice("Kind", ["ball", "ring"], 2);
t = InputText("Label", 0, "hello");
v = Input("Value", -1, 1, 0.5);
Button("Reset");
?r; ?show; ?k; ?t; ?v; ?again = Slider("Radius"); ?time = Time; ?dt = dTime;
"""


def test_the_flags_have_clucalcs_values():
    assert (events.EM_NEW, events.EM_CHANGE, events.EM_ANIMATE, events.EM_USER, events.EM_TOOL, events.EM_AGAIN,
            events.EM_KEYDOWN, events.EM_KEYUP, events.EM_RESHAPE, events.EM_LINK) == tuple(2**k for k in range(10))
    assert events.exec_mode("EM_CHANGE|tool") == 18 and events.exec_mode("5") == 5
    assert clu.Event().exec_mode == events.EM_NEW | events.EM_CHANGE  # a first run, as CLUCalc's
    with pytest.raises(ValueError, match="unknown ExecMode flag"):
        events.exec_mode("EM_SOMETIMES")


def test_a_first_run_gives_the_tools_their_initial_values_and_records_them():
    result = clu.run(SCRIPT, state={"count": 0.0})
    assert dict(result.prints) == {"first": "1", "r": "1", "show": "1", "k": "2", "t": "hello", "v": "0.5",
                                   "again": "1", "time": "0", "dt": "0"}
    kinds = [(w.kind, w.name) for w in result.widgets]
    assert kinds == [("slider", "Radius"), ("checkbox", "Show sphere"), ("choice", "Kind"), ("text", "Label"),
                     ("input", "Value"), ("button", "Reset")]
    slider = result.widgets[0]
    assert (slider.minimum, slider.maximum, slider.step, slider.default, slider.tooltip, slider.line) == (
        0.0, 2.0, 0.1, 1.0, "the radius", 5)
    assert result.widgets[2].options == ["ball", "ring"]
    assert json.loads(json.dumps(result.to_json()))["widgets"][0]["name"] == "Radius"


def test_a_tool_event_runs_with_the_tools_values_and_the_previous_variables():
    first = clu.run(SCRIPT, state={"count": 0.0})
    event = clu.Event(events.EM_TOOL, time=2.5, dtime=0.04, tool_name="Radius",
                      tools=(("Radius", 5.0), ("Show sphere", 0), ("Kind", 1), ("Label", "bye")))
    again = clu.run(SCRIPT, event=event, state=first.variables)
    printed = dict(again.prints)
    assert "first" not in printed and printed["tool"] == "Radius"
    assert (printed["r"], printed["show"], printed["k"], printed["t"]) == ("2", "0", "1", "bye")  # 5 clamped to 2
    assert (printed["time"], printed["dt"]) == ("2.5", "0.04") and again.variables["count"] == 2.0


def test_tool_and_mouse_errors_and_values():
    assert clu.run("?m = Mouse(1, 1, 1); ?g = GetMouseValue(1, 1);").prints == [("m", "0"), ("g", "[0, 0, 0]")]
    with pytest.raises(ScriptError, match="first argument is the tool's name"):
        clu.run("x = Slider(1, 0, 1, 0.1, 0);")
    with pytest.raises(ScriptError, match="Slider takes a name and 4 to 5 more arguments"):
        clu.run('x = Slider("a", 0, 1);')


def test_cgalab_run_takes_the_event_and_the_tools(tmp_path, capsys):
    script = tmp_path / "tools.clu"
    script.write_text(SCRIPT.replace("count = count + 1;", ""))
    assert main(["run", str(script), "--tool", "Radius=0.5", "--exec-mode", "EM_TOOL", "--tool-name", "Radius",
                 "--json"]) == 0
    output = json.loads(capsys.readouterr().out)
    assert dict(map(tuple, output["prints"]))["r"] == "0.5" and dict(map(tuple, output["prints"]))["tool"] == "Radius"
    assert [w["kind"] for w in output["widgets"]][:2] == ["slider", "checkbox"]
