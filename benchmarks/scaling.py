"""Strong scaling of the compiled kernels (issue 17, "every core"): one thread against all the cores this process
may use (``cgalab.threads``), the same public calls, the same inputs, interleaved medians.

Measured: ``arm7.solve`` (10^6 wrists, its compiled kernel through the public call), a chain's forward kinematics
(``Chain.forward`` on 10^6 configurations of the Panda: the pose matrices), its analytic IK (``solve_all``, all 8
branches of 10^6 PUMA poses) and its numeric IK (``chain.solve`` on 2 x 10^4 Panda targets: the compiled step
iterated), ``cga.dissect`` of 10^6 point pairs, and the Pratt accumulation behind ``fit.sphere`` (one sum over 10^7
points). The results are checked to be the same bits on both.

Run: ``.venv/bin/python benchmarks/scaling.py [--quick] [--out-of-core [--points N]]``. ``--out-of-core`` then
runs ``benchmarks/out_of_core.py`` (a sphere fitted to a Zarr store of 2 x 10^8 points on a LocalCluster of two
1 GB workers, against reading the store once; ``--points``: its size), a script of its own because it needs its
own cluster, minutes and 4.8 GB of disk.
"""

from __future__ import annotations

import argparse
import datetime
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))
from common import interleaved_medians, print_header, print_machine  # noqa: E402
from robot_models import ROBOTS  # noqa: E402

import cgalab  # noqa: E402
from cgalab import cga, fit  # noqa: E402
from cgalab.compiler import threads  # noqa: E402
from cgalab.kinematics import Chain, arm7  # noqa: E402


def cases(scale: float):
    """(name, what is timed, entries, call) for each kernel."""
    rng = np.random.default_rng(17)
    n = int(10**6 * scale)
    wrists = rng.normal(size=(n, 3)) * 0.4
    phi = rng.uniform(0, 2 * np.pi, n)
    panda = Chain.from_urdf(ROBOTS / "panda.urdf")
    q = panda.random(n, rng)
    puma = Chain.from_urdf(ROBOTS / "puma560.urdf")
    poses = puma.forward(puma.random(n, rng), backend="c").matrix
    m = int(2 * 10**4 * scale)
    targets = panda.forward(panda.random(m, rng), backend="c").matrix
    a, b = cga.point(rng.normal(size=(n, 3))), cga.point(rng.normal(size=(n, 3)))
    pairs = cga.point_pair_of(a, b)
    points = rng.normal(size=(10 * n, 3))
    points /= np.linalg.norm(points, axis=1, keepdims=True)
    return [
        ("arm7.solve", "compute", n, lambda: arm7.solve(wrists, phi, 0.5, 0.45, backend="c").shoulder),
        ("Chain.forward (Panda)", "compute", n, lambda: panda.forward(q, backend="c").matrix),
        ("Chain.solve_all (PUMA)", "compute", n, lambda: puma.solve_all(poses, backend="c").q),
        ("Chain.solve (Panda)", "compute", m, lambda: panda.solve(targets, rng=0, backend="c").q),
        ("cga.dissect", "memory", n, lambda: dissect_values(pairs)),
        ("fit.sphere (Pratt sum)", "memory", 10 * n, lambda: np.array([fit.sphere(points).radius])),
    ]


def dissect_values(pairs):
    first, second = cga.dissect(pairs, backend="c")
    return np.concatenate([first.values, second.values])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="10^5 entries instead of 10^6, 3 runs")
    parser.add_argument("--out-of-core", action="store_true", help="then the out-of-core fit (out_of_core.py)")
    parser.add_argument("--points", type=float, default=2e8, help="points of the out-of-core store (default 2e8)")
    args = parser.parse_args()
    scale, runs = (0.1, 3) if args.quick else (1.0, 5)
    cores = threads.available()
    print_machine("numpy", "cgalab")
    print(f"date: {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC, {cores} cores, "
          f"medians of {runs} interleaved runs\n")
    print_header(f"| {'kernel':<24} | {'bound':<7} | {'entries':>8} | {'1 thread ms':>11} | "
                 f"{f'{cores} threads ms':>12} | {'speed-up':>8} | {'same bits':>9} |")
    for name, bound, entries, call in cases(scale):
        def one(call=call) -> np.ndarray:
            with cgalab.threads(1):
                return call()

        def every(call=call) -> np.ndarray:
            with cgalab.threads(cores):
                return call()

        same = np.array_equal(np.asarray(one()), np.asarray(every()), equal_nan=True)
        t1, tn = interleaved_medians([one, every], runs)
        print(f"| {name:<24} | {bound:<7} | {entries:>8.0e} | {t1 * 1e3:>11.1f} | {tn * 1e3:>12.1f} | "
              f"{t1 / tn:>7.2f}x | {str(same):>9} |")
    print(f"\ntarget: >= 0.85 x {cores} = {0.85 * cores:.2f}x for the compute-bound kernels")
    if args.out_of_core:
        import out_of_core

        print()
        out_of_core.main(["--points", str(args.points)])


if __name__ == "__main__":
    main()
