"""One target per call (issue 17, "no Python you don't need"): the public call a user makes, against its parts and
a peer, same run.

Timed, each as the median over ``--runs`` rounds of the mean of 1,000 calls on distinct inputs (rows of a
pre-made array, so indexing is part of every row alike):

* ``chain.forward(q[i])`` on the Panda, iiwa and UR5 (the tip's Pose: motor coefficients and matrix), against
  pinocchio's ``forwardKinematics`` + ``updateFramePlacement`` + reading the tip's homogeneous matrix; and
  ``chain.frames(q[i])``;
* ``arm7.solve(w[i], phi[i], d1, d2)`` (thesis ch. 7: an ArmSolution of quaternions and the elbow);
* a ``cgalab.compile`` user function of one entry;
* beside each, its kernel's CPython entry point alone (``kernel.entry(checked=True)``), the floor of a call, and
  ``run_entries`` (the ctypes path every single call took before the entry point).

Targets: ``arm7.solve`` <= 10 us, ``chain.forward`` <= 2 us per call.

Run: ``.venv/bin/python benchmarks/calls.py [--runs 7]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))
from common import print_header, print_machine  # noqa: E402
from robot_models import ROBOTS, TIPS  # noqa: E402

from cgalab import compile  # noqa: E402
from cgalab.kinematics import Chain, arm7  # noqa: E402

CALLS = 1000


def per_call(fns: list, runs: int) -> list[float]:
    """Median over ``runs`` rounds of the mean time of one call of each ``fn(i)``, i = 0 .. CALLS - 1, the
    functions timed in turn within a round (the same machine state for a ratio)."""
    for fn in fns:
        for i in range(20):
            fn(i)
    samples: list[list[float]] = [[] for _ in fns]
    for _ in range(runs):
        for fn, times in zip(fns, samples):
            start = time.perf_counter()
            for i in range(CALLS):
                fn(i)
            times.append((time.perf_counter() - start) / CALLS)
    return [statistics.median(times) for times in samples]


def us(seconds: float) -> str:
    return f"{seconds * 1e6:.2f} us"


def chain_rows(runs: int) -> list[tuple]:
    import pinocchio as pin

    rows = []
    for name in ("panda", "iiwa14", "ur5"):
        chain = Chain.from_urdf(ROBOTS / f"{name}.urdf")
        q = chain.random(CALLS, 1)
        chain.forward(q[0], backend="c"), chain.frames(q[0], backend="c")  # build: the timed calls find it made
        kernel = chain.kernel("forward", "c")
        entry = kernel.entry(checked=True)
        one = [np.ascontiguousarray(q[i:i + 1]) for i in range(CALLS)]
        model = pin.buildModelFromUrdf(str(ROBOTS / f"{name}.urdf"))
        data, tip = model.createData(), model.getFrameId(TIPS[name])

        def pinocchio(i, model=model, data=data, tip=tip, q=q):
            pin.forwardKinematics(model, data, q[i])
            pin.updateFramePlacement(model, data, tip)
            return data.oMf[tip].homogeneous

        assert np.allclose(pinocchio(3), chain.forward(q[3]).matrix, atol=1e-10)
        fns = [lambda i, c=chain, q=q: c.forward(q[i]), lambda i, c=chain, q=q: c.frames(q[i]),
               (lambda i, e=entry, q=q: e(q[i])) if entry else (lambda i: None),
               lambda i, k=kernel, one=one: k.run_entries([one[i]]), pinocchio]
        forward, frames, alone, ctypes_path, peer = per_call(fns, runs)
        rows.append((name, forward, frames, alone if entry else float("nan"), ctypes_path, peer))
    return rows


def arm_row(runs: int) -> tuple:
    rng = np.random.default_rng(2)
    wrist, phi = rng.normal(size=(CALLS, 3)) * 0.4, rng.uniform(0, 2 * np.pi, CALLS)
    arm7.solve(wrist[0], phi[0], 0.5, 0.45)
    kernel = arm7._compiled(False, "auto")
    entry = kernel.entry(checked=True)
    one = [[wrist[i:i + 1].copy(), phi[i:i + 1].copy(), np.array([0.5]), np.array([0.45])] for i in range(CALLS)]
    fns = [lambda i: arm7.solve(wrist[i], phi[i], 0.5, 0.45),
           (lambda i: entry(wrist[i], phi[i], 0.5, 0.45)) if entry else (lambda i: None),
           lambda i: kernel.run_entries(one[i])]
    solve, alone, ctypes_path = per_call(fns, runs)
    return ("arm7.solve", solve, alone if entry else float("nan"), ctypes_path)


def user_row(runs: int) -> tuple:
    @compile(inputs={"x": "vector", "s": "scalar"}, backend="c", name="bench_user")
    def scaled_length(x, s):
        return {"y": x * s, "length": np.sqrt(np.sum(x * x))}

    x = np.random.default_rng(3).normal(size=(CALLS, 3))
    scaled_length(x[0], 2.0)
    entry = scaled_length.entry()
    one = [[x[i:i + 1].copy(), np.array([2.0])] for i in range(CALLS)]
    fns = [lambda i: scaled_length(x[i], 2.0), (lambda i: entry(x[i], 2.0)) if entry else (lambda i: None),
           lambda i: scaled_length.run_entries(one[i])]
    call, alone, ctypes_path = per_call(fns, runs)
    return ("cgalab.compile'd function", call, alone if entry else float("nan"), ctypes_path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--runs", type=int, default=7)
    runs = parser.parse_args().runs
    print_machine("numpy", "pin")
    print(f"\none target per call: median of {runs} rounds of the mean of {CALLS:,} calls\n")
    print_header("| robot | chain.forward | chain.frames | entry point alone | run_entries (ctypes) | pinocchio FK |"
                 " forward / pinocchio |")
    for name, forward, frames, alone, ctypes_path, peer in chain_rows(runs):
        print(f"| {name} | {us(forward)} | {us(frames)} | {us(alone)} | {us(ctypes_path)} | {us(peer)} | "
              f"{forward / peer:.2f} |")
    print()
    print_header("| call | public call | entry point alone | run_entries (ctypes) |")
    for name, call, alone, ctypes_path in (arm_row(runs), user_row(runs)):
        print(f"| {name} | {us(call)} | {us(alone)} | {us(ctypes_path)} |")
    print("\ntargets: arm7.solve <= 10 us, chain.forward <= 2 us per call")


if __name__ == "__main__":
    main()
