"""Serial robots from URDF (issue 15, "Performance"): cgalab's ``Chain`` against pinocchio, same run, same inputs.

For Panda, UR5 and iiwa14 (``tests/data/robots``), the FK results are checked against pinocchio first (allclose
1e-10), then timed: batched FK and tip Jacobian (cgalab's compiled C backend against pinocchio's per-call loop,
pinocchio having no batch API: it is timed on a tenth of the batch and scaled), one configuration per call from
Python, and IK on random reachable targets (FK of random configurations within the limits): ``chain.solve``
against the damped-least-squares CLIK loop of pinocchio's documentation. roboticstoolbox is not installed, so its
rows of the issue (rtb's batch FK, ``ik_LM``) are not measured.

Run: ``.venv/bin/python benchmarks/robots.py [--quick]``.
"""

from __future__ import annotations

import argparse
import datetime
import importlib.util
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))
from common import interleaved_medians, print_header, print_machine  # noqa: E402
from robot_models import TIPS, load  # noqa: E402


def pin_clik(pin, model, data, tip, target, q0, eps=1e-10, it_max=1000, dt=1e-1, damp=1e-12):
    """pinocchio's documented inverse-kinematics example (CLIK, damped least squares: err = log6(oMdes^-1 oMf),
    v = -J^T (J J^T + damp I)^-1 err, q = integrate(q, v dt)) on the tip frame."""
    q = q0.copy()
    for _ in range(it_max):
        pin.framesForwardKinematics(model, data, q)
        err = pin.log(target.actInv(data.oMf[tip])).vector
        if np.linalg.norm(err) < eps:
            return q, True
        J = pin.computeFrameJacobian(model, data, q, tip)  # in the tip's frame (LOCAL)
        v = -J.T.dot(np.linalg.solve(J.dot(J.T) + damp * np.eye(6), err))
        q = pin.integrate(model, q, v * dt)
    return q, False


def measure(name: str, pin, n: int, n_pin: int, n_ik: int, runs: int, singles: int):
    """One robot's rows: batched FK and Jacobian, one configuration per call, IK (each against pinocchio)."""
    chain, model, data, tip = load(name)
    rng = np.random.default_rng(15)
    q = chain.random(n, rng)
    qp = q[:n_pin]

    def pin_fk(qs=qp):
        out = np.empty((len(qs), 4, 4))
        for i, entry in enumerate(qs):
            pin.forwardKinematics(model, data, entry)
            pin.updateFramePlacement(model, data, tip)
            out[i] = data.oMf[tip].homogeneous
        return out

    def pin_jac(qs=qp):
        out = np.empty((len(qs), 6, chain.dof))
        for i, entry in enumerate(qs):
            out[i] = pin.computeFrameJacobian(model, data, entry, tip, pin.WORLD)
        return out

    np.testing.assert_allclose(chain.forward(qp, backend="c").matrix, pin_fk(), rtol=0, atol=1e-10)
    np.testing.assert_allclose(chain.jacobian(qp, backend="c"), pin_jac(), rtol=0, atol=1e-10)
    t_fk, t_fkm, t_jac, t_pfk, t_pjac = interleaved_medians(
        [lambda: chain.forward(q, backend="c"), lambda: chain.forward(q, backend="c").matrix,
         lambda: chain.jacobian(q, backend="c"), pin_fk, pin_jac], runs)
    fk_row = (name, chain.dof, t_fk / n, t_fkm / n, t_pfk / n_pin, t_jac / n, t_pjac / n_pin)

    # one configuration per call, default backend, the 4x4 matrix read as pinocchio gives it
    s = q[:singles]
    np.testing.assert_allclose(chain.forward(s[0]).matrix, pin_fk(s[:1])[0], rtol=0, atol=1e-10)
    t_s_fk, t_s_pfk, t_s_jac, t_s_pjac = interleaved_medians(
        [lambda: [chain.forward(e).matrix for e in s], lambda: pin_fk(s),
         lambda: [chain.jacobian(e) for e in s], lambda: pin_jac(s)], runs)
    single_row = (name, t_s_fk / singles, t_s_pfk / singles, t_s_jac / singles, t_s_pjac / singles)

    # IK: reachable targets = FK of random configurations within the limits
    q_goal = chain.random(n_ik, np.random.default_rng(16))
    targets = chain.forward(q_goal, backend="c").matrix
    ik_times = []
    for r in range(3):
        start = time.perf_counter()
        result = chain.solve(targets, rng=100 + r)
        ik_times.append(time.perf_counter() - start)
    t_ik = float(np.median(ik_times)) / n_ik
    ok = np.asarray(result.success)
    low, high = chain.limits[:, 0], chain.limits[:, 1]
    within = np.all((result.q >= low - 1e-12) & (result.q <= high + 1e-12), axis=-1)
    check = chain.forward(result.q, backend="c").matrix
    err = np.max(np.abs(check - targets).reshape(n_ik, -1), axis=-1)
    cg_ok = ok & within & (err <= 1e-9)
    neutral = pin.neutral(model)
    pin_ok, pin_within, pin_t = 0, 0, []
    for m in targets:
        goal = pin.SE3(m[:3, :3].copy(), m[:3, 3].copy())
        start = time.perf_counter()
        qs, success = pin_clik(pin, model, data, tip, goal, neutral)
        pin_t.append(time.perf_counter() - start)
        pin_ok += success
        pin_within += success and bool(np.all((qs >= low) & (qs <= high)))
    one_t = []
    for i in range(10):  # single target per call
        start = time.perf_counter()
        chain.solve(targets[i], rng=200 + i)
        one_t.append(time.perf_counter() - start)
    ik_row = (name, int(ok.sum()), int(cg_ok.sum()), t_ik, pin_ok, pin_within, float(np.median(pin_t)),
              float(np.sum(pin_t)) / n_ik, float(np.median(one_t)))
    return fk_row, single_row, ik_row


def main() -> None:
    import pinocchio as pin

    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="smaller batches and 50 IK targets (smoke test)")
    args = parser.parse_args()
    n = 10**4 if args.quick else 10**5
    n_pin = n // 10
    n_ik = 50 if args.quick else 200
    runs = 3 if args.quick else 5
    singles = 200

    print_machine("numpy", "cgalab", "pin")
    print(f"date: {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC")
    have_rtb = importlib.util.find_spec("roboticstoolbox") is not None
    rtb = "installed (not benchmarked here)" if have_rtb else "not installed: its rows are not measured"
    print(f"roboticstoolbox: {rtb}")
    print(f"medians of {runs} runs, timed interleaved; batches of {n:.0e} configurations, pinocchio's loop timed on "
          f"{n_pin:.0e} and scaled (marked *); ratio = pinocchio time / cgalab time (above 1: cgalab is faster)\n")
    fk_rows, single_rows, ik_rows = [], [], []
    for name in sorted(TIPS):
        fk_row, single_row, ik_row = measure(name, pin, n, n_pin, n_ik, runs, singles)
        fk_rows.append(fk_row)
        single_rows.append(single_row)
        ik_rows.append(ik_row)

    print_header(f"| {'robot':<6} | {'dof':>3} | {'cgalab FK ns':>12} | {'+ .matrix ns':>12} | {'pin FK ns*':>10} |"
                 f" {'ratio':>6} | {'cgalab J ns':>11} | {'pin J ns*':>9} | {'ratio':>6} |")
    for name, dof, fk, fkm, pfk, jac, pjac in fk_rows:
        print(f"| {name:<6} | {dof:>3} | {fk * 1e9:>12.1f} | {fkm * 1e9:>12.1f} | {pfk * 1e9:>10.0f} |"
              f" {pfk / fkm:>6.1f} | {jac * 1e9:>11.1f} | {pjac * 1e9:>9.0f} | {pjac / jac:>6.1f} |")
    print(f"\nbatched FK and Jacobian, {n:.0e} configurations, chain.forward/jacobian(q, backend='c') against "
          "pinocchio's loop of forwardKinematics + updateFramePlacement (matrix copied out) / computeFrameJacobian "
          "(WORLD); the FK ratio uses the time with .matrix built")
    worst_fk = max(r[3] for r in fk_rows) * 1e9
    worst_j = max(r[5] for r in fk_rows) * 1e9
    min_ratio = min(r[4] / r[3] for r in fk_rows)
    print(f"target: FK <= 40 ns per configuration (with .matrix: worst {worst_fk:.1f} ns; motor only: worst "
          f"{max(r[2] for r in fk_rows) * 1e9:.1f} ns): {'met' if worst_fk <= 40 else 'not met'}; "
          f">= 15x pinocchio (worst {min_ratio:.1f}x): {'met' if min_ratio >= 15 else 'not met'}; "
          f">= 15x rtb: not measured (roboticstoolbox not installed); "
          f"Jacobian <= 80 ns (worst {worst_j:.1f} ns): {'met' if worst_j <= 80 else 'not met'}\n")

    print_header(f"| {'robot':<6} | {'cgalab FK us':>12} | {'pin FK us':>9} | {'/pin':>5} |"
                 f" {'cgalab J us':>11} | {'pin J us':>8} | {'/pin':>5} |")
    for name, fk, pfk, jac, pjac in single_rows:
        print(f"| {name:<6} | {fk * 1e6:>12.2f} | {pfk * 1e6:>9.2f} | {fk / pfk:>5.1f} | {jac * 1e6:>11.2f} |"
              f" {pjac * 1e6:>8.2f} | {jac / pjac:>5.1f} |")
    worst = max(max(r[1] / r[2], r[3] / r[4]) for r in single_rows)
    print(f"\none configuration per call from Python (default backend, chain.forward(q).matrix, chain.jacobian(q)); "
          f"/pin = cgalab time / pinocchio time; target: within 3x (worst {worst:.1f}x): "
          f"{'met' if worst <= 3 else 'not met'}\n")

    print_header(f"| {'robot':<6} | {'targets':>7} | {'cgalab success':>14} | {'in limits, 1e-9':>15} |"
                 f" {'cgalab us/target':>16} | {'pin success':>11} | {'pin in limits':>13} |"
                 f" {'pin median us':>13} | {'pin mean us':>11} | {'cgalab 1/call us':>16} |")
    for name, ok, cg_ok, t_ik, pok, pwithin, pmed, pmean, one in ik_rows:
        print(f"| {name:<6} | {n_ik:>7} | {ok / n_ik:>13.1%} | {cg_ok / n_ik:>14.1%} | {t_ik * 1e6:>16.1f} |"
              f" {pok / n_ik:>10.1%} | {pwithin / n_ik:>12.1%} | {pmed * 1e6:>13.0f} | {pmean * 1e6:>11.0f} |"
              f" {one * 1e6:>16.0f} |")
    worst_rate = min(r[1] for r in ik_rows) / n_ik
    worst_t = max(r[3] for r in ik_rows) * 1e6
    worst_one = max(r[8] for r in ik_rows) * 1e6
    print(f"\nIK on {n_ik} random reachable targets (FK of random configurations within limits): chain.solve(targets) "
          "batched (default tolerance 1e-10, success within limits; time per target = median of 3 batch runs / "
          "targets; 'in limits, 1e-9' re-checks the returned q: within limits and matrix entries within 1e-9); "
          "pinocchio: the CLIK loop of its docs (log6 error, LOCAL frame Jacobian, eps 1e-10, 1000 iterations, dt 0.1, "
          "damp 1e-12) "
          "from the neutral configuration, one target per call, success = |err| < 1e-10, 'in limits' counts "
          "successes within the joint limits; 'cgalab 1/call' = median of 10 targets solved one per call")
    print(f"target: success >= 99.9 % on 10^4 targets (measured on {n_ik}; worst {worst_rate:.1%}): "
          f"{'met' if worst_rate >= 0.999 else 'not met'} at this size; batched <= 5 us per target (worst "
          f"{worst_t:.1f} us): {'met' if worst_t <= 5 else 'not met'}; >= 10x ik_LM of rtb: not measured "
          f"(roboticstoolbox not installed); single target per call <= 50 us (worst {worst_one:.0f} us): "
          f"{'met' if worst_one <= 50 else 'not met'}")


if __name__ == "__main__":
    main()
