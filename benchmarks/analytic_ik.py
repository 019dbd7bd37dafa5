"""Closed-form IK of the three robot families (issue 16, "Performance"): ``chain.solve_all`` against the numeric
solver of issue 15 (``chain.solve``) and roboticstoolbox's analytic ``ikine_a`` of the PUMA 560, same run.

For iiwa14 (family "srs", one swivel angle per pose), puma560 ("spherical_wrist") and ur5 ("ur") from
``examples/robots``: random configurations within the limits, their tip poses by ``chain.forward`` as the targets.
Timed: all 8 branches of a batch (default 10^6 poses) by ``chain.solve_all(targets, backend="c")``, its kernel built
and called once before the timing (one thread: the compiled loop is single-threaded); one pose per call from Python
(default backend, warmed up), a 4x4 matrix target and a Pose target, the median of many calls each timed alone.
Checked: the fraction of poses whose configuration is one of the 8 branches (mod 2 pi, within ANGLE radians),
among the valid ones (reachable and within the limits) and among the reachable ones; the largest FK residual of
every reachable branch (metres and radians, as benchmarks/robots.py measures them). The swivel of an iiwa pose is
the swivel of the configuration it came from, so that configuration is one of the branches.

Against ``chain.solve`` on the first targets (default 10^4, one batch; per target = batch time / targets): the
ratio, and the fraction of its answers that are one of the analytic branches (for the iiwa, at the answer's own
swivel). Against rtb's ``models.DH.Puma560().ikine_a(T, config)`` (``benchmarks/baselines/robot_libraries.py``;
the URDF is rtb's DH table with no base or tool, checked there) on the first PUMA targets (default 200): each of
its 8 configs ("lun" ... "rdf") one call per pose, and one call per config on all of them as a trajectory; the
fraction of its answers that are one of cgalab's reachable branches (rtb knows no joint limits), and of cgalab's
reachable branches that rtb's 8 answers cover.

Run: ``.venv/bin/python benchmarks/analytic_ik.py [--quick] [--poses N]``.
"""

from __future__ import annotations

import argparse
import datetime
import importlib.util
import os
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))
from baselines import robot_libraries  # noqa: E402
from common import call_times, interleaved_medians, print_header, print_machine  # noqa: E402
from robot_models import ROBOTS  # noqa: E402

FAMILIES = {"iiwa14": "srs", "puma560": "spherical_wrist", "ur5": "ur"}
ANGLE = 1e-8  # radians: a configuration is a branch when every joint agrees to this, mod 2 pi
NUMERIC_ANGLE = 1e-6  # the same for the numeric solver's answers: 1e-10 at the tip can be 1e-8 in a joint near a
# singular pose (an iiwa target with the elbow almost stretched, q4 = -0.013)
CHUNK = 10**5  # poses per step of the checks (their temporaries: 8 branches x dof doubles a pose)


def wrapped(x: np.ndarray) -> np.ndarray:
    """Angles (or differences of angles) in [-pi, pi)."""
    return np.remainder(x + np.pi, 2 * np.pi) - np.pi


def among(q: np.ndarray, branches: np.ndarray, mask: np.ndarray, tol: float = ANGLE) -> np.ndarray:
    """(n,) whether each configuration q (n, dof) is one of its branches (n, 8, dof) where ``mask`` (n, 8), every
    joint within ``tol`` mod 2 pi (an unreachable branch, NaN, is none)."""
    out = np.empty(len(q), dtype=bool)
    for s in range(0, len(q), CHUNK):
        d = np.abs(wrapped(branches[s:s + CHUNK] - q[s:s + CHUNK, None, :])).max(axis=-1)
        out[s:s + CHUNK] = np.any(mask[s:s + CHUNK] & (d <= tol), axis=-1)
    return out


def pose_error(chain, q: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """max(position error in metres, rotation angle of R*^T R in radians) of configurations q (n, dof) against
    target matrices (n, 4, 4) (the measure of benchmarks/robots.py's ``reached``)."""
    m = chain.forward(q, backend="c").matrix
    position = np.linalg.norm(m[:, :3, 3] - targets[:, :3, 3], axis=-1)
    angle = 2 * np.arcsin(np.minimum(1.0, np.linalg.norm(m[:, :3, :3] - targets[:, :3, :3], axis=(1, 2)) / 8**0.5))
    return np.maximum(position, angle)


def residual(chain, result, targets: np.ndarray) -> tuple[float, float]:
    """The largest pose error of every reachable branch against its target, and its 99.99 % quantile."""
    errors = []
    for s in range(0, len(targets), CHUNK):
        q, reach = result.q[s:s + CHUNK], np.asarray(result.reachable[s:s + CHUNK])
        if reach.any():
            rows = np.broadcast_to(targets[s:s + CHUNK, None], reach.shape + (4, 4))[reach]
            errors.append(pose_error(chain, q[reach], rows))
    errors = np.concatenate(errors) if errors else np.zeros(1)
    return float(errors.max()), float(np.quantile(errors, 0.9999))


def swivel_of(chain, q: np.ndarray):
    """The swivel angles of configurations q of an SRS chain (None for the other families)."""
    return chain.swivel(q) if chain.family == "srs" else None


def measure(name: str, n: int, runs: int, singles: int):
    """One robot's row: all 8 branches of n poses batched, one pose per call, the branches against the poses'
    configurations and the FK residual; and what the comparisons need."""
    from cgalab.kinematics import Chain, analytic
    chain = Chain.from_urdf(ROBOTS / f"{name}.urdf")
    assert chain.family == FAMILIES[name], (name, chain.family)
    q = chain.random(n, np.random.default_rng(16))
    poses = chain.forward(q, backend="c")
    targets = poses.matrix
    swivel = swivel_of(chain, q)
    chain.solve_all(targets[:64], swivel=None if swivel is None else swivel[:64], backend="c")  # build or load
    # the compiled kernel alone, on the inputs solve_all hands it (the matrices, swivels, the limits)
    kernel = analytic.compiled(chain, "c")
    inputs = [np.ascontiguousarray(targets)] + ([] if swivel is None else [swivel])
    inputs += [chain.limits[:, 0], chain.limits[:, 1]]
    t_batch, t_kernel = (t / n for t in interleaved_medians(
        [lambda: chain.solve_all(targets, swivel=swivel, backend="c"), lambda: kernel(*inputs)], runs))
    result = chain.solve_all(targets, swivel=swivel, backend="c")
    reachable, valid = np.asarray(result.reachable), np.asarray(result.valid)
    in_valid, in_reachable = among(q, result.q, valid).mean(), among(q, result.q, reachable).mean()
    worst, most = residual(chain, result, targets)

    # one pose per call, default backend: a 4x4 matrix, then a Pose (one of chain.forward's)
    k = min(singles, n)
    s = [None] * k if swivel is None else [float(v) for v in swivel[:k]]
    matrices = [(targets[i], s[i]) for i in range(k)]
    pose_args = [(chain.forward(q[i]), s[i]) for i in range(k)]
    one = lambda target, phi: chain.solve_all(target, swivel=phi)  # noqa: E731
    for a in matrices[:32] + pose_args[:32]:  # warm: "auto" builds or loads the kernel by its 16th call
        one(*a)
    t_matrix, t_pose = call_times(one, matrices), call_times(one, pose_args)
    # ... and the compiled kernel alone on one entry (run_entries: no argument handling, no target reading)
    per_pose, limits = inputs[:-2], [a[None] for a in inputs[-2:]]
    entries = [tuple([a[i:i + 1] for a in per_pose] + limits) for i in range(k)]
    t_entry = call_times(lambda *a: kernel.run_entries(list(a)), entries)
    single = chain.solve_all(targets[0], swivel=s[0])  # one call agrees with the batch
    np.testing.assert_allclose(single.q, result.q[0], rtol=0, atol=1e-12, equal_nan=True)
    row = (name, chain.family, chain.dof, n, t_batch, t_kernel, t_matrix, t_pose, t_entry, in_valid, in_reachable,
           valid.any(axis=-1).mean(), valid.sum(axis=-1).mean(), worst, most)
    return row, (chain, q, targets, swivel, result, t_batch)


def versus_numeric(robot, n_num: int):
    """chain.solve on the first n_num targets against the analytic batch: time per target, and whether its
    answers are analytic branches (for an SRS chain at the answer's own swivel, by a second solve_all)."""
    chain, q, targets, swivel, result, t_batch = robot
    m = targets[:n_num]
    chain.solve(m[:8], rng=399)  # a fresh chain: its kernels are built (or loaded) before the timing
    start = time.perf_counter()
    numeric = chain.solve(m, rng=400)
    t_num = (time.perf_counter() - start) / n_num
    ok = np.asarray(numeric.success)
    answer_swivel = swivel_of(chain, numeric.q)
    branches = result if answer_swivel is None else chain.solve_all(m, swivel=answer_swivel, backend="c")
    found = [among(numeric.q, branches.q[:n_num], np.asarray(mask[:n_num]), NUMERIC_ANGLE)[ok].mean()
             if ok.any() else np.nan
             for mask in (branches.valid, branches.reachable)]
    return (chain.name, n_num, t_batch, t_num, ok.mean(), *found,
            pose_error(chain, numeric.q[ok], m[ok]).max() if ok.any() else float("nan"))


def versus_rtb(robot, n_rtb: int, notes: dict):
    """rtb's ikine_a on the first n_rtb PUMA targets, each of its 8 configs one call per pose (interleaved with
    cgalab's one call per pose), and one call per config on all of them; agreement with cgalab's branches."""
    chain, q, targets, swivel, result, t_batch = robot
    try:
        peer = robot_libraries.rtb_puma_analytic(chain)
    except ImportError as error:
        notes["rtb"] = f"skipped: import failed ({error})"
        return None
    except ValueError as error:
        notes["rtb/puma560"] = f"skipped: {error}"
        return None
    m = targets[:n_rtb]
    for config in peer.configs:  # warm-up
        peer.ik(m[0], config)
    chain.solve_all(m[0])
    t_rtb, t_cg = [], []
    answers = np.empty((n_rtb, len(peer.configs), chain.dof))
    flags = np.empty((n_rtb, len(peer.configs)), dtype=bool)
    for i, target in enumerate(m):
        start = time.perf_counter()
        chain.solve_all(target)
        t_cg.append(time.perf_counter() - start)
        for j, config in enumerate(peer.configs):
            start = time.perf_counter()
            answers[i, j], flags[i, j] = peer.ik(target, config)
            t_rtb.append(time.perf_counter() - start)
    start = time.perf_counter()
    for config in peer.configs:
        peer.ik(m, config)
    t_rtb_batch = (time.perf_counter() - start) / n_rtb
    reach = np.asarray(result.reachable[:n_rtb])
    branches = result.q[:n_rtb]
    found = np.array([among(answers[:, j], branches, reach) for j in range(len(peer.configs))]).T  # (n, 8)
    # every reachable cgalab branch that one of rtb's 8 answers equals
    d = np.abs(wrapped(branches[:, :, None, :] - answers[:, None, :, :])).max(axis=-1)  # (n, cgalab 8, rtb 8)
    covered = (np.nan_to_num(d, nan=np.inf) <= ANGLE).any(axis=-1)
    return (f"{peer.library} {peer.version}", n_rtb, statistics.median(t_rtb), t_rtb_batch, statistics.median(t_cg),
            t_batch, flags.mean(), found[flags].mean() if flags.any() else float("nan"),
            covered[reach].mean() if reach.any() else float("nan"), peer.ik_call)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true",
                        help="10^4 poses, the numeric solver on 200, rtb on 20 (a smoke run of seconds)")
    parser.add_argument("--poses", type=int, help="the batch size (default 10^6, --quick 10^4)")
    args = parser.parse_args()
    n = args.poses or (10**4 if args.quick else 10**6)
    n_num = min(n, 200 if args.quick else 10**4)
    n_rtb = min(n, 20 if args.quick else 200)
    runs = 3 if args.quick else 5
    singles = 200 if args.quick else 2000

    versions = ["roboticstoolbox-python"] if importlib.util.find_spec("roboticstoolbox") is not None else []
    print_machine("numpy", "cgalab", *versions)
    print(f"date: {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC")
    print(f"batches of {n:.0e} poses, median of {runs} runs; one pose per call: median of {singles} calls\n")
    rows, numeric_rows, rtb_row, notes = [], [], None, {}
    for name in FAMILIES:
        row, robot = measure(name, n, runs, singles)
        rows.append(row)
        numeric_rows.append(versus_numeric(robot, n_num))
        if name == "puma560":
            rtb_row = versus_rtb(robot, n_rtb, notes)

    print_header(f"| {'robot':<7} | {'family':<15} | {'poses':>7} | {'ns/pose (8)':>11} | {'kernel ns':>9} |"
                 f" {'1 call, 4x4 us':>14} | {'1 call, Pose us':>15} | {'kernel us':>9} | {'q in valid':>10} |"
                 f" {'q in reachable':>14} | {'any valid':>9} | {'valid/pose':>10} | {'max residual':>12} |"
                 f" {'99.99 %':>7} |")
    for name, family, _, k, batch, alone, matrix, pose, entry, in_valid, in_reach, any_valid, per, worst, most in rows:
        print(f"| {name:<7} | {family:<15} | {k:>7.0e} | {batch * 1e9:>11.1f} | {alone * 1e9:>9.1f} |"
              f" {matrix * 1e6:>14.2f} | {pose * 1e6:>15.2f} | {entry * 1e6:>9.2f} | {in_valid:>10.4%} |"
              f" {in_reach:>14.4%} | {any_valid:>9.2%} | {per:>10.2f} | {worst:>12.1e} | {most:>7.0e} |")
    worst_batch = max(r[4] for r in rows) * 1e9
    worst_one = max(max(r[6], r[7]) for r in rows) * 1e6
    print(f"\nall 8 branches of {n:.0e} random reachable poses (FK of random configurations within the limits; the "
          "iiwa at each configuration's own swivel), chain.solve_all(targets, swivel, backend='c'), batch time / "
          "poses; 'kernel': the compiled kernel alone (cgalab.kinematics.analytic.compiled) on the positions, "
          "swivels and limits solve_all hands it (the kernel reads the matrices: Shepperd's rotor, the rigid-motion check); "
          "'1 call': chain.solve_all(target, swivel) one pose per call, default backend, the second 'kernel' the "
          "compiled kernel alone on one pose (run_entries, as the chain's own one-entry calls); 'q in valid' / "
          "'q in reachable': the pose's configuration is one of the valid (reachable, within the limits) / "
          f"reachable branches, every joint within {ANGLE:g} rad mod 2 pi; 'valid/pose': valid branches per "
          "pose (mean); 'max residual': the largest FK error of every reachable branch, max(metres, radians), and its "
          "99.99 % quantile")
    print(f"target: <= 200 ns per pose, all 8 branches (worst {worst_batch:.1f} ns): "
          f"{'met' if worst_batch <= 200 else 'not met'}; one pose per call <= 20 us (worst {worst_one:.2f} us): "
          f"{'met' if worst_one <= 20 else 'not met'}\n")

    print_header(f"| {'robot':<7} | {'targets':>7} | {'analytic us':>11} | {'numeric us':>10} | {'ratio':>6} |"
                 f" {'numeric success':>15} | {'in valid branches':>17} | {'in reachable':>12} |"
                 f" {'numeric residual':>16} |")
    for name, k, t_an, t_num, ok, in_valid, in_reach, worst in numeric_rows:
        print(f"| {name:<7} | {k:>7} | {t_an * 1e6:>11.3f} | {t_num * 1e6:>10.1f} | {t_num / t_an:>6.0f} |"
              f" {ok:>15.2%} | {in_valid:>17.2%} | {in_reach:>12.2%} | {worst:>16.1e} |")
    print(f"\nthe numeric solver of issue 15, chain.solve(targets) (tolerance 1e-10, 20 seeds), on the first {n_num:,} "
          "targets of the batch above, one batch, time per target = batch time / targets; 'analytic us' = the "
          "8-branch batch's time per pose; ratio = numeric / analytic; 'in valid branches' / 'in reachable' = its "
          "successful answers (within the limits) that are one of the valid / reachable analytic branches (the "
          f"iiwa's at the answer's own swivel, chain.swivel(q)), within {NUMERIC_ANGLE:g} rad mod 2 pi; 'numeric "
          "residual': the largest pose error of its successful answers\n")

    if rtb_row is not None:
        label, k, t_call, t_traj, t_one, t_batch, own, found, covered, call = rtb_row
        print_header(f"| {'solver':<24} | {'poses':>5} | {'per call us':>11} | {'per pose, 8 branches us':>23} |"
                     f" {'batched, per pose us':>20} | {'own flag':>8} | {'in cgalab branches':>18} |"
                     f" {'cgalab covered':>14} |")
        print(f"| {'cgalab solve_all':<24} | {k:>5} | {t_one * 1e6:>11.2f} | {t_one * 1e6:>23.2f} |"
              f" {t_batch * 1e6:>20.3f} | {'-':>8} | {'-':>18} | {'-':>14} |")
        print(f"| {label + ' ikine_a':<24} | {k:>5} | {t_call * 1e6:>11.1f} | {8 * t_call * 1e6:>23.1f} |"
              f" {t_traj * 1e6:>20.1f} | {own:>8.2%} | {found:>18.2%} | {covered:>14.2%} |")
        print(f"\nPUMA 560, the first {k} targets: {call}, each of its 8 configs one call per pose (cgalab's one "
              "call per pose for all 8 timed in turn with them), median per call; 'batched': one call per config on "
              f"the {k} targets as an (n, 4, 4) trajectory (cgalab: the 8-branch batch above); ratios rtb / cgalab: "
              f"one pose, 8 branches {8 * t_call / t_one:.0f}x, batched {t_traj / t_batch:.0f}x; 'in cgalab "
              "branches' = rtb's answers (with its own flag) that are one of cgalab's reachable branches, "
              f"'cgalab covered' = cgalab's reachable branches that one of rtb's 8 answers equals (within {ANGLE:g} "
              "rad mod 2 pi)")
    for key, note in sorted(notes.items()):
        print(f"note: {key}: {note}")


if __name__ == "__main__":
    main()
