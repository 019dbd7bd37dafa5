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
