"""7-DOF arm IK benchmark (issue 5): cgalab's interpreted CGA solve against the conventional NumPy baseline.

Solves per second for one target at a time and for a batch of 10**6 targets, same inputs, results checked
against each other first: cgalab, the conventional NumPy baseline, and the same CGA algorithm written with
kingdon and with clifford (``peers_arm7.py``), and the conventional C baseline (``baselines/arm7.c``). (The
compiled cgalab path comes with the compiler issue.)

Run: ``.venv/bin/python benchmarks/arm7.py [--quick]``.
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from baselines import arm7_c, arm7_numpy  # noqa: E402
from common import median_time, print_machine  # noqa: E402
from peers_arm7 import CliffordArm, KingdonArm  # noqa: E402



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
    kingdon = KingdonArm()
    # kingdon's dual has the opposite sign, so its direct point pair lists the points the other way round
    assert np.allclose(kingdon.solve(wrist[:1000], phi[:1000], d1, d2, second=False)[2], ours.elbow_point, atol=1e-9)

    singles = 200
    cga_single = median_time(lambda: [arm7.solve(wrist[i], phi[i], d1, d2) for i in range(singles)], runs) / singles
    np_single = median_time(lambda: [arm7_numpy.solve(wrist[i], phi[i], d1, d2) for i in range(singles)],
                            runs) / singles
    kg_single = median_time(lambda: [kingdon.solve(wrist[i], phi[i], d1, d2, False) for i in range(singles)],
                            runs) / singles
    cga_batch = median_time(lambda: arm7.solve(wrist, phi, d1, d2), runs) / n
    np_batch = median_time(lambda: arm7_numpy.solve(wrist, phi, d1, d2), runs) / n
    kg_batch = median_time(lambda: kingdon.solve(wrist, phi, d1, d2, False), runs) / n
    clifford = CliffordArm()
    assert np.allclose(clifford.solve(wrist[0], phi[0], d1, d2)[2], ours.elbow_point[0], atol=1e-9)
    cl_single = median_time(lambda: [clifford.solve(wrist[i], phi[i], d1, d2) for i in range(singles)],
                            runs) / singles
    solve_c = arm7_c.load()
    assert np.allclose(solve_c(wrist[:1000], phi[:1000], d1, d2)[2], ours.elbow_point, atol=1e-12)
    c_batch = median_time(lambda: solve_c(wrist, phi, d1, d2), runs) / n

    print_machine("numpy", "cgalab", "kingdon")
    print(f"medians of {runs} runs; ratios = time per solve, cgalab / peer "
          "(below 1: cgalab is faster)\n")
    print(f"| {'mode':<22} | {'cgalab solves/s':>16} | {'numpy solves/s':>16} | {'kingdon solves/s':>16} |"
          f" {'/numpy':>7} | {'/kingdon':>8} |")
    print(f"|{'-' * 24}|{'-' * 18}|{'-' * 18}|{'-' * 18}|{'-' * 9}|{'-' * 10}|")
    for mode, c, p, k in ((("one target per call"), cga_single, np_single, kg_single),
                          (f"batch of {n:.0e}", cga_batch, np_batch, kg_batch)):
        print(f"| {mode:<22} | {1 / c:>16,.0f} | {1 / p:>16,.0f} | {1 / k:>16,.0f} | {c / p:>7.2f} | {c / k:>8.2f} |")
    print(f"\nclifford (no batch type: one target per call, a batch is a loop): {1 / cl_single:,.0f} solves/s; "
          f"cgalab / clifford = {cga_single / cl_single:.2f} one at a time, {cga_batch / cl_single:.4f} batched")
    print(f"\nconventional C baseline (baselines/arm7.c, gcc -O3, batch loop): {1 / c_batch:,.0f} solves/s, "
          f"{c_batch * 1e9:.0f} ns per solve; cgalab batch / C = {cga_batch / c_batch:.1f}")


if __name__ == "__main__":
    main()
