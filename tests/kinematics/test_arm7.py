"""The 7-DOF arm IK of thesis ch. 7 against its forward kinematics and the closed-form elbow circle."""

from __future__ import annotations

import numpy as np
import pytest

from cgalab.errors import CGAError, ParameterError
from cgalab.kinematics import arm7

RNG = np.random.default_rng(7)


@pytest.fixture(autouse=True, params=["c", "interpreted"])
def backend(request, monkeypatch):
    """Every test runs on the compiled default path and on the interpreted CGA code."""
    monkeypatch.setenv("CGALAB_BACKEND", request.param)
    return request.param


def closed_form_elbow(wrist, phi, d1, d2):
    """elbow(phi) = c + rho (cos(phi) a + sin(phi) (u x a)) (CONVENTIONS.md, chapter 7)."""
    r = np.linalg.norm(wrist, axis=-1)
    u = wrist / r[..., None]
    c = u * ((d1**2 - d2**2 + r**2) / (2 * r))[..., None]
    rho = np.sqrt(np.maximum(d1**2 - np.sum(c**2, axis=-1), 0))
    a = np.array([0, 0, 1.0]) - u * u[..., 2:3]
    a /= np.linalg.norm(a, axis=-1, keepdims=True)
    return c + rho[..., None] * (np.cos(phi)[..., None] * a + np.sin(phi)[..., None] * np.cross(u, a))


def random_reachable(n):
    d1, d2 = RNG.uniform(0.3, 1.5, n), RNG.uniform(0.3, 1.5, n)
    direction = RNG.standard_normal((n, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    reach = RNG.uniform(np.abs(d1 - d2) + 1e-3, d1 + d2 - 1e-3)
    return direction * reach[:, None], RNG.uniform(0, 2 * np.pi, n), d1, d2


def test_forward_of_solve_reproduces_100000_targets():
    wrist, phi, d1, d2 = random_reachable(100_000)
    solution = arm7.solve(wrist, phi, d1, d2)
    assert solution.valid.all()
    elbow, reached = arm7.forward(solution.shoulder, solution.elbow, d1, d2)
    np.testing.assert_allclose(reached, wrist, atol=1e-10)
    np.testing.assert_allclose(elbow, solution.elbow_point, atol=1e-10)
    # the elbow lies on the elbow circle at the requested swivel angle
    np.testing.assert_allclose(solution.elbow_point, closed_form_elbow(wrist, phi, d1, d2), atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(solution.shoulder, axis=1), 1, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(solution.elbow, axis=1), 1, atol=1e-12)


def test_scalar_mode_matches_batch():
    wrist, phi, d1, d2 = random_reachable(5)
    batch = arm7.solve(wrist, phi, d1, d2)
    for n in range(5):
        single = arm7.solve(wrist[n], phi[n], d1[n], d2[n])
        assert single.valid is True and isinstance(single.elbow_angle, float)
        np.testing.assert_allclose(single.shoulder, batch.shoulder[n], atol=1e-14)
        np.testing.assert_allclose(single.elbow, batch.elbow[n], atol=1e-14)


def test_swivel_sweeps_the_whole_circle():
    wrist, d1, d2 = np.array([0.4, 0.3, 0.9]), 1.0, 0.8
    phis = np.linspace(0, 2 * np.pi, 9)[:-1]
    elbows = arm7.solve(np.broadcast_to(wrist, (8, 3)), phis, d1, d2).elbow_point
    np.testing.assert_allclose(elbows, closed_form_elbow(wrist, phis, d1, d2), atol=1e-12)
    assert np.linalg.norm(elbows[0] - elbows[4]) > 0.5  # phi and phi + pi are different elbows


def test_out_of_reach_targets():
    far = np.array([3.0, 0.0, 0.0])
    with pytest.raises(CGAError, match="distance 3 .* outside \\[0.2, 1.8\\]"):
        arm7.solve(far, 0.0, 1.0, 0.8, strict=True)
    batch = arm7.solve(np.array([[3.0, 0, 0], [1.0, 0.5, 0.2]]), 0.3, 1.0, 0.8)
    assert batch.valid.tolist() == [False, True]
    assert np.isnan(batch.shoulder[0]).all() and np.isfinite(batch.shoulder[1]).all()
    clamped = arm7.solve(far, 0.0, 1.0, 0.8, clamp=True)
    _, reached = arm7.forward(clamped.shoulder, clamped.elbow, 1.0, 0.8)
    np.testing.assert_allclose(reached, [1.8, 0, 0], atol=1e-9)  # moved onto the reachable shell
    near = arm7.solve([0.05, 0, 0], 0.0, 1.0, 0.8, clamp=True)
    _, reached = arm7.forward(near.shoulder, near.elbow, 1.0, 0.8)
    np.testing.assert_allclose(reached, [0.2, 0, 0], atol=1e-9)


@pytest.mark.parametrize("wrist", [[0, 0, 1.2], [0, 0, -1.2], [0, 0, 0.5]])
def test_wrist_on_the_e3_axis_uses_the_e1_fallback(wrist):
    solution = arm7.solve(wrist, 0.7, 1.0, 0.8)
    assert solution.valid and np.isfinite(solution.shoulder).all()
    _, reached = arm7.forward(solution.shoulder, solution.elbow, 1.0, 0.8)
    np.testing.assert_allclose(reached, wrist, atol=1e-10)


@pytest.mark.parametrize("wrist", [[1.8, 0, 0], [0, 0.2, 0], [0.3, -1.0, 1.4]])
def test_stretched_and_folded_arms(wrist):
    wrist = np.asarray(wrist, float)
    wrist = wrist / np.linalg.norm(wrist) * (1.8 if np.linalg.norm(wrist) > 1 else 0.2)
    solution = arm7.solve(wrist, 1.3, 1.0, 0.8)
    assert solution.valid
    _, reached = arm7.forward(solution.shoulder, solution.elbow, 1.0, 0.8)
    np.testing.assert_allclose(reached, wrist, atol=1e-7)
    expected_angle = 0.0 if np.linalg.norm(wrist) > 1 else np.pi
    assert solution.elbow_angle == pytest.approx(expected_angle, abs=1e-6)


def test_elbow_at_rest_and_opposite():
    # wrist straight above with the elbow at rest (d1 e3): Q12 = 1
    at_rest = arm7.solve([0.0, 0.8, 1.0], np.pi / 2, 1.0, 0.8)
    assert at_rest.valid
    _, reached = arm7.forward(at_rest.shoulder, at_rest.elbow, 1.0, 0.8)
    np.testing.assert_allclose(reached, [0.0, 0.8, 1.0], atol=1e-10)
    # elbow straight down (-d1 e3): Q12 = i, a half turn about e1. Near there the half-angle formulas of
    # eq. 7.8-7.9 are only good to about sqrt(eps) (module docstring)
    for phi in np.linspace(0, 2 * np.pi, 12):
        down = arm7.solve([0.0, 0.8, -1.0], phi, 1.0, 0.8)
        _, reached = arm7.forward(down.shoulder, down.elbow, 1.0, 0.8)
        np.testing.assert_allclose(reached, [0.0, 0.8, -1.0], atol=1e-7)
        assert np.isfinite(down.shoulder).all()


def test_bad_input():
    with pytest.raises(CGAError, match="positive"):
        arm7.solve([1, 0, 0], 0.0, -1.0, 0.8)
    with pytest.raises(CGAError, match="non-finite"):
        arm7.solve([np.nan, 0, 0], 0.0, 1.0, 0.8)


def test_continuous_motion_and_slerp_between_solutions():
    d1, d2 = 1.0, 0.8
    path = np.stack([np.full(20, 0.5), np.linspace(-0.6, 0.6, 20), np.full(20, 0.9)], axis=1)
    previous, solutions = None, []
    for wrist in path:
        previous = arm7.solve(wrist, 0.4, d1, d2, previous=previous)
        solutions.append(previous)
    for a, b in zip(solutions, solutions[1:]):  # no sign flips between neighbouring frames
        assert a.shoulder @ b.shoulder > 0 and a.elbow @ b.elbow > 0
    shoulder, elbow = arm7.interpolate(solutions[0], solutions[1], np.array([0.0, 1.0]))
    np.testing.assert_allclose(shoulder, [solutions[0].shoulder, solutions[1].shoulder], atol=1e-12)
    np.testing.assert_allclose(elbow, [solutions[0].elbow, solutions[1].elbow], atol=1e-12)
    middle_s, middle_e = arm7.interpolate(solutions[0], solutions[-1], 0.5)
    np.testing.assert_allclose(np.linalg.norm(middle_s), 1, atol=1e-12)
    _, wrist = arm7.forward(middle_s, middle_e, d1, d2)
    assert np.linalg.norm(wrist) <= d1 + d2 + 1e-12  # a pose of the arm between the two


def test_full_goal_pose_and_euler_angles():
    from scipy.spatial.transform import Rotation

    from cgalab import cga

    rng = np.random.default_rng(11)
    wrist, phi, d1, d2 = random_reachable(50)
    hand = rng.standard_normal((50, 4))
    hand /= np.linalg.norm(hand, axis=1, keepdims=True)
    arm, wrist_q = arm7.solve_pose(wrist, hand, phi, d1, d2)
    total = cga.quaternion(arm.shoulder) * cga.quaternion(arm.elbow) * cga.quaternion(wrist_q)
    composed = cga.to_quaternion(total)
    np.testing.assert_allclose(np.abs(np.sum(composed * hand, axis=1)), 1, atol=1e-12)  # Qs Qe Qw = Qh (+-)
    angles = arm7.euler_zyx(arm.shoulder)
    np.testing.assert_allclose(angles, Rotation.from_quat(arm.shoulder, scalar_first=True).as_euler("ZYX"),
                               atol=1e-10)


def test_results_are_writable_arrays_of_the_whole_batch(backend):
    solution = arm7.solve([0.3, 0.4, 0.5], np.linspace(0, 1, 4), 1.0, 0.8)  # valid does not depend on phi
    for field in ("shoulder", "elbow", "elbow_point", "elbow_angle", "valid"):
        value = getattr(solution, field)
        assert value.shape[:1] == (4,) and value.flags.writeable, field


def test_unknown_backend_names_the_setting(monkeypatch):
    with pytest.raises(CGAError, match="backend must be one of"):
        arm7.solve([0.3, 0.4, 0.5], 0.0, 1.0, 0.8, backend="gpu")
    monkeypatch.setenv("CGALAB_BACKEND", "fast")
    with pytest.raises(CGAError, match="CGALAB_BACKEND"):
        arm7.solve([0.3, 0.4, 0.5], 0.0, 1.0, 0.8)


BACKENDS = ["c", "numpy", "interpreted"]


@pytest.mark.parametrize("kind", BACKENDS)
def test_the_wrist_at_the_shoulder(kind):
    """arm7.solve([0, 0, 0], 0.7, 0.5, 0.5): the compiled path said valid=True with NaN quaternions, the
    interpreted one raised an error about an internal 'x' (the fix-up for this target put the wrist back at the
    shoulder, and u = 0 / 0). With d1 = d2 the target is reachable, the arm folded."""
    solution = arm7.solve([0, 0, 0], 0.7, 0.5, 0.5, backend=kind)
    assert solution.valid and np.isfinite(solution.shoulder).all() and np.isfinite(solution.elbow).all()
    assert solution.elbow_angle == pytest.approx(np.pi)
    np.testing.assert_allclose(solution.elbow_point, 0.5 * np.array([np.cos(0.7), np.sin(0.7), 0]), atol=1e-12)
    elbow, reached = arm7.forward(solution.shoulder, solution.elbow, 0.5, 0.5)
    np.testing.assert_allclose(reached, 0, atol=1e-12)
    np.testing.assert_allclose(elbow, solution.elbow_point, atol=1e-12)
    batch = arm7.solve([[0, 0, 0], [0.3, 0.2, 0.1]], 0.7, 0.5, 0.5, backend=kind)  # one entry at the shoulder
    assert batch.valid.tolist() == [True, True]
    np.testing.assert_allclose(batch.shoulder[0], solution.shoulder, atol=1e-12)


#: targets, lengths: reachable, out of reach, and the extremes of floating point
EDGE_CASES = [([0, 0, 0], 0.5, 0.5), ([0, 0, 0], 0.5, 0.5 + 1e-14), ([1e-13, 0, 0], 0.5, 0.5 + 1e-14),
              ([3e199, 2e199, 5e199], 1e200, 8e199), ([3e-201, 2e-201, 5e-201], 1e-200, 8e-201),
              ([1e300, 0, 0], 1.0, 1.0), ([1, 0, 0], 1e-300, 1e-300), ([0, 0, 1e-310], 1.0, 1.0),
              ([1, 2, 3], 1e-5, 4.0), ([0, 0, 2], 1.0, 1.0), ([0, 0, -2], 1.0, 1.0), ([0.2, 0, 0], 1.0, 0.8)]


@pytest.mark.parametrize("clamp", [False, True])
@pytest.mark.parametrize("kind", BACKENDS)
def test_valid_is_true_exactly_where_every_output_is_finite(kind, clamp):
    """One check in the kernel, shared by every backend; internal errors never reach the user."""
    for wrist, d1, d2 in EDGE_CASES:
        solution = arm7.solve(wrist, 0.3, d1, d2, clamp=clamp, backend=kind)
        finite = all(np.isfinite(v).all() for v in (solution.shoulder, solution.elbow, solution.elbow_point,
                                                      solution.elbow_angle))
        assert solution.valid == finite, (wrist, d1, d2)
        if solution.valid and not clamp:  # valid means right: the arm reaches the target
            _, reached = arm7.forward(solution.shoulder, solution.elbow, d1, d2)
            np.testing.assert_allclose(reached, wrist, rtol=0, atol=1e-7 * (d1 + d2))
    far = arm7.solve([1e300, 0, 0], 0.3, 1.0, 1.0, backend=kind)
    assert not far.valid and np.isnan(far.shoulder).all()


@pytest.mark.parametrize("scale", [1e-200, 1e-5, 1e5, 1e200])
def test_the_solution_does_not_depend_on_the_unit_of_length(scale):
    wrist, phi, d1, d2 = random_reachable(20)
    reference = arm7.solve(wrist, phi, d1, d2)
    scaled = arm7.solve(wrist * scale, phi, d1 * scale, d2 * scale)
    assert scaled.valid.all()
    np.testing.assert_allclose(scaled.shoulder, reference.shoulder, atol=1e-12)
    np.testing.assert_allclose(scaled.elbow_point / scale, reference.elbow_point, atol=1e-12)


@pytest.mark.parametrize("arguments, operand", [
    (([0.3 + 1j, 0, 0.5], 0.7, 0.5, 0.5), "wrist"), (([0.3, 0, 0.5], 0.7j, 0.5, 0.5), "swivel"),
    (([0.3, 0, 0.5], 0.7, 0.5 + 0j, 0.5), "d1"), (([0.3, 0, 0.5], 0.7, 0.5, "0.5"), "d2")])
def test_complex_input_is_rejected_naming_the_operand(arguments, operand):
    with pytest.raises(ParameterError, match=f"^{operand} "):
        arm7.solve(*arguments)


def test_the_hand_orientation_is_a_non_zero_quaternion():
    wrist, phi, d1, d2 = random_reachable(3)
    hand = np.array([0.5, 0.5, 0.5, 0.5])
    _, wrist_q = arm7.solve_pose(wrist, hand, phi, d1, d2)
    _, scaled = arm7.solve_pose(wrist, 3 * hand, phi, d1, d2)  # any scale is the same orientation
    np.testing.assert_allclose(scaled, wrist_q, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(wrist_q, axis=-1), 1, atol=1e-12)
    with pytest.raises(ParameterError, match="hand"):  # a zero hand gave a zero wrist quaternion, valid
        arm7.solve_pose(wrist, np.zeros(4), phi, d1, d2)
    with pytest.raises(ParameterError, match="^hand .*complex"):
        arm7.solve_pose(wrist, hand * 1j, phi, d1, d2)
    with pytest.raises(ParameterError, match="^q .*complex"):
        arm7.euler_zyx(hand * 1j)
    assert np.isnan(arm7.euler_zyx([[np.nan] * 4, [0, 0, 0, 0]])).all()  # unsolved entries stay NaN


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_solve_writes_into_the_last_solution(backend):
    """out=: the last frame's ArmSolution is written in place (issue 17), previous= may be the same object."""
    rng = np.random.default_rng(31)
    wrist, phi = rng.normal(size=(500, 3)) * 0.4, rng.uniform(0, 6, 500)
    last = arm7.solve(wrist[::-1].copy(), phi, 0.5, 0.45, backend=backend)
    arrays = (last.shoulder, last.elbow, last.elbow_point, last.elbow_angle, last.valid)
    _ = last.shoulder_versor
    again = arm7.solve(wrist, phi, 0.5, 0.45, backend=backend, out=last, previous=last)
    fresh = arm7.solve(wrist, phi, 0.5, 0.45, backend=backend, previous=arm7.solve(wrist[::-1].copy(), phi, 0.5,
                                                                                     0.45, backend=backend))
    assert again is last and all(a is b for a, b in zip(arrays, (again.shoulder, again.elbow, again.elbow_point,
                                                                   again.elbow_angle, again.valid)))
    for name in ("shoulder", "elbow", "elbow_point", "elbow_angle", "valid"):
        np.testing.assert_array_equal(getattr(again, name), getattr(fresh, name))
    np.testing.assert_allclose(again.shoulder_versor.values[0], again.shoulder[:, 0])  # versors made again
    with pytest.raises(ParameterError, match="ArmSolution"):
        arm7.solve(wrist, phi, 0.5, 0.45, backend=backend, out=last.shoulder)
    with pytest.raises(CGAError):
        arm7.solve(wrist[:10], phi[:10], 0.5, 0.45, backend=backend, out=last)


def test_one_target_per_call_is_the_batch_answer_bit_for_bit_and_its_errors_are_kept(backend):
    """One target per call (the C kernel's entry point once it is built) gives the bits and types of the same
    target in a batch of one; what the entry point declines (NaN, a length <= 0, a list) gets the usual answer."""
    wrist, phi = RNG.normal(size=(40, 3)) * 0.45, RNG.uniform(0, 2 * np.pi, 40)
    for i in range(40):
        one, batch = arm7.solve(wrist[i], phi[i], 0.5, 0.45), arm7.solve(wrist[i:i + 1], phi[i:i + 1], 0.5, 0.45)
        same = np.array_equal if backend == "c" else lambda a, b, equal_nan: np.allclose(a, b, 0, 1e-14, equal_nan)
        for name in ("shoulder", "elbow", "elbow_point", "elbow_angle"):
            assert same(getattr(one, name), getattr(batch, name)[0], equal_nan=True)
        assert type(one.elbow_angle) is float and type(one.valid) is bool and one.valid == batch.valid[0]
    if backend == "c":
        assert arm7._ENTRIES.get(False) is not None  # (where Python's headers exist: the shortcut was taken)
    with pytest.raises(CGAError, match="wrist"):
        arm7.solve(np.array([np.nan, 0.0, 0.3]), 0.1, 0.5, 0.45)
    with pytest.raises(ParameterError, match="positive"):
        arm7.solve(np.array([0.1, 0.0, 0.3]), 0.1, -0.5, 0.45)
    listed = arm7.solve([0.1, 0.2, 0.3], 0.4, 0.5, 0.45)
    assert np.array_equal(listed.shoulder, arm7.solve(np.array([0.1, 0.2, 0.3]), 0.4, 0.5, 0.45).shoulder)
    fast = arm7.solve(np.array([0.1, 0.2, 0.3]), 0.4, 0.5, 0.45)  # a record like the general path's
    assert repr(fast).startswith("ArmSolution(shoulder=array(") and fast.shoulder_versor.isclose(listed.shoulder_versor)
    with pytest.raises(AttributeError):
        fast.valid = False  # frozen, as ever
