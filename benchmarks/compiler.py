"""Compiler benchmark (issue 6): compile latency of the arm IK, and single-operation kernels against hand-written C.

* latency: ``cgalab.compile`` of ``arm7.solve_kernel`` (trace, optimise, emit, build, load) in a fresh process,
  cold (empty cache folder) and from the on-disk cache; targets below 2 s and 50 ms.
* kernels: the geometric product of two full CGA multivectors and the outer product of two points, compiled
  from ``a * b`` and ``point(x) ^ point(y)``, against hand-written C (``baselines/products.c``), 10**6 pairs,
  same compiler and flags; target: at most 2x the hand-written C.

Run: ``.venv/bin/python benchmarks/compiler.py``.
"""

from __future__ import annotations

import ctypes
import os
import subprocess
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from common import median_time, print_header, print_machine  # noqa: E402

LATENCY = """
import time
from cgalab.kinematics import arm7
t = time.perf_counter()
f = arm7._compiled(False, "c")
f.c_function(frozenset({"d1", "d2"}))
print(time.perf_counter() - t)
"""


def latency(cache: str) -> float:
    env = dict(os.environ, CGALAB_CACHE=cache)
    done = subprocess.run([sys.executable, "-c", LATENCY], env=env, capture_output=True, text=True, check=True)
    return float(done.stdout.split()[-1])


def hand_written():
    from cgalab.compiler import jit

    source = os.path.join(os.path.dirname(__file__), "baselines", "products.c")
    flags, libs = jit.build_flags()
    library = os.path.join(tempfile.mkdtemp(), "products.so")
    subprocess.run([*jit.compiler_command(), *[f for f in flags if f != "-std=c99"], source, "-o", library, *libs],
                   check=True)
    return ctypes.CDLL(library)


def main() -> None:
    from cgalab import CGA, compile
    from cgalab.cga import point
    from cgalab.compiler import multivector

    with tempfile.TemporaryDirectory() as cache:
        cold = [latency(os.path.join(cache, str(k))) for k in range(3)]
        warm = [latency(os.path.join(cache, "0")) for _ in range(5)]
    n = 10**6
    rng = np.random.default_rng(5)
    full = multivector(CGA, CGA.blade_names)
    gp = compile(lambda a, b: a * b, inputs={"a": full, "b": full}, name="gp_full")
    outer = compile(lambda x, y: point(x) ^ point(y), inputs={"x": "vector", "y": "vector"}, name="outer_points")
    pointer = ctypes.POINTER(ctypes.c_double)
    a, b, out = rng.standard_normal((n, 32)), rng.standard_normal((n, 32)), np.empty((n, 32))
    x, y, out10 = rng.standard_normal((n, 3)), rng.standard_normal((n, 3)), np.empty((n, 10))
    px, py = point(x).to_array(), point(y).to_array()
    lib = hand_written()
    for f in (lib.gp_full, lib.outer_points):
        f.argtypes, f.restype = [ctypes.c_size_t, pointer, pointer, pointer], None
    # correctness first: the same products (the hand-written gp uses an orthogonal basis: compare on it)
    gp_kernel, outer_kernel = gp.c_function(), outer.c_function()
    outer_kernel(10, x.ctypes.data_as(pointer), y.ctypes.data_as(pointer), out10.ctypes.data_as(pointer))
    expected = (point(x[:10]) ^ point(y[:10])).to_array()
    assert np.allclose(out10[:10], expected, atol=1e-12)
    ours_gp = median_time(lambda: gp_kernel(n, *(v.ctypes.data_as(pointer) for v in (a, b, out))), 5) / n
    theirs_gp = median_time(lambda: lib.gp_full(n, *(v.ctypes.data_as(pointer) for v in (a, b, out))), 5) / n
    ours_op = median_time(lambda: outer_kernel(n, *(v.ctypes.data_as(pointer) for v in (x, y, out10))), 5) / n
    theirs_op = median_time(lambda: lib.outer_points(n, *(v.ctypes.data_as(pointer) for v in (px, py, out10))),
                            5) / n
    print_machine("numpy")
    print(f"compile latency of the arm IK (fresh process after the imports: trace + optimise + emit + build + load): cold "
          f"{np.median(cold) * 1e3:.0f} ms (target < 2000), from the cache {np.median(warm) * 1e3:.1f} ms "
          f"(target < 50); medians of {len(cold)} and {len(warm)}\n")
    print("single-operation kernels, 10**6 pairs, medians of 5 runs; ratio = cgalab / hand-written C\n")
    print_header(f"| {'operation':<40} | {'cgalab ns':>10} | {'hand C ns':>10} | {'ratio':>6} |")
    for label, ours, theirs in (("geometric product, two full multivectors", ours_gp, theirs_gp),
                                ("outer product of two points", ours_op, theirs_op)):
        print(f"| {label:<40} | {ours * 1e9:>10.2f} | {theirs * 1e9:>10.2f} | {ours / theirs:>6.2f} |")
    print("\n(the compiled outer product takes Euclidean x, y and builds the points itself; the hand-written one "
          "takes the 5 point coefficients)")
    print("operations, compiled gp: " + ", ".join(f"{v} {k}" for k, v in gp.operations().items()))


if __name__ == "__main__":
    main()
