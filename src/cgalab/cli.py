"""The ``cgalab`` command line."""

from __future__ import annotations

import argparse
from collections.abc import Sequence


def demo() -> None:
    """Print the thesis's worked examples: the sphere translation (eq. 2.40-2.45) and a circle intersection."""
    from cgalab import cga

    e1, einf, e0 = cga.e1, cga.einf, cga.e0
    print("cgalab demo: the conformal algebra G(4,1) on e1, e2, e3, einf, e0 (thesis Table 2.4)\n")
    sphere = -einf + e0
    translator = 1 - 2 * e1 * einf
    print("Translation of a sphere (thesis eq. 2.40-2.45)")
    print(f"  S = {sphere}            the sphere of radius sqrt(2) at the origin, S = P - r^2/2 einf (eq. 2.24)")
    print(f"  T = {translator}         translator by t = 4 e1, T = 1 - t einf / 2 (eq. 2.42)")
    moved = cga.apply(translator, sphere)
    found = cga.classify(moved)
    print(f"  T S ~T = {moved}  (eq. 2.45: a {found.kind} of radius {found.radius:.6g} at {_clean(found.center)})\n")

    s1 = cga.sphere([0, 0, 0], 1.0)
    s2 = cga.sphere([1, 0, 0], 1.0)
    circle = s1 ^ s2
    print("Intersection of two spheres: Z = S1 ^ S2 (thesis eq. 2.28)")
    print(f"  S1 = {s1}")
    print(f"  S2 = {s2}")
    print(f"  Z  = {circle}")
    z = cga.classify(circle)
    print(f"  classify(Z): {z.kind}, centre {_clean(z.center)}, radius {z.radius:.6g} (sqrt(3)/2), "
          f"normal {_clean(z.normal)}")
    on_circle = cga.point([0.5, 3**0.5 / 2, 0])
    off_circle = cga.point([0.5, 0, 0])
    print(f"  P(0.5, sqrt(3)/2, 0) | Z = {(on_circle | circle).prune(1e-12)}   (on the circle: zero)")
    print(f"  P(0.5, 0, 0) | Z         = {(off_circle | circle).prune(1e-12)}   (inside it: not zero)")
    plane = cga.plane([0, 0, 1], 0.0)
    pair = circle ^ plane
    first, second = cga.dissect(pair)
    print(f"  Z ^ (plane z = 0) is a point pair (eq. 2.33) at {_clean(cga.down(first))} and "
          f"{_clean(cga.down(second))} (eq. 6.11)")


def _clean(values) -> list[float]:
    """Coordinates rounded for printing, without negative zeros."""
    import numpy as np

    return (np.round(values, 6) + 0.0).tolist()


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="cgalab", description="Conformal Geometric Algebra toolkit")
    commands = parser.add_subparsers(dest="command", required=True)
    commands.add_parser("demo", help="print the thesis's worked examples")
    args = parser.parse_args(argv)
    if args.command == "demo":
        demo()
    return 0
