"""Input checks, normalisation and the 5x5 accumulator of the conformal least-squares fits (thesis sec. 5.2-5.3).

For a point P_i = x_i + x_i^2/2 einf + e0 and a sphere or plane S with coefficients s on (e1, e2, e3, einf, e0),
P_i . S = w_i . s with w_i = G P_i, G the conformal metric (eq. 5.19, 5.26). The least-squares objective
sum_i (P_i . S)^2 is then s^T B s with the accumulator B = sum_i w_i w_i^T = G (sum_i P_i P_i^T) G (eq. 5.28):
one pass over the points and a 5x5 matrix, whatever their number.

Numerical care: the fits other than "thesis-eigen" run on data moved to its (weighted) centroid and scaled to
unit RMS radius, and the result is mapped back. The entries of B grow like |x|^4, so for data far from the origin
or in large units B loses most of its significant digits before the eigenproblem starts; the normalisation keeps
it well conditioned. "thesis-eigen" normalises s^T s = 1 on the raw data, faithful to sec. 5.3, and therefore
depends on the origin and the units.
"""

from __future__ import annotations

from functools import cache
from typing import Any

import numpy as np

from cgalab.algebra import Algebra
from cgalab.cga import point
from cgalab.errors import BatchShapeError, CGAError, DegenerateError


@cache
def conformal_metric(dimension: int) -> np.ndarray:
    """The metric of the conformal model of ``dimension``-D space on (e1 .. e_d, einf, e0): einf . e0 = -1."""
    return Algebra.conformal(dimension).metric.copy()


def check_points(points: Any, weights: Any, minimum: int, dimension: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """Points (..., N, d) and weights (..., N) as float arrays, or a :class:`CGAError` naming the problem."""
    x = np.asarray(points, dtype=float)
    if x.ndim < 2 or x.shape[-1] != dimension:
        raise BatchShapeError(f"points must have shape (..., N, {dimension}), got {x.shape}")
    if x.shape[-2] < minimum:
        raise CGAError(f"this fit needs at least {minimum} points, got {x.shape[-2]}")
    if not np.all(np.isfinite(x)):
        raise CGAError("points contain non-finite values (NaN or infinity)")
    if weights is None:
        w = np.ones(x.shape[:-1])
    else:
        w = np.asarray(weights, dtype=float)
        try:
            w = np.broadcast_to(w, x.shape[:-1])
        except ValueError:
            raise BatchShapeError(f"weights of shape {w.shape} do not match points of shape {x.shape}") from None
        if not np.all(np.isfinite(w)) or np.any(w < 0):
            raise CGAError("weights must be finite and non-negative")
        if np.any(np.sum(w > 0, axis=-1) < minimum):
            raise CGAError(f"this fit needs at least {minimum} points of non-zero weight")
    return x, w


def normalise(x: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(x - m) / sigma with m the weighted centroid and sigma the weighted RMS distance from it."""
    total = np.sum(w, axis=-1)
    mean = np.einsum("...n,...ni->...i", w, x) / total[..., None]
    local = x - mean[..., None, :]
    spread = np.sqrt(np.einsum("...n,...ni,...ni->...", w, local, local) / total)
    if np.any(spread == 0):
        raise DegenerateError("all points coincide: no sphere, plane or circle is determined")
    local /= spread[..., None, None]
    return local, mean, spread


def conformal_rows(x: np.ndarray) -> np.ndarray:
    """The coefficients (d + 2, ..., N) of the conformal points x + x^2/2 einf + e0 (Table 5.1, erratum)."""
    if x.shape[-1] == 3:
        return point(x).values  # the conformal model's own points, stored blade-first
    rows = np.empty((x.shape[-1] + 2,) + x.shape[:-1])
    rows[:-2] = np.moveaxis(x, -1, 0)
    rows[-2] = 0.5 * np.sum(x * x, axis=-1)
    rows[-1] = 1.0
    return rows


def accumulator(x: np.ndarray, w: np.ndarray) -> np.ndarray:
    """B = sum_i w_i G P_i P_i^T G (eq. 5.28), shape (..., d + 2, d + 2)."""
    rows = np.moveaxis(conformal_rows(x), 0, -2)  # (..., d + 2, N)
    weighted = rows if np.all(w == 1) else rows * w[..., None, :]
    moments = weighted @ np.swapaxes(rows, -1, -2)  # sum_i w_i P_i P_i^T: one BLAS pass
    metric = conformal_metric(x.shape[-1])
    return metric @ moments @ metric
