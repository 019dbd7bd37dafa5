"""Radius bias of every fitting method against the angle of the spherical cap the points cover (issue 4).

Points on caps of a unit sphere with Gaussian noise of 0.01; for each cap angle the mean fitted radius minus 1
over 40 point sets of 200 points, for every method. Writes ``docs/fit_accuracy.png`` and prints the table.

Run: ``.venv/bin/python benchmarks/fit_accuracy.py``.
"""

from __future__ import annotations

import os

import numpy as np

from cgalab import fit

NOISE = 0.01
ANGLES = (10, 15, 20, 30, 45, 60, 90, 135, 180)


def caps(angle: float, rng: np.random.Generator, sets: int = 40, n: int = 200) -> np.ndarray:
    z = rng.uniform(np.cos(np.radians(angle)), 1, (sets, n))
    phi = rng.uniform(0, 2 * np.pi, (sets, n))
    s = np.sqrt(1 - z * z)
    p = np.stack([s * np.cos(phi), s * np.sin(phi), z], axis=-1)
    return p + NOISE * rng.standard_normal(p.shape)


def main() -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rng = np.random.default_rng(2006)
    bias = {method: [] for method in fit.METHODS}
    for angle in ANGLES:
        points = caps(angle, rng)
        for method in fit.METHODS:
            bias[method].append(float(np.mean(fit.sphere(points, method=method).radius) - 1.0))
    print("cap angle | " + " | ".join(f"{m:>13}" for m in fit.METHODS))
    for i, angle in enumerate(ANGLES):
        print(f"{angle:>9} | " + " | ".join(f"{bias[m][i]:>13.5f}" for m in fit.METHODS))

    figure, axis = plt.subplots(figsize=(7, 4.2))
    for method, style in zip(fit.METHODS, ("o-", "s-", "^-", "x--")):
        axis.plot(ANGLES, bias[method], style, label=method)
    axis.axhspan(-NOISE, NOISE, color="0.9", label="noise level")
    axis.set_xlabel("cap half-angle (degrees)")
    axis.set_ylabel("mean radius bias (unit sphere)")
    axis.set_yscale("symlog", linthresh=1e-3)
    axis.set_title(f"Radius bias of the sphere fits, noise {NOISE}, 40 sets of 200 points")
    axis.legend()
    axis.grid(True, alpha=0.3)
    figure.tight_layout()
    target = os.path.join(os.path.dirname(__file__), "..", "docs", "fit_accuracy.png")
    figure.savefig(target, dpi=110)
    print(f"\nwrote {os.path.normpath(target)}")


if __name__ == "__main__":
    main()
