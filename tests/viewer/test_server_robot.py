"""The viewer's robot routes: the description, the drawing of a pose, inverse kinematics, the mesh files; every bad
body a JSON 400 that says what was wrong, and the server's Host, token and route checks as for the script routes."""

from __future__ import annotations

import http.client
import json
import math
import urllib.error
import urllib.parse
import urllib.request

import numpy as np
import pytest
from viewer_client import call  # noqa: F401  (the server tests' client)

from cgalab.kinematics import Chain
from cgalab.viewer import robot as robot_module
from cgalab.viewer.robot import Robot


def fetch(server, path):
    """(status, content type, bytes) of a GET with the token."""
    request = urllib.request.Request(f"{server.origin}{path}", headers={"X-Cgalab-Token": server.token})
    try:
        with urllib.request.urlopen(request, timeout=20) as response:
            return response.status, response.headers["Content-Type"], response.read()
    except urllib.error.HTTPError as error:
        return error.code, error.headers["Content-Type"], error.read()


def test_the_page_and_the_description(panda, robot_server):
    server = robot_server(panda)
    with urllib.request.urlopen(server.url, timeout=10) as response:
        page = response.read().decode()
    assert "/static/robot.js" in page and f'content="{server.token}"' in page
    status, found = call(server, "/api/robot")
    chain = panda.chain
    assert status == 200 and found["dof"] == 7 and (found["base"], found["tip"]) == ("panda_link0", "panda_hand")
    assert [j["name"] for j in found["joints"]] == list(chain.joint_names)
    assert [[j["lower"], j["upper"]] for j in found["joints"]] == chain.limits.tolist()
    assert np.allclose(found["home"], chain.limits.mean(axis=1)) and found["meshes"] == {} and found["urdf"] is None
    assert 1.0 < found["reach"] < 1.5  # the Panda's links add up to about 1.3 m


def test_a_pose_is_the_chain_s_frames(panda, robot_server):
    server = robot_server(panda)
    chain = panda.chain
    q = chain.random(1, rng=3)[0]
    status, drawn = call(server, "/api/robot/pose", {"q": q.tolist()})
    assert status == 200 and drawn["q"] == q.tolist()
    np.testing.assert_allclose(drawn["tip"], chain.forward(q).matrix, atol=1e-12)
    points, axes = np.array(drawn["points"]), np.array(drawn["axes"])
    assert points.shape == (9, 3) and axes.shape == (7, 3)
    np.testing.assert_allclose(points[0], 0)
    np.testing.assert_allclose(points[-1], chain.forward(q).position, atol=1e-12)
    # a second oracle: the world Jacobian's columns are (p x u; u) for joint k's origin p and axis u
    jacobian = chain.jacobian(q, frame="world")
    np.testing.assert_allclose(axes, jacobian[3:].T, atol=1e-12)
    np.testing.assert_allclose(np.cross(points[1:-1], axes), jacobian[:3].T, atol=1e-12)


def test_the_robot_follows_a_target(panda, robot_server):
    server = robot_server(panda)
    chain = panda.chain
    home = np.array(call(server, "/api/robot")[1]["home"])
    wanted = chain.random(1, rng=11)[0] * 0.3 + home * 0.7  # a reachable pose not far from home
    target = chain.forward(wanted)
    status, answer = call(server, "/api/robot/solve", {"position": target.position.tolist(),
                                                      "quaternion": target.quaternion.tolist(), "q0": home.tolist()})
    assert status == 200 and answer["success"], answer
    q = np.array(answer["q"])
    assert np.all((chain.limits[:, 0] <= q) & (q <= chain.limits[:, 1]))
    np.testing.assert_allclose(chain.forward(q).matrix, target.matrix, atol=1e-9)
    assert answer["pose"]["q"] == answer["q"] and answer["position_error"] < 1e-9
    # position only, and a target out of reach: the nearest pose found, within the limits, success false
    status, answer = call(server, "/api/robot/solve", {"position": [0.3, 0.2, 0.4], "quaternion": [1, 0, 0, 0],
                                                      "q0": home.tolist(), "position_only": True})
    assert status == 200 and answer["success"]
    np.testing.assert_allclose(chain.forward(answer["q"]).position, [0.3, 0.2, 0.4], atol=1e-9)
    status, answer = call(server, "/api/robot/solve", {"position": [3.0, 0, 0], "quaternion": [0, 1, 0, 0],
                                                      "q0": home.tolist()})
    q = np.array(answer["q"])
    assert status == 200 and not answer["success"] and answer["position_error"] > 1.5
    assert np.all((chain.limits[:, 0] <= q) & (q <= chain.limits[:, 1]))


HOME = [0.0, 0.0, 0.0, -1.5708, 0.0, 1.8675, 0.0]
TARGET = {"position": [0.4, 0.1, 0.5], "quaternion": [0, 1, 0, 0], "q0": HOME}
BAD = [
    ("/api/robot/pose", b"{", "not JSON"),
    ("/api/robot/pose", b"[1, 2]", "JSON object"),
    ("/api/robot/pose", b"{}", "'q' must be an array"),
    ("/api/robot/pose", b'{"q": "0 0 0"}', "'q' must be an array"),
    ("/api/robot/pose", b'{"q": [0, 0, 0]}', "q must have 7 values"),
    ("/api/robot/pose", json.dumps({"q": HOME + [0]}).encode(), "q must have 7 values"),
    ("/api/robot/pose", b'{"q": [0, 0, 0, NaN, 0, 1, 0]}', "q[3] must be a finite number"),
    ("/api/robot/pose", b'{"q": [0, 0, 0, -1, 0, Infinity, 0]}', "q[5] must be a finite number"),
    ("/api/robot/pose", b'{"q": [0, 0, 0, -1, 0, 1e999, 0]}', "q[5] must be a finite number"),
    ("/api/robot/pose", b'{"q": [0, 0, true, -1, 0, 1, 0]}', "q[2] must be a number"),
    ("/api/robot/pose", b'{"q": [0, 0, 0, [1], 0, 1, 0]}', "q[3] must be a number"),
    ("/api/robot/pose", b'{"q": [0, 0, 0, 1, 0, 1, 0]}', "outside the limits"),
    ("/api/robot/solve", json.dumps({**TARGET, "position": [0.4, 0.1]}).encode(), "'position' must have 3"),
    ("/api/robot/solve", json.dumps({**TARGET, "quaternion": [0, 0, 0, 0]}).encode(), "must not be zero"),
    ("/api/robot/solve", json.dumps({**TARGET, "quaternion": None}).encode(), "'quaternion' must be an array"),
    ("/api/robot/solve", json.dumps({**TARGET, "q0": HOME[:6]}).encode(), "q0 must have 7 values"),
    ("/api/robot/solve", json.dumps({**TARGET, "q0": [9.0] * 7}).encode(), "outside the limits"),
    ("/api/robot/solve", json.dumps({**TARGET, "position_only": "yes"}).encode(), "'position_only' must be a bool"),
    ("/api/robot/solve", json.dumps({**TARGET, "position": [0.4, "a", 0.5]}).encode(), "position[1] must be"),
    ("/api/robot/solve", b'{"position": [0.4, 0.1, NaN], "quaternion": [0, 1, 0, 0], "q0": []}', "finite"),
]


@pytest.mark.parametrize("path, body, message", BAD, ids=[f"{p.rsplit('/', 1)[1]}-{m}" for p, _, m in BAD])
def test_a_bad_body_is_a_json_400_that_says_why(panda, robot_server, path, body, message):
    server = robot_server(panda)
    status, answer = call(server, path, raw=body)
    assert status == 400 and message in answer["error"]["message"], answer


def test_robot_routes_keep_the_server_s_checks(panda, robot_server, raw_server):
    server = robot_server(panda)
    assert call(server, "/api/robot", token=False)[0] == 403
    assert call(server, "/api/robot/pose", {"q": HOME}, token=False)[0] == 403
    connection = http.client.HTTPConnection("127.0.0.1", server.port, timeout=10)
    connection.request("GET", "/api/robot", headers={"Host": "evil.example", "X-Cgalab-Token": server.token})
    answer = connection.getresponse()
    assert answer.status == 403 and "wrong host" in json.loads(answer.read())["error"]["message"]
    connection.close()
    assert call(server, "/api/robot/nothing", {"q": HOME})[0] == 404
    # a server on a script has no robot: 404, whatever the body
    for path, body in [("/api/robot", None), ("/api/robot/pose", {"q": HOME}), ("/api/robot/solve", {"q": 1})]:
        status, answer = call(raw_server, path, body)
        assert status == 404 and "without --robot" in answer["error"]["message"]


def test_only_the_meshes_the_urdf_names_are_served(mesh_urdf, robot_server):
    robot = Robot.load(mesh_urdf)
    assert [m.filename for m in robot.meshes] == ["package://slider_robot/meshes/base.stl", "../meshes/link1.stl"]
    server = robot_server(robot)
    status, found = call(server, "/api/robot")
    assert found["meshes"] == {"package://slider_robot/meshes/base.stl": "/api/robot/mesh/0",
                               "../meshes/link1.stl": "/api/robot/mesh/1"}
    assert found["urdf"] == mesh_urdf.read_text()
    status, kind, data = fetch(server, "/api/robot/mesh/1")
    assert status == 200 and kind == "model/stl"
    assert data == (mesh_urdf.parents[1] / "meshes" / "link1.stl").read_bytes()
    for path in ["/api/robot/mesh/2", "/api/robot/mesh/-1", "/api/robot/mesh/../../urdf/slider.urdf",
                 "/api/robot/mesh/%2e%2e%2fmeshes%2ftool.png", "/api/robot/mesh/1/", "/api/robot/mesh/",
                 "/api/robot/mesh/" + "9" * 40, "/api/robot/mesh/\u0661"]:
        status, kind, data = fetch(server, urllib.parse.quote(path, safe="/%"))
        assert status == 404 and kind == "application/json" and b"no mesh" in data, (path, data)
    request = urllib.request.Request(f"{server.origin}/api/robot/mesh/0")  # no token
    with pytest.raises(urllib.error.HTTPError) as refused:
        urllib.request.urlopen(request, timeout=10)
    assert refused.value.code == 403


def test_slider_ranges_and_the_home_configuration(mesh_urdf):
    chain = Robot.load(mesh_urdf).chain
    assert chain.kinds == ("continuous", "prismatic")
    assert robot_module.ranges(chain).tolist() == [[-math.pi, math.pi], [0.0, 0.25]]
    assert robot_module.home(chain).tolist() == [0.0, 0.125]
    unlimited = Chain.from_dh([(1.0, 0, 0, 0)], limits=[[-np.inf, np.inf]])
    assert robot_module.ranges(unlimited).tolist() == [[-math.pi, math.pi]]
    drawn = robot_module.pose(chain, [math.pi / 2, 0.2])  # turned a quarter about z, then slid 0.2 along x
    np.testing.assert_allclose(drawn["points"][2], [0, 0.1, 0.3], atol=1e-12)  # the prismatic joint's origin
    np.testing.assert_allclose(drawn["axes"][1], [-math.sin(0.3), math.cos(0.3), 0], atol=1e-12)
    np.testing.assert_allclose(drawn["points"][3], np.array([0, 0.1, 0.3]) + 0.25 * np.array(drawn["axes"][1]),
                               atol=1e-12)  # slid 0.2, then the fixed tool 0.05 further along the axis


def test_package_names_resolve_next_to_the_urdf(tmp_path):
    (tmp_path / "pkg" / "m").mkdir(parents=True)
    (tmp_path / "pkg" / "m" / "a.STL").write_text("solid a\nendsolid a\n")
    (tmp_path / "urdf").mkdir()
    (tmp_path / "urdf" / "b.obj").write_text("v 0 0 0\n")
    urdf = ('<robot name="r"><link name="l"><visual><geometry><mesh filename="{}"/></geometry></visual></link>'
            '</robot>')
    cases = {"package://pkg/m/a.STL": tmp_path / "pkg" / "m" / "a.STL",  # a folder pkg beside the URDF's folder
             "b.obj": tmp_path / "urdf" / "b.obj", f"file://{tmp_path}/pkg/m/a.STL": tmp_path / "pkg" / "m" / "a.STL",
             "package://urdf/b.obj": tmp_path / "urdf" / "b.obj",  # the URDF's own folder is the package
             "package://other/m/a.STL": None, "package://pkg": None, "m/a.STL": None, "": None}
    for filename, expected in cases.items():
        found = robot_module.mesh_files(urdf.format(filename), tmp_path / "urdf")
        assert [m.path for m in found] == ([expected.resolve()] if expected else []), filename
    assert robot_module.mesh_files("<robot", tmp_path) == []
