"""RANSAC: spheres and planes through data with outliers, from minimal samples in the direct forms."""

from __future__ import annotations

from typing import Any

import numpy as np

from cgalab import cga
from cgalab.errors import BatchShapeError, DegenerateError, ParameterError
from cgalab.cga.basis import count, parameter
from cgalab.fit.accumulate import check_points, local_accumulator
from cgalab.fit.result import FitResult
from cgalab.fit.span import require, span
from cgalab.fit.spheres import best_plane, check_method, sphere, sphere_or_plane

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
    model is refitted on its inliers with ``method`` (a plane: the orthogonal-regression plane). Returns a
    :class:`FitResult` with ``.inliers``.

    ``threshold`` (> 0) is the largest distance of an inlier (default: 1% of the data's RMS radius); sampling
    stops early once ``confidence`` (in (0, 1)) says a clean sample was drawn, and never exceeds ``iterations``
    (>= 1) samples. Bad settings raise :class:`~cgalab.errors.ParameterError`; points that span no model at all
    (coincident, collinear, or coplanar for a sphere) raise :class:`~cgalab.errors.DegenerateError`, as the fits do.
    """
    if model not in MODELS:
        raise ParameterError(f"model must be one of {', '.join(MODELS)}, got {model!r}")
    check_method(method)
    iterations = count(iterations, "iterations", 1)
    confidence = parameter(confidence, "confidence", 0.0, 1.0, closed=False)
    x, _ = check_points(points, None, minimum=MODELS[model])
    if x.ndim != 2:
        raise BatchShapeError("ransac fits one point set at a time: points of shape (N, 3)")
    b, origin, spread = local_accumulator(x, None, "interpreted")
    require(span(b, origin, spread), 3 if model == "sphere" else 2, f"fit.ransac ({model})", model.replace("_", " "),
            " (the best sphere has infinite radius: use model='sphere_or_plane')" if model == "sphere" else "")
    threshold = 0.01 * float(spread) if threshold is None else parameter(threshold, "threshold", 0.0, closed=False)
    best, drawn = _best_sample(x, model, threshold, iterations, confidence, np.random.default_rng(rng))
    if best is None:
        raise DegenerateError(f"fit.ransac: none of the {drawn} samples of {MODELS[model]} points spans a "
                              f"{model.replace('_', ' ')} (most points lie on one line or circle?); raise iterations")
    valid, *shape = _candidates(x, best[None], model)
    inliers = _distances(x, *shape)[0] < threshold
    refit = _refit(x[inliers], model, method)
    final = np.abs(_residuals(x, refit)) < threshold
    result = _refit(x[final], model, method)
    return FitResult(result.kind, result.center, result.radius, result.normal, result.distance, result.vector,
                     lambda: _residuals(x, result), np.where(final, 1.0, 0.0), f"ransac+{method}", final)


def _best_sample(x: np.ndarray, model: str, threshold: float, iterations: int, confidence: float,
                 rng: np.random.Generator) -> tuple[np.ndarray | None, int]:
    """The minimal sample whose candidate has most points within ``threshold``, and how many were drawn.

    Samples are drawn in chunks, at most ``iterations`` in all, and no more once ``confidence`` says that one
    of them was all inliers: 1 - (1 - ratio^size)^k >= confidence for the best inlier ratio so far.
    """
    n, size = len(x), MODELS[model]
    best_count, best = size - 1, None  # a candidate must explain at least its own sample
    drawn, needed = 0, iterations
    while drawn < min(needed, iterations):
        chunk = min(256, iterations - drawn)
        samples = rng.integers(0, n, (chunk, size))
        drawn += chunk
        samples = samples[np.all(np.diff(np.sort(samples, axis=1), axis=1) > 0, axis=1)]
        if not len(samples):
            continue
        valid, *shape = _candidates(x, samples, model)
        counts = np.where(valid, np.sum(_distances(x, *shape) < threshold, axis=1), -1)
        k = int(np.argmax(counts))
        if counts[k] > best_count:
            best_count, best = int(counts[k]), samples[k]
            ratio = best_count / n
            needed = 0 if ratio == 1 else int(np.ceil(np.log1p(-confidence) / np.log1p(-ratio**size)))
    return best, drawn


def _refit(x: np.ndarray, model: str, method: str) -> FitResult:
    """The model fitted to the inliers: a sphere, a plane (orthogonal regression) or either."""
    if model == "plane":
        return best_plane(x)
    return (sphere if model == "sphere" else sphere_or_plane)(x, method=method)


def _residuals(x: np.ndarray, fit: FitResult) -> np.ndarray:
    if fit.kind == "plane":
        return x @ np.asarray(fit.normal) - fit.distance
    return np.linalg.norm(x - np.asarray(fit.center), axis=-1) - fit.radius
