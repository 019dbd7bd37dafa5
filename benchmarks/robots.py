"""Serial robots from URDF (issue 15, "Performance"): cgalab's ``Chain`` against pinocchio, roboticstoolbox-python,
pygafro and ikpy, same run, same configurations, every library's model read from the same URDF file.

For Panda, UR5, iiwa14 and PUMA 560 (``examples/robots``), the FK results are checked against pinocchio first
(allclose 1e-10; each peer's FK, batch FK and Jacobian to 1e-9, a peer that disagrees is not timed), then timed:
batched FK and tip Jacobian (cgalab's compiled C backend against pinocchio's per-call loop, pinocchio having no
batch API: it is timed on a tenth of the batch and scaled), one configuration per call from Python, and IK on
random reachable targets (FK of random configurations within the limits): ``chain.solve`` against the
damped-least-squares CLIK loop of pinocchio's documentation. The peers (``benchmarks/baselines/robot_libraries.py``,
the ``bench`` extra): rtb's ``fkine`` per call and on a batch, ``jacob0``, ``ik_LM(tol=1e-10, joint_limits=True)``;
pygafro's FK and Jacobian per call; ikpy's FK per call and IK. A peer whose import fails is skipped with a note.
Every IK answer is re-checked the same way: q within the limits, tip within 1e-10 m and 1e-10 rad of the target.
Last, the issue's check: ``chain.solve`` on 10^4 random reachable targets per robot.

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
from baselines import robot_libraries  # noqa: E402
from common import interleaved_medians, print_header, print_machine  # noqa: E402
from robot_models import ROBOTS, TIPS, load  # noqa: E402

STRICT, LOOSE = 1e-10, 1e-6  # IK success: metres and radians


def reached(chain, q, targets):
    """(within the limits and within STRICT m and rad of the targets, the same within LOOSE) for answers q (n, dof)
    to target matrices (n, 4, 4), from cgalab's forward kinematics (checked against pinocchio above)."""
    q = np.asarray(q, dtype=float)
    within = np.all((q >= chain.limits[:, 0]) & (q <= chain.limits[:, 1]), axis=-1)
    m = chain.forward(q, backend="c").matrix
    position = np.linalg.norm(m[:, :3, 3] - targets[:, :3, 3], axis=-1)
    # the angle of R*^T R from |R - R*|_F = 2 sqrt(2) sin(angle / 2), accurate for tiny angles (arccos is not)
    angle = 2 * np.arcsin(np.minimum(1.0, np.linalg.norm(m[:, :3, :3] - targets[:, :3, :3], axis=(1, 2)) / 8**0.5))
    error = np.maximum(position, angle)
    return within & (error <= STRICT), within & (error <= LOOSE)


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
    solved = reached(chain, result.q, targets)
    cgalab = ("cgalab (batched)", result.q, t_ik, t_ik, result.success)
    return fk_row, single_row, ik_row, (chain, model, data, tip, q, targets, cgalab, solved)


def measure_peers(name: str, pin, robot, n_pin: int, runs: int, singles: int, ik_sizes: dict, notes: dict):
    """The peers' rows for one robot: FK and Jacobian per call and batched, each against cgalab's in the same
    interleaved timing; their IK on the first targets of measure()'s, from the same random starts."""
    chain, model, data, tip, q, targets, cgalab, solved = robot
    peers = robot_libraries.peers(ROBOTS / f"{name}.urdf", chain, notes)
    s, qp = q[:singles], q[:n_pin]
    reference = chain.forward(qp, backend="c").matrix
    frames = {"world": pin.WORLD, "local_world_aligned": pin.LOCAL_WORLD_ALIGNED}
    checked = []
    for peer in peers:  # each against pinocchio (cgalab's matrices equal pinocchio's to 1e-10, asserted above)
        errors = [np.abs(np.array([peer.fk(e) for e in s]) - reference[:singles]).max()]
        if peer.fk_batch is not None:
            errors.append(np.abs(peer.fk_batch_matrices(peer.fk_batch(qp)) - reference).max())
        if peer.jacobian is not None:
            theirs = np.array([peer.jacobian_rows(peer.jacobian(e)) for e in s])
            pins = np.array([pin.computeFrameJacobian(model, data, e, tip, frames[peer.jacobian_frame]) for e in s])
            errors.append(np.abs(theirs - pins).max())
        if max(errors) > 1e-9:
            notes[f"{peer.library}/{name}"] = f"not timed: differs from pinocchio by {max(errors):.1e} (> 1e-9)"
            continue
        checked.append(peer)

    calls = [lambda: [chain.forward(e).matrix for e in s], lambda: [chain.jacobian(e) for e in s],
             lambda: chain.forward(qp, backend="c").matrix]
    for peer in checked:
        calls.append(lambda peer=peer: [peer.fk(e) for e in s])
        if peer.jacobian is not None:
            calls.append(lambda peer=peer: [peer.jacobian(e) for e in s])
        if peer.fk_batch is not None:
            calls.append(lambda peer=peer: peer.fk_batch(qp))
    times = iter(interleaved_medians(calls, runs))
    t_fk, t_jac, t_batch = next(times) / singles, next(times) / singles, next(times) / n_pin
    rows = []
    for peer in checked:
        fk = next(times) / singles
        jac = next(times) / singles if peer.jacobian is not None else None
        batch = next(times) / n_pin if peer.fk_batch is not None else None
        rows.append((name, f"{peer.library} {peer.version}", fk, fk / t_fk, jac, jac and jac / t_jac, batch,
                     batch and batch / t_batch))
    rows.insert(0, (name, "cgalab", t_fk, 1.0, t_jac, 1.0, t_batch, 1.0))

    # IK: the first targets of measure()'s, the same random starts for every peer, one target per call
    label, q_cg, t_cg, _, own = cgalab
    ik_rows = []
    for peer in checked:
        if peer.ik is None:
            continue
        k = ik_sizes.get(peer.library, ik_sizes["default"])
        starts = chain.random(k, np.random.default_rng(300))
        answers, flags, seconds = [], [], []
        for target, q0 in zip(targets[:k], starts):
            start = time.perf_counter()
            answer, flag = peer.ik(target, q0)
            seconds.append(time.perf_counter() - start)
            answers.append(answer)
            flags.append(flag)
        strict, loose = reached(chain, np.array(answers), targets[:k])
        ik_rows.append((name, f"{peer.library} {peer.version}", k, strict.mean(), loose.mean(),
                        np.mean(flags) if peer.library == "rtb" else None, float(np.median(seconds)),
                        float(np.mean(seconds)), peer.ik_call))
    k = len(targets)
    ik_rows.insert(0, (name, label, k, solved[0].mean(), solved[1].mean(), np.asarray(own).mean(), t_cg, t_cg,
                       "chain.solve(targets) (tolerance 1e-10, 20 seeds), time = batch time / targets"))
    return rows, ik_rows


def check_ik(name: str, n: int):
    """The issue's IK check: chain.solve on n random reachable targets (FK of random configurations within the
    limits; the first of them are measure()'s), its answers re-checked by reached()."""
    chain, model, data, tip = load(name)
    targets = chain.forward(chain.random(n, np.random.default_rng(16)), backend="c").matrix
    chain.solve(targets[:8], rng=399)  # a fresh chain: its kernels are built (or loaded) before the timing
    start = time.perf_counter()
    result = chain.solve(targets, rng=400)
    seconds = time.perf_counter() - start
    strict, loose = reached(chain, result.q, targets)
    return (name, n, np.asarray(result.success).mean(), strict.mean(), loose.mean(), seconds / n,
            float(np.median(result.iterations)), int(np.max(result.iterations)))


def main() -> None:
    import pinocchio as pin

    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true",
                        help="smaller batches, 50 IK targets (10 for ikpy), the 10^4 check on 500 (smoke test)")
    args = parser.parse_args()
    n = 10**4 if args.quick else 10**5
    n_pin = n // 10
    n_ik = 50 if args.quick else 200
    n_check = 500 if args.quick else 10**4
    ik_sizes = {"default": n_ik, "ikpy": 10 if args.quick else 50}  # ikpy takes ~0.1 s a target here
    runs = 3 if args.quick else 5
    singles = 200

    versions = [p for p, module in (("roboticstoolbox-python", "roboticstoolbox"), ("pygafro", "pygafro"),
                                    ("ikpy", "ikpy")) if importlib.util.find_spec(module) is not None]
    print_machine("numpy", "cgalab", "pin", *versions)
    print(f"date: {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC")
    print(f"medians of {runs} runs, timed interleaved; batches of {n:.0e} configurations, pinocchio's loop timed on "
          f"{n_pin:.0e} and scaled (marked *); ratio = pinocchio time / cgalab time (above 1: cgalab is faster)\n")
    fk_rows, single_rows, ik_rows, peer_rows, peer_ik_rows, notes = [], [], [], [], [], {}
    for name in sorted(TIPS):
        fk_row, single_row, ik_row, robot = measure(name, pin, n, n_pin, n_ik, runs, singles)
        fk_rows.append(fk_row)
        single_rows.append(single_row)
        ik_rows.append(ik_row)
        rows, ik_peers = measure_peers(name, pin, robot, n_pin, runs, singles, ik_sizes, notes)
        peer_rows += rows
        peer_ik_rows += ik_peers
    check_rows = [check_ik(name, n_check) for name in sorted(TIPS)]
    rtb_batch = {r[0]: r[6] for r in peer_rows if r[1].startswith("rtb")}
    rtb_ik = {r[0]: r[6] for r in peer_ik_rows if r[1].startswith("rtb")}

    print_header(f"| {'robot':<7} | {'dof':>3} | {'cgalab FK ns':>12} | {'+ .matrix ns':>12} | {'pin FK ns*':>10} |"
                 f" {'ratio':>6} | {'cgalab J ns':>11} | {'pin J ns*':>9} | {'ratio':>6} |")
    for name, dof, fk, fkm, pfk, jac, pjac in fk_rows:
        print(f"| {name:<7} | {dof:>3} | {fk * 1e9:>12.1f} | {fkm * 1e9:>12.1f} | {pfk * 1e9:>10.0f} |"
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
          f">= 15x rtb: {_versus(rtb_batch, {r[0]: r[3] for r in fk_rows}, 15)}; "
          f"Jacobian <= 80 ns (worst {worst_j:.1f} ns): {'met' if worst_j <= 80 else 'not met'}\n")

    print_header(f"| {'robot':<7} | {'cgalab FK us':>12} | {'pin FK us':>9} | {'/pin':>5} |"
                 f" {'cgalab J us':>11} | {'pin J us':>8} | {'/pin':>5} |")
    for name, fk, pfk, jac, pjac in single_rows:
        print(f"| {name:<7} | {fk * 1e6:>12.2f} | {pfk * 1e6:>9.2f} | {fk / pfk:>5.1f} | {jac * 1e6:>11.2f} |"
              f" {pjac * 1e6:>8.2f} | {jac / pjac:>5.1f} |")
    worst = max(max(r[1] / r[2], r[3] / r[4]) for r in single_rows)
    print(f"\none configuration per call from Python (default backend, chain.forward(q).matrix, chain.jacobian(q)); "
          f"/pin = cgalab time / pinocchio time; target: within 3x (worst {worst:.1f}x): "
          f"{'met' if worst <= 3 else 'not met'}\n")

    print_header(f"| {'robot':<7} | {'targets':>7} | {'cgalab success':>14} | {'in limits, 1e-9':>15} |"
                 f" {'cgalab us/target':>16} | {'pin success':>11} | {'pin in limits':>13} |"
                 f" {'pin median us':>13} | {'pin mean us':>11} | {'cgalab 1/call us':>16} |")
    for name, ok, cg_ok, t_ik, pok, pwithin, pmed, pmean, one in ik_rows:
        print(f"| {name:<7} | {n_ik:>7} | {ok / n_ik:>13.1%} | {cg_ok / n_ik:>14.1%} | {t_ik * 1e6:>16.1f} |"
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
    print(f"target: success >= 99.9 % (the 10^4 check below; here {n_ik} targets, worst {worst_rate:.1%}); "
          f"batched <= 5 us per target (worst {worst_t:.1f} us): {'met' if worst_t <= 5 else 'not met'}; "
          f">= 10x ik_LM of rtb: {_versus(rtb_ik, {r[0]: r[3] for r in ik_rows}, 10)}; single target per call "
          f"<= 50 us (worst {worst_one:.0f} us): {'met' if worst_one <= 50 else 'not met'}\n")

    print_header(f"| {'robot':<7} | {'library':<14} | {'FK us':>7} | {'/cgalab':>7} | {'J us':>7} | {'/cgalab':>7} |"
                 f" {'batch FK ns*':>12} | {'/cgalab':>7} |")
    for name, library, fk, rfk, jac, rjac, batch, rbatch in peer_rows:
        print(f"| {name:<7} | {library:<14} | {fk * 1e6:>7.2f} | {rfk:>7.2f} | {_cell(jac, 1e6, 7, '.2f')} |"
              f" {_cell(rjac, 1, 7, '.2f')} | {_cell(batch, 1e9, 12, '.0f')} | {_cell(rbatch, 1, 7, '.2f')} |")
    print(f"\nthe peers from the same URDF files, checked against pinocchio (FK, batch FK, Jacobian within 1e-9) before "
          f"timing; FK and J: one configuration per call ({singles} calls; cgalab: chain.forward(q).matrix, "
          "chain.jacobian(q); rtb: ets.fkine(q).A, ets.jacob0(q); pygafro: getEEMotor(q).toTransformationMatrix(), "
          "getEEGeometricJacobian(q), a list of twists; ikpy: forward_kinematics); batch FK: one call on "
          f"{n_pin:.0e} configurations (cgalab: chain.forward(q, backend='c').matrix; rtb: ets.fkine(q), an SE3 of "
          "them), per configuration; /cgalab = peer time / cgalab time (above 1: cgalab is faster), cgalab timed in "
          "the same interleaved runs; '-': the library has no such call")
    for key, note in sorted(notes.items()):
        print(f"note: {key}: {note}")
    print()

    print_header(f"| {'robot':<7} | {'solver':<16} | {'targets':>7} | {'in limits, 1e-10':>16} |"
                 f" {'in limits, 1e-6':>15} | {'own flag':>8} | {'median us':>9} | {'mean us':>9} |")
    for name, solver, k, strict, loose, own, median, mean, _ in peer_ik_rows:
        print(f"| {name:<7} | {solver:<16} | {k:>7} | {strict:>16.1%} | {loose:>15.1%} |"
              f" {'-' if own is None else f'{own:.1%}':>8} | {median * 1e6:>9.0f} | {mean * 1e6:>9.0f} |")
    calls = {solver.split()[0]: call for _, solver, *_, call in peer_ik_rows}
    print(f"\nIK of the peers on the first targets of the table above, one target per call, each from the same random "
          f"start within the limits: {'; '.join(f'{k}: {v}' for k, v in calls.items())}. Every answer re-checked: "
          "'in limits, 1e-10' = q within the joint limits and the tip within 1e-10 m and 1e-10 rad of the target "
          "(the angle of R*^T R), '1e-6' the same to 1e-6; 'own flag' = the solver's success flag (rtb's: its "
          "residual 0.5 e^T e < tol, i.e. |e| < 1.4e-5 for tol = 1e-10)\n")

    print_header(f"| {'robot':<7} | {'targets':>7} | {'success':>7} | {'in limits, 1e-10':>16} | {'in limits, 1e-6':>15} |"
                 f" {'us/target':>9} | {'median iterations':>17} | {'max iterations':>14} |")
    for name, k, own, strict, loose, per, median, most in check_rows:
        print(f"| {name:<7} | {k:>7} | {own:>7.2%} | {strict:>16.2%} | {loose:>15.2%} | {per * 1e6:>9.0f} |"
              f" {median:>17.0f} | {most:>14} |")
    worst_check = min(r[3] for r in check_rows)
    print(f"\nthe issue's IK check: chain.solve(targets) on {n_check:,} random reachable targets per robot (FK of random "
          "configurations within the limits, random seeds; one batch, one run), answers re-checked as above; "
          f"target: >= 99.9 % within limits to 1e-10 m and 1e-10 rad (worst {worst_check:.2%}): "
          f"{'met' if worst_check >= 0.999 else 'not met'}")


def _cell(value, scale: float, width: int, spec: str) -> str:
    """A number of a table cell, or '-' where the library has no such call."""
    return f"{'-':>{width}}" if value is None else f"{value * scale:>{width}{spec}}"


def _versus(peer: dict, cgalab: dict, factor: float) -> str:
    """Whether cgalab is at least ``factor`` times faster than a peer on every robot, from per-robot times."""
    if not peer:
        return "not measured (roboticstoolbox not installed)"
    worst = min(peer[name] / cgalab[name] for name in peer)
    return f"{'met' if worst >= factor else 'not met'} (worst {worst:.1f}x)"


if __name__ == "__main__":
    main()
