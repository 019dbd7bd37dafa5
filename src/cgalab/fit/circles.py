"""The best circle through points in 3D: the meet of the best plane and the best sphere centred in it."""

from __future__ import annotations

from typing import Any

import numpy as np

from cgalab import cga
from cgalab.algebra.multivector import unwrap
from cgalab.compiler import lazy
from cgalab.fit.accumulate import check_points
from cgalab.fit.geometric import plane_pca
from cgalab.fit.result import FitResult
from cgalab.fit.spheres import check_method, dask_or_checked, fit_vector


def circle(points: Any, method: str = "pratt", weights: Any = None) -> FitResult:
    """The least-squares circle through points (..., N, 3), beyond the thesis.

    The carrier plane is the orthogonal-regression plane; within it the circle is fitted by ``method`` (the
    sphere methods of :func:`~cgalab.fit.sphere` in the plane's 2D conformal model), and the result is the
    standard form Z = S ^ pi of the sphere with that centre and radius and the plane (eq. 2.28). Residuals are
    the distances of the points from the circle. Collinear or coincident points raise
    :class:`~cgalab.errors.DegenerateError` (:mod:`cgalab.fit.span`).

    ``points`` may be a dask array (N, 3) chunked along N (no weights, an algebraic method): the plane, the
    in-plane frame and the accumulator are tree sums over the chunks (five passes), the solves run once; the
    residuals are a dask array.
    """
    check_method(method)
    if lazy.is_dask(points):
        x, w = dask_or_checked(points, weights, 3, method)
    else:
        x, w = check_points(points, weights, minimum=3)
    normal, distance = plane_pca(x, w)
    # an orthonormal frame (u, v) of the plane, so that in-plane coordinates are x . u, x . v
    helper = np.where(np.abs(normal[..., :1]) < 0.9, np.array([1.0, 0, 0]), np.array([0, 1.0, 0]))
    u = np.cross(normal, helper)
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    v = np.cross(normal, u)
    local = x @ np.stack([u, v], axis=-1)  # (..., N, 2); a dask array of points: lazily, chunk by chunk
    p = fit_vector(local, w, method, "circle")
    center = (p["center"][..., :1] * u + p["center"][..., 1:] * v) + distance[..., None] * normal
    radius = p["radius"]

    def residuals() -> np.ndarray:
        offset = x - center[..., None, :]
        height = np.einsum("...ni,...i->...n", offset, normal)
        in_plane = np.sqrt(np.maximum(np.sum(offset**2, axis=-1) - height**2, 0.0))
        return np.sqrt((in_plane - radius[..., None]) ** 2 + height**2)

    vector = cga.sphere(center, radius) ^ cga.plane(normal, distance)
    return FitResult(
        unwrap(np.full(radius.shape, "circle")),
        center,
        unwrap(radius),
        normal,
        unwrap(distance),
        vector,
        residuals,
        w,
        method,
    )
