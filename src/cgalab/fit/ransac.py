"""RANSAC: spheres and planes through data with outliers, from minimal samples in the direct forms."""

from __future__ import annotations

from typing import Any

import numpy as np

from cgalab import cga
from cgalab.cga.basis import count, parameter
from cgalab.compiler import lazy
from cgalab.errors import BatchShapeError, DegenerateError, ParameterError
from cgalab.fit.accumulate import check_points, local_accumulator
from cgalab.fit.result import FitResult
from cgalab.fit.span import require, span
from cgalab.fit.spheres import best_plane, check_method, dask_or_checked, sphere, sphere_or_plane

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
    """The distances (candidates, points) of the points from each candidate, element by element (so that a
    point's distance is the same in any chunk of the points)."""
    with np.errstate(invalid="ignore"):
        to_sphere = np.abs(np.linalg.norm(x[None] - center[:, None, :], axis=-1) - radius[:, None])
        to_plane = np.abs(np.sum(x[None] * normal[:, None, :], axis=-1) - distance[:, None])
    return np.where(flat[:, None], to_plane, to_sphere)


#: points scored at once against the candidates of a round (bounds the (candidates, points, 3) temporaries)
SCORE_BLOCK = 4096


def _counts(x: np.ndarray, shape: tuple[np.ndarray, ...], threshold: float) -> np.ndarray:
    """How many of the points (N, 3) lie within ``threshold`` of each candidate (``shape``: their parameters)."""
    counts = np.zeros(len(shape[0]), dtype=np.int64)
    for start in range(0, len(x), SCORE_BLOCK):
        counts += np.sum(_distances(x[start : start + SCORE_BLOCK], *shape) < threshold, axis=1)
    return counts


class _Memory:
    """Points (N, 3) in memory as RANSAC reads them: gathered by index, scored, filtered."""

    def __init__(self, x: np.ndarray):
        self.x = x

    def gather(self, indices: np.ndarray) -> np.ndarray:
        return self.x[indices]

    def counts(self, shape: tuple[np.ndarray, ...], threshold: float) -> np.ndarray:
        return _counts(self.x, shape, threshold)

    def within(self, shape: tuple[np.ndarray, ...], threshold: float) -> Any:
        """Which points lie within ``threshold`` of the one candidate of ``shape``."""
        return _within(self.x, shape, threshold)

    def select(self, mask: Any) -> Any:
        return self.x[mask]


class _Dask(_Memory):
    """A dask array of points (N, 3) chunked along N: samples gathered from the chunks that hold them, each
    round's candidates scored per chunk in parallel (one task a chunk, integer counts added), filtered lazily."""

    x: Any  # a dask array (dask ships no type information)

    def gather(self, indices: np.ndarray) -> np.ndarray:
        unique, position = np.unique(indices, return_inverse=True)
        return np.asarray(self.x[unique].compute(), dtype=float)[position.reshape(indices.shape)]

    def counts(self, shape: tuple[np.ndarray, ...], threshold: float) -> np.ndarray:
        parts = self.x.map_blocks(
            _chunk_counts,
            shape,
            threshold,
            dtype=np.int64,
            drop_axis=1,
            new_axis=1,
            chunks=((1,) * self.x.numblocks[0], (len(shape[0]),)),
        )
        return np.asarray(parts.sum(axis=0).compute())

    def within(self, shape: tuple[np.ndarray, ...], threshold: float) -> Any:
        return self.x.map_blocks(_within, shape, threshold, dtype=bool, drop_axis=1)

    def select(self, mask: Any) -> Any:
        return self.x[mask].compute_chunk_sizes()  # (one pass: the fits need the number of points)


def _within(x: np.ndarray, shape: tuple[np.ndarray, ...], threshold: float) -> np.ndarray:
    """Which of the points (N, 3) lie within ``threshold`` of the one candidate of ``shape``."""
    return np.concatenate(
        [_distances(x[start : start + SCORE_BLOCK], *shape)[0] < threshold for start in range(0, len(x), SCORE_BLOCK)]
        or [np.zeros(0, dtype=bool)]
    )


def _chunk_counts(x: np.ndarray, shape: tuple[np.ndarray, ...], threshold: float) -> np.ndarray:
    """One chunk's counts (1, candidates) (what a dask task of :class:`_Dask` returns)."""
    return _counts(np.asarray(x, dtype=float), shape, threshold)[None]


def ransac(
    points: Any,
    model: str = "sphere",
    threshold: float | None = None,
    iterations: int = 1000,
    confidence: float = 0.999,
    method: str = "pratt",
    rng: Any = None,
) -> FitResult:
    """Robust fit: minimal samples give candidate spheres/planes, the one explaining most points wins, and the
    model is refitted on its inliers with ``method`` (a plane: the orthogonal-regression plane). Returns a
    :class:`FitResult` with ``.inliers``.

    ``threshold`` (> 0) is the largest distance of an inlier (default: 1% of the data's RMS radius); sampling
    stops early once ``confidence`` (in (0, 1)) says a clean sample was drawn, and never exceeds ``iterations``
    (>= 1) samples. Bad settings raise :class:`~cgalab.errors.ParameterError`; points that span no model at all
    (coincident, collinear, or coplanar for a sphere) raise :class:`~cgalab.errors.DegenerateError`, as the fits do.

    ``points`` may be a dask array (N, 3) chunked along N (an algebraic ``method``): the samples are drawn as in
    memory (indices into all N points, from ``rng``) and gathered from their chunks, each round of up to 256
    candidates is scored chunk by chunk in parallel, and the refits are the dask fits of the inliers; the
    chosen sample is the in-memory one whatever the chunks (a point's distance is computed the same in any
    chunk and counts are integers), the fits agree with the in-memory ones to ~1e-15; ``inliers`` and the
    residuals are dask arrays.
    """
    if model not in MODELS:
        raise ParameterError(f"model must be one of {', '.join(MODELS)}, got {model!r}")
    check_method(method)
    iterations = count(iterations, "iterations", 1)
    confidence = parameter(confidence, "confidence", 0.0, 1.0, closed=False)
    if lazy.is_dask(points):
        x, _ = dask_or_checked(points, None, MODELS[model], method)
        source: _Memory = _Dask(x)
    else:
        x, _ = check_points(points, None, minimum=MODELS[model])
        if x.ndim != 2:
            raise BatchShapeError("ransac fits one point set at a time: points of shape (N, 3)")
        source = _Memory(x)
    b, origin, spread = local_accumulator(x, None, "interpreted")
    require(
        span(b, origin, spread),
        3 if model == "sphere" else 2,
        f"fit.ransac ({model})",
        model.replace("_", " "),
        " (the best sphere has infinite radius: use model='sphere_or_plane')" if model == "sphere" else "",
    )
    threshold = 0.01 * float(spread) if threshold is None else parameter(threshold, "threshold", 0.0, closed=False)
    best, drawn = _best_sample(source, len(x), model, threshold, iterations, confidence, np.random.default_rng(rng))
    if best is None:
        raise DegenerateError(
            f"fit.ransac: none of the {drawn} samples of {MODELS[model]} points spans a "
            f"{model.replace('_', ' ')} (most points lie on one line or circle?); raise iterations"
        )
    valid, *shape = _candidates(source.gather(best), np.arange(len(best))[None], model)
    refit = _refit(source.select(source.within(tuple(shape), threshold)), model, method)
    final = np.abs(_residuals(x, refit)) < threshold
    result = _refit(source.select(final), model, method)
    return FitResult(
        result.kind,
        result.center,
        result.radius,
        result.normal,
        result.distance,
        result.vector,
        lambda: _residuals(x, result),
        np.where(final, 1.0, 0.0),
        f"ransac+{method}",
        final,
    )


def _best_sample(
    source: _Memory, n: int, model: str, threshold: float, iterations: int, confidence: float, rng: np.random.Generator
) -> tuple[np.ndarray | None, int]:
    """The minimal sample (indices) whose candidate has most points within ``threshold``, and how many were
    drawn.

    Samples are drawn in rounds, at most ``iterations`` in all, and no more once ``confidence`` says that one
    of them was all inliers: 1 - (1 - ratio^size)^k >= confidence for the best inlier ratio so far.
    """
    size = MODELS[model]
    best_count, best = size - 1, None  # a candidate must explain at least its own sample
    drawn, needed = 0, iterations
    while drawn < min(needed, iterations):
        chunk = min(256, iterations - drawn)
        samples = rng.integers(0, n, (chunk, size))
        drawn += chunk
        samples = samples[np.all(np.diff(np.sort(samples, axis=1), axis=1) > 0, axis=1)]
        if not len(samples):
            continue
        gathered = source.gather(samples)  # (samples, size, 3)
        valid, *shape = _candidates(
            gathered.reshape(-1, 3), np.arange(gathered[..., 0].size).reshape(samples.shape), model
        )
        counts = np.where(valid, source.counts(tuple(shape), threshold), -1)
        k = int(np.argmax(counts))
        if counts[k] > best_count:
            best_count, best = int(counts[k]), samples[k]
            ratio = best_count / n
            needed = 0 if ratio == 1 else int(np.ceil(np.log1p(-confidence) / np.log1p(-(ratio**size))))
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
