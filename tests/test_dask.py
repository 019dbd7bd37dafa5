"""dask arrays through the batched functions (compiler/lazy.py): lazy results chunk by chunk, equal to the
in-memory results to the last bit, on dask's local scheduler and on a LocalCluster of two worker processes
(each compiles the kernels it needs itself: no shared state but the disk cache)."""

from __future__ import annotations

import numpy as np
import pytest
from robot_models import ROBOTS

from cgalab.errors import ParameterError
from cgalab.kinematics import Chain, arm7

da = pytest.importorskip("dask.array")
distributed = pytest.importorskip("distributed")
pytest.importorskip("yourdfpy")

RNG = np.random.default_rng(23)


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as connected:
        yield connected


def arm_inputs(n=5000):
    wrist = RNG.normal(size=(n, 3)) * 0.45
    return wrist, RNG.uniform(0, 2 * np.pi, n)


def same(lazy_value, value):
    """``lazy_value`` is a dask array (not computed on the way in) whose values are ``value``'s."""
    assert hasattr(lazy_value, "dask"), type(lazy_value)
    assert np.array_equal(lazy_value.compute(), value, equal_nan=True)


def test_arm7_solve_of_dask_arrays_is_lazy_and_bit_equal():
    wrist, phi = arm_inputs()
    lazy = arm7.solve(da.from_array(wrist, chunks=(1200, 3)), da.from_array(phi, chunks=1200), 0.5, 0.45)
    assert all(hasattr(v, "dask") for v in (lazy.shoulder, lazy.elbow, lazy.elbow_point, lazy.valid))
    expected = arm7.solve(wrist, phi, 0.5, 0.45)
    for name in ("shoulder", "elbow", "elbow_point", "elbow_angle", "valid"):
        same(getattr(lazy, name), getattr(expected, name))
    with pytest.raises(ParameterError, match="in memory"):
        arm7.solve(da.from_array(wrist, chunks=1000), phi, 0.5, 0.45, strict=True)


def test_on_two_worker_processes_the_results_are_the_in_memory_ones(client):
    wrist, phi = arm_inputs()
    lazy = arm7.solve(da.from_array(wrist, chunks=(1000, 3)), da.from_array(phi, chunks=1000), 0.5, 0.45)
    shoulder, valid = client.compute([lazy.shoulder, lazy.valid], sync=True)
    expected = arm7.solve(wrist, phi, 0.5, 0.45)
    assert np.array_equal(shoulder, expected.shoulder, equal_nan=True) and np.array_equal(valid, expected.valid)
    panda = Chain.from_urdf(ROBOTS / "panda.urdf")  # the chain travels pickled, without its compiled kernels
    q = panda.random(3000, RNG)
    pose = panda.forward(da.from_array(q, chunks=(700, 7)))
    matrix, motor = client.compute([pose.matrix, pose.coefficients], sync=True)
    here = panda.forward(q)
    assert np.array_equal(matrix, here.matrix) and np.array_equal(motor, here.coefficients)
    workers = client.run(lambda: __import__("os").getpid())
    assert len(set(workers.values())) == 2


def test_chain_frames_of_a_dask_array_and_bad_requests():
    panda = Chain.from_urdf(ROBOTS / "panda.urdf")
    q = panda.random(500, RNG)
    frames = panda.frames(da.from_array(q, chunks=(200, 7)), backend="interpreted")
    same(frames.matrix, panda.frames(q, backend="interpreted").matrix)
    with pytest.raises(ParameterError, match="in memory"):
        panda.forward(da.from_array(q, chunks=100), out=panda.forward(q))


def noisy_sphere(n=120_000):
    points = RNG.normal(size=(n, 3))
    points = points / np.linalg.norm(points, axis=1, keepdims=True) * 2.5 + [1.0, -2.0, 0.5]
    return points + RNG.normal(scale=1e-3, size=points.shape)


@pytest.mark.parametrize("fit_name", ["sphere", "sphere_or_plane"])
def test_fits_of_dask_points_sum_the_chunks_accumulators(fit_name, client):
    """The moment matrices of the chunks summed as a tree (on the cluster's two workers), then one solve: the
    in-memory fit to 1e-12 relative."""
    from cgalab import fit

    points = noisy_sphere()
    fitter = getattr(fit, fit_name)
    expected = fitter(points)
    found = fitter(da.from_array(points, chunks=(25_000, 3)))  # (the client is the default scheduler here)
    assert found.kind == expected.kind == "sphere"
    np.testing.assert_allclose(found.center, expected.center, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(found.radius, expected.radius, rtol=1e-12)
    with pytest.raises(ParameterError, match="without weights"):
        fitter(da.from_array(points, chunks=25_000), weights=np.ones(len(points)))
    with pytest.raises(ParameterError, match="geometric"):
        fitter(da.from_array(points, chunks=25_000), method="geometric")


def test_jacobians_and_every_analytic_branch_of_dask_arrays():
    puma = Chain.from_urdf(ROBOTS / "puma560.urdf")
    q = puma.random(2000, RNG)
    lazy_q = da.from_array(q, chunks=(600, 6))
    same(puma.jacobian(lazy_q, frame="local", backend="interpreted"), puma.jacobian(q, frame="local",
                                                                                   backend="interpreted"))
    targets = puma.forward(q, backend="interpreted").matrix
    found = puma.solve_all(da.from_array(targets, chunks=(600, 4, 4)), backend="interpreted")
    expected = puma.solve_all(targets, backend="interpreted")
    for name in ("q", "reachable", "valid"):
        same(getattr(found, name), getattr(expected, name))
    iiwa = Chain.from_urdf(ROBOTS / "iiwa14.urdf")
    q = iiwa.random(1000, RNG)
    phi = iiwa.swivel(q)
    found = iiwa.solve_all(da.from_array(iiwa.forward(q).matrix, chunks=(300, 4, 4)), da.from_array(phi, chunks=300))
    same(found.q, iiwa.solve_all(iiwa.forward(q).matrix, phi).q)


def test_a_worker_killed_mid_computation_is_retried_and_the_result_is_right(client):
    """One of the two worker processes exits while the tasks run; its nanny starts another, which loads the
    kernels from its disk cache, and Dask runs the lost tasks again."""
    import os
    import signal
    import time

    wrist, phi = arm_inputs(60_000)
    lazy = arm7.solve(da.from_array(wrist, chunks=(500, 3)), da.from_array(phi, chunks=500), 0.5, 0.45)
    future = client.compute(lazy.shoulder)
    victim = sorted(client.scheduler_info()["workers"])[0]
    pid = client.run(os.getpid, workers=[victim])[victim]
    deadline = time.monotonic() + 30
    while not client.processing()[victim] and time.monotonic() < deadline:  # until it holds tasks
        time.sleep(0.005)
    os.kill(pid, signal.SIGKILL)  # (the worker processes run on this machine)
    result = future.result(timeout=120)
    assert np.array_equal(result, arm7.solve(wrist, phi, 0.5, 0.45).shoulder, equal_nan=True)
    client.wait_for_workers(2, timeout=60)
    assert victim not in client.scheduler_info()["workers"]  # it was replaced by a new worker


def test_cga_constructors_down_and_dissect_of_dask_arrays_are_lazy_multivectors_bit_equal():
    """Each constructor of dask coordinates (or of lazy multivectors) is a MultiVector whose values are a dask
    array, of the in-memory result's blades and form; computed, the in-memory coefficients to the last bit (5000
    entries: the compiled kernels, as in memory)."""
    from cgalab import cga

    n = 5000
    x, y, z, u = (RNG.normal(size=(n, 3)) for _ in range(4))
    r = RNG.uniform(0.5, 2.0, n)
    lazy_x, lazy_y, lazy_z, lazy_u = (da.from_array(a, chunks=(1500, 3)) for a in (x, y, z, u))
    lazy_r = da.from_array(r, chunks=1500)
    cases = [
        (cga.point, (lazy_x,), (x,)), (cga.sphere, (lazy_x, lazy_r), (x, r)), (cga.plane, (lazy_x, lazy_r), (x, r)),
        (cga.sphere_through, (lazy_x, lazy_y, lazy_z, lazy_u), (x, y, z, u)),
        (cga.plane_through, (lazy_x, y, lazy_z), (x, y, z)), (cga.circle_through, (lazy_x, lazy_y, z), (x, y, z)),
        (cga.line_through, (lazy_x, [1.0, 2.0, 3.0]), (x, [1.0, 2.0, 3.0])),
        (cga.point_pair_of, (lazy_x, lazy_y), (x, y)),
        (cga.circle, (cga.sphere(lazy_x, lazy_r), cga.sphere(lazy_y, 1.5)), (cga.sphere(x, r), cga.sphere(y, 1.5))),
        (cga.line, (cga.plane(lazy_x, 1.0), cga.plane(lazy_y, lazy_r)), (cga.plane(x, 1.0), cga.plane(y, r))),
        (cga.point_pair, tuple(cga.sphere(a, 3.0) for a in (lazy_x, lazy_y, lazy_z)),
         tuple(cga.sphere(a, 3.0) for a in (x, y, z))),
        (cga.standard, (cga.circle_through(lazy_x, lazy_y, lazy_z),), (cga.circle_through(x, y, z),)),
    ]
    for fn, lazy_args, args in cases:
        found, expected = fn(*lazy_args), fn(*args)
        assert hasattr(found.values, "dask") and found.batch_shape == (n,), fn.__name__
        assert found.blades == expected.blades and found.form == expected.form, fn.__name__
        assert np.array_equal(cga.compute(found).values, expected.values, equal_nan=True), fn.__name__
    same(cga.down(cga.sphere(lazy_x, lazy_r)), cga.down(cga.sphere(x, r)))
    first, second = cga.dissect(cga.point_pair_of(lazy_x, lazy_y))
    first, second = cga.compute((first, second))
    expected = cga.dissect(cga.point_pair_of(x, y))
    assert np.array_equal(first.values, expected[0].values) and np.array_equal(second.values, expected[1].values)


def test_classify_of_a_lazy_multivector_gives_dask_fields_of_the_in_memory_values():
    """Every parameter of the grade is a dask array, the in-memory one (NaN where that is None); bad requests
    fail before anything runs, a degenerate entry at compute time, with the in-memory error."""
    from cgalab import cga
    from cgalab.errors import DegenerateError, GradeError

    x, y, z = (RNG.normal(size=(3000, 3)) for _ in range(3))
    lazy_x = da.from_array(x, chunks=(1000, 3))
    for lazy_blade, blade in ((cga.circle_through(lazy_x, y, z), cga.circle_through(x, y, z)),
                              (cga.point_pair_of(lazy_x, y), cga.point_pair_of(x, y))):
        found, expected = cga.classify(lazy_blade), cga.classify(blade)
        assert hasattr(found.kind, "dask") and hasattr(found.center, "dask")
        computed = cga.compute(found)
        assert np.array_equal(computed.kind, expected.kind) and np.array_equal(computed.real, expected.real)
        for name in ("center", "radius", "radius_squared", "normal", "direction", "points", "moment", "support"):
            value = getattr(expected, name)
            if value is not None:
                assert np.array_equal(getattr(computed, name), value, equal_nan=True), name
            elif getattr(computed, name) is not None:
                assert np.all(np.isnan(getattr(computed, name))), name
        if expected.axis is not None:
            assert np.array_equal(computed.axis.values, expected.axis.values)
    with pytest.raises(GradeError, match="one grade"):
        cga.classify(cga.point(lazy_x) + cga.point_pair_of(lazy_x, y))
    coincident = cga.line_through(lazy_x, x)  # built lazily; the check runs with the chunks
    with pytest.raises(DegenerateError, match="coincide"):
        cga.compute(coincident)


def test_lazy_entities_on_two_worker_processes(client):
    """The chunk tasks (a multivector's algebra and blade set travel pickled) run on the cluster's workers."""
    from cgalab import cga

    x, y, z = (RNG.normal(size=(3000, 3)) for _ in range(3))
    lazy_x = da.from_array(x, chunks=(700, 3))
    circle = cga.circle_through(lazy_x, y, z)
    values, center = client.compute([circle.values, cga.classify(circle).center], sync=True)
    assert np.array_equal(values, cga.circle_through(x, y, z).values)
    assert np.array_equal(center, cga.classify(cga.circle_through(x, y, z)).center)


def test_numeric_chain_solve_of_dask_targets_is_the_in_memory_solve_whatever_the_chunks(client):
    """Each chunk solved on a worker with its entries' indices, which key the random restarts: bit-equal to the
    in-memory solve for two chunkings (targets as matrices, a lazy Pose, and a (position, quaternion) tuple)."""
    panda = Chain.from_urdf(ROBOTS / "panda.urdf")
    q = panda.random(90, RNG)
    pose = panda.forward(q)
    targets = pose.matrix.copy()
    targets[:3, :3, 3] *= 4.0  # out of reach: these use all their restarts
    expected = panda.solve(targets, rng=9, seeds=2, max_iterations=30)
    for chunks, scheduler in ((40, client), (64, "threads")):  # (a task on a worker traces the chain's kernels)
        found = panda.solve(da.from_array(targets, chunks=(chunks, 4, 4)), rng=9, seeds=2, max_iterations=30)
        assert hasattr(found.q, "dask")
        computed = da.compute(found.q, found.success, found.iterations, found.position_error, scheduler=scheduler)
        for value, name in zip(computed, ("q", "success", "iterations", "position_error")):
            assert np.array_equal(value, getattr(expected, name)), (chunks, name)
    lazy_pose = panda.forward(da.from_array(q[3:23], chunks=(7, 7)))
    found = panda.solve(lazy_pose, rng=2).q.compute(scheduler="threads")
    assert np.array_equal(found, panda.solve(panda.forward(q[3:23]), rng=2).q)
    pair = (da.from_array(pose.position[3:23], chunks=(7, 3)), pose.quaternion[3:23])
    found = panda.solve(pair, q0=q[0], rng=2).q.compute(scheduler="threads")
    assert np.array_equal(found, panda.solve((pose.position[3:23], pose.quaternion[3:23]), q0=q[0], rng=2).q)
    from cgalab.errors import BatchShapeError

    with pytest.raises(BatchShapeError, match=r"\(\.\.\., 4, 4\)"):
        panda.solve(da.from_array(targets[:, :3, :3], chunks=50))
    with pytest.raises(BatchShapeError, match="q0"):
        panda.solve(da.from_array(targets, chunks=50), q0=np.zeros(6))


def test_circle_fit_of_dask_points_is_tree_sums_then_one_solve(client):
    """The plane, the in-plane frame and the accumulator as tree sums over the chunks (on the two workers): the
    in-memory circle to 1e-12 relative, for the algebraic methods; weights and 'geometric' refused."""
    from cgalab import fit

    t = RNG.uniform(0, 2 * np.pi, 60_000)
    normal = np.array([1.0, 2.0, 2.0]) / 3
    u = np.cross(normal, [1.0, 0, 0])
    u /= np.linalg.norm(u)
    v = np.cross(normal, u)
    points = [3.0, -1.0, 2.0] + 1.7 * (np.cos(t)[:, None] * u + np.sin(t)[:, None] * v)
    points += RNG.normal(scale=1e-3, size=points.shape)
    lazy_points = da.from_array(points, chunks=(16_000, 3))
    for method in ("pratt", "thesis-linear"):
        expected, found = fit.circle(points, method=method), fit.circle(lazy_points, method=method)
        assert found.kind == "circle"
        np.testing.assert_allclose(found.center, expected.center, rtol=1e-12)
        np.testing.assert_allclose(found.radius, expected.radius, rtol=1e-12)
        np.testing.assert_allclose(found.normal, expected.normal, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(found.vector.values, expected.vector.values, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(found.residuals.compute(), expected.residuals, rtol=1e-9, atol=1e-12)
    with pytest.raises(ParameterError, match="without weights"):
        fit.circle(lazy_points, weights=np.ones(len(points)))
    with pytest.raises(ParameterError, match="geometric"):
        fit.circle(lazy_points, method="geometric")


@pytest.mark.parametrize("model", ["sphere", "plane"])
def test_ransac_of_dask_points_chooses_the_in_memory_sample_whatever_the_chunks(model, client):
    """Samples drawn by global index and gathered from their chunks, each round scored chunk by chunk on the
    workers: the same inliers as in memory for two chunkings, the refit to 1e-12."""
    import dask

    from cgalab import fit

    n = 8000
    if model == "sphere":
        points = RNG.normal(size=(n, 3))
        points = points / np.linalg.norm(points, axis=1, keepdims=True) * 2.0 + [1.0, 2.0, 3.0]
    else:
        points = RNG.normal(size=(n, 3))
        points[:, 2] = 0.5 * points[:, 0] + 1.0
    points += RNG.normal(scale=1e-3, size=points.shape)
    points[:2800] = RNG.uniform(-3, 6, size=(2800, 3))  # 35 % outliers
    expected = fit.ransac(points, model, threshold=0.02, rng=5)
    for chunks in (2500, 3333):  # the first on the cluster's workers, the second on threads (faster rounds)
        if chunks == 2500:
            found = fit.ransac(da.from_array(points, chunks=(chunks, 3)), model, threshold=0.02, rng=5)
        else:
            with dask.config.set(scheduler="threads"):
                found = fit.ransac(da.from_array(points, chunks=(chunks, 3)), model, threshold=0.02, rng=5)
        assert found.kind == expected.kind == model
        assert np.array_equal(found.inliers.compute(), expected.inliers)
        for name in ("center", "radius", "normal", "distance"):
            np.testing.assert_allclose(getattr(found, name), getattr(expected, name), rtol=1e-12, atol=1e-12)
    with pytest.raises(ParameterError, match="geometric"):
        fit.ransac(da.from_array(points, chunks=(2500, 3)), model, method="geometric")


def test_inputs_with_entries_of_different_sizes_and_a_chain_unpickled_twice():
    """map_entries names each input's entry axes apart (a (3,) and a (4,) entry are not one axis); a chain pickled
    twice (as every task of a graph carries it) unpickles to one object, whose kernels a worker builds once."""
    import pickle

    from cgalab.compiler import lazy

    def joined(p, q):
        return [np.concatenate([p, q], axis=-1)]

    p, q = RNG.normal(size=(50, 3)), RNG.normal(size=(50, 4))
    (lazy_joined,) = lazy.map_entries(joined, [da.from_array(p, chunks=(16, 3)), q], [1, 1], [((7,), "f")])
    assert np.array_equal(lazy_joined.compute(), np.concatenate([p, q], axis=-1))
    panda = Chain.from_urdf(ROBOTS / "panda.urdf")
    first, second = pickle.loads(pickle.dumps(panda)), pickle.loads(pickle.dumps(panda))
    assert first is second and first is not panda and np.array_equal(first.origins, panda.origins)
    first.forward(panda.random(5000, RNG), backend="c")
    assert second._kernels  # the kernel built for one task serves the next


def test_a_dask_sphere_fit_reads_each_chunk_once_even_when_the_chunks_lie_far_apart():
    """One pass, no sample (a sample would decode most chunks of a compressed store): each chunk's B about its own
    centroid, moved exactly to the common centroid up the tree; points sorted along x, so that no chunk's centroid
    is near the data's, still give the in-memory fit."""
    from cgalab import fit

    directions = RNG.normal(size=(30000, 3))
    points = directions / np.linalg.norm(directions, axis=1, keepdims=True) * 7.25 + [100.0, -3.0, 2.0]
    points = points[np.argsort(points[:, 0])] + RNG.normal(scale=0.01, size=points.shape)
    reads = []

    def counted(block, block_info=None):
        reads.append(block_info[0]["chunk-location"])
        return block

    import dask

    lazy = da.from_array(points, chunks=(4000, 3)).map_blocks(counted, dtype=float)
    with dask.config.set(scheduler="threads"):  # (in this process, whatever client an earlier test made)
        found = fit.sphere(lazy)
    expected = fit.sphere(points)
    assert sorted(reads) == [(k, 0) for k in range(8)]  # every chunk once
    assert np.allclose(found.center, expected.center, rtol=1e-12, atol=0)
    assert abs(found.radius - expected.radius) <= 1e-12 * expected.radius


def test_a_worker_without_a_c_compiler_runs_numpys_kernels(client):
    """The client resolves backend="auto" to "c" for the whole batch; a worker that has no compiler (CC names no
    program there) runs the chunk on the NumPy backend instead of failing, with the same results to rounding."""
    import os

    from cgalab import cga
    from cgalab.compiler import jit

    def set_compiler(value):  # (a closure travels by value: the worker's own os.environ is changed)
        if value is None:
            os.environ.pop("CC", None)
        else:
            os.environ["CC"] = value

    client.run(set_compiler, "no-such-c-compiler-for-cgalab")
    try:
        assert all(found is None for found in client.run(jit.find_compiler).values())
        x = RNG.normal(size=(9000, 3))
        lazy_points = cga.point(da.from_array(x, chunks=(3000, 3)))
        computed = client.compute(lazy_points.values, sync=True)
        assert np.allclose(computed, cga.point(x).values, rtol=1e-14, atol=1e-14)
    finally:
        client.run(set_compiler, None)
