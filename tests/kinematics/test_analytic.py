"""Analytic IK (kinematics/analytic.py, families.py, swivel.py): the families read from the joint lines, every
branch against forward kinematics on the test robots and on perturbed chains of each family, singular poses,
the closed-form swivel intervals against a dense brute force, and the numeric solver seeded by a branch."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from robot_models import ROBOTS

from cgalab.errors import BatchShapeError, ParameterError
from cgalab.kinematics import Chain, analytic

pytest.importorskip("yourdfpy")

HALF_PI = np.pi / 2


def puma_like(rng):
    """PUMA 560's DH table (CONVENTIONS.md) with perturbed link lengths and offsets: a spherical wrist."""
    a = np.array([0, 0.4318, 0.0203, 0, 0, 0]) * rng.uniform(0.7, 1.3, 6) + [rng.uniform(0, 0.1), 0, 0, 0, 0, 0]
    d = np.array([0.3, 0, 0.15005, 0.4318, 0, 0.08]) * rng.uniform(0.7, 1.3, 6)
    alpha = [HALF_PI, 0, -HALF_PI, HALF_PI, -HALF_PI, 0]
    return Chain.from_dh(np.column_stack([a, alpha, d, rng.uniform(-1, 1, 6)]))


def ur_like(rng):
    """UR5's DH table with perturbed lengths and joint offsets."""
    d = np.array([0.089159, 0, 0, 0.10915, 0.09465, 0.0823]) * rng.uniform(0.7, 1.3, 6)
    a = np.array([0, -0.425, -0.39225, 0, 0, 0]) * rng.uniform(0.7, 1.3, 6)
    alpha = [HALF_PI, 0, 0, HALF_PI, -HALF_PI, 0]
    return Chain.from_dh(np.column_stack([a, alpha, d, rng.uniform(-1, 1, 6)]))


def srs_like(rng):
    """An iiwa-type arm by DH with perturbed lengths (base, upper arm, forearm, flange) and joint offsets."""
    d = np.array([0.36, 0, 0.42, 0, 0.40, 0, 0.126]) * rng.uniform(0.7, 1.3, 7)
    alpha = [-HALF_PI, HALF_PI, HALF_PI, -HALF_PI, -HALF_PI, HALF_PI, 0]
    return Chain.from_dh(np.column_stack([np.zeros(7), alpha, d, rng.uniform(-1, 1, 7)]))


@pytest.fixture(scope="module")
def robots():
    return {name: Chain.from_urdf(str(ROBOTS / f"{name}.urdf")) for name in ("iiwa14", "puma560", "ur5", "panda")}


CASES = {"iiwa14": "srs", "puma560": "spherical_wrist", "ur5": "ur", "srs_like": "srs",
         "puma_like": "spherical_wrist", "ur_like": "ur"}
MAKERS = {"srs_like": srs_like, "puma_like": puma_like, "ur_like": ur_like}


def chain_of(name, robots):
    return robots[name] if name in robots else MAKERS[name](np.random.default_rng(sorted(CASES).index(name)))


def test_the_family_is_read_from_the_joint_lines(robots):
    assert {name: chain_of(name, robots).family for name in CASES} == CASES
    assert robots["panda"].family is None  # an offset elbow and no spherical wrist
    rows = np.array([(0, HALF_PI, 0.3, 0), (0.4, 0, 0, 0), (0, HALF_PI, 0, 0), (0, -HALF_PI, 0.4, 0),
                     (0, HALF_PI, 0, 0), (0, 0, 0.1, 0)])
    assert Chain.from_dh(rows).family == "spherical_wrist"
    rows[4, 2] = 0.05  # joint 5's line no longer meets joint 4's at the wrist centre
    assert Chain.from_dh(rows).family is None
    rows[4, 2] = 1e-12  # within the tolerance of 1e-9 of the arm's size
    assert Chain.from_dh(rows).family == "spherical_wrist"
    with pytest.raises(analytic.NotAnalyticError, match="belongs to none of the analytic families"):
        robots["panda"].solve_all(np.eye(4))
    assert issubclass(analytic.NotAnalyticError, ValueError)


def residual(chain, solution, target):
    """Each branch's largest matrix-entry difference to the target, translations in units of the arm's size."""
    n = target.shape[0]
    q = np.where(solution.reachable[..., None], solution.q, 0.0)
    reached = chain.forward(q.reshape(-1, chain.dof), backend="interpreted").matrix.reshape(n, 8, 4, 4)
    scale = analytic.solvable(chain).scale
    difference = np.abs(reached - target.matrix[:, None])
    difference[..., :3, 3] /= scale
    return np.where(solution.reachable, difference.max(axis=(-1, -2)), 0.0)


def angle_distance(a, b):
    return np.abs(np.mod(a - b + np.pi, 2 * np.pi) - np.pi).max(axis=-1)


@pytest.mark.parametrize("name", sorted(CASES))
def test_every_reachable_branch_reaches_the_pose_and_q_is_one_of_them(robots, name):
    """10^4 configurations within the limits: the test robots through the compiled kernel (a batch of 10^4
    compiles), the perturbed chains interpreted: every reachable branch within 1e-12 of the arm's size (measured:
    1e-14; before the wrists' middle angles were read from cross and dot products, 2e-11 next to singular
    poses)."""
    chain = chain_of(name, robots)
    q = chain.random(10_000, np.random.default_rng(11))
    target = chain.forward(q, backend="interpreted")
    swivel = chain.swivel(q) if chain.family == "srs" else None
    solution = chain.solve_all(target, swivel, backend="auto" if name in robots else "interpreted")
    assert solution.q.shape == (10_000, 8, chain.dof) and solution.valid.shape == (10_000, 8)
    assert not np.isnan(solution.q[solution.reachable]).any()
    assert np.isnan(solution.q[~solution.reachable]).all()
    assert not (solution.valid & ~solution.reachable).any()
    error = residual(chain, solution, target)
    assert error.max() <= 1e-12
    distance = angle_distance(solution.q, q[:, None])
    nearest = np.nanargmin(distance, axis=1)
    assert np.nanmin(distance, axis=1).max() <= 1e-8  # q itself is a branch (modulo 2 pi)
    assert np.take_along_axis(solution.valid, nearest[:, None], axis=1).all()  # ... and a valid one
    # generic poses: the reachable branches are distinct (the iiwa and the PUMA reach all 8 here)
    pairs = [(i, j) for i in range(8) for j in range(i + 1, 8)]
    both = np.stack([solution.reachable[:, i] & solution.reachable[:, j] for i, j in pairs], axis=1)
    apart = np.stack([angle_distance(solution.q[:, i], solution.q[:, j]) for i, j in pairs], axis=1)
    assert np.mean(np.all(~both | (apart > 1e-6), axis=1)) >= 0.999
    if name in ("iiwa14", "puma560"):  # (a UR's, or an offset shoulder's, other side often leaves the elbow out of
        assert np.mean(solution.reachable.all(axis=1)) >= 0.99


@pytest.mark.parametrize("name", ["iiwa14", "puma560", "ur5"])
def test_the_compiled_kernel_computes_the_interpreted_branches(robots, name):
    chain = robots[name]
    q = chain.random(300, np.random.default_rng(3))
    target = chain.forward(q, backend="interpreted")
    swivel = np.random.default_rng(4).uniform(0, 2 * np.pi, 300) if chain.family == "srs" else None
    compiled = chain.solve_all(target, swivel, backend="c")
    interpreted = chain.solve_all(target, swivel, backend="interpreted")
    assert (compiled.reachable == interpreted.reachable).all() and (compiled.valid == interpreted.valid).all()
    np.testing.assert_allclose(compiled.q, interpreted.q, atol=1e-8, rtol=0)
    one = chain.solve_all(target.matrix[7], None if swivel is None else swivel[7], backend="c")
    np.testing.assert_allclose(one.q, compiled.q[7], atol=1e-12, rtol=0)


SINGULAR = {
    "iiwa14": np.zeros(7),  # stretched up: the wrist centre on line 1, the elbow straight, axes 5 and 7 aligned
    "puma560": np.array([0.3, -0.4, 0.2, 0.7, 0.0, -0.5]),  # the wrist singularity q5 = 0
    "ur5": np.array([0.3, -1.0, 0.8, -0.4, 0.0, 0.6]),  # q5 = 0: axes 4 and 6 parallel
}


@pytest.mark.parametrize("name", sorted(SINGULAR))
def test_singular_poses_have_finite_documented_branches(robots, name):
    chain, q = robots[name], SINGULAR[name]
    target = chain.forward(q[None], backend="interpreted")
    swivel = np.zeros(1) if chain.family == "srs" else None
    solution = chain.solve_all(target, swivel, backend="interpreted")
    assert solution.reachable[0].any()
    assert np.isfinite(solution.q[solution.reachable]).all()
    assert residual(chain, solution, target).max() <= 1e-12
    # (at an exactly singular pose the split between the aligned joints follows the rounding: analytic.py)


def test_targets_out_of_reach_have_no_branch(robots):
    chain = robots["puma560"]
    far = np.eye(4)
    far[:3, 3] = [3.0, 0.0, 0.5]
    solution = chain.solve_all(far, backend="interpreted")
    assert not solution.reachable.any() and not solution.valid.any() and np.isnan(solution.q).all()


def inside(intervals, phi):
    found = np.zeros(phi.shape, bool)
    for start, end in intervals:
        found |= ((phi >= start) & (phi <= end)) if start <= end else ((phi >= start) | (phi <= end))
    return found


def near_boundary(intervals, phi, within=1e-7):
    found = np.zeros(phi.shape, bool)
    for start, end in intervals:
        for b in (start, end):
            found |= np.abs(np.mod(phi - b + np.pi, 2 * np.pi) - np.pi) < within
    return found


def brute_force(chain, target, samples=100_000):
    phi = np.linspace(0, 2 * np.pi, samples, endpoint=False)
    batch = (np.broadcast_to(target.position, (samples, 3)), np.broadcast_to(target.quaternion, (samples, 4)))
    return phi, chain.solve_all(batch, swivel=phi, backend="c").valid


def test_swivel_intervals_match_a_dense_brute_force(robots):
    chain = robots["iiwa14"]
    for q in chain.random(3, np.random.default_rng(8)):
        target = chain.forward(q, backend="interpreted")
        intervals = chain.swivel_intervals(target)
        assert len(intervals) == 8
        phi, valid = brute_force(chain, target)
        for k in range(8):
            agree = (inside(intervals[k], phi) == valid[:, k]) | near_boundary(intervals[k], phi)
            assert agree.all(), (k, intervals[k])
        swivel = chain.swivel(q)
        branch = int(np.nanargmin(angle_distance(chain.solve_all(target, swivel).q, q)))
        assert inside(intervals[branch], np.array([swivel]))[0]  # q's own swivel is feasible for its branch


def test_an_interval_narrower_than_a_milliradian_is_found_exactly(robots):
    """Joint 2's lower limit just below its largest value over the swivel circle leaves a feasible interval of
    a few 1e-4 rad (a grid of 720 steps would miss it); its ends are where q2 equals the limit."""
    iiwa = robots["iiwa14"]
    target = iiwa.forward(np.array([0.4, 0.9, -0.3, 1.1, 0.6, -0.8, 0.2]), backend="interpreted")
    free = np.tile([-4.0, 4.0], (7, 1))  # beyond +-pi: every other joint value is inside
    loose = dataclasses.replace(iiwa, position_limits=free, _kernels={})
    phi, _ = brute_force(loose, target, 20_000)
    q2 = loose.solve_all((np.broadcast_to(target.position, (20_000, 3)),
                          np.broadcast_to(target.quaternion, (20_000, 4))), swivel=phi).q[:, 0, 1]
    limits = free.copy()
    limits[1, 0] = np.nanmax(q2) - 2e-8
    narrow = dataclasses.replace(iiwa, position_limits=limits, _kernels={})
    intervals = narrow.swivel_intervals(target)[0]
    assert len(intervals) == 1
    start, end = intervals[0]
    assert 0 < np.mod(end - start, 2 * np.pi) < 1e-3
    ends = narrow.solve_all((np.broadcast_to(target.position, (2, 3)), np.broadcast_to(target.quaternion, (2, 4))),
                            swivel=np.array([start, end]), backend="interpreted").q[:, 0, 1]
    np.testing.assert_allclose(ends, limits[1, 0], atol=1e-9)
    phi, valid = brute_force(narrow, target)
    agree = (inside(intervals, phi) == valid[:, 0]) | near_boundary(intervals, phi)
    assert agree.all() and valid[:, 0].any()


@pytest.mark.parametrize("name", ["iiwa14", "puma560", "ur5"])
def test_the_numeric_solver_seeded_by_the_best_branch_converges_at_once(robots, name):
    chain = robots[name]
    q = chain.random(50, np.random.default_rng(6))
    target = chain.forward(q, backend="interpreted")
    swivel = chain.swivel(q) if chain.family == "srs" else None
    seed = chain.solve_all(target, swivel, backend="interpreted").best(q + 0.01)
    result = chain.solve(target, q0=seed, backend="interpreted")
    assert result.success.all() and (result.iterations <= 2).all()


def test_bad_requests_are_named(robots):
    iiwa, puma = robots["iiwa14"], robots["puma560"]
    with pytest.raises(ParameterError, match="swivel angle is for 'srs' chains"):
        puma.solve_all(np.eye(4), swivel=0.3)
    with pytest.raises(ParameterError, match="finite"):
        iiwa.solve_all(np.eye(4), swivel=np.nan)
    with pytest.raises(BatchShapeError, match="one pose"):
        iiwa.swivel_intervals(np.broadcast_to(np.eye(4), (2, 4, 4)))
    with pytest.raises(analytic.NotAnalyticError, match="'srs' chains"):
        puma.elbow_circle(np.eye(4))
    with pytest.raises(BatchShapeError):
        iiwa.solve_all(np.eye(3))
    stretched = np.diag([1.0, 1.0, 2.0, 1.0])  # no rotation: every analytic call says so, none reads it as a pose
    for call in (iiwa.solve_all, iiwa.elbow_circle, iiwa.swivel_intervals):
        with pytest.raises(ParameterError, match="not a rigid motion"):
            call(stretched)


@pytest.mark.parametrize("backend", ["interpreted", "c"])
def test_a_configuration_at_its_limits_is_a_valid_branch(robots, backend):
    """A joint at a limit comes back a rounding past it: it is read as at the limit (within 1e-9), not moved by
    2 pi to the other side (q2 = 2.0943951 had become -4.1887902, an invalid branch)."""
    chain = robots["iiwa14"]
    q = np.array([[0.3, 0.0, 0.2, 1.0, 0.1, 0.5, 0.0]] * 2)
    q[0, 1], q[0, 3] = chain.limits[1, 1], chain.limits[3, 0]
    q[1, 1], q[1, 5] = chain.limits[1, 0], chain.limits[5, 1]
    solution = chain.solve_all(chain.forward(q, backend="interpreted"), chain.swivel(q), backend=backend)
    nearest = np.nanargmin(angle_distance(solution.q, q[:, None]), axis=1)
    assert solution.valid[np.arange(2), nearest].all()
    found = solution.q[np.arange(2), nearest]
    assert np.all((found >= chain.limits[:, 0]) & (found <= chain.limits[:, 1]))


def test_targets_that_are_no_rigid_motions_are_refused(robots):
    puma = robots["puma560"]
    for bad in (np.diag([1.0, 1.0, 2.0, 1.0]), np.diag([1.0, -1.0, 1.0, 1.0]), np.full((4, 4), np.nan)):
        for backend in ("interpreted", "c"):
            with pytest.raises(ParameterError, match="not a rigid motion|non-finite"):
                puma.solve_all(np.stack([np.eye(4), bad]), backend=backend)


def test_arm7_is_the_srs_solver_on_the_human_arm_chain():
    """arm7.solve_pose (the thesis's ch. 7, quaternions) and solve_all on Chain.human_arm (joint angles) are one
    construction: every branch's elbow is arm7's elbow point, the branches with elbow angle -theta4 (e = 0) have
    R1 R2 R3 = Qs and R5 R6 R7 = Qw, at the same swivel angles."""
    from cgalab.cga import quaternion, to_matrix
    from cgalab.kinematics import arm7

    d1, d2, n = 0.5, 0.45, 50
    rng = np.random.default_rng(21)
    wrist = rng.normal(size=(n, 3))
    wrist *= (rng.uniform(0.1, 0.9, n) / np.linalg.norm(wrist, axis=1))[:, None]
    hand = rng.normal(size=(n, 4))
    hand /= np.linalg.norm(hand, axis=1, keepdims=True)
    phi = rng.uniform(0, 2 * np.pi, n)
    arm, wrist_q = arm7.solve_pose(wrist, hand, phi, d1, d2, backend="interpreted")
    human = Chain.human_arm(d1, d2)
    assert human.family == "srs"
    solution = human.solve_all((wrist, hand), swivel=phi, backend="interpreted")
    assert solution.reachable.all()
    frames = human.frames(solution.q.reshape(-1, 7), backend="interpreted").matrix.reshape(n, 8, 8, 4, 4)
    np.testing.assert_allclose(frames[:, :, 3, :3, 3], np.broadcast_to(arm.elbow_point[:, None], (n, 8, 3)),
                               atol=1e-14)
    elbow_down = [k for k in range(8) if (k // 2) % 2 == 0]
    np.testing.assert_allclose(solution.q[:, elbow_down, 3], -np.broadcast_to(arm.elbow_angle[:, None], (n, 4)),
                               atol=1e-12)
    shoulder, wrist_rotation = to_matrix(quaternion(arm.shoulder)), to_matrix(quaternion(wrist_q))
    for k in elbow_down:
        np.testing.assert_allclose(frames[:, k, 2, :3, :3], shoulder, atol=1e-12)
        relative = np.swapaxes(frames[:, k, 3, :3, :3], -1, -2) @ frames[:, k, 6, :3, :3]
        np.testing.assert_allclose(relative, wrist_rotation, atol=1e-12)


@pytest.mark.parametrize("backend", ["c", "interpreted"])
def test_solve_all_writes_into_an_earlier_result(backend):
    """out=: the C kernel writes q, reachable and valid into an earlier AnalyticIK's arrays (call_into), the
    interpreted path copies; equal to a fresh call; a wrong shape, dtype or type is named, nothing written."""
    iiwa = Chain.from_urdf(ROBOTS / "iiwa14.urdf")
    rng = np.random.default_rng(31)
    q = iiwa.random(200, rng)
    targets, phi = iiwa.forward(q).matrix, iiwa.swivel(q)
    earlier = analytic.solve_all(iiwa, targets[::-1].copy(), phi[::-1].copy(), backend)
    arrays = (earlier.q, earlier.reachable, earlier.valid)
    found = analytic.solve_all(iiwa, targets, phi, backend, out=earlier)
    fresh = analytic.solve_all(iiwa, targets, phi, backend)
    assert all(a is b for a, b in zip((found.q, found.reachable, found.valid), arrays))
    assert np.array_equal(found.q, fresh.q, equal_nan=True) and np.array_equal(found.valid, fresh.valid)
    assert np.array_equal(found.reachable, fresh.reachable) and found.swivel is phi
    before = earlier.q.copy()
    with pytest.raises(BatchShapeError, match=r"q: output 0 must have shape \(20, 8, 7\)"):
        analytic.solve_all(iiwa, targets[:20], phi[:20], backend, out=earlier)
    bad = analytic.AnalyticIK(earlier.q, earlier.reachable.astype(float), earlier.valid, phi, "srs")
    with pytest.raises(BatchShapeError, match="reachable must be a writable bool array"):
        analytic.solve_all(iiwa, targets, phi, backend, out=bad)
    with pytest.raises(ParameterError, match="AnalyticIK"):
        analytic.solve_all(iiwa, targets, phi, backend, out=earlier.q)
    assert np.array_equal(earlier.q, before, equal_nan=True)
