"""Every scene the examples draw is valid against the documented schema (docs/scene.schema.json)."""

from __future__ import annotations

import json
import pathlib

import jsonschema
import pytest

from cgalab import clu

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCHEMA = json.loads((ROOT / "docs" / "scene.schema.json").read_text())
INPUTS = {"px": 0.3, "py": -0.4, "pz": 0.5, "phi": 0.7, "d1": 0.5, "d2": 0.45, "d3": 0.9, "d4": 0.3, "t": 1e3}


@pytest.mark.parametrize("path", sorted((ROOT / "examples").glob("*.clu")), ids=lambda p: p.name)
def test_example_scenes_follow_the_schema(path):
    result = clu.run(path.read_text(), inputs=INPUTS).to_json()
    jsonschema.validate(json.loads(json.dumps(result)), SCHEMA)
    assert result["scene"]


def test_every_kind_and_parameter_follows_the_schema():
    script = """
    :VecN3(1, 2, 3); :SphereN3(0, 0, 0, 1); :e3 + 2*einf; :SphereN3(0,0,0,1)^SphereN3(1,0,0,1);
    :(e3 + einf)^(e1 + einf); :SphereN3(0,0,0,1)^SphereN3(1,0,0,1)^e2; :OPNS; :VecN3(1,2,3)^einf;
    :e1^einf; :e0 + 0.5*einf;
    """
    result = clu.run(script).to_json()
    jsonschema.validate(json.loads(json.dumps(result)), SCHEMA)
    assert {d["kind"] for d in result["scene"]} >= {"point", "sphere", "plane", "circle", "line", "point_pair",
                                                    "flat_point", "direction"}


def test_every_drawing_built_in_and_e3_p3_kind_follows_the_schema(tmp_path):
    from PIL import Image

    from cgalab.clu.interpreter import Interpreter
    from cgalab.clu.parser import parse

    Image.new("RGB", (2, 2)).save(tmp_path / "a.png")
    script = """
    DefVarsE3(); :e1; :E3_DRAW_VEC_AS_ARROW; :e2; :E3_DRAW_VEC_AS_POINT; :e3; :e1^e2; :E3_DRAW_PLANE_AS_RECT;
    :e2^e3; :I; :RotorE3(0, 0, 1, 1); SetPointSize(4); SetLineWidth(2); :DRAW_POINT_AS_SPHERE;
    DrawPoint(1, 2, 3); DrawLine(e1, e2); DrawArrow(e1, e3); DrawPlane(e1, e2, e3); DrawPlane(e1, e2, e3, 1);
    DrawBox(e1, e2, e3, 1); DrawTriangle(e1, e2, e3); DrawSphere(e1, 1); DrawCircle(e1, e2, 1); DrawCone(e1, e2, 1);
    DrawCylinder(e1, e2, 1); DrawArc(e1, e2, e3, 1); DrawDisk(e1, e2, e3, 1, 0); DrawEllipse(e1, e2, e3);
    DrawPointList([e1, e2]); DrawPointList([e1, e2], [Red, Color(0, 2, 0)]);
    DrawPointSurface(2, 2, [e1, e2, e3, e1 + e2], [Red, Red, Blue, Blue], 1, 0, 0, 0.5);
    DrawPointGrid(2, 2, [e1, e2, e3, e1 + e2]); StartOverlay(); DrawText(1, 2, 3, "t"); DrawLatex(e1, "$x$"); EndOverlay();
    PushFrame(); TranslateFrame(1, 0, 0); RotateFrame(RotorE3(1, 0, 0, 1)); :e1; PopFrame();
    Img = ReadImg("a.png"); :Img; DrawImg(0, 0, 0, Img); SetAmbientLight(0.2); SetTexture(Img);
    SetFrameRotor(RotorE3(0, 1, 0, 1));
    DrawCircleSurface([VecN3(1, 0, 0)^VecN3(0, 1, 0)^VecN3(-1, 0, 0), VecN3(1, 0, 1)^VecN3(0, 1, 1)^VecN3(-1, 0, 1)]);
    DefVarsP3(); :VecP3(1, 2, 3); :DirVecP3(1, 0, 0); :VecP3(1, 0, 0)^VecP3(0, 1, 0);
    :VecP3(0, 0, 1)^VecP3(1, 0, 1)^VecP3(0, 1, 1);
    """
    interpreter = Interpreter()
    interpreter.folder = tmp_path
    result = interpreter.run(parse(script)).to_json()
    jsonschema.validate(json.loads(json.dumps(result)), SCHEMA)
    kinds = SCHEMA["$defs"]["drawable"]["properties"]["kind"]["enum"]
    assert {d["kind"] for d in result["scene"]} == set(kinds) - {"sphere", "circle", "point_pair", "flat_point",
                                                                 "tangent"} | {"sphere", "circle"}
