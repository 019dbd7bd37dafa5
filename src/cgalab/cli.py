"""The ``cgalab`` command line."""

from __future__ import annotations

import argparse
from collections.abc import Sequence


def demo() -> None:
    """Print the thesis's worked examples: the sphere translation (eq. 2.40-2.45) and a circle intersection."""
    from cgalab.algebra import CGA

    e1, e2, e3, einf, e0 = CGA.e1, CGA.e2, CGA.e3, CGA.einf, CGA.e0
    print("cgalab demo: the conformal algebra G(4,1) on e1, e2, e3, einf, e0 (thesis Table 2.4)\n")
    sphere = -einf + e0
    translator = 1 - 2 * e1 * einf
    print("Translation of a sphere (thesis eq. 2.40-2.45)")
    print(f"  S = {sphere}            unit sphere at the origin, S = P - r^2/2 einf (eq. 2.24)")
    print(f"  T = {translator}         translator by t = 4 e1, T = 1 - t einf / 2 (eq. 2.42)")
    print(f"  T S ~T = {translator.sandwich(sphere)}  (eq. 2.45: centre 4 e1, same radius)\n")

    def point(x: float, y: float, z: float):
        return x * e1 + y * e2 + z * e3 + 0.5 * (x * x + y * y + z * z) * einf + e0

    s1 = point(0, 0, 0) - 0.5 * einf  # radius 1 at the origin
    s2 = point(1, 0, 0) - 0.5 * einf  # radius 1 at (1, 0, 0)
    circle = s1 ^ s2
    print("Intersection of two spheres: Z = S1 ^ S2 (thesis eq. 2.28)")
    print(f"  S1 = {s1}")
    print(f"  S2 = {s2}")
    print(f"  Z  = {circle}")
    on_circle = point(0.5, 3**0.5 / 2, 0)
    off_circle = point(0.5, 0, 0)
    print(f"  P(0.5, sqrt(3)/2, 0) | Z = {(on_circle | circle).prune(1e-12)}   (on the circle: zero)")
    print(f"  P(0.5, 0, 0) | Z         = {(off_circle | circle).prune(1e-12)}   (inside it: not zero)")


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="cgalab", description="Conformal Geometric Algebra toolkit")
    commands = parser.add_subparsers(dest="command", required=True)
    commands.add_parser("demo", help="print the thesis's worked examples")
    args = parser.parse_args(argv)
    if args.command == "demo":
        demo()
    return 0
