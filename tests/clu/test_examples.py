"""The thesis's algorithms as CLUScripts (examples/), each checked against the library's own implementation."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

from cgalab import cga, clu, fit
from cgalab.kinematics import arm7, grasp, robot5

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples"
RNG = np.random.default_rng(8)


def script(name: str) -> str:
    return (EXAMPLES / name).read_text()


def test_arm7_ik_sec_7_2_matches_arm7_solve():
    source = script("arm_ik.clu")
    for _ in range(10):
        d1, d2 = RNG.uniform(0.3, 0.6, 2)
        direction = RNG.standard_normal(3)
        target = direction / np.linalg.norm(direction) * RNG.uniform(abs(d1 - d2) + 0.05, d1 + d2 - 0.05)
        phi = RNG.uniform(-np.pi, np.pi)
        result = clu.run(source, inputs={"px": target[0], "py": target[1], "pz": target[2], "phi": phi,
                                         "d1": d1, "d2": d2})
        expected = arm7.solve(target, phi, d1, d2)
        np.testing.assert_allclose(cga.to_quaternion(result.variables["Qs"]), expected.shoulder, atol=1e-10)
        np.testing.assert_allclose(cga.to_quaternion(result.variables["Qe"]), expected.elbow, atol=1e-10)
        np.testing.assert_allclose(cga.down(result.variables["Pe"]), expected.elbow_point, atol=1e-10)
        assert [d["name"] for d in result.scene] == ["Pw", "swivel", "Z", "Pe"]


def test_robot5_ik_sec_6_2_matches_robot5_solve():
    source = script("robot5_ik.clu")
    lengths = np.array([1.0, 1.0, 0.9, 0.3])
    for target in ([1.2, 0.8, 0.6], [-0.7, 1.5, 0.9], [0.4, 0.2, -1.1]):
        result = clu.run(source, inputs=dict(zip(("px", "py", "pz"), target)) | dict(
            zip(("d1", "d2", "d3", "d4"), lengths)))
        expected = robot5.solve(target, lengths)
        np.testing.assert_allclose(cga.down(result.variables["P1"]), expected.p1, atol=1e-10)
        np.testing.assert_allclose(cga.down(result.variables["P2"]), expected.p2, atol=1e-10)
        prints = dict(result.values)
        np.testing.assert_allclose([prints["theta2"], prints["theta3"], prints["theta4"]],
                                   np.abs(expected.angles[1:4]), atol=1e-10)
        np.testing.assert_allclose(robot5.forward(expected.angles, lengths), target, atol=1e-10)


def test_grasp_sec_6_3_matches_grasp_plan():
    result = clu.run(script("grasp.clu"))
    plan = grasp.plan([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0.3, 0.3, 1.2]], [2, 2, 2], [3, 2, 2], [2, 2.5, 3], 0.4)
    values = dict(result.values)
    assert values["da"] == pytest.approx(1.2)
    assert values["distance"] == pytest.approx(plan.distance, abs=1e-10)
    assert values["angle"] == pytest.approx(plan.angle, abs=1e-10)
    zt = result.variables["Zt"]
    assert cga.classify(zt).center == pytest.approx(cga.classify(plan.grasping_circle).center, abs=1e-10)
    assert cga.classify(zt).radius == pytest.approx(cga.classify(plan.grasping_circle).radius, abs=1e-10)
    assert result.variables["Zh"] == plan.gripper_circle


def test_sphere_fit_ch_5_matches_fit_sphere():
    result = clu.run(script("sphere_fit.clu"))
    points = np.array([[1, 0, 0], [1, 1, 0], [0, 0, 1], [0, 1, 1], [-1, 0, 1]], dtype=float)
    fitted = fit.sphere(points)
    values = dict(result.values)
    assert values["S"] == fitted.vector  # the thesis's -0.5 e1 + 0.5 e2 - 0.5 e3 - einf + e0
    assert values["r2"] == pytest.approx(fitted.radius**2) == 2.75
    assert abs(values["onSphere"]) < 1e-12
    q = np.array([2.0, 0, 0])
    assert values["inner"] == pytest.approx((fitted.radius**2 - np.sum((q - fitted.center) ** 2)) / 2)
    plane = fit.sphere_or_plane(points[:3])
    assert values["height"] == pytest.approx(abs(points[4] @ plane.normal - plane.distance))


@pytest.mark.parametrize("t", [1e2, 1e4, 1e6])
def test_the_role_of_infinity_ch_4(t):
    values = dict(clu.run(script("infinity.clu"), inputs={"t": t}).values)
    for name in ("sphere", "point", "plane"):  # sec. 4.1: each tends to einf, with an error of order 1/t
        assert (values[name] - cga.einf).coefficient_norm() <= 3 / t
    limit_plane = cga.plane([0, 0, 1], 0.5)
    assert (values["limitplane"] - limit_plane).coefficient_norm() <= 2 / t  # eq. 4.14
    translator = cga.translator([0, 2 * 0.25, 0])  # eq. 4.23-4.24: t = 2 tt e2
    assert (values["rotor"] - translator).coefficient_norm() <= 1 / t


def test_every_example_runs_from_the_command_line(capsys):
    from cgalab.cli import main

    settings = ["--set", "px=0.3", "--set", "py=-0.4", "--set", "pz=0.5", "--set", "phi=0.7", "--set", "d1=0.5",
                "--set", "d2=0.45", "--set", "d3=0.9", "--set", "d4=0.3", "--set", "t=1e3"]
    for path in sorted(EXAMPLES.glob("*.clu")):
        assert main(["run", str(path), "--json", *settings]) == 0, path
        assert '"scene"' in capsys.readouterr().out
