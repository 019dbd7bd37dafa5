"""The three algebraic fits on an accumulator B (thesis sec. 5.2-5.3, CONVENTIONS.md errata).

Each returns the coefficients s on (e1 .. e_d, einf, e0) of the sphere or plane S minimising s^T B s under a
normalisation: e0 coefficient 1 (eq. 5.22, Kasa's fit), s^T s = 1 (sec. 5.3), or the conformal norm S . S = 1
(Pratt's fit: B s = mu G s with the smallest non-negative mu, planes included).
"""

from __future__ import annotations

import numpy as np

from cgalab.errors import DegenerateError
from cgalab.fit.accumulate import conformal_metric


def kasa(b: np.ndarray) -> np.ndarray:
    """Eq. 5.22: fix the e0 coefficient to 1 and solve the normal equations for the rest."""
    n = b.shape[-1]
    system, rhs = b[..., : n - 1, : n - 1], -b[..., : n - 1, n - 1]
    condition = np.linalg.cond(system)
    if np.any(~np.isfinite(condition) | (condition > 1e14)):
        raise DegenerateError("thesis-linear: the points are coplanar or collinear (the sphere is not determined)")
    s = np.linalg.solve(system, rhs[..., None])[..., 0]
    return np.concatenate([s, np.ones(s.shape[:-1] + (1,))], axis=-1)


def eigen(b: np.ndarray) -> np.ndarray:
    """Sec. 5.3: the eigenvector of B with the smallest eigenvalue, normalised s^T s = 1."""
    _, vectors = np.linalg.eigh(b)
    return vectors[..., :, 0]


def pratt(b: np.ndarray) -> np.ndarray:
    """B s = mu G s with the smallest mu >= 0 among eigenvectors of positive conformal norm s^T G s (Pratt 1987).

    This normalises S . S = r^2 (e0 = 1), i.e. the fit of sum (P . S)^2 / (S . S): invariant under moves and
    scalings of the data, and it gives planes (e0 = 0) where the data are flat.
    """
    metric = conformal_metric(b.shape[-1] - 2)
    values, vectors = np.linalg.eig(metric @ b)  # metric is its own inverse
    values, vectors = values.real, vectors.real
    norms = np.einsum("...ik,ij,...jk->...k", vectors, metric, vectors)
    scale = np.max(np.abs(values), axis=-1, keepdims=True)
    admissible = (norms > 1e-12) & (values >= -1e-12 * scale)
    ranked = np.where(admissible, values, np.inf)
    best = np.argmin(ranked, axis=-1)
    if np.any(~np.isfinite(np.take_along_axis(ranked, best[..., None], axis=-1))):
        raise DegenerateError("pratt: no real sphere or plane fits these points (they are collinear)")
    s = np.take_along_axis(vectors, best[..., None, None], axis=-1)[..., 0]
    return s / np.sqrt(np.take_along_axis(norms, best[..., None], axis=-1))
