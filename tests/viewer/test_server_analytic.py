"""The viewer's closed-form IK route (/api/robot/analytic, chain.solve_all): on the iiwa one branch's joint values
and pose, the eight branches' flags, the swivel intervals and the elbow circle; a branch that cannot take the target
is answered without a pose; every bad body a JSON 400 that says what was wrong; a robot without a closed form a 409."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from robot_models import IIWA_HOME
from viewer_client import call


def target_of(chain, q):
    pose = chain.forward(q)
    return {"position": pose.position.tolist(), "quaternion": pose.quaternion.tolist()}


def test_the_closed_form_keeps_the_robot_then_turns_its_elbow(iiwa, robot_server):
    server = robot_server(iiwa)
    chain = iiwa.chain
    description = call(server, "/api/robot")[1]
    assert description["family"] == "srs" and description["home"] == IIWA_HOME
    target = target_of(chain, IIWA_HOME)

    # no swivel and no branch: those of the robot as it stands, so the closed form does not move it
    status, found = call(server, "/api/robot/analytic", {**target, "q": IIWA_HOME})
    assert status == 200, found
    assert found["family"] == "srs" and len(found["branches"]) == 8 and len(set(found["branches"])) == 8
    assert len(found["reachable"]) == len(found["valid"]) == 8 and all(found["reachable"])
    assert found["valid"][found["branch"]] and found["outside"] == []
    np.testing.assert_allclose(found["q"], IIWA_HOME, atol=1e-9)
    assert found["pose"]["q"] == found["q"]
    assert abs(found["swivel"]) < 1e-9 or abs(found["swivel"] - 2 * math.pi) < 1e-9  # the elbow in the plane of z
    circle = found["circle"]
    elbow = np.array(found["pose"]["points"][4])  # the elbow joint's origin (iiwa_joint_4)
    np.testing.assert_allclose(found["elbow"], elbow, atol=1e-9)
    assert abs(np.linalg.norm(elbow - circle["center"]) - circle["radius"]) < 1e-9
    assert abs(np.dot(elbow - circle["center"], circle["normal"])) < 1e-9
    assert len(found["intervals"]) == 8
    for intervals in found["intervals"]:
        assert all(len(i) == 2 and 0 <= i[0] <= 2 * math.pi and 0 <= i[1] <= 2 * math.pi for i in intervals)

    # a swivel of 0.5 on the same branch: the hand stays, the joints move, the elbow is the circle's point there
    status, turned = call(server, "/api/robot/analytic", {**target, "swivel": 0.5, "branch": found["branch"]})
    assert status == 200 and turned["swivel"] == pytest.approx(0.5) and turned["branch"] == found["branch"]
    assert turned["valid"][turned["branch"]], turned
    np.testing.assert_allclose(chain.forward(turned["q"]).matrix, chain.forward(IIWA_HOME).matrix, atol=1e-9)
    assert np.abs(np.subtract(turned["q"], IIWA_HOME)).max() > 0.1
    side = np.cross(circle["normal"], circle["reference"])
    expected = np.add(circle["center"], circle["radius"] * (math.cos(0.5) * np.array(circle["reference"])
                                                            + math.sin(0.5) * side))
    np.testing.assert_allclose(turned["elbow"], expected, atol=1e-9)
    np.testing.assert_allclose(turned["pose"]["points"][4], expected, atol=1e-9)
    assert turned["circle"] == circle and turned["intervals"] == found["intervals"]  # the same target's

    # each branch's intervals are its own: valid in the middle of one, not in the middle of a gap between two
    for k, intervals in enumerate(found["intervals"]):
        if intervals in ([], [[0.0, 2 * math.pi]]):
            continue
        (start, end), (after, _) = intervals[0], intervals[1 % len(intervals)]
        inside = (start + ((end - start) % (2 * math.pi)) / 2) % (2 * math.pi)
        gap = (end + ((after - end) % (2 * math.pi)) / 2) % (2 * math.pi)
        flags = [call(server, "/api/robot/analytic", {**target, "swivel": phi, "branch": k})[1]["valid"][k]
                 for phi in (inside, gap)]
        assert flags == [True, False], (k, intervals)


def test_a_branch_that_cannot_take_the_target_has_no_pose(iiwa, robot_server):
    server = robot_server(iiwa)
    target = target_of(iiwa.chain, IIWA_HOME)
    found = call(server, "/api/robot/analytic", {**target, "q": IIWA_HOME})[1]
    limits = next(k for k in range(8) if found["reachable"][k] and not found["valid"][k])
    status, outside = call(server, "/api/robot/analytic", {**target, "swivel": 0.0, "branch": limits})
    assert status == 200 and outside["branch"] == limits and outside["pose"] is None
    assert outside["q"] is not None and outside["outside"]  # the joints it would put outside their limits
    low, high = iiwa.chain.limits.T
    named = [name for name, x, lo, hi in zip(iiwa.chain.joint_names, outside["q"], low, high) if not lo <= x <= hi]
    assert outside["outside"] == named
    # out of reach: no branch, no joint values, no circle; the answer still names the branch asked for
    status, far = call(server, "/api/robot/analytic", {"position": [2.0, 0, 0.3], "quaternion": [1, 0, 0, 0],
                                                      "swivel": 1.0, "branch": 3})
    assert status == 200 and far["branch"] == 3 and not any(far["reachable"]) and not any(far["valid"])
    assert far["q"] is None and far["pose"] is None and far["circle"] is None and far["elbow"] is None


def test_a_robot_without_a_closed_form_is_a_409(panda, robot_server):
    server = robot_server(panda)
    assert call(server, "/api/robot")[1]["family"] is None
    status, answer = call(server, "/api/robot/analytic", {"position": [0.4, 0, 0.5], "quaternion": [0, 1, 0, 0]})
    assert status == 409 and "no closed-form inverse kinematics" in answer["error"]["message"], answer
    assert "/api/robot/solve" in answer["error"]["message"]  # what it has instead


TARGET = {"position": [0.5, 0.0, 0.4], "quaternion": [0, 1, 0, 0]}
BAD = [
    (b'{"quaternion": [1, 0, 0, 0]}', "'position' must be an array"),
    (json.dumps({**TARGET, "quaternion": [0, 0, 0, 0]}).encode(), "must not be zero"),
    (json.dumps({**TARGET, "swivel": "half"}).encode(), "'swivel' must be a number"),
    (b'{"position": [0.5, 0, 0.4], "quaternion": [0, 1, 0, 0], "swivel": NaN}', "'swivel' must be a finite"),
    (json.dumps({**TARGET, "branch": -1}).encode(), "'branch' must be an integer from 0"),
    (json.dumps({**TARGET, "branch": 1.5}).encode(), "'branch' must be an integer from 0"),
    (json.dumps({**TARGET, "branch": True}).encode(), "'branch' must be an integer from 0"),
    (json.dumps({**TARGET, "branch": "2"}).encode(), "'branch' must be an integer from 0"),
    (json.dumps({**TARGET, "branch": 8}).encode(), "branch must be one of 0 to 7"),
    (json.dumps({**TARGET, "q": IIWA_HOME[:6]}).encode(), "q must have 7 values"),
    (json.dumps({**TARGET, "q": [3.0] * 7}).encode(), "outside the limits"),
    (json.dumps({**TARGET, "q": "home"}).encode(), "'q' must be an array"),
]


@pytest.mark.parametrize("body, message", BAD, ids=[m for _, m in BAD])
def test_a_bad_body_is_a_json_400_that_says_why(iiwa, robot_server, body, message):
    status, answer = call(robot_server(iiwa), "/api/robot/analytic", raw=body)
    assert status == 400 and message in answer["error"]["message"], answer
