"""The CLUScript fragments printed in the thesis run unchanged and give what the text says."""

from __future__ import annotations

import numpy as np
import pytest

from cgalab import cga, clu

SEC_2_13_1 = """
:s1 = p1 - 0.5*r1*r1*einf;
:s2 = p2 - 0.5*r2*r2*einf;
:z = s1^s2;
"""

# sec. 2.13.1, figure 2.6: the Earth turned about the Sun, verbatim (the two listings of the page joined)
EARTH = """
_DoAnimate = 1;

DefVarsN3();
angle = ((Time * 45) % 360) * RadPerDeg;

SetMode(N3_IPNS, N3_SOLID);
:Red;
:a = VecN3(0,-2,0);

:b=VecN3(0,2,0);

:Green;
axis = *(a^b^einf);
:axis;
axis=axis/abs(axis);
?axis;

:Yellow;
:Sun = e0 -0.5*einf;

:Red;
:Earth =VecN3(2,0,0)-0.125*einf;

?R = exp(-angle/2*axis);

:Blue;
:R * Earth * ~R;
"""

# sec. 6.2.3: the elbow point P1 of the 5-DOF robot
STEP_P1 = """
s1 = p0 - 0.5*d2*d2*einf;
s2 = p2 - 0.5*d3*d3*einf;
Pp1 = s1^s2^PI1;
// choose one of the two points
p1 = DissectSecond(*Pp1);
"""


def test_two_spheres_and_their_circle_sec_2_13_1():
    inputs = {"p1": cga.point([0.0, 0.0, 0.0]), "p2": cga.point([1.0, 0.0, 0.0]), "r1": 1.0, "r2": 1.0}
    result = clu.run(SEC_2_13_1, inputs=inputs)
    s1, s2, z = (result.variables[k] for k in ("s1", "s2", "z"))
    assert s1 == cga.sphere([0, 0, 0], 1.0) and s2 == cga.sphere([1, 0, 0], 1.0)
    assert z == cga.circle(s1, s2)
    kinds = [(d["kind"], d["name"], d["line"]) for d in result.scene]
    assert kinds == [("sphere", "s1", 2), ("sphere", "s2", 3), ("circle", "z", 4)]
    circle = result.scene[2]
    np.testing.assert_allclose(circle["center"], [0.5, 0, 0], atol=1e-12)
    assert circle["radius"] == pytest.approx(np.sqrt(3) / 2) and circle["real"]
    np.testing.assert_allclose(np.abs(circle["normal"]), [1, 0, 0], atol=1e-12)


def rotation_about_y(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


@pytest.mark.parametrize("time", [0.0, 1.0, 2.0, 3.5, 9.0])
def test_the_earth_turns_about_the_sun_sec_2_13_1(time):
    result = clu.run(EARTH, time=time)
    assert result.animate
    angle = np.radians((time * 45) % 360)
    prints = dict(result.prints)
    assert prints["axis"] == "e1^e3"  # the line through a and b (the y axis), normalised
    axis = result.variables["axis"]
    assert axis == (cga.e0 ^ cga.point([0, 1, 0]) ^ cga.einf).dual()
    assert result.variables["R"] == (-angle / 2 * axis).exp()
    colours = [tuple(d["color"][:3]) for d in result.scene]
    kinds = [d["kind"] for d in result.scene]
    assert kinds == ["point", "point", "line", "sphere", "sphere", "sphere"]
    assert colours == [(1, 0, 0), (1, 0, 0), (0, 1, 0), (1, 1, 0), (1, 0, 0), (0, 0, 1)]
    sun, earth, turned = result.scene[3:]
    assert sun["radius"] == pytest.approx(1.0) and np.allclose(sun["center"], 0)
    assert earth["radius"] == pytest.approx(0.5) and np.allclose(earth["center"], [2, 0, 0])
    # the rotor exp(-phi/2 L) turns by -phi about the axis a -> b (docs/conventions.md), keeping the radius
    np.testing.assert_allclose(turned["center"], rotation_about_y(-angle) @ [2, 0, 0], atol=1e-12)
    assert turned["radius"] == pytest.approx(0.5)
    assert turned["name"] == "((R * Earth) * ~R)" and turned["line"] == 28


def test_the_elbow_point_p1_sec_6_2_3():
    d2, d3 = 1.2, 0.9
    p0, p2 = np.array([0.0, 1.0, 0.0]), np.array([1.3, 1.4, 0.2])
    plane = cga.plane(np.cross(p0, p2), 0.0)  # a plane through the origin, P0 and P2 (the arm plane)
    inputs = {"p0": cga.point(p0), "p2": cga.point(p2), "PI1": plane, "d2": d2, "d3": d3}
    result = clu.run(STEP_P1, inputs=inputs)
    p1 = result.variables["p1"]
    s1, s2 = cga.sphere(p0, d2), cga.sphere(p2, d3)
    pair = cga.point_pair(s1, s2, plane)
    assert p1 == cga.dissect(pair)[1]  # DissectSecond(*Pp1): the second point of cga.dissect(Pp1)
    x = cga.down(p1)
    assert np.linalg.norm(x - p0) == pytest.approx(d2) and np.linalg.norm(x - p2) == pytest.approx(d3)
    assert abs(float((cga.point(x) | plane).scalar())) < 1e-12
