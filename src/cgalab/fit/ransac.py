"""RANSAC: spheres and planes through data with outliers, from minimal samples in the direct forms."""

from __future__ import annotations

from typing import Any

import numpy as np

from cgalab import cga
from cgalab.errors import CGAError, DegenerateError
from cgalab.fit.accumulate import check_points
from cgalab.fit.result import FitResult
from cgalab.fit.spheres import sphere, sphere_or_plane

MODELS = {"sphere": 4, "plane": 3, "sphere_or_plane": 4}


def _candidates(x: np.ndarray, samples: np.ndarray, model: str) -> tuple[np.ndarray, ...]:
    """Standard forms of the spheres P1^P2^P3^P4 or planes P1^P2^P3^einf of each sample (eq. 2.25, 2.27)."""
    p = [cga.point(x[samples[:, k]]) for k in range(samples.shape[1])]
    direct = p[0] ^ p[1] ^ p[2] ^ (p[3] if model != "plane" else cga.einf)
    s = direct.dual()  # the standard forms s1 e1 + s2 e2 + s3 e3 + s4 einf + s5 e0
    coefficients = np.stack([np.asarray(s[b], dtype=float) for b in ("e1", "e2", "e3", "einf", "e0")], axis=-1)
    size = np.linalg.norm(coefficients, axis=-1)
    scale = np.prod([q.coefficient_norm() for q in p], axis=0)
    valid = size > 1e-9 * scale  # not coincident, collinear or concyclic
    euclid, s4, s5 = coefficients[:, :3], coefficients[:, 3], coefficients[:, 4]
    length = np.linalg.norm(euclid, axis=-1)
    flat = np.abs(s5) <= 1e-9 * np.maximum(length, 1e-300)
    if model == "sphere":
        valid &= ~flat
    with np.errstate(all="ignore"):
        center = euclid / s5[:, None]
        radius = np.sqrt(np.sum(center**2, axis=-1) - 2 * s4 / s5)
        normal, distance = euclid / length[:, None], s4 / length
    valid &= flat | np.isfinite(radius)
    return valid, flat, center, radius, normal, distance


def _distances(x: np.ndarray, flat, center, radius, normal, distance) -> np.ndarray:
    with np.errstate(invalid="ignore"):
        to_sphere = np.abs(np.linalg.norm(x[None] - center[:, None, :], axis=-1) - radius[:, None])
        to_plane = np.abs(x @ normal.T - distance).T
    return np.where(flat[:, None], to_plane, to_sphere)


def ransac(points: Any, model: str = "sphere", threshold: float | None = None, iterations: int = 1000,
           confidence: float = 0.999, method: str = "pratt", rng: Any = None) -> FitResult:
    """Robust fit: minimal samples give candidate spheres/planes, the one explaining most points wins, and the
    model is refitted on its inliers with ``method``. Returns a :class:`FitResult` with ``.inliers``.

    ``threshold`` is the largest distance of an inlier (default: 1% of the data's RMS radius); sampling stops
    early once ``confidence`` says a clean sample was drawn, and never exceeds ``iterations`` samples.
    """
    if model not in MODELS:
        raise CGAError(f"model must be one of {', '.join(MODELS)}, got {model!r}")
    x, _ = check_points(points, None, minimum=MODELS[model])
    if x.ndim != 2:
        raise CGAError("ransac fits one point set at a time: points of shape (N, 3)")
    rng = np.random.default_rng(rng)
    n, size = len(x), MODELS[model]
    if threshold is None:
        threshold = 0.01 * np.sqrt(np.mean(np.sum((x - x.mean(axis=0)) ** 2, axis=-1)))
    best_count, best = -1, None
    drawn, needed, chunk = 0, iterations, 256
    while drawn < min(needed, iterations):
        samples = rng.integers(0, n, (chunk, size))
        distinct = np.all(np.diff(np.sort(samples, axis=1), axis=1) > 0, axis=1)
        samples = samples[distinct]
        drawn += chunk
        if not len(samples):
            continue
        valid, *shape = _candidates(x, samples, model)
        counts = np.where(valid, np.sum(_distances(x, *shape) < threshold, axis=1), -1)
        k = int(np.argmax(counts))
        if counts[k] > best_count:
            best_count, best = int(counts[k]), samples[k]
            ratio = best_count / n
            if 0 < ratio < 1:
                needed = int(np.ceil(np.log(1 - confidence) / np.log(1 - ratio**size)))
            elif ratio == 1:
                needed = 0
    if best is None or best_count < size:
        raise DegenerateError("ransac found no sample that spans the model (all points coincident or collinear?)")
    valid, *shape = _candidates(x, best[None], model)
    inliers = _distances(x, *shape)[0] < threshold
    refit = (sphere if model == "sphere" else sphere_or_plane)(x[inliers], method=method)
    if model == "plane" and refit.kind != "plane":
        refit = sphere_or_plane(x[inliers], method="geometric")
    final = np.abs(_residuals(x, refit)) < threshold
    result = (sphere if model == "sphere" else sphere_or_plane)(x[final], method=method)
    return FitResult(result.kind, result.center, result.radius, result.normal, result.distance, result.vector,
                     lambda: _residuals(x, result), np.where(final, 1.0, 0.0), f"ransac+{method}", final)


def _residuals(x: np.ndarray, fit: FitResult) -> np.ndarray:
    if fit.kind == "plane":
        return x @ np.asarray(fit.normal) - fit.distance
    return np.linalg.norm(x - np.asarray(fit.center), axis=-1) - fit.radius
