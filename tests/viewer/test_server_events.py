"""The server's runs with CLUCalc's events: ExecMode, dTime, ToolName and the tools' values from the page, the
variables kept per page session between runs (as CLUCalc keeps them between executions), and their limits."""

from __future__ import annotations

import json
import urllib.error
import urllib.request

import pytest

from cgalab.clu.events import EM_ANIMATE, EM_CHANGE, EM_KEYDOWN, EM_NEW, EM_TOOL
from cgalab.clu.parser import parse
from cgalab.viewer.sessions import Sessions, StateTooLarge, reacts_to_events, state_bytes

# A counter in CLUCalc's style: set up on EM_CHANGE, advanced by dTime on each animation frame
COUNTER = """_DoAnimate = 1;
if (ExecMode & EM_CHANGE) { n = 0; t = 0; }
else if (ExecMode & EM_ANIMATE) { n = n + 1; t = t + dTime; }
?n; ?t; ?m = ExecMode;
"""


@pytest.fixture
def server(serve, tmp_path):
    script = tmp_path / "s.clu"
    script.write_text(COUNTER)
    return serve(script, time_limit=2.0)


def call(server, body, path="/api/run"):
    request = urllib.request.Request(f"{server.origin}{path}", data=json.dumps(body).encode(),
                                     headers={"Content-Type": "application/json", "X-Cgalab-Token": server.token})
    try:
        with urllib.request.urlopen(request, timeout=10) as response:
            return response.status, json.loads(response.read())
    except urllib.error.HTTPError as error:
        return error.code, json.loads(error.read())


def printed(result):
    return {name: text for name, text in result["prints"]}


def test_variables_persist_between_runs_of_one_session_as_in_clucalc(server):
    first = call(server, {"source": COUNTER, "session": "page1",
                          "event": {"exec_mode": EM_NEW | EM_CHANGE}})[1]
    assert first["error"] is None and first["animate"] and first["events"]
    assert printed(first)["n"] == "0"
    for frame in range(1, 4):  # three animation frames of 0.25 s: the counter goes on from the last run's
        result = call(server, {"source": COUNTER, "session": "page1", "time": 0.25 * frame,
                               "event": {"exec_mode": EM_ANIMATE, "dtime": 0.25}})[1]
        assert result["error"] is None
        assert printed(result)["n"] == str(frame) and printed(result)["m"] == str(EM_ANIMATE)
    assert float(printed(result)["t"]) == pytest.approx(0.75)
    other = call(server, {"source": COUNTER, "session": "page2", "event": {"exec_mode": EM_NEW | EM_CHANGE}})[1]
    assert printed(other)["n"] == "0"  # pages share nothing


def test_a_run_without_kept_variables_is_a_first_run_after_reading(server):
    # the page asks for an animation frame, but nothing was kept for this text: CLUCalc parsed it, so EM_CHANGE
    result = call(server, {"source": COUNTER, "session": "fresh", "event": {"exec_mode": EM_ANIMATE, "dtime": 0.1}})[1]
    assert result["error"] is None and printed(result)["n"] == "0"
    assert printed(result)["m"] == str(EM_ANIMATE | EM_CHANGE)
    call(server, {"source": COUNTER, "session": "fresh", "event": {"exec_mode": EM_ANIMATE}})
    edited = COUNTER + "?edited = 1;\n"  # an edit: another text, the variables start again
    result = call(server, {"source": edited, "session": "fresh", "event": {"exec_mode": EM_ANIMATE}})[1]
    assert printed(result)["n"] == "0"


def test_without_a_session_or_event_each_run_is_a_first_run(server):
    for _ in range(2):
        result = call(server, {"source": COUNTER})[1]
        assert printed(result)["n"] == "0" and printed(result)["m"] == str(EM_NEW | EM_CHANGE)


def test_tools_take_the_pages_values_and_toolname_says_which_changed(server):
    source = """r = Slider("Radius", 0, 2, 0.1, 0.5); on = CheckBox("Show", 1); k = Choice("Kind", ["a", "b", "c"], 1);
    s = InputText("Label", 0, "hi"); Button("Go");
    ?r; ?on; ?k; ?s; ?w = ToolName; ?m = ExecMode;
    :Red; :VecN3(0, 0, 0) - 0.5*r*r*einf;
    """
    result = call(server, {"source": source, "session": "t"})[1]
    assert [(w["kind"], w["name"], w["value"]) for w in result["widgets"]] == [
        ("slider", "Radius", 0.5), ("checkbox", "Show", 1.0), ("choice", "Kind", 1.0), ("text", "Label", "hi"),
        ("button", "Go", None)]
    assert result["widgets"][0]["minimum"] == 0 and result["widgets"][0]["maximum"] == 2
    assert result["widgets"][2]["options"] == ["a", "b", "c"]
    assert result["scene"][0]["radius"] == pytest.approx(0.5)
    tools = {"Radius": 1.5, "Show": 0, "Kind": 3, "Label": "there"}
    result = call(server, {"source": source, "session": "t",
                           "event": {"exec_mode": EM_TOOL, "tool_name": "Radius", "tools": tools}})[1]
    assert printed(result) == {"r": "1.5", "on": "0", "k": "3", "s": "there", "w": "Radius", "m": str(EM_TOOL)}
    assert result["scene"][0]["radius"] == pytest.approx(1.5)
    clamped = call(server, {"source": source, "session": "t",
                            "event": {"exec_mode": EM_TOOL, "tool_name": "Radius", "tools": {"Radius": 9}}})[1]
    assert clamped["widgets"][0]["value"] == 2.0  # beyond the slider's range: its maximum


def test_keys_arrive_as_keydown_with_the_key_as_toolname(server):
    source = """if (ExecMode & EM_CHANGE) { x = 0; }
    else if (ExecMode & EM_KEYDOWN) { if (ToolName == "d") { x = x + 1; } else if (ToolName == "a") { x = x - 1; } }
    ?x;"""
    call(server, {"source": source, "session": "k"})
    for key, expected in [("d", "1"), ("d", "2"), ("a", "1")]:
        result = call(server, {"source": source, "session": "k",
                               "event": {"exec_mode": EM_KEYDOWN, "tool_name": key}})[1]
        assert printed(result)["x"] == expected


def test_a_failed_run_keeps_nothing(server):
    source = """if (ExecMode & EM_CHANGE) { n = 0; } else { n = n + 1; } ?n; if (n == 2) { ?boom = 1 / "x"; }"""
    assert printed(call(server, {"source": source, "session": "f"})[1])["n"] == "0"
    assert printed(call(server, {"source": source, "session": "f", "event": {"exec_mode": EM_ANIMATE}})[1])["n"] == "1"
    failed = call(server, {"source": source, "session": "f", "event": {"exec_mode": EM_ANIMATE}})[1]
    assert failed["error"] is not None
    again = call(server, {"source": source, "session": "f", "event": {"exec_mode": EM_ANIMATE}})[1]
    assert printed(again)["n"] == "0"  # started again: the failed run's variables were not kept


@pytest.mark.parametrize("event, message", [
    ({"exec_mode": "EM_ANIMATE"}, "exec_mode"), ({"exec_mode": 1 << 20}, "exec_mode"), ({"exec_mode": True}, "exec_mode"),
    ({"dtime": -1}, "dtime"), ({"dtime": "soon"}, "dtime"), ({"tool_name": 3}, "tool_name"),
    ({"tool_name": "x" * 300}, "tool_name"), ({"tools": []}, "tools"), ({"tools": {"a": [1]}}, "tools"),
    ({"tools": {f"t{k}": 1 for k in range(300)}}, "tools"), ({"tools": {"a": "x" * 70000}}, "characters"),
    ({"tools": {"a": 1e400}}, "finite"), ("animate", "'event' must be an object"),
])
def test_bad_events_are_refused_with_a_message(server, event, message):
    body = json.dumps({"source": "?a = 1;", "event": event}).replace("1e+400", "1e400")
    request = urllib.request.Request(f"{server.origin}/api/run", data=body.encode(),
                                     headers={"Content-Type": "application/json", "X-Cgalab-Token": server.token})
    with pytest.raises(urllib.error.HTTPError) as refused:
        urllib.request.urlopen(request, timeout=10)
    assert refused.value.code == 400
    assert message in json.loads(refused.value.read())["error"]["message"]


@pytest.mark.parametrize("session", ["", "x" * 65, "a b", "../x", 7, "é"])
def test_bad_sessions_are_refused(server, session):
    status, answer = call(server, {"source": "?a = 1;", "session": session})
    assert status == 400 and "session" in answer["error"]["message"]


def test_a_script_with_events_or_tools_gets_no_compiled_kernel(server):
    status, answer = call(server, {"source": COUNTER}, "/api/kernel")
    assert status == 200 and answer["kernel"] is None and "event" in answer["why"]
    slider = 'r = Slider("r", 0, 1, 0.1, 0.5); ?s = VecN3(x, 0, 0) - r*einf;'
    assert call(server, {"source": slider, "inputs": {"x": 1}}, "/api/kernel")[1]["kernel"] is None


def test_reacts_to_events_finds_event_names_and_tools_anywhere():
    assert reacts_to_events(parse("a = 1; if (a) { b = [1, Mouse(1, 1, 1)]; }"))
    assert reacts_to_events(parse("f = { ?ToolName; }; f();"))
    assert reacts_to_events(parse("x = dTime * 2;"))
    assert not reacts_to_events(parse("x = Time * 2; ?y = VecN3(x, 0, 0);"))


def test_sessions_forget_the_least_recent_and_refuse_too_large_variables():
    sessions = Sessions(capacity=2, max_bytes=1000)
    for name in ("a", "b", "c"):
        sessions.keep(name, "src", {"v": 1.0})
    assert len(sessions) == 2 and sessions.take("a", "src") is None  # the oldest went first
    assert sessions.take("b", "other text") is None  # another text: a parse resets the variables
    assert sessions.take("c", "src") == {"v": 1.0}
    with pytest.raises(StateTooLarge, match="exceed"):
        sessions.keep("d", "src", {"big": [[0.0] * 100, [0.0] * 100]})  # 8 bytes an entry, nested lists too
    shared = [0.0] * 10
    assert state_bytes({"a": shared, "b": shared, "c": "abc"}, 10_000) == 80 + 3  # a list held twice counts once
    loop = []
    loop.append(loop)  # a list within itself: counted once, the walk ends
    assert state_bytes({"l": loop}, 10_000) == 8


def test_a_run_whose_variables_grow_past_the_limit_says_so(server):
    server.sessions.max_bytes = 4000
    source = "if (ExecMode & EM_CHANGE) { L = []; } L << [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]; ?n = Size(L);"
    errors = []
    for _ in range(80):
        result = call(server, {"source": source, "session": "grow", "event": {"exec_mode": EM_ANIMATE}})[1]
        if result["error"]:
            errors.append(result["error"]["message"])
            break
    assert errors and "kept between runs exceed" in errors[0]


def test_the_mouse_modes_values_reach_mouse_and_get_mouse_value(server):
    source = "?r = Mouse(1, 1, 3); ?t = GetMouseValue(2, 2); ?u = Mouse(3, 2, 1);"
    mouse = {"1": {"rotation": [0, 0, 0.5], "translation": [0, 0, 0]}, "2": {"translation": [1, 2, 3]}}
    result = call(server, {"source": source, "event": {"exec_mode": 8, "mouse": mouse}})[1]
    assert printed(result) == {"r": "0.5", "t": "[1, 2, 3]", "u": "0"}


@pytest.mark.parametrize("mouse", [[], {"0": {}}, {"10": {}}, {"1": []}, {"1": {"rotation": [1, 2]}},
                                   {"1": {"translation": [1, 2, "x"]}}])
def test_bad_mouse_values_are_refused(server, mouse):
    status, answer = call(server, {"source": "?a = 1;", "event": {"mouse": mouse}})
    assert status == 400 and "mouse" in answer["error"]["message"]


def test_a_run_reads_includes_and_images_from_the_scripts_folder(server, tmp_path):
    from PIL import Image

    (tmp_path / "lib.clu").write_text("Twice = { 2 * _P(1) };\n")
    Image.new("RGB", (3, 2)).save(tmp_path / "a.png")
    source = '//# include "lib.clu"\n?y = Twice(21);\nImg = ReadImg("a.png"); :Img;\n'
    result = call(server, {"source": source})[1]
    assert result["error"] is None, result["error"]
    assert printed(result) == {"y": "42"}
    assert [(e["kind"], e["width"], e["height"]) for e in result["scene"]] == [("image", 3, 2)]


def test_the_scripts_background_colour_is_sent_to_the_page(server):
    assert call(server, {"source": "_BGColor = White; :Black; :VecN3(0, 0, 0);"})[1]["background"] == [1, 1, 1]
    assert call(server, {"source": "_BGColor = Color(0.2, 1.5, -1);"})[1]["background"] == [0.2, 1, 0]  # clamped
    assert call(server, {"source": "_BGColor = 3;"})[1]["background"] is None  # not a colour: the page's own
    assert call(server, {"source": ":VecN3(0, 0, 0);"})[1]["background"] is None
