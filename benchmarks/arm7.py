"""7-DOF arm IK benchmark (issue 5): cgalab's interpreted CGA solve against the conventional NumPy baseline.

Solves per second for one target at a time and for a batch of 10**6 targets, same inputs, results checked
against each other first. (The same algorithm written with clifford and kingdon, the C baseline and the
compiled cgalab path are still to come: see the issue notes.)

Run: ``.venv/bin/python benchmarks/arm7.py [--quick]``.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time
from importlib.metadata import version

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from baselines import arm7_numpy  # noqa: E402
from engine import cpu_name  # noqa: E402


def median_time(fn, runs: int) -> float:
    fn()
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    from cgalab.kinematics import arm7

    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="a 10**5 batch (smoke test)")
    args = parser.parse_args()
    n = 10**5 if args.quick else 10**6
    runs = 3 if args.quick else 5
    rng = np.random.default_rng(1)
    d1, d2 = 1.0, 0.8
    direction = rng.standard_normal((n, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    wrist = direction * rng.uniform(0.25, 1.75, n)[:, None]
    phi = rng.uniform(0, 2 * np.pi, n)
    ours = arm7.solve(wrist[:1000], phi[:1000], d1, d2)
    theirs = arm7_numpy.solve(wrist[:1000], phi[:1000], d1, d2)
    assert np.allclose(ours.elbow_point, theirs[2], atol=1e-12)

    singles = 200
    cga_single = median_time(lambda: [arm7.solve(wrist[i], phi[i], d1, d2) for i in range(singles)], runs) / singles
    np_single = median_time(lambda: [arm7_numpy.solve(wrist[i], phi[i], d1, d2) for i in range(singles)],
                            runs) / singles
    cga_batch = median_time(lambda: arm7.solve(wrist, phi, d1, d2), runs) / n
    np_batch = median_time(lambda: arm7_numpy.solve(wrist, phi, d1, d2), runs) / n

    print(f"machine: {platform.machine()} {cpu_name()}, {platform.system()} {platform.release()}")
    print(f"python {platform.python_version()}, numpy {np.__version__}, cgalab {version('cgalab')}")
    print(f"medians of {runs} runs; ratio = cgalab / numpy baseline (time per solve; below 1: cgalab is faster)\n")
    print(f"| {'mode':<22} | {'cgalab solves/s':>16} | {'numpy solves/s':>16} | {'ratio':>7} |")
    print(f"|{'-' * 24}|{'-' * 18}|{'-' * 18}|{'-' * 9}|")
    print(f"| {'one target per call':<22} | {1 / cga_single:>16,.0f} | {1 / np_single:>16,.0f} |"
          f" {cga_single / np_single:>7.2f} |")
    print(f"| {f'batch of {n:.0e}':<22} | {1 / cga_batch:>16,.0f} | {1 / np_batch:>16,.0f} |"
          f" {cga_batch / np_batch:>7.2f} |")


if __name__ == "__main__":
    main()
