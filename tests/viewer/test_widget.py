"""cgalab.show: the scene it sends to Jupyter, and its widget's JavaScript rendering it in a real browser."""

from __future__ import annotations

import json

import pytest

import cgalab
from cgalab import clu, cga
from cgalab.errors import CGAError
from cgalab.viewer.widget import scene_of


def test_scenes_of_what_show_takes():
    s1, s2 = cga.sphere([0, 0, 0], 1.0), cga.sphere([1, 0, 0], 1.0)
    named = scene_of({"s1": s1, "z": s1 ^ s2})
    assert [(d["kind"], d["name"]) for d in named] == [("sphere", "s1"), ("circle", "z")]
    assert named[0]["color"] != named[1]["color"]
    assert [d["name"] for d in scene_of([s1, s2])] == ["x1", "x2"]
    assert scene_of(s1)[0]["radius"] == pytest.approx(1.0)
    result = clu.run(":Red; :p = VecN3(1, 2, 3);")
    assert scene_of(result) == result.scene and scene_of(result.scene) == result.scene
    assert scene_of(cga.point_pair_of([0, 0, 0], [1, 0, 0]), representation="OPNS")[0]["kind"] == "point_pair"
    with pytest.raises(CGAError, match="show takes"):
        scene_of(42)
    with pytest.raises(CGAError, match="representation"):
        scene_of(s1, representation="both")


def test_show_reads_each_object_s_form_and_scripts_keep_their_mode():
    line, circle = cga.line_through([0, 0, 0], [1, 1, 1]), cga.circle_through([1, 0, 0], [0, 1, 0], [0, 0, 1])
    shown = scene_of({"l": line, "c": circle, "s": cga.sphere([0, 0, 0], 1.0)})
    assert [(d["kind"], d["representation"]) for d in shown] == [("line", "OPNS"), ("circle", "OPNS"),
                                                                 ("sphere", "IPNS")]
    assert scene_of(circle, representation="IPNS")[0]["kind"] == "point_pair"  # the argument overrides the form
    # a script's draws follow its :IPNS/:OPNS mode, whatever form the value carries (CLUCalc's behaviour)
    script = "DefVarsN3(); :c = VecN3(1, 0, 0) ^ VecN3(0, 1, 0) ^ VecN3(0, 0, 1); :OPNS; :d = c;"
    assert [d["kind"] for d in clu.run(script).scene] == ["point_pair", "circle"]


def test_show_makes_an_anywidget_with_the_scene():
    pytest.importorskip("anywidget")
    from cgalab.viewer.server import STATIC

    if not (STATIC / "widget.js").is_file():
        pytest.skip("the viewer's bundle is not built")
    widget = cgalab.show({"s": cga.sphere([0, 0, 0], 1.0)}, width=300, height=200)
    assert widget.scene[0]["kind"] == "sphere" and widget.width == 300
    assert "render" in str(widget._esm)


def test_the_widget_renders_in_a_browser(viewer):
    page = viewer("?a = 1;\n")
    scene = json.dumps(clu.run(":Red; :s = SphereN3(0, 0, 0, 1);").scene)
    state = page.evaluate(f"""async () => {{
        const {{ default: widget }} = await import('/static/widget.js');
        const values = {{ scene: {scene}, width: 320, height: 240 }};
        const model = {{ get: (key) => values[key], on: () => {{}} }};
        const el = document.createElement('div');
        document.body.append(el);
        widget.render({{ model, el }});
        const canvas = el.querySelector('canvas');
        const gl = canvas.getContext('webgl2') || canvas.getContext('webgl');
        const pixel = new Uint8Array(4);
        gl.readPixels(160, 120, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
        return {{ frames: el.cgalab.frames, objects: el.cgalab.scene.length, centre: Array.from(pixel) }};
    }}""")
    assert state["frames"] >= 1 and state["objects"] == 1
    red, green, blue = state["centre"][:3]
    assert red > 100 and red > 2 * blue, state  # the red sphere fills the middle of the view
