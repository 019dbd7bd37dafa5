"""A gallery of CLUCalc-style scripts in a real browser (scripts written for this test, one per group of
constructs): each is screenshotted and must draw something (pixels that are not the background) and draw every
entry of its scene (the page's count of the entries that made an object, against a count by hand and the
server's scene). Then what CLUCalc draws differently from an unbounded picture: planes as finite squares, lines
as finite segments; every scene kind the schema lists drawn from a scene made by hand; and the events: tools,
keys and animation frames reaching the script, with its variables kept between runs."""

from __future__ import annotations

import io
import json
import pathlib

import numpy as np
import pytest
from PIL import Image

from cgalab import clu

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCHEMA = json.loads((ROOT / "docs" / "scene.schema.json").read_text())
BACKGROUND = np.array([0x20, 0x22, 0x26])

# name -> (script, the entries it draws, counted by hand, the kinds among them)
GALLERY = {
    "n3_entities": ("""
        :Red; :P = VecN3(1, 0, 0);
        :Green; :S = VecN3(0, 0, 0) - 0.5*einf;
        :Blue; :E = e3 + 0.5*einf;
        :Yellow; :C = S ^ E;
        :OPNS;
        :Magenta; :L = VecN3(0, 0, 0)^VecN3(1, 1, 0)^einf;
        :Cyan; :PP = VecN3(-1, 0, 0)^VecN3(0, -1, 0);
        """, 6, {"point", "sphere", "plane", "circle", "line", "point_pair"}),
    "e3_values": ("""
        DefVarsE3();
        :Red; :e1;                       // a line from the origin and a point at its tip
        :E3_DRAW_VEC_AS_ARROW; :e2;
        :Blue; :e1^e2;                    // a disk of area 1
        :E3_DRAW_PLANE_AS_RECT; :e2^e3;   // a square of area 1
        :Green; :2*I;                     // a cube of volume 2
        :Orange; :RotorE3(0, 0, 1, Pi/2);
        """, 7, {"segment", "point", "arrow", "disk", "polygon", "box", "rotor"}),
    "p3_values": ("""
        DefVarsP3();
        :Red; :VecP3(1, 2, 3);
        :Green; :DirVecP3(1, 0, 0);
        :Blue; :VecP3(1, 0, 0)^VecP3(0, 1, 0);
        :Yellow; :VecP3(0, 0, 1)^VecP3(1, 0, 1)^VecP3(0, 1, 1);
        """, 4, {"point", "direction", "line", "plane"}),
    "drawing_calls": ("""
        DefVarsE3();
        :Red; DrawPoint(VecE3(1, 1, 1)); DrawLine(VecE3(0, 0, 0), VecE3(1, 0, 0)); DrawArrow(e2, e2 + e3);
        :Green; DrawPlane(VecE3(0, 0, -1), e1, e2); DrawPlane(VecE3(0, 0, -2), e1, e2, 0.5);
        :Blue; DrawBox(VecE3(-2, 0, 0), e1, e2, 0.5); DrawTriangle(e1, e2, e3);
        :Yellow; DrawSphere(VecE3(2, 0, 0), 0.3); DrawCircle(VecE3(0, 2, 0), e3, 0.5);
        :Magenta; DrawCone(VecE3(1, -1, 0), VecE3(0, 0, 1), 0.3); DrawCylinder(VecE3(-1, -1, 0), VecE3(0, 0, 1), 0.2);
        :Cyan; DrawArc(VecE3(0, 0, 0), e1, e2, 1.5); DrawDisk(VecE3(0, 0, 2), e1, e2, 0.5, 0);
        :Orange; DrawEllipse(VecE3(0, 0, 0), 2*e1, e3);
        """, 14, {"point", "segment", "arrow", "polygon", "disk", "box", "sphere", "circle", "cone", "cylinder",
                  "polyline"}),
    "frames_and_sizes": ("""
        DefVarsE3();
        SetPointSize(12); :DRAW_POINT_AS_SPHERE;
        :Red; DrawPoint(VecE3(0, 0, 0));
        PushFrame(); TranslateFrame(1, 0, 0); RotateFrame(RotorE3(0, 0, 1, Pi/2));
        :Blue; :e1; DrawBox(VecE3(0, 0, 0), e1, e2, 0.3);
        PopFrame();
        :Green; DrawCone(VecE3(-1, 0, 0), VecE3(0, 1, 0), 0.2);
        """, 5, {"point", "segment", "box", "cone"}),
    "text_overlay_image": ("""
        DefVarsE3();
        :Red; DrawSphere(VecE3(0, 0, 0), 0.5);
        :White; DrawText(VecE3(0, 1, 0), "a sphere");
        :Yellow; DrawLatex(VecE3(0, -1, 0), "$\\alpha \\wedge \\beta$");
        StartOverlay(); :Green; DrawText(5, 8, 0, "overlay text"); EndOverlay();
        Img = ReadImg("stripes.png"); DrawImg(1, 0, 0, Img); :Img;
        """, 6, {"sphere", "text", "image"}),
    "circle_surface": ("""
        :Red;
        DrawCircleSurface([VecN3(1, 0, 0)^VecN3(0, 1, 0)^VecN3(-1, 0, 0),
                           VecN3(0.5, 0, 1)^VecN3(0, 0.5, 1)^VecN3(-0.5, 0, 1),
                           VecN3(1, 0, 2)^VecN3(0, 1, 2)^VecN3(-1, 0, 2)]);
        """, 1, {"circle_surface"}),
    "tools": ("""
        r = Slider("Radius", 0.1, 2, 0.1, 0.8); on = CheckBox("Second", 1); k = Choice("Where", ["left", "right"], 2);
        Button("Reset"); t = InputText("Label", 0, "hi");
        :Red; :S = VecN3(0, 0, 0) - 0.5*r*r*einf;
        if (on) { :Blue; :T = VecN3(2*k - 3, 2, 0) - 0.125*einf; }
        """, 2, {"sphere"}),
    "animation": ("""
        _DoAnimate = 1;
        if (ExecMode & EM_CHANGE) { n = 0; }
        else if (ExecMode & EM_ANIMATE) { n = n + 1; }
        :Red; :P = VecN3(0.01*n, 0, 0) - 0.02*einf;
        """, 1, {"sphere"}),
}


def stripes(path):
    """A 40 x 20 PNG of red and blue stripes."""
    pixels = np.zeros((20, 40, 3), np.uint8)
    pixels[:, ::4] = [255, 0, 0]
    pixels[:, 1::4] = [0, 0, 255]
    Image.fromarray(pixels).save(path)


def show(page, source):
    """Put ``source`` in the editor and wait for the run of exactly that text."""
    runs = page.evaluate("window.cgalab.runs")
    page.evaluate("text => window.cgalab.setSource(text)", source)
    page.wait_for_function(f"window.cgalab.runs > {runs} && window.cgalab.source() === {json.dumps(source)}",
                           timeout=20000)
    page.wait_for_timeout(300)  # a second run queued by the edit, a texture arriving
    page.evaluate("window.cgalab.fitAll()")


def drawn_pixels(page, path):
    """The share of the canvas's pixels (from its screenshot, saved at ``path``) that are not the background."""
    png = page.locator("#view canvas").screenshot(path=str(path))
    pixels = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=int)
    return float(np.mean(np.abs(pixels - BACKGROUND).sum(axis=-1) > 24))


def test_each_gallery_script_draws_every_entry(viewer, tmp_path):
    stripes(tmp_path / "stripes.png")
    page = viewer(":Red; :VecN3(0, 0, 0);\n", width=900, height=600)
    page.click("#grid")  # the grid and the axes off: only the script's pixels differ from the background
    page.click("#axes")
    for name, (source, count, kinds) in GALLERY.items():
        show(page, source)
        assert page.evaluate("window.cgalab.error") is None, name
        expected = [e for e in clu.run(source, folder=str(tmp_path)).scene if e["kind"] != "setting"]
        assert len(expected) == count, (name, [e["kind"] for e in expected])  # the count by hand
        assert page.evaluate("window.cgalab.drawn") == count, (name, page.evaluate("window.cgalab.kinds"))
        assert set(page.evaluate("window.cgalab.kinds")) == kinds, name
        share = drawn_pixels(page, tmp_path / f"{name}.png")
        assert share > 0.003, (name, share)  # something is on the screen
        assert page.evaluate("window.cgalab.coverage()") > 0.003, name


def test_planes_and_lines_are_finite_as_clucalc_draws_them(viewer):
    page = viewer(":Blue; :E = e3 + 0.5*einf;\n:OPNS; :Red; :L = VecN3(1, 2, 0)^VecN3(2, 2, 0)^einf;\n")
    low, high = np.array(page.evaluate("window.cgalab.bounds('E')"))
    # a square of side 3 about the plane's point nearest the origin, (0, 0, 0.5), in the plane z = 0.5
    np.testing.assert_allclose((low + high) / 2, [0, 0, 0.5], atol=1e-6)
    np.testing.assert_allclose(sorted(high - low), [0, 3, 3], atol=1e-6)
    low, high = np.array(page.evaluate("window.cgalab.bounds('L')"))
    # the line y = 2 in the plane z = 0: a segment of length 8 about its support (0, 2, 0)
    np.testing.assert_allclose(low, [-4, 2, 0], atol=1e-6)
    np.testing.assert_allclose(high, [4, 2, 0], atol=1e-6)
    page.evaluate("window.cgalab.fitAll()")
    corner = np.array(page.evaluate("window.cgalab.pixel(3, 3)")[:3])
    assert np.all(np.abs(corner - BACKGROUND) < 12)  # the plane does not fill the view
    assert page.evaluate("window.cgalab.coverage()") < 0.9


def test_every_kind_of_the_schema_is_drawn_from_a_scene_made_by_hand(viewer):
    page = viewer(":Red; :VecN3(0, 0, 0);\n")
    kinds = set(SCHEMA["$defs"]["drawable"]["properties"]["kind"]["enum"])
    assert kinds <= set(page.evaluate("window.cgalab.supported"))
    common = {"name": "x", "line": 1, "color": [1, 0.5, 0, 1], "real": True, "representation": "IPNS",
              "style": "SOLID", "imaginary": "SHOW"}
    square = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    grid = [[x, y, 0.2 * x * y] for y in range(3) for x in range(4)]
    entries = [
        {"kind": "point", "center": [0, 0, 0]}, {"kind": "sphere", "center": [1, 0, 0], "radius": 0.5},
        {"kind": "plane", "normal": [0, 0, 1], "support": [0, 0, 1], "distance": 1},
        {"kind": "circle", "center": [0, 0, 0], "normal": [0, 1, 0], "radius": 1},
        {"kind": "line", "direction": [1, 0, 0], "support": [0, 1, 0], "moment": [0, 0, -1]},
        {"kind": "point_pair", "points": [[0, 0, 0], [1, 1, 1]], "center": [0.5, 0.5, 0.5]},
        {"kind": "flat_point", "center": [2, 2, 2]},
        {"kind": "tangent", "center": [0, 2, 0], "direction": [0, 0, 1]},
        {"kind": "direction", "direction": [0, 1, 1]},
        {"kind": "segment", "start": [0, 0, 0], "end": [0, 0, 2]},
        {"kind": "arrow", "start": [0, 0, 0], "end": [2, 0, 0]},
        {"kind": "polygon", "vertices": square},
        {"kind": "polyline", "vertices": square, "closed": True},
        {"kind": "point_list", "vertices": square},
        {"kind": "disk", "center": [0, 0, -1], "normal": [0, 0, 1], "radius": 0.5},
        {"kind": "box", "center": [-1, 0, 0], "axes": [[0.5, 0, 0], [0, 0.5, 0], [0, 0, 0.5]],
         "colors": [[1, 0, 0, 1], [0, 1, 0, 1]]},
        {"kind": "cone", "base": [0, -1, 0], "axis": [0, 0, 1], "radius": 0.3},
        {"kind": "cylinder", "base": [1, -1, 0], "axis": [0, 0, 1], "radius": 0.3},
        {"kind": "rotor", "center": [0, 0, 0], "axis": [0, 0, 1], "angle": 1.0},
        {"kind": "circle_surface", "centers": [[0, 0, 0], [0, 0, 1]], "normals": [[0, 0, 1], [0, 0, 1]],
         "radii": [1, 0.5], "colors": [[1, 0, 0, 1], [0, 0, 1, 1]]},
        {"kind": "text", "position": [0, 0, 0], "text": "label", "latex": False, "align": [0, 0], "scale": 1},
        {"kind": "text", "position": [0, 0, 0], "text": "$\\alpha$", "latex": True, "align": [0.5, 0.5], "scale": 1},
        {"kind": "image", "position": [0, 0, 0], "width": 1, "height": 1, "align": [0, 0], "scale": 100,
         "source": "a.png", "data": "data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mP8z8DwHwAFBQIAX8jx0gAAAABJRU5ErkJggg=="},
        {"kind": "image", "position": [2, 0, 0], "width": 1, "height": 1, "align": [0, 0], "scale": 100,
         "source": "a.png"},  # a later entry of the same image: its data is in the first
        {"kind": "point_surface", "rows": 3, "cols": 4, "vertices": grid, "normals": [[0, 0, 1]] * 12},
        {"kind": "segments", "vertices": [[0, 0, 0], [0, 0, 1], [1, 0, 0], [1, 0, 1]]},
        {"kind": "text", "position": [10, 10, 0], "text": "on the screen", "latex": False, "align": [0, 0],
         "scale": 1, "overlay": True},
        {"kind": "setting", "setting": "SetAmbientLight", "arguments": [0.2]},
    ]
    scene = [{**common, "name": f"x{k}", **entry} for k, entry in enumerate(entries)]
    page.evaluate("scene => window.cgalab.showScene(scene)", scene)
    assert page.evaluate("window.cgalab.drawn") == len(entries) - 1  # all but the setting
    assert set(page.evaluate("window.cgalab.kinds")) == {e["kind"] for e in entries} - {"setting"}
    assert kinds - {"setting"} <= {e["kind"] for e in entries}  # the schema's kinds all among them
    texts = page.locator("#labels span.text").all_inner_texts()
    assert "label" in texts and "α" in texts and "on the screen" in texts


def test_tools_become_controls_that_run_the_script_with_em_tool(viewer):
    source = """r = Slider("Radius", 0.1, 2, 0.1, 0.5); on = CheckBox("Second", 0);
    Button("Go"); ?w = ToolName; ?m = ExecMode;
    :Red; :S = VecN3(0, 0, 0) - 0.5*r*r*einf;
    if (on) { :Blue; :T = VecN3(2, 0, 0) - 0.1*einf; }
    """
    page = viewer(source)
    page.wait_for_selector("#gui [data-tool='Radius']", timeout=10000)
    assert page.evaluate("window.cgalab.widgets.map(w => w.kind)") == ["slider", "checkbox", "button"]
    assert page.evaluate("window.cgalab.scene[0].radius") == pytest.approx(0.5)
    radius = page.locator("#gui [data-tool='Radius'] input").last
    radius.fill("1.5")
    radius.press("Enter")
    page.wait_for_function("Math.abs(window.cgalab.scene[0].radius - 1.5) < 1e-9", timeout=20000)
    assert page.evaluate("window.cgalab.prints") == [["w", "Radius"], ["m", "16"]]  # EM_TOOL, the slider's name
    page.locator("#gui [data-tool='Second'] input").check()
    page.wait_for_function("window.cgalab.scene.length === 2", timeout=20000)
    page.locator("#gui [data-tool='Go'] button").click()
    page.wait_for_function("window.cgalab.prints[0][1] === 'Go'", timeout=20000)
    assert page.evaluate("window.cgalab.scene.length") == 2  # the check box's value is sent with every run


def test_keys_over_the_view_reach_the_script_and_its_variables_persist(viewer):
    source = """if (ExecMode & EM_CHANGE) { x = 0; }
    else if (ExecMode & EM_KEYDOWN) { if (ToolName == "d") { x = x + 1; } }
    ?x; ?m = ExecMode;
    :Red; :P = VecN3(x, 0, 0);
    """
    page = viewer(source)
    page.click("#view canvas", position={"x": 5, "y": 5})
    for expected in ("1", "2"):
        page.keyboard.press("d")
        page.wait_for_function(f"window.cgalab.prints[0][1] === '{expected}'", timeout=20000)
    assert page.evaluate("window.cgalab.prints[1][1]") in ("64", "128")  # EM_KEYDOWN, or EM_KEYUP after it
    assert page.evaluate("window.cgalab.scene[0].center[0]") == 2


def test_an_animated_script_gets_em_animate_frames_and_keeps_its_variables(viewer):
    source = """_DoAnimate = 1;
    if (ExecMode & EM_CHANGE) { n = 0; t = 0; }
    else if (ExecMode & EM_ANIMATE) { n = n + 1; t = t + dTime; }
    ?n; ?t; ?T = Time;
    :Red; :P = VecN3(n, 0, 0);
    """
    page = viewer(source)
    page.wait_for_function("window.cgalab.prints.length && Number(window.cgalab.prints[0][1]) >= 5", timeout=20000)
    assert page.evaluate("window.cgalab.events").count(4) >= 5  # EM_ANIMATE frames
    n, t, time = (float(text) for _, text in page.evaluate("window.cgalab.prints"))
    assert t == pytest.approx(time, abs=0.5)  # the dTimes add up to the time since the first frame, about
    assert not page.evaluate("window.cgalab.compiled")  # the server runs it: its scene depends on its runs before


def test_the_output_pane_folds_away_when_nothing_is_printed(viewer):
    page = viewer(":Red; :S = VecN3(0, 0, 0) - 0.5*einf;\n")
    assert page.evaluate("document.getElementById('app').classList.contains('quiet')")
    assert page.locator("#output").is_hidden()
    editor = page.locator("#editor").bounding_box()
    assert editor["y"] + editor["height"] == pytest.approx(page.viewport_size["height"], abs=2)  # to the bottom
    assert page.locator("#gui .lil-gui.root").evaluate_all("roots => roots.filter(r => r.offsetHeight > 0).length") == 0
    show(page, ":Red; :S = VecN3(0, 0, 0) - 0.5*einf;\n?S;\n")
    assert page.locator("#output").is_visible()
    assert page.locator("#output").inner_text().startswith("S = ")


def test_a_drag_in_a_mouse_mode_changes_the_values_mouse_reads(viewer):
    source = "?a = Mouse(1, 1, 1); ?x = Mouse(1, 2, 1);\n:Red; :P = VecN3(Mouse(1, 2, 1), 0, 0) - 0.1*einf;\n"
    page = viewer(source)
    assert page.locator("#mouse-mode").is_visible()  # the script reads the mouse: the menu is offered
    page.select_option("#mouse-mode select", "1")
    box = page.locator("#view canvas").bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()  # the left button: rotation, 2 degrees a pixel along x
    page.mouse.move(x + 45, y, steps=3)
    page.mouse.up()
    page.wait_for_function("Math.abs(Number(window.cgalab.prints[0][1]) - Math.PI / 2) < 1e-3", timeout=20000)
    page.mouse.move(x, y)
    page.mouse.down(button="right")  # the right button: translation, 0.05 a pixel along x
    page.mouse.move(x + 20, y, steps=2)
    page.mouse.up(button="right")
    page.wait_for_function("window.cgalab.prints[1][1] === '1'", timeout=20000)
    page.wait_for_function("Math.abs(window.cgalab.scene[0].center[0] - 1) < 1e-9", timeout=20000)
    assert 8 in page.evaluate("window.cgalab.events")  # EM_USER
    assert not page.locator("#mouse-mode").is_hidden()


def test_the_view_takes_the_scripts_background_colour(viewer):
    page = viewer("_BGColor = White;\n:Black; :S = VecN3(0, 0, 0) - 0.5*einf;\n")
    page.click("#grid")
    page.click("#axes")
    corner = np.array(page.evaluate("window.cgalab.pixel(3, 3)")[:3])
    assert np.all(corner > 245), corner  # white, as CLUCalc draws it
    assert 0.003 < page.evaluate("window.cgalab.coverage()") < 0.9  # the black sphere against it
    show(page, ":Red; :S = VecN3(0, 0, 0) - 0.5*einf;\n")  # no _BGColor: the page's own again
    corner = np.array(page.evaluate("window.cgalab.pixel(3, 3)")[:3])
    assert np.all(np.abs(corner - BACKGROUND) < 12), corner
