"""Engine benchmark: cgalab against clifford and kingdon, side by side in one run (issue 2).

Rows: import time; first-call latency of a product on new types; geometric product of two full multivectors;
outer product of two conformal points; sphere ^ sphere; rotor sandwich on a point; the same sandwich on 10**6
points, where a hand-written NumPy expression of the same formula is the reference. Each number is the
median of repeated runs; ratios are cgalab / peer (below 1 means cgalab is faster).

Run: ``make bench`` (or ``.venv/bin/python benchmarks/engine.py [--quick]``).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import textwrap

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from common import fmt, median_seconds, print_header, print_machine  # noqa: E402

RNG = np.random.default_rng(0)
BATCH = 10**6


def in_fresh_process(code: str, runs: int) -> float:
    """Median of the number a fresh interpreter prints for ``code`` (after one discarded warm-up run).

    Bytecode caching is switched on for these processes (some shells set PYTHONDONTWRITEBYTECODE), so every
    library is imported from its .pyc files as it would be after installation.
    """
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    values = []
    for _ in range(runs + 1):
        out = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], check=True, capture_output=True,
                             text=True, env=env).stdout
        values.append(float(out.strip().splitlines()[-1]))
    return statistics.median(values[1:])


IMPORT = {
    "cgalab": "from cgalab.algebra import CGA",
    "clifford": "from clifford import g3c",
    "kingdon": "from kingdon import Algebra; alg = Algebra(4, 1)",
}

FIRST_CALL = {
    "cgalab": """
        from cgalab.algebra import CGA
        p = CGA.vector([1.0, 2.0, 3.0, 7.0, 1.0]); q = CGA.vector([0.5, 0.1, 0.2, 0.15, 1.0])
        t = time.perf_counter(); p ^ q; print(time.perf_counter() - t)""",
    "clifford": """
        from clifford import g3c
        p = g3c.up(1.0 * g3c.e1 + 2.0 * g3c.e2 + 3.0 * g3c.e3); q = g3c.up(0.5 * g3c.e1 + 0.1 * g3c.e2)
        t = time.perf_counter(); p ^ q; print(time.perf_counter() - t)""",
    "kingdon": """
        from kingdon import Algebra
        alg = Algebra(4, 1)
        p = alg.vector([1.0, 2.0, 3.0, 7.0, 1.0]); q = alg.vector([0.5, 0.1, 0.2, 0.15, 1.0])
        t = time.perf_counter(); p ^ q; print(time.perf_counter() - t)""",
}


class Cgalab:
    name = "cgalab"

    def __init__(self):
        from cgalab.algebra import CGA

        self.alg = CGA

    def full(self, values):
        return self.alg.from_dense(values)

    def point(self, x):
        return self.alg.vector([x[0], x[1], x[2], 0.5 * x @ x, 1.0])

    def sphere(self, c, r):
        return self.alg.vector([c[0], c[1], c[2], 0.5 * (c @ c - r * r), 1.0])

    def rotor(self, q):
        return self.alg.multivector(q, blades=["1", "e1^e2", "e1^e3", "e2^e3"])

    def sandwich(self, rotor, x):
        return rotor.sandwich(x)

    def points(self, xyz):
        sq = 0.5 * np.einsum("ij,ij->i", xyz, xyz)
        return self.alg.vector(np.column_stack([xyz, sq, np.ones(len(xyz))]))


class Clifford:
    name = "clifford"

    def __init__(self):
        from clifford import g3c

        self.g = g3c
        self.layout = g3c.layout
        self.basis = [g3c.e1, g3c.e2, g3c.e3, g3c.einf, g3c.eo]
        self.blades = [self.layout.scalar, g3c.e12, g3c.e13, g3c.e23]

    def full(self, values):
        return self.layout.MultiVector(values)

    def point(self, x):
        return self.g.up(x[0] * self.g.e1 + x[1] * self.g.e2 + x[2] * self.g.e3)

    def sphere(self, c, r):
        return self.point(c) - 0.5 * r * r * self.g.einf

    def rotor(self, q):
        return sum(c * b for c, b in zip(q, self.blades))

    def sandwich(self, rotor, x):
        return rotor * x * ~rotor

    def batch_sandwich(self):
        """clifford has no batched multivectors: its idiom is a numba loop over value arrays."""
        import numba

        gmt = self.layout.gmt_func

        @numba.njit(cache=False)
        def apply(rotor, reverse, values):
            out = np.empty_like(values)
            for n in range(values.shape[0]):
                out[n] = gmt(gmt(rotor, values[n]), reverse)
            return out

        return apply


class Kingdon:
    name = "kingdon"

    def __init__(self):
        from kingdon import Algebra

        self.alg = Algebra(4, 1)  # e1..e4 square +1, e5 -1: einf = e4 + e5, eo = (e5 - e4) / 2

    def full(self, values):
        return self.alg.multivector(values)

    def _conformal(self, x, einf_coef):
        # x e_i + einf_coef einf + eo on kingdon's orthogonal basis
        return self.alg.vector([x[0], x[1], x[2], einf_coef - 0.5, einf_coef + 0.5])

    def point(self, x):
        return self._conformal(x, 0.5 * x @ x)

    def sphere(self, c, r):
        return self._conformal(c, 0.5 * (c @ c - r * r))

    def rotor(self, q):
        return self.alg.multivector(e=q[0], e12=q[1], e13=q[2], e23=q[3])

    def sandwich(self, rotor, x):
        return rotor >> x

    def points(self, xyz):
        sq = 0.5 * np.einsum("ij,ij->i", xyz, xyz)
        return self.alg.vector(np.array([xyz[:, 0], xyz[:, 1], xyz[:, 2], sq - 0.5, sq + 0.5]))


def rotation_matrix(q):
    """The rotation matrix of the rotor q = s + b12 e1^e2 + b13 e1^e3 + b23 e2^e3, worked out by hand."""
    s, b12, b13, b23 = q
    return np.array([
        [s * s - b12 * b12 - b13 * b13 + b23 * b23, 2 * (s * b12 - b13 * b23), 2 * (s * b13 + b12 * b23)],
        [-2 * (s * b12 + b13 * b23), s * s - b12 * b12 + b13 * b13 - b23 * b23, 2 * (s * b23 - b12 * b13)],
        [-2 * (s * b13 - b12 * b23), -2 * (s * b23 + b12 * b13), s * s + b12 * b12 - b13 * b13 - b23 * b23],
    ])


def numpy_rotor_sandwich(q, rows):
    """Hand-written NumPy: the rotor's rotation matrix applied to coordinate rows (5, N), the layout that
    suits element-wise NumPy best (contiguous rows)."""
    m = rotation_matrix(q)
    out = np.empty_like(rows)
    x, y, z = rows[0], rows[1], rows[2]
    out[0] = m[0, 0] * x + m[0, 1] * y + m[0, 2] * z
    out[1] = m[1, 0] * x + m[1, 1] * y + m[1, 2] * z
    out[2] = m[2, 0] * x + m[2, 1] * y + m[2, 2] * z
    out[3] = rows[3]
    out[4] = rows[4]
    return out


def numpy_rotation_matmul(q, pts):
    """The expert NumPy version: the same rotation matrix applied with one matmul."""
    m = rotation_matrix(q)
    out = pts.copy()
    out[:, :3] = pts[:, :3] @ m.T
    return out


def check_agreement(cg: Cgalab, q, xyz):
    """The numbers compared are the same numbers: all libraries give the same rotated point."""
    p = cg.sandwich(cg.rotor(q), cg.point(xyz[0])).values
    rows = cg.points(xyz[:1]).values
    np.testing.assert_allclose(p, numpy_rotor_sandwich(q, rows)[:, 0], atol=1e-12)
    np.testing.assert_allclose(p, numpy_rotation_matmul(q, rows.T.copy())[0], atol=1e-12)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="fewer repeats and a 10**5 batch (smoke test)")
    args = parser.parse_args()
    runs = 3 if args.quick else 7
    batch = 10**5 if args.quick else BATCH

    libs = [Cgalab(), Clifford(), Kingdon()]
    rows: list[tuple[str, dict[str, float]]] = []

    rows.append(("import (fresh process)", {
        name: in_fresh_process(f"import time; t = time.perf_counter(); {code}; print(time.perf_counter() - t)", runs)
        for name, code in IMPORT.items()}))
    rows.append(("first product on new types", {
        name: in_fresh_process("import time\n" + textwrap.dedent(code), runs) for name, code in FIRST_CALL.items()}))

    full_a, full_b = RNG.standard_normal(32), RNG.standard_normal(32)
    x, y = RNG.standard_normal(3), RNG.standard_normal(3)
    q = RNG.standard_normal(4)
    q /= np.linalg.norm(q)
    xyz = RNG.standard_normal((batch, 3))
    check_agreement(libs[0], q, xyz)

    def per_lib(make):
        return {lib.name: median_seconds(make(lib), repeats=runs) for lib in libs}

    def full_gp(lib):
        a, b = lib.full(full_a), lib.full(full_b)
        return lambda: a * b

    def outer_points(lib):
        a, b = lib.point(x), lib.point(y)
        return lambda: a ^ b

    def sphere_sphere(lib):
        a, b = lib.sphere(x, 1.5), lib.sphere(y, 0.7)
        return lambda: a ^ b

    def sandwich_point(lib):
        r, p = lib.rotor(q), lib.point(x)
        return lambda: lib.sandwich(r, p)

    rows.append(("geometric product, full x full", per_lib(full_gp)))
    rows.append(("outer product of two points", per_lib(outer_points)))
    rows.append(("sphere ^ sphere", per_lib(sphere_sphere)))
    rows.append(("rotor sandwich on a point", per_lib(sandwich_point)))

    cg, cl, kg = libs
    rotor, pts = cg.rotor(q), cg.points(xyz)
    kr, kpts = kg.rotor(q), kg.points(xyz)
    apply = cl.batch_sandwich()
    cr = cl.rotor(q)
    cvalues = np.zeros((batch, 32))  # clifford's dense values of the same points: e1, e2, e3, e4 = e+, e5 = e-
    sq = 0.5 * np.einsum("ij,ij->i", xyz, xyz)
    cvalues[:, 1:6] = np.column_stack([xyz, sq - 0.5, sq + 0.5])
    big = {
        "cgalab": median_seconds(lambda: cg.sandwich(rotor, pts), repeats=runs, budget=0.3),
        "clifford": median_seconds(lambda: apply(cr.value, (~cr).value, cvalues), repeats=runs, budget=0.3),
        "kingdon": median_seconds(lambda: kr >> kpts, repeats=runs, budget=0.3),
    }
    soa, block = pts.values, pts.to_array()  # each NumPy version gets the layout it prefers
    numpy_time = median_seconds(lambda: numpy_rotor_sandwich(q, soa), repeats=runs, budget=0.3)
    matmul_time = median_seconds(lambda: numpy_rotation_matmul(q, block), repeats=runs, budget=0.3)
    rows.append((f"rotor sandwich on {batch:.0e} points", big))

    print_machine("numpy", "cgalab", "clifford", "kingdon", "numba")
    print(f"medians of {runs} runs; ratio = cgalab / peer (below 1: cgalab is faster)\n")
    header = f"| {'operation':<34} | {'cgalab':>10} | {'clifford':>10} | {'kingdon':>10} | {'/clifford':>9} | {'/kingdon':>8} |"
    print_header(header)
    for name, t in rows:
        print(f"| {name:<34} | {fmt(t['cgalab']):>10} | {fmt(t['clifford']):>10} | {fmt(t['kingdon']):>10} | "
              f"{t['cgalab'] / t['clifford']:>9.3f} | {t['cgalab'] / t['kingdon']:>8.3f} |")
    print(f"\nhand-written NumPy, the same {batch:.0e} points:")
    print(f"  rotation-matrix formula on coordinate rows: {fmt(numpy_time)}; "
          f"cgalab / numpy = {big['cgalab'] / numpy_time:.2f} (target: below 2)")
    print(f"  the same matrix as one matmul on the xyz block: {fmt(matmul_time)}; "
          f"cgalab / numpy = {big['cgalab'] / matmul_time:.2f}")


if __name__ == "__main__":
    main()
