"""CLUCalc's conic space C2 (cgalab.clu.conics, cgalab.clu.builtins_conics) against closed forms: conics through
five points of known ellipses, hyperbolas, parabolas and line pairs; intersections of conics solved by hand;
rotations and reflections of the plane; what the scene draws for a C2 value."""

from __future__ import annotations

import json
import math
import pathlib

import jsonschema
import numpy as np
import pytest

from cgalab import clu
from cgalab.algebra import C2, CGA, G3
from cgalab.clu import ScriptError, conics

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCHEMA = json.loads((ROOT / "docs" / "scene.schema.json").read_text())


def implicit(m: np.ndarray, xy) -> float:
    p = np.array([xy[0], xy[1], 1.0])
    return float(p @ m @ p)


def through(points) -> conics.Conic:
    """The conic through five points: the OPNS reading of their outer product."""
    blade = conics.point(*points[0])
    for p in points[1:]:
        blade = blade ^ conics.point(*p)
    return conics.read(blade, "OPNS")


def rotate(v, angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def values(source: str) -> dict:
    return dict(clu.run(source).values)


# ------------------------------------------------------------------------------------------------ embedding
def test_a_point_on_a_conic_has_inner_product_half_its_implicit_value():
    rng = np.random.default_rng(3)
    for _ in range(5):
        m = rng.normal(size=(3, 3))
        m = m + m.T
        x, y = rng.normal(size=2)
        inner = float((conics.point(x, y) * conics.from_matrix(m)).scalar())
        assert inner == pytest.approx(implicit(m, (x, y)) / 2, rel=1e-12, abs=1e-12)
        np.testing.assert_allclose(conics.to_matrix(conics.from_matrix(m)), m, atol=1e-12)
    # a point is the matrix p p^T (CLUCalc's El2GA::Vec): x e1 + y e2 + (e3 + x^2 e4 + y^2 e5)/sqrt2 + xy e6
    np.testing.assert_allclose(conics.to_matrix(conics.point(2.0, -3.0)), np.outer([2, -3, 1], [2, -3, 1]))


def test_def_vars_c2_and_vec_c2_forms():
    got = values("DefVarsC2(); ?a = VecC2(2, -3); ?b = 2*e1 - 3*e2 + (e3 + 4*e4 + 9*e5)/sqrt(2) - 6*e6; ?i = I;"
                 "?c = VecC2([2, -3]); ?d = VecC2(VecE3(2, -3, 7)); ?f = VecC2(VecN3(2, -3, 1));"
                 "?g = VecC2(VecP3(4, -6, 0, 2)); ?h = VecC2([[2, -3], VecE3(1, 0, 0)]); ?k = VecC2(0);"
                 "?m = VecC2(Matrix([[1, 2, 3], [2, 4, 5], [3, 5, 6]])); ?p = VecE3(a);")
    assert got["a"].algebra is C2 and got["i"] == C2.I
    for name in ("b", "c", "d", "f", "g"):
        assert (got[name] - got["a"]).coefficient_norm() < 1e-12, name
    assert len(got["h"]) == 2 and (got["h"][0] - got["a"]).coefficient_norm() < 1e-12
    assert (got["k"] - conics.point(0.0, 0.0)).coefficient_norm() < 1e-15  # mouse object 0 at rest
    np.testing.assert_allclose(conics.to_matrix(got["m"]), [[1, 2, 3], [2, 4, 5], [3, 5, 6]], atol=1e-12)
    assert got["p"].algebra is G3
    np.testing.assert_allclose([float(got["p"][n]) for n in ("e1", "e2")], [2, -3], atol=1e-12)


def test_def_vars_c2_and_back_to_n3():
    got = values("DefVarsC2(); ?a = e6; ?c = e1; DefVarsN3(); ?b = e1;")
    assert got["a"] == C2.e6 and got["c"] == C2.e1 and got["b"].algebra is CGA


# ------------------------------------------------------------------------------------------------ conics
@pytest.mark.parametrize("center, a, b, turn", [((1.0, -2.0), 2.0, 1.0, 0.5), ((0.0, 0.0), 1.5, 1.5, 0.0),
                                                ((-3.0, 0.5), 0.7, 2.5, -1.2)])
def test_the_conic_through_five_points_of_an_ellipse(center, a, b, turn):
    center = np.array(center)

    def on(t):
        return center + rotate([a * math.cos(t), b * math.sin(t)], turn)

    found = through([on(t) for t in (0.1, 1.3, 2.2, 3.9, 5.0)])
    assert found.kind == "ellipse" and found.real
    np.testing.assert_allclose(found.center, center, atol=1e-9)
    assert sorted(np.linalg.norm(v) for v in found.axes) == pytest.approx(sorted([a, b]), rel=1e-9)
    for t in (0.4, 2.7, 4.4):  # other points of the ellipse satisfy its equation, points off it do not
        assert abs(implicit(found.matrix, on(t))) < 1e-9
    assert abs(implicit(found.matrix, center)) > 0.1
    assert abs(implicit(found.matrix, center + 1.5 * (on(0.4) - center))) > 0.1


def test_the_conic_through_five_points_of_a_hyperbola_and_its_drawing():
    # (x - 1)^2 / 4 - (y + 1)^2 = 1: vertices (1 +- 2, -1), both branches
    def on(t, side):
        return np.array([1 + side * 2 * math.cosh(t), -1 + math.sinh(t)])

    found = through([on(0.3, 1), on(-1.0, 1), on(0.0, -1), on(1.2, -1), on(-0.6, -1)])
    assert found.kind == "hyperbola"
    np.testing.assert_allclose(found.center, [1, -1], atol=1e-9)
    assert np.linalg.norm(found.axes[0]) == pytest.approx(2, rel=1e-9)  # centre to vertex
    assert abs(found.axes[0][1]) < 1e-9 and np.linalg.norm(found.axes[1]) == pytest.approx(1, rel=1e-9)
    (_, first), (_, second) = conics.shapes(found)
    for vertex in first["vertices"] + second["vertices"]:
        x, y = vertex[0] - 1, vertex[1] + 1
        assert x * x / 4 - y * y == pytest.approx(1, abs=1e-6 * (1 + x * x))
    assert {np.sign(v[0] - 1) for v in first["vertices"]} != {np.sign(v[0] - 1) for v in second["vertices"]}


def test_the_conic_through_five_points_of_a_parabola():
    found = through([(x, x * x + 1) for x in (-2.0, -0.5, 0.3, 1.0, 2.5)])
    assert found.kind == "parabola"
    np.testing.assert_allclose(found.center, [0, 1], atol=1e-9)
    ((kind, drawn),) = conics.shapes(found)
    assert kind == "polyline" and not drawn["closed"]
    for x, y, _ in drawn["vertices"]:
        assert y == pytest.approx(x * x + 1, abs=1e-7 * (1 + y))


def test_three_collinear_points_make_a_line_pair():
    # y = x (three points) and x + 2y = 3 (two points): the pair crossing at (1, 1)
    found = through([(-1.0, -1.0), (0.5, 0.5), (2.0, 2.0), (3.0, 0.0), (-1.0, 2.0)])
    assert found.kind == "line_pair"
    np.testing.assert_allclose(found.center, [1, 1], atol=1e-8)
    crossed = sorted(abs(float(d[0] * w[1] - d[1] * w[0])) for d in found.directions
                     for w in (np.array([1, 1]) / math.sqrt(2), np.array([2, -1]) / math.sqrt(5)))
    assert crossed[0] < 1e-8 and crossed[1] < 1e-8  # each direction is parallel to one of the lines


@pytest.mark.parametrize("matrix, kind, real, supports", [
    ([[1, 0, -2], [0, 0, 0], [-2, 0, 3]], "parallel_lines", True, [3, 1]),  # (x - 1)(x - 3) = 0
    ([[1, 0, 0], [0, 0, 0], [0, 0, 1]], "parallel_lines", False, [1, -1]),  # x^2 + 1 = 0
    ([[1, 0, 0], [0, 0, 0], [0, 0, 0]], "parallel_lines", True, [0]),  # x^2 = 0, a double line
])
def test_parallel_line_pairs(matrix, kind, real, supports):
    found = conics.conic(matrix)
    assert (found.kind, found.real) == (kind, real)
    assert sorted(float(s[0]) for s in found.supports) == pytest.approx(sorted(supports), abs=1e-12)
    assert abs(found.directions[0][0]) < 1e-12


def test_a_line_and_a_point():
    line = conics.conic([[0, 0, 1], [0, 0, 2], [1, 2, -4]])  # 2x + 4y - 4 = 0
    assert line.kind == "line"
    np.testing.assert_allclose(line.supports[0], [0.4, 0.8], atol=1e-12)  # its point nearest the origin
    assert abs(float(np.dot(line.directions[0], [1, 2]))) < 1e-12
    dot = conics.conic([[1, 0, -1], [0, 1, -2], [-1, -2, 5]])  # (x - 1)^2 + (y - 2)^2 = 0
    assert dot.kind == "point"
    np.testing.assert_allclose(dot.center, [1, 2], atol=1e-9)


# ------------------------------------------------------------------------------------------------ two conics
def test_the_meet_of_two_conics_is_their_intersection_points():
    # x^2 + y^2 = 4 and x^2/9 + y^2 = 1 meet where x^2 = 27/8, y^2 = 5/8
    result = clu.run("""
        :C1 = *VecC2(Matrix([[1, 0, 0], [0, 1, 0], [0, 0, -4]]));
        :C2 = *VecC2(Matrix([[1/9, 0, 0], [0, 1, 0], [0, 0, -1]]));
        :C1 & C2;
        ?A = AnalyzeMV(C1 & C2);
        :IPNS;
        :VecC2(Matrix([[1, 0, 0], [0, 1, 0], [0, 0, -4]])) ^ VecC2(Matrix([[1/9, 0, 0], [0, 1, 0], [0, 0, -1]]));
    """)
    expected = sorted((sx * math.sqrt(27 / 8), sy * math.sqrt(5 / 8)) for sx in (1, -1) for sy in (1, -1))
    for line in (4, 7):
        points = sorted(tuple(e["center"][:2]) for e in result.scene if e["line"] == line)
        np.testing.assert_allclose(points, expected, atol=1e-9)
    analysis = dict(result.values)["A"]
    assert analysis[0] == "pointset" and len(analysis[1][1]) == 4


@pytest.mark.parametrize("second, expected", [
    ([[1, 0, -1], [0, 1, 0], [-1, 0, 0]], [(0.5, -math.sqrt(3) / 2), (0.5, math.sqrt(3) / 2)]),  # (x-1)^2+y^2=1
    ([[1, 0, -5], [0, 1, 0], [-5, 0, 24]], []),  # (x - 5)^2 + y^2 = 1: apart
    ([[1, 0, -1], [0, 0, 0], [-1, 0, 1]], [(1.0, 0.0)]),  # the double line (x - 1)^2 = 0: a tangent
])
def test_intersections_with_complex_or_tangent_points(second, expected):
    unit = np.diag([1.0, 1.0, -1.0])
    found = conics.intersection(unit, second)
    assert len(found) == len(expected)
    np.testing.assert_allclose(np.reshape(found, (-1, 2)), np.reshape(expected, (-1, 2)), atol=1e-6)


def test_find_all_deg_conics_and_deg_conic():
    got = values("?D = FindAllDegConics(VecC2(Matrix([[1,0,0],[0,1,0],[0,0,-4]])),"
                 " VecC2(Matrix([[1/9,0,0],[0,1,0],[0,0,-1]])));"
                 "?G = DegConic(VecC2(Matrix([[1, 0, -1], [0, 1, -2], [-1, -2, 1]])));")
    points = [(sx * math.sqrt(27 / 8), sy * math.sqrt(5 / 8)) for sx in (1, -1) for sy in (1, -1)]
    assert len(got["D"]) == 3
    for member in got["D"]:
        m = conics.to_matrix(member)
        assert abs(np.linalg.det(m)) < 1e-9
        assert all(abs(implicit(m, p)) < 1e-9 for p in points)
    degenerate, shift = got["G"]  # (x - 1)^2 + (y - 2)^2 = 4 made the point (1, 2), its constant moved by 4
    assert shift == pytest.approx(4)
    found = conics.conic(conics.to_matrix(degenerate))
    assert found.kind == "point"
    np.testing.assert_allclose(found.center, [1, 2], atol=1e-9)


# ------------------------------------------------------------------------------------------------ versors
@pytest.mark.parametrize("angle", [0.3, math.pi / 2, -2.2])
def test_rotor_c2_turns_points_and_conics(angle):
    got = values(f"?R = RotorC2({angle}); ?P = R * VecC2(1.5, -0.5) * ~R;"
                 "?E = R * (VecC2(3, 0)^VecC2(1, 0)^VecC2(2, 0.5)^VecC2(2, -0.5)^VecC2(2.8, 0.3)) * ~R;")
    assert (got["P"] - conics.point(*rotate([1.5, -0.5], angle))).coefficient_norm() < 1e-12
    ellipse = conics.read(got["E"], "OPNS")  # centre (2, 0) turned about the origin
    assert ellipse.kind == "ellipse"
    np.testing.assert_allclose(ellipse.center, rotate([2, 0], angle), atol=1e-9)


@pytest.mark.parametrize("angle", [0.0, 0.4, 2.0])
def test_reflector_c2_reflects_in_the_line_at_the_angle(angle):
    (versor,) = values(f"?R = ReflectorC2({angle});").values()
    u = np.array([math.cos(angle), math.sin(angle)])
    p = np.array([0.7, 1.9])
    mirrored = 2 * np.dot(p, u) * u - p
    assert (versor * conics.point(*p) * versor.reverse() - conics.point(*mirrored)).coefficient_norm() < 1e-12


# ------------------------------------------------------------------------------------------------ drawing
def test_drawn_conics_lie_on_their_equation_and_follow_the_schema():
    result = clu.run("""
        :Red; :A = VecC2(1, 0); :C = VecC2(1,0)^VecC2(0,1)^VecC2(-1,0)^VecC2(0,-1)^VecC2(0.6,0.8);
        :IPNS; :Conic = VecC2(Matrix([[-1, 0, 0], [0, 1, 0], [0, 0, 1]])); ?X = AnalyzeMV(Conic);
        :Lines = VecC2(Matrix([[1, 0, 0], [0, -1, 0], [0, 0, 0]]));
        :Circle = VecC2(Matrix([[1, 0, 0], [0, 1, 0], [0, 0, 1]]));
    """)
    json_scene = result.to_json()
    jsonschema.validate(json.loads(json.dumps(json_scene)), SCHEMA)
    by_name: dict[str, list] = {}
    for entry in result.scene:
        by_name.setdefault(entry["name"], []).append(entry)
    assert [e["kind"] for e in by_name["A"]] == ["point"] and by_name["A"][0]["center"] == pytest.approx([1, 0, 0])
    (circle,) = by_name["C"]
    assert circle["kind"] == "polyline" and circle["closed"] and circle["color"] == [1, 0, 0, 1]
    assert all(math.hypot(x, y) == pytest.approx(1) and z == 0 for x, y, z in circle["vertices"])
    hyperbola = by_name["Conic"]  # read as IPNS: y^2 - x^2 + 1 = 0
    assert [e["kind"] for e in hyperbola] == ["polyline", "polyline"]
    assert all(x * x - y * y == pytest.approx(1, abs=1e-6 * (1 + x * x)) for e in hyperbola
               for x, y, _ in e["vertices"])
    assert dict(result.values)["X"][0] == "hyperbola"
    assert sorted(tuple(np.round(np.abs(e["direction"]), 9)) for e in by_name["Lines"]) == [
        (round(math.sqrt(0.5), 9), round(math.sqrt(0.5), 9), 0.0)] * 2
    (imaginary,) = by_name["Circle"]  # x^2 + y^2 + 1 = 0: drawn as CLUCalc does, marked imaginary
    assert imaginary["real"] is False


def test_n3_ipns_leaves_c2_in_opns():
    result = clu.run(":N3_IPNS; :VecC2(1, 2); :IPNS; :VecC2(1, 2); :OPNS; :VecC2(1, 2);")
    kinds = [(e["line"], e["kind"]) for e in result.scene]
    assert kinds == [(1, "point"), (1, "line"), (1, "point")]  # a point's IPNS reading: the double line x + 2y + 1


@pytest.mark.parametrize("source, words", [
    ("VecC2(Matrix([[1, 0], [0, 1]]));", "3x3"),
    ("VecC2(\"a\");", "VecC2"),
    ("VecC2(12);", "mouse object"),
    ("VecC2([1, 2, 3]);", "2 coordinates"),
    ("AnalyzeMV(VecN3(1, 2, 3));", "C2"),
    ("VecE3(VecC2(1, 0) ^ VecC2(0, 1));", "point"),
    ("FindAllDegConics(VecC2(1, 0), VecC2(1,0)^VecC2(0,1)^VecC2(-1,0)^VecC2(0,-1)^VecC2(2,2));", "one of each"),
    ("RotorC2();", "RotorC2"),
])
def test_wrong_arguments_are_script_errors(source, words):
    with pytest.raises(ScriptError, match=words):
        clu.run(source)
