"""cgalab.show: the scene it sends to Jupyter, and its widget's JavaScript rendering it in a real browser."""

from __future__ import annotations

import numpy as np
import pytest

import cgalab
from cgalab import cga, clu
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


# Render the widget's bundle in a page of the viewer's origin with a model of these values; read back its test
# hook and, of its canvas, the centre pixel and the count of bright pixels (the robot's links and joints).
RENDER = """async (values) => {
    const { default: widget } = await import('/static/widget.js');
    const model = { get: (key) => values[key], on: () => {} };
    const el = document.createElement('div');
    document.body.append(el);
    widget.render({ model, el });
    const canvas = el.querySelector('canvas');
    const gl = canvas.getContext('webgl2') || canvas.getContext('webgl');
    const pixels = new Uint8Array(values.width * values.height * 4);
    gl.readPixels(0, 0, values.width, values.height, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
    const at = 4 * (values.width * (values.height / 2) + values.width / 2);
    let bright = 0;
    for (let k = 0; k < pixels.length; k += 4) if (pixels[k] + pixels[k + 1] + pixels[k + 2] > 360) bright += 1;
    const robot = el.cgalab.robot;
    return { frames: el.cgalab.frames, objects: el.cgalab.scene.length, centre: Array.from(pixels.slice(at, at + 4)),
             bright, tip: robot && robot.tip(), q: robot && robot.q() };
}"""


def test_the_widget_renders_a_scene_and_a_robot_in_a_browser(viewer, panda):
    from cgalab.viewer import robot

    page = viewer("?a = 1;\n")  # one page for both: a page costs seconds to open in the test browser
    scene = clu.run(":Red; :s = SphereN3(0, 0, 0, 1);").scene
    state = page.evaluate(RENDER, {"scene": scene, "robot": {}, "pose": {}, "width": 320, "height": 240})
    assert state["frames"] >= 1 and state["objects"] == 1 and state["tip"] is None
    red, green, blue = state["centre"][:3]
    assert red > 100 and red > 2 * blue, state  # the red sphere fills the middle of the view
    q = [0.3, -0.4, 0.2, -2.0, 0.1, 1.9, 0.5]
    values = {"scene": [], "robot": robot.description(panda.chain), "pose": robot.pose(panda.chain, q), "width": 320,
              "height": 240}
    state = page.evaluate(RENDER, values)
    assert state["frames"] >= 1 and state["q"] == q
    np.testing.assert_allclose(state["tip"], panda.chain.forward(q).position, atol=1e-6)
    assert state["bright"] > 200, state  # the links are drawn


def test_show_of_a_chain_draws_the_robot_and_follows_q():
    pytest.importorskip("anywidget")
    from cgalab.kinematics import Chain
    from cgalab.viewer.server import STATIC

    if not (STATIC / "widget.js").is_file():
        pytest.skip("the viewer's bundle is not built")
    chain = Chain.from_dh([(1.0, 0, 0, 0), (1.0, 0, 0, 0)], names=["shoulder", "elbow"])
    widget = cgalab.show(chain, [0.0, np.pi / 2], width=300)
    assert widget.scene == [] and [j["name"] for j in widget.robot["joints"]] == ["shoulder", "elbow"]
    np.testing.assert_allclose(widget.pose["tip"], chain.forward([0.0, np.pi / 2]).matrix, atol=1e-12)
    widget.q = [np.pi / 2, 0.0]  # the pose follows
    np.testing.assert_allclose(np.array(widget.pose["points"])[-1], [0, 2, 0], atol=1e-12)
    assert cgalab.show(chain).q == [0.0, 0.0]  # the middle of the limits
    with pytest.raises(CGAError, match="must have 2 values"):
        widget.q = [1.0]
    with pytest.raises(CGAError, match="outside the limits"):
        cgalab.show(chain, [4.0, 0.0])
    with pytest.raises(CGAError, match="q gives a Chain's joint values"):
        cgalab.show(cga.sphere([0, 0, 0], 1.0), [0.0])
    with pytest.raises(CGAError, match="representation"):
        cgalab.show(chain, representation="OPNS")
