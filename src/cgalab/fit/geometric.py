"""Geometric (orthogonal-distance) refinement: Levenberg-Marquardt for spheres, PCA for planes, batched."""

from __future__ import annotations

import numpy as np

from cgalab.compiler import lazy


def refine_sphere(
    x: np.ndarray, w: np.ndarray, center: np.ndarray, radius: np.ndarray, iterations: int = 100
) -> tuple[np.ndarray, np.ndarray]:
    """Minimise sum_i w_i (|x_i - c| - r)^2 from a start (c, r), for every set of a batch at once.

    Levenberg-Marquardt on the d + 1 parameters (c, r) with residual |x_i - c| - r and Jacobian
    (-(x_i - c)/|x_i - c|, -1); steps that do not lower the cost raise the damping and are undone.
    """
    c, r = center.copy(), radius.copy()
    damping = np.full(r.shape, 1e-3)

    def cost_and_parts(c, r):
        delta = x - c[..., None, :]
        dist = np.sqrt(np.sum(delta * delta, axis=-1))
        res = dist - r[..., None]
        return np.sum(w * res * res, axis=-1), delta, dist, res

    cost, delta, dist, res = cost_and_parts(c, r)
    d = x.shape[-1]
    for _ in range(iterations):
        with np.errstate(all="ignore"):
            unit = delta / np.where(dist > 0, dist, 1.0)[..., None]
        jac = np.concatenate([-unit, -np.ones(unit.shape[:-1] + (1,))], axis=-1)  # (..., N, d + 1)
        jtj = np.einsum("...ni,...n,...nj->...ij", jac, w, jac)
        jtr = np.einsum("...ni,...n,...n->...i", jac, w, res)
        diagonal = np.diagonal(jtj, axis1=-2, axis2=-1)
        step = np.linalg.solve(
            jtj + (damping[..., None] * (diagonal + 1e-12))[..., None] * np.eye(d + 1), -jtr[..., None]
        )[..., 0]
        new_c, new_r = c + step[..., :d], r + step[..., d]
        new_cost, new_delta, new_dist, new_res = cost_and_parts(new_c, new_r)
        better = new_cost <= cost
        c = np.where(better[..., None], new_c, c)
        r = np.where(better, new_r, r)
        cost = np.where(better, new_cost, cost)
        delta = np.where(better[..., None, None], new_delta, delta)
        dist = np.where(better[..., None], new_dist, dist)
        res = np.where(better[..., None], new_res, res)
        damping = np.where(better, damping / 3, damping * 4)
        if np.all(np.max(np.abs(step), axis=-1) <= 1e-14 * (1 + np.abs(r))) or np.all(damping > 1e12):
            break
    # Near the minimum the cost no longer resolves a flat valley (its changes drown in round-off), so finish with
    # plain Gauss-Newton steps: they solve the normal equations for the stationary point itself.
    for _ in range(3):
        delta = x - c[..., None, :]
        dist = np.sqrt(np.sum(delta * delta, axis=-1))
        with np.errstate(all="ignore"):
            unit = delta / np.where(dist > 0, dist, 1.0)[..., None]
        jac = np.concatenate([-unit, -np.ones(unit.shape[:-1] + (1,))], axis=-1)
        res = dist - r[..., None]
        jtj = np.einsum("...ni,...n,...nj->...ij", jac, w, jac)
        jtr = np.einsum("...ni,...n,...n->...i", jac, w, res)
        step = np.linalg.solve(
            jtj + 1e-14 * np.eye(d + 1) * np.trace(jtj, axis1=-2, axis2=-1)[..., None, None], -jtr[..., None]
        )[..., 0]
        new_c, new_r = c + step[..., :d], r + step[..., d]
        new_cost = cost_and_parts(new_c, new_r)[0]
        keep = new_cost <= cost * (1 + 1e-12) + 1e-300  # never a real step backwards
        c, r = np.where(keep[..., None], new_c, c), np.where(keep, new_r, r)
        cost = np.where(keep, new_cost, cost)
    return c, np.abs(r)


def plane_pca(x: np.ndarray, w: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """The plane of least orthogonal squared distances: the weighted centroid and the direction of least spread.

    ``x`` may be a dask array of points (N, 3) (``w`` None): the centroid and then the covariance about it are
    tree sums over the chunks, and the 3x3 eigenproblem is solved here."""
    if lazy.is_dask(x):
        mean = np.asarray(x.mean(axis=0).compute())
        centered = x - mean
        covariance = np.asarray((centered.T @ centered).compute())
        return _least_spread(covariance, mean)
    w = np.ones(x.shape[:-1]) if w is None else w
    total = np.sum(w, axis=-1, keepdims=True)
    mean = np.sum(w[..., None] * x, axis=-2) / total
    centered = x - mean[..., None, :]
    covariance = np.einsum("...ni,...n,...nj->...ij", centered, w, centered)
    return _least_spread(covariance, mean)


def _least_spread(covariance: np.ndarray, mean: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The unit normal (the covariance's eigenvector of least eigenvalue) and distance of the plane through mean."""
    _, vectors = np.linalg.eigh(covariance)
    normal = vectors[..., :, 0]
    return normal, np.einsum("...i,...i->...", normal, mean)
