"""7-DOF arm IK benchmark (issues 5 and 6): cgalab's CGA solve, interpreted and compiled, against its peers.

Solves per second for one target at a time and for a batch of 10**6 targets, same inputs, results checked
against each other first: cgalab interpreted, the conventional NumPy baseline, and the same CGA algorithm
written with kingdon and with clifford (``peers_arm7.py``); then the compiled CGA kernel (``cgalab.compile``
of the same ``arm7.solve_kernel``) against the conventional C baselines, IKAN-style (``baselines/arm7.c``:
rotation matrices, then matrix to quaternion) and hand-optimised (``baselines/arm7_direct.c``: quaternions
directly), built with the same compiler and flags, plus the operation counts of the compiled kernel.

Run: ``.venv/bin/python benchmarks/arm7.py [--quick]``.
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from baselines import arm7_c, arm7_numpy  # noqa: E402
from common import median_time, print_header, print_machine  # noqa: E402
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
    cga_single = median_time(lambda: [arm7.solve(wrist[i], phi[i], d1, d2, backend="interpreted")
                                      for i in range(singles)], runs) / singles
    default_single = median_time(lambda: [arm7.solve(wrist[i], phi[i], d1, d2) for i in range(singles)],
                                 runs) / singles
    np_single = median_time(lambda: [arm7_numpy.solve(wrist[i], phi[i], d1, d2) for i in range(singles)],
                            runs) / singles
    kg_single = median_time(lambda: [kingdon.solve(wrist[i], phi[i], d1, d2, False) for i in range(singles)],
                            runs) / singles
    cga_batch = median_time(lambda: arm7.solve(wrist, phi, d1, d2, backend="interpreted"), runs) / n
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
    print("cgalab = arm7.solve(backend='interpreted'): the CGA code run by the engine, no compiler\n")
    print_header(f"| {'mode':<22} | {'cgalab solves/s':>16} | {'numpy solves/s':>16} | {'kingdon solves/s':>16} |"
                 f" {'/numpy':>7} | {'/kingdon':>8} |")
    for mode, c, p, k in ((("one target per call"), cga_single, np_single, kg_single),
                          (f"batch of {n:.0e}", cga_batch, np_batch, kg_batch)):
        print(f"| {mode:<22} | {1 / c:>16,.0f} | {1 / p:>16,.0f} | {1 / k:>16,.0f} | {c / p:>7.2f} | {c / k:>8.2f} |")
    print(f"\nclifford (no batch type: one target per call, a batch is a loop): {1 / cl_single:,.0f} solves/s; "
          f"cgalab / clifford = {cga_single / cl_single:.2f} one at a time, {cga_batch / cl_single:.4f} batched")
    print(f"\nconventional C baseline (baselines/arm7.c, gcc -O3, batch loop): {1 / c_batch:,.0f} solves/s, "
          f"{c_batch * 1e9:.0f} ns per solve; cgalab interpreted batch / C = {cga_batch / c_batch:.1f}")
    print(f"\narm7.solve with the default backend (compiled) one target per call: {1 / default_single:,.0f} "
          f"solves/s, {kg_single / default_single:.1f}x kingdon's")
    compiled_report(wrist, phi, d1, d2, runs, kg_batch)


def compiled_report(wrist, phi, d1, d2, runs, kg_batch) -> None:
    """The compiled kernel against the C baselines: same 10**6 inputs, same compiler and flags, medians."""
    import ctypes

    from cgalab.compiler import jit
    from cgalab.kinematics import arm7

    n = len(wrist)
    compiled = arm7._compiled(False, "c")
    kernel = compiled.c_function(frozenset({"d1", "d2"}))
    pointer = ctypes.POINTER(ctypes.c_double)
    outputs = [np.empty((n, 4)), np.empty((n, 4)), np.empty((n, 3)), np.empty(n), np.empty(n)]
    arguments = [a.ctypes.data_as(pointer) for a in [wrist, phi, np.array(d1), np.array(d2)] + outputs]
    ours = median_time(lambda: kernel(n, *arguments), runs) / n
    import cgalab

    last = arm7.solve(wrist, phi, d1, d2, backend="c")
    with cgalab.threads(1):  # the whole public call on one thread, as the baselines run
        api = median_time(lambda: arm7.solve(wrist, phi, d1, d2, backend="c", out=last), runs) / n
        api_new = median_time(lambda: arm7.solve(wrist, phi, d1, d2, backend="c"), runs) / n
    cores = cgalab.compiler.threads.available()
    with cgalab.threads(cores):
        api_all = median_time(lambda: arm7.solve(wrist, phi, d1, d2, backend="c", out=last), runs) / n
    check = arm7.solve(wrist[:1000], phi[:1000], d1, d2, backend="c")
    baselines = {}
    for variant in ("matrix", "direct"):
        best = None
        for flags in ("cgalab", "plain"):  # the same flags as ours, and the baseline's own -O3 -march=native
            solve = arm7_c.load(variant, flags)
            assert np.allclose(solve(wrist[:1000], phi[:1000], d1, d2)[2], check.elbow_point, atol=1e-12)
            out = (np.empty((n, 4)), np.empty((n, 4)), np.empty((n, 3)))
            t = median_time(lambda solve=solve, out=out: solve(wrist, phi, d1, d2, out), runs) / n
            best = t if best is None else min(best, t)
        baselines[variant] = best
    flags, libs = jit.build_flags()
    print(f"\ncompiled CGA kernel ({' '.join(jit.compiler_command())} {' '.join(flags)} {' '.join(libs)}; the baselines "
          "with these flags and with plain -O3 -march=native, the faster counted), 10**6 targets, "
          f"medians of {runs} runs; ratio = baseline time / compiled time (above 1: compiled is faster)\n")
    print_header(f"| {'version':<52} | {'ns per solve':>12} | {'solves/s':>14} | {'ratio':>6} |")
    rows = [("compiled CGA kernel (cgalab.compile of arm7.solve_kernel)", ours),
            ("arm7.solve(backend='c', out=last), 1 thread", api),
            ("arm7.solve(backend='c'), 1 thread: new arrays", api_new),
            (f"arm7.solve(backend='c', out=last), {cores} threads", api_all),
            ("C baseline, IKAN-style: matrices, then quaternion", baselines["matrix"]),
            ("C baseline, hand-optimised: quaternions directly", baselines["direct"])]
    for label, t in rows:
        print(f"| {label:<52} | {t * 1e9:>12.1f} | {1 / t:>14,.0f} | {t / ours:>6.2f} |")
    print(f"\nIKAN-style / compiled = {baselines['matrix'] / ours:.2f} (thesis: 3.3; target >= 3.3); "
          f"hand-optimised / compiled = {baselines['direct'] / ours:.2f} (target >= 1); "
          f"IKAN-style / arm7.solve(out=) on 1 thread = {baselines['matrix'] / api:.2f} (target >= 3.3); "
          f"kingdon batch / arm7.solve(backend='c') = {kg_batch / api:.1f}")
    counts = compiled.operations()
    print("operations per solve, compiled kernel: " + ", ".join(f"{v} {k}" for k, v in counts.items()))
    print("operations per solve, hand-optimised C (read off arm7_direct.c): 8 square roots, 4 divisions, "
          "sin and cos, about 110 multiplications and 70 additions; IKAN-style: 6 square roots, 10 divisions, "
          "sin, cos and acos for the elbow, and the matrix-to-quaternion branch")


if __name__ == "__main__":
    main()
