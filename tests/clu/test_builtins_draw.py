"""The drawing built-ins, E3 and P3 values drawn with ``:``, frames and the recorded settings, against closed-form
geometry (CLUDraw's: a plane's corners P +- A/2 +- B/2, an E3 bivector's disk of area |B|, ...)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cgalab import clu
from cgalab.clu import ScriptError


def scene(source: str) -> list[dict]:
    return clu.run(source).scene


def only(source: str, kind: str) -> dict:
    found = [e for e in scene(source) if e["kind"] == kind]
    assert len(found) == 1, found
    return found[0]


def test_shapes_of_the_drawing_calls():
    entries = scene("""
        :Blue;
        DrawPoint(VecE3(1, 2, 3)); DrawLine(VecE3(0, 0, 0), VecE3(1, 0, 0)); DrawArrow(0, 0, 0, 0, 2, 0);
        DrawPlane(VecE3(1, 1, 1), VecE3(2, 0, 0), VecE3(0, 4, 0)); DrawPlane(VecE3(0, 0, 0), VecE3(1, 0, 0), VecE3(0, 1, 0), 3);
        DrawBox(VecE3(0, 0, 0), VecE3(1, 0, 0), VecE3(0, 2, 0), 3); DrawTriangle(VecE3(0, 0, 0), VecE3(1, 0, 0), VecE3(0, 1, 0));
        DrawSphere(VecN3(1, 0, 0), 2); DrawCircle(VecE3(0, 0, 1), VecE3(0, 0, 2), 0.5); DrawCone(VecE3(0, 0, 0), VecE3(0, 0, 1), 0.3);
        DrawCylinder(VecE3(0, 0, 0), VecE3(1, 0, 0), 0.2); DrawEllipse(VecE3(0, 0, 0), VecE3(2, 0, 0), VecE3(0, 1, 0));
        DrawPointList([VecE3(1, 0, 0), VecN3(0, 1, 0), [0, 0, 1]]);
    """)
    kinds = [e["kind"] for e in entries]
    assert kinds == ["point", "segment", "arrow", "polygon", "disk", "box", "polygon", "sphere", "circle", "cone",
                     "cylinder", "polyline", "polyline"]  # DrawPointList: CLUCalc's line strip
    assert all(e["color"] == [0, 0, 1, 1] for e in entries)
    point, segment, arrow, plane, disk, box, triangle, sphere, circle, cone, cylinder, ellipse, cloud = entries
    assert point["center"] == [1, 2, 3] and segment["end"] == [1, 0, 0] and arrow["end"] == [0, 2, 0]
    assert sorted(map(tuple, plane["vertices"])) == sorted((1 + a, 1 + b, 1) for a in (-1, 1) for b in (-2, 2))
    assert plane["normal"] == [0, 0, 1] and disk["radius"] == 3 and disk["normal"] == [0, 0, 1]
    np.testing.assert_allclose(box["axes"], [[1, 0, 0], [0, 2, 0], [0, 0, 3]])
    assert sphere["center"] == [1, 0, 0] and sphere["radius"] == 2
    assert circle["normal"] == [0, 0, 1] and circle["radius"] == 0.5
    assert cone["axis"] == [0, 0, 1] and cylinder["base"] == [0, 0, 0]
    vertices = np.array(ellipse["vertices"])
    np.testing.assert_allclose((vertices[:, 0] / 2) ** 2 + vertices[:, 1] ** 2, 1)
    assert ellipse["closed"] and cloud["vertices"] == [[1, 0, 0], [0, 1, 0], [0, 0, 1]] and not cloud["closed"]


@pytest.mark.parametrize("short, sweep", [(1, math.pi / 2), (0, -3 * math.pi / 2)])
def test_arcs_run_from_a_to_b_the_short_or_the_long_way(short, sweep):
    arc = only(f"DrawArc(VecE3(0, 0, 0), VecE3(2, 0, 0), VecE3(0, 3, 0), 1.5, {short});", "polyline")
    points = np.array(arc["vertices"])
    np.testing.assert_allclose(np.linalg.norm(points, axis=1), 1.5)
    np.testing.assert_allclose(points[0], [1.5, 0, 0], atol=1e-12)
    np.testing.assert_allclose(points[-1], [0, 1.5, 0], atol=1e-12)
    angles = np.unwrap(np.arctan2(points[:, 1], points[:, 0]))
    assert math.isclose(angles[-1] - angles[0], sweep, abs_tol=1e-9)
    sector = only("DrawDisk(VecE3(0, 0, 0), VecE3(1, 0, 0), VecE3(0, 1, 0), 1);", "polygon")
    assert sector["vertices"][0] == [0, 0, 0]


def test_circle_surfaces_pass_through_their_circles():
    surface = only("C = [VecN3(2, 0, 0)^VecN3(0, 2, 0)^VecN3(-2, 0, 0), VecN3(1, 0, 3)^VecN3(0, 1, 3)^VecN3(-1, 0, 3)];"
                   "DrawCircleSurface(C); PushFrame(); TranslateFrame(0, 0, 1); PopFrame();", "circle_surface")
    np.testing.assert_allclose(surface["centers"], [[0, 0, 0], [0, 0, 3]], atol=1e-12)
    np.testing.assert_allclose(np.abs(surface["normals"]), [[0, 0, 1], [0, 0, 1]], atol=1e-12)
    np.testing.assert_allclose(surface["radii"], [2, 1])
    with pytest.raises(ScriptError, match="no real circle"):
        clu.run("DrawCircleSurface([VecN3(0, 0, 0), VecN3(1, 0, 0)]);")


def test_e3_values_draw_as_clucalc_draws_them():
    entries = scene("DefVarsE3(); :e1 + e2; :E3_DRAW_VEC_AS_ARROW; :e3; :E3_DRAW_VEC_AS_POINT; :e2;"
                    ":e1^e3; :E3_DRAW_PLANE_AS_RECT; :e1^e2; :I; :RotorE3(1, 0, 0, 0.5);")
    kinds = [e["kind"] for e in entries]
    assert kinds == ["segment", "point", "arrow", "point", "disk", "polygon", "box", "rotor"]
    assert entries[0]["end"] == [1, 1, 0] and entries[2]["end"] == [0, 0, 1] and entries[3]["center"] == [0, 1, 0]
    disk = entries[4]  # e1^e3: area 1, normal e1 x e3 = -e2
    assert math.isclose(math.pi * disk["radius"] ** 2, 1) and disk["normal"] == [0, -1, 0]
    square = np.array(entries[5]["vertices"])
    assert math.isclose(np.linalg.norm(square[0] - square[1]), 1) and np.all(square[:, 2] == 0)
    rotor = entries[7]
    assert rotor["axis"] == [1, 0, 0] and math.isclose(rotor["angle"], 0.5)


def test_p3_values_draw_as_points_lines_and_planes():
    entries = scene("DefVarsP3(); :VecP3(2, 4, 6, 2); :DirVecP3(0, 0, 1); :VecP3(1, 0, 0)^VecP3(1, 1, 0);"
                    ":VecP3(0, 0, 2)^VecP3(1, 0, 2)^VecP3(0, 1, 2);")
    point, direction, line, plane = entries
    assert point == {**point, "kind": "point", "center": [1, 2, 3]} and direction["kind"] == "direction"
    assert line["kind"] == "line" and np.allclose(line["direction"], [0, 1, 0]) and np.allclose(line["support"],
                                                                                                [1, 0, 0])
    assert np.allclose(np.cross(line["support"], line["direction"]), line["moment"])
    assert plane["kind"] == "plane" and np.allclose(np.abs(plane["normal"]), [0, 0, 1])
    assert np.allclose(np.array(plane["normal"]) * plane["distance"], [0, 0, 2])


def test_frames_map_what_is_drawn_after_them():
    entries = scene("""
        PushFrame(); TranslateFrame(1, 0, 0); RotateFrame(RotorE3(0, 0, 1, Pi/2));
        DrawPoint(VecE3(1, 0, 0)); :VecN3(1, 0, 0); :SphereN3(2, 0, 0, 0.5); DrawLine(VecE3(0, 0, 0), VecE3(0, 1, 0));
        PopFrame(); DrawPoint(VecE3(1, 0, 0)); PopFrame(); DrawPoint(VecE3(0, 0, 1));
    """)
    drawn, n3, sphere, segment, after, unchanged = entries
    np.testing.assert_allclose(drawn["center"], [1, 1, 0], atol=1e-12)  # rotated by 90 degrees, then shifted
    np.testing.assert_allclose(n3["center"], [1, 1, 0], atol=1e-12)
    np.testing.assert_allclose(sphere["center"], [1, 2, 0], atol=1e-12)
    assert math.isclose(sphere["radius"], 0.5)
    np.testing.assert_allclose(segment["end"], [0, 0, 0], atol=1e-12)
    assert after["center"] == [1, 0, 0] and unchanged["center"] == [0, 0, 1]


def test_styles_overlays_and_settings():
    entries = scene("""
        SetPointSize(6); SetLineWidth(2); :DRAW_POINT_AS_SPHERE; DrawPoint(VecE3(0, 0, 0));
        StartOverlay(); DrawText(50, 50, 0, "hello"); SetLatexAlign(0.5, 1); SetLatexMagStep(8);
        DrawLatex(VecE3(1, 1, 0), "$x^2$", "formula"); EndOverlay();
        SetAmbientLight(0.1); SetAmbientLight(0.3); EnableLight(1, 1); SetTexture(); SetFrameOrigin(0, 0, -5);
        ?s = GetPointSize();
    """)
    point, text, latex, *settings = entries
    assert (point["point_size"], point["line_width"], point["point_as"]) == (6, 2, "sphere")
    assert "overlay" not in point and text["overlay"] and latex["overlay"]
    assert text["text"] == "hello" and not text["latex"] and text["position"] == [50, 50, 0]
    assert latex["latex"] and latex["name"] == "formula" and latex["align"] == [0.5, 1]
    assert math.isclose(latex["scale"], 1.2**2)
    assert [(s["setting"], s["arguments"]) for s in settings] == [
        ("SetAmbientLight", [0.3]), ("EnableLight", [1, 1]), ("SetTexture", []), ("SetFrameOrigin", [0, 0, -5])]


def test_alpha_colours_are_clamped_and_the_palette_is_clucalcs():
    got = dict(clu.run("?a = MRed; ?b = DOrange; ?c = Orange; ?d = MAlpha;").values)
    assert got["a"].rgba() == [0.6, 0, 0, 1] and got["b"].rgba() == [0.3, 0.1, 0, 1]
    assert got["c"].rgba() == [1, 0.7, 0, 1] and got["d"].rgba() == [0, 0, 0, -0.4]
    (entry,) = scene(":DAlpha; DrawPoint(VecE3(0, 0, 0));")
    assert entry["color"] == [0, 0, 0, 0]


@pytest.mark.parametrize("source, words", [
    ("DrawPlane(VecE3(0, 0, 0), VecE3(1, 0, 0), VecE3(2, 0, 0));", "parallel"),
    ("DrawSphere(VecE3(0, 0, 0), -1);", ">= 0"),
    ("DrawLine(1, 2, 3);", "2 or 6 arguments"),
    ("DrawArc(VecE3(0, 0, 0), VecE3(1, 0, 0), VecE3(1, 0, 0), 1);", "different directions"),
    ("RotateFrame(2);", "rotor"),
    ("DrawPoint(\"x\");", "DrawPoint"),
])
def test_bad_drawing_arguments(source, words):
    with pytest.raises(ScriptError, match=words):
        clu.run(source)


def test_box_colours_and_one_setting_per_light():
    entries = scene("DrawBox(VecE3(0, 0, 0), VecE3(1, 0, 0), VecE3(0, 1, 0), 1, [Red, MBlue]);"
                    "EnableLight(0, 0); EnableLight(1, 1); SetLightPos(1, VecE3(1, 2, 3)); EnableLight(1, 0);")
    box, *settings = entries
    assert box["colors"] == [[1, 0, 0, 1], [0, 0, 0.6, 1]]
    assert [(s["setting"], s["arguments"]) for s in settings] == [
        ("EnableLight", [0, 0]), ("SetLightPos", [1, {"e1": 1, "e2": 2, "e3": 3}]), ("EnableLight", [1, 0])]


def test_offset_draws_a_line_as_a_segment_and_a_plane_as_a_square():
    entries = scene(":OPNS; Offset(VecN3(0, 0, 0)^VecN3(1, 0, 0)^einf, VecE3(0, 1, 0), 2); :IPNS;"
                    "Offset(e3 + 2*einf, VecE3(0, 0, 2), 4); DefVarsP3(); Offset(VecP3(0, 0, 0)^VecP3(0, 0, 1), VecE3(1, 1, 1));")
    line, plane, p3 = entries
    assert line["kind"] == "segment" and np.allclose(line["start"], [0, 1, 0])
    assert np.allclose(np.abs(np.subtract(line["end"], line["start"])), [2, 0, 0])
    square = np.array(plane["vertices"])
    assert plane["kind"] == "polygon" and np.allclose(square[:, 2], 2)
    assert np.allclose(np.linalg.norm(square - [0, 0, 2], axis=1), 2 * np.sqrt(2))
    assert np.allclose(p3["end"], [1, 1, 2])


def test_draw_point_list_is_a_vertex_list_drawn_now_and_again():
    # CLUCalc's DrawPointList gives its vertex list (Gravitation2.clu: vl = DrawPointList(L, C); ... :vl;), a
    # colour per point (a longer colour list is read up to the points), drawn now unless its third argument is 0
    entries = scene("""
        DefVarsE3(); :Red; L = [VecE3(0, 0, 0), VecE3(1, 0, 0), 0]; C = [Color(1, 0, 0), Color(0, 2, 0), Blue, Red];
        vl = DrawPointList(L, C); :Green; :vl; PushFrame(); TranslateFrame(0, 0, 1); :vl; PopFrame();
        hidden = DrawPointList(L, C, 0); ?t = Type(vl); ?s = vl;
    """)
    assert [e["kind"] for e in entries] == ["polyline"] * 3
    now, again, moved = entries
    assert now["vertices"] == [[0, 0, 0], [1, 0, 0], [0, 0, 0]]  # a number is the origin, as in CLUCalc
    assert now["colors"] == [[1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 1, 1]]  # clamped as OpenGL clamps
    assert now["color"] == [1, 0, 0, 1] and again["color"] == [0, 1, 0, 1]  # the colour of each draw
    assert again["vertices"] == now["vertices"] and moved["vertices"] == [[0, 0, 1], [1, 0, 1], [0, 0, 1]]
    printed = dict(clu.run("L = [VecE3(0, 0, 0), VecE3(1, 0, 0)]; vl = DrawPointList(L); ?vl;").prints)
    assert printed["vl"] == "VertexList(polyline, 2 vertices)"


def test_draw_point_surface_joins_rows_and_has_clucalcs_normals():
    # the plane z = x + 2y sampled on a 3 x 2 grid: CLUCalc's normal (dP/dcol x dP/drow) is (-1, -2, 1)/sqrt(6)
    source = """
        DefVarsE3(); L = [];
        j = 0; loop { if (j > 1) break; i = 0; loop { if (i > 2) break; L << VecE3(i, j, i + 2*j); i = i + 1; }
        j = j + 1; }
        S = DrawPointSurface(3, 2, L, 0, 1, 0, 0, 0.5); ?n = Len(S);
        N = DrawPointSurface(3, 2, L, 0, 0, 1); ?m = Len(N);
    """
    result = clu.run(source)
    entries = result.scene
    assert [e["kind"] for e in entries] == ["point_surface", "segments"]  # N: not drawn (draw 0)
    surface, lines = entries
    assert surface["rows"] == 2 and surface["cols"] == 3 and len(surface["vertices"]) == 6
    assert surface["vertices"][4] == [1, 1, 3]  # row 2, column 2
    np.testing.assert_allclose(surface["normals"], [np.array([-1, -2, 1]) / math.sqrt(6)] * 6, atol=1e-12)
    starts, ends = np.array(lines["vertices"][0::2]), np.array(lines["vertices"][1::2])
    np.testing.assert_allclose(ends - starts, [0.5 * np.array([-1, -2, 1]) / math.sqrt(6)] * 6, atol=1e-12)
    printed = dict(result.prints)
    assert printed["n"] == "2" and printed["m"] == "1"
    negated = result.variables["N"][0].parameters["normals"]
    np.testing.assert_allclose(negated, [np.array([1, 2, -1]) / math.sqrt(6)] * 6, atol=1e-12)


def test_draw_point_grid_draws_the_grid_lines():
    entry = only("DefVarsE3(); G = DrawPointGrid(2, 2, [VecE3(0,0,0), VecE3(1,0,0), VecE3(0,1,0), VecE3(1,1,0)]);",
                 "segments")
    pairs = {tuple(map(tuple, pair)) for pair in zip(entry["vertices"][0::2], entry["vertices"][1::2])}
    assert pairs == {((0, 0, 0), (1, 0, 0)), ((0, 0, 0), (0, 1, 0)), ((1, 0, 0), (1, 1, 0)), ((0, 1, 0), (1, 1, 0))}


def test_plot_over_two_ranges_with_a_function_list_is_a_point_surface():
    # Plot([f, colour], [x..], [y..], scale): CLUCalc's DrawPointSurface of the samples, x along each row, not
    # drawn; the value is [surface, normal lines] (PlotTest4.clu draws Vex(1))
    result = clu.run("""
        DefVarsE3(); f = { VecE3(_P(1), _P(2), 0) }; c = { Color(_P(1), 0, 1) };
        Vex = Plot([f(x, y), c(x, y)], [x, 0, 1, 2], [y, 0, 2, 1], 0.25); :Vex(1);
        W = Plot(f(x, y), [x, 0, 1, 1], [y, 0, 1, 1], 0); ?w = Len(W);
    """)
    (surface,) = result.scene
    assert surface["kind"] == "point_surface" and surface["cols"] == 3 and surface["rows"] == 2
    assert surface["vertices"] == [[0, 0, 0], [0.5, 0, 0], [1, 0, 0], [0, 2, 0], [0.5, 2, 0], [1, 2, 0]]
    assert [c[0] for c in surface["colors"]] == [0, 0.5, 1, 0, 0.5, 1]
    lines = result.variables["Vex"][1].parameters["vertices"]
    np.testing.assert_allclose(np.array(lines[1]) - np.array(lines[0]), [0, 0, 0.25])  # the normal is +z
    assert dict(result.prints)["w"] == "1"  # scale 0: no normal lines


def test_draw_circle_surface_gives_its_vertex_list():
    result = clu.run("""
        C = [VecN3(1, 0, 0)^VecN3(0, 1, 0)^VecN3(-1, 0, 0), VecN3(1, 0, 1)^VecN3(0, 1, 1)^VecN3(-1, 0, 1)];
        K = DrawCircleSurface(C, [Red, Color(0, 0.5, 1.5)], 0); :K;
    """)
    (entry,) = result.scene
    assert entry["kind"] == "circle_surface" and entry["colors"] == [[1, 0, 0, 1], [0, 0.5, 1, 1]]
    np.testing.assert_allclose(entry["radii"], [1, 1])


@pytest.mark.parametrize("source, words", [
    ("DrawPointSurface(2, 2, [0, 0, 0]);", "3 points do not fill 2 rows of 2"),
    ("DrawPointSurface(1, 2, [0, 0]);", "columns"),
    ("DrawPointList([0, 0], [Red]);", "a colour per point"),
    ("DrawPointList([0, 0], [Red, 1]);", "colour 2 is no colour"),
    ("DefVarsE3(); Plot([VecE3(x, y, 0), e1, e2, e3, e1], [x, 0, 1, 1], [y, 0, 1, 1]);", "1 to 4 entries"),
    ("Plot(x, [x, 0, 1, 1], [y, 0, 1, 1], \"s\");", "normal lines"),
    ("DrawPointGrid(2, 2, [0]);", "rows of 2 points"),
])
def test_bad_vertex_list_arguments(source, words):
    with pytest.raises(ScriptError, match=words):
        clu.run(source)
