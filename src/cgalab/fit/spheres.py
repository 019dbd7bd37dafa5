"""Least-squares spheres and planes through point sets (thesis ch. 5, with the errata of CONVENTIONS.md)."""

from __future__ import annotations

from typing import Any

import numpy as np

from cgalab.algebra import CGA
from cgalab.algebra.multivector import unwrap
from cgalab.compiler import lazy
from cgalab.errors import BatchShapeError, DegenerateError, ParameterError
from cgalab.fit import solvers
from cgalab.fit.accumulate import (
    accumulator,
    check_finite_points,
    check_points,
    exact_local_accumulator,
    local_accumulator,
    normalise,
    ones,
    original_accumulator,
)
from cgalab.fit.geometric import plane_pca, refine_sphere
from cgalab.fit.result import FitResult
from cgalab.fit.span import Span, require, span

METHODS = ("thesis-linear", "thesis-eigen", "pratt", "geometric")
# In normalised units (unit RMS radius), a solution whose e0 coefficient is below this fraction of its normal is a
# plane: a sphere of radius above ~1e9 times the data's size.
_FLAT = 1e-9


_SOLVERS = {"thesis-linear": solvers.kasa, "thesis-eigen": solvers.eigen, "pratt": solvers.pratt}


def _parameters(s: np.ndarray) -> dict[str, np.ndarray]:
    """Centre/radius or normal/distance of coefficient vectors s on (e1, e2, e3, einf, e0), batched."""
    euclid, s4, s5 = s[..., :-2], s[..., -2], s[..., -1]
    length = np.linalg.norm(euclid, axis=-1)
    flat = np.abs(s5) <= _FLAT * np.maximum(length, 1e-300)
    with np.errstate(all="ignore"):
        center = euclid / s5[..., None]
        radius_squared = np.sum(center * center, axis=-1) - 2 * s4 / s5
        normal = euclid / length[..., None]
        distance = s4 / length
    return {"flat": flat, "center": center, "radius_squared": radius_squared, "normal": normal, "distance": distance}


def check_method(method: str) -> None:
    if method not in METHODS:
        raise ParameterError(f"unknown method {method!r}; choose one of {', '.join(METHODS)}")


def fit_vector(
    x: np.ndarray, w: np.ndarray | None, method: str, model: str, backend: str = "auto"
) -> dict[str, np.ndarray]:
    """Fit spheres (and planes) to (..., N, d) points; parameters in the original coordinates.

    ``model`` is "sphere" (the points must span all d directions), "sphere_or_plane" (d - 1 suffice: points in
    one plane give that plane), "plane" (the orthogonal-regression plane, for every method) or "circle" (the
    circle fit's in-plane sphere, d = 2): :mod:`cgalab.fit.span` checks it for every method before its solver
    runs. Points in 3D are accumulated by :func:`~cgalab.fit.accumulate.accumulate` (compiled or interpreted,
    by ``backend``) and have not been checked for finite values yet; other dimensions (the circle fit's
    planes) have been, and use the BLAS accumulator. Every method accumulates in a local frame, which the
    check reads; "thesis-eigen" then maps B back to the original coordinates, where sec. 5.3 solves.
    """
    check_method(method)
    solve = _SOLVERS["pratt" if method == "geometric" else method]
    d = x.shape[-1]
    allow_plane = model == "plane" or model == "sphere_or_plane" and method != "thesis-linear"
    local, b, mean, spread = _local_frame(x, w, method, backend)
    found = span(b, mean, spread)
    require(
        found,
        d - 1 if allow_plane else d,
        f"fit.{model} ({method})",
        model.replace("_", " "),
        _FLAT_HINTS.get("thesis-linear" if method == "thesis-linear" else model, ""),
    )
    if model == "plane":
        return _plane_parameters(found)
    if method == "thesis-eigen":  # faithful: s^T s = 1 on the raw data, so B in the original coordinates
        b = original_accumulator(b, mean, spread)
        mean, spread = np.zeros(mean.shape), np.ones(spread.shape)
    params = _parameters(solve(b))
    in_plane = found.rank < d  # (only where allowed) points in one plane: their plane, whatever the solver found
    flat = params["flat"] | in_plane
    if not allow_plane and np.any(flat):
        raise DegenerateError("the points are coplanar: the best sphere has infinite radius (use sphere_or_plane)")
    with np.errstate(all="ignore"):
        radius = np.sqrt(params["radius_squared"])
    if np.any(~flat & ~(params["radius_squared"] > 0)):
        raise DegenerateError(f"{method}: no real sphere fits these points (they are degenerate)")
    center, normal, distance = params["center"], params["normal"], params["distance"]
    if method == "geometric":
        # the geometric fit's local frame is always made (dask_or_checked refuses dask points for it)
        assert local is not None
        w = ones(x, w)
        if np.any(~flat):
            c, r = refine_sphere(local, w, np.where(flat[..., None], 0.0, center), np.where(flat, 1.0, radius))
            center, radius = np.where(flat[..., None], center, c), np.where(flat, radius, r)
        if np.any(flat):
            n, dist = plane_pca(local, w)
            normal, distance = np.where(flat[..., None], n, normal), np.where(flat, dist, distance)
    # map back: x = mean + spread x'
    center = mean + spread[..., None] * center
    radius = spread * radius
    distance = spread * distance + np.einsum("...i,...i->...", normal, mean)
    normal = np.where(in_plane[..., None], found.normal, normal)
    distance = np.where(in_plane, found.distance, distance)
    nan3 = np.full(center.shape, np.nan)
    return {
        "flat": flat,
        "center": np.where(flat[..., None], nan3, center),
        "radius": np.where(flat, np.nan, radius),
        "normal": np.where(flat[..., None], normal, nan3),
        "distance": np.where(flat, distance, np.nan),
    }


_FLAT_HINTS = {
    "sphere": " (the best sphere has infinite radius: use sphere_or_plane)",
    "thesis-linear": " (thesis-linear fixes the e0 coefficient to 1: it cannot give a plane)",
}


def _plane_parameters(found: Span) -> dict[str, np.ndarray]:
    """The parameters of the best plane through points: the span's plane through the centroid (least spread)."""
    flat = np.ones(found.rank.shape, bool)
    return {
        "flat": flat,
        "center": np.full(found.normal.shape, np.nan),
        "radius": np.full(flat.shape, np.nan),
        "normal": found.normal,
        "distance": found.distance,
    }


def _local_frame(
    x: np.ndarray, w: np.ndarray | None, method: str, backend: str
) -> tuple[np.ndarray | None, np.ndarray, np.ndarray, np.ndarray]:
    """The points in a local frame x = mean + spread y (only for the geometric fit and in 2D, else None), the
    accumulator B of y, the frame's origin and scale: compiled in one pass for 3D points, else exact."""
    if lazy.is_dask(x) and x.shape[-1] != 3:  # (the circle fit's in-plane points) the exact frame, tree sums
        return None, *exact_local_accumulator(x, backend)
    if method == "geometric" or x.shape[-1] != 3:
        check_finite_points(x)
        local, mean, spread = normalise(x, w)
        return local, accumulator(local, w), mean, spread
    return None, *local_accumulator(x, w, backend)


def _result(x: np.ndarray, w: np.ndarray, p: dict[str, np.ndarray], method: str) -> FitResult:
    flat = p["flat"]

    def residuals() -> np.ndarray:
        with np.errstate(invalid="ignore"):
            to_sphere = np.linalg.norm(x - p["center"][..., None, :], axis=-1) - p["radius"][..., None]
            to_plane = np.einsum("...ni,...i->...n", x, p["normal"]) - p["distance"][..., None]
        return np.where(flat[..., None], to_plane, to_sphere)

    kind = np.where(flat, "plane", "sphere")
    return FitResult(
        unwrap(kind),
        np.asarray(p["center"]),
        unwrap(p["radius"]),
        np.asarray(p["normal"]),
        unwrap(p["distance"]),
        lambda: _standard_form(flat, p),
        residuals,
        w,
        method,
    )


def _standard_form(flat: np.ndarray, p: dict[str, np.ndarray]):
    """The standard forms c + (c^2 - r^2)/2 einf + e0 of spheres and n + d einf of planes (eq. 2.24, 2.26)."""
    with np.errstate(invalid="ignore"):
        sphere_values = np.concatenate(
            [
                p["center"],
                (0.5 * (np.sum(p["center"] ** 2, axis=-1) - p["radius"] ** 2))[..., None],
                np.ones(flat.shape + (1,)),
            ],
            axis=-1,
        )
    plane_values = np.concatenate([p["normal"], p["distance"][..., None], np.zeros(flat.shape + (1,))], axis=-1)
    return CGA.vector(np.where(flat[..., None], plane_values, sphere_values)).with_form("standard")


def sphere(points: Any, method: str = "pratt", weights: Any = None, backend: str = "auto") -> FitResult:
    """The least-squares sphere through points (..., N, 3) (thesis sec. 5.2-5.3).

    Methods: "thesis-linear" (eq. 5.22, Kasa's fit), "thesis-eigen" (sec. 5.3, s^T s = 1 on the raw data),
    "pratt" (the default: the conformal norm S . S = 1, invariant and unbiased on small arcs), "geometric"
    (orthogonal distances, Levenberg-Marquardt from Pratt). ``weights`` (..., N) weight each point.
    Points that span no sphere raise :class:`~cgalab.errors.DegenerateError` for every method: coincident,
    collinear or coplanar ones (for a plane use :func:`sphere_or_plane`); :mod:`cgalab.fit.span` decides.
    ``backend`` runs the accumulation compiled or interpreted (:mod:`cgalab.compiler.dispatch`).

    Examples
    --------
    >>> import numpy as np
    >>> fit = sphere([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, -1]])
    >>> fit.kind, (np.round(fit.center, 12) + 0.0).tolist(), round(fit.radius, 12)
    ('sphere', [0.0, 0.0, 0.0], 1.0)
    """
    x, w = dask_or_checked(points, weights, 4, method)
    return _result(x, w, fit_vector(x, w, method, "sphere", backend=backend), method)


def sphere_or_plane(points: Any, method: str = "pratt", weights: Any = None, backend: str = "auto") -> FitResult:
    """The best sphere or plane through points (..., N, 3): a plane where the data are flat (sec. 5.3).

    "thesis-linear" fixes the e0 coefficient and so cannot give a plane; the other methods can. Points in one
    plane give that plane, for every method (concyclic ones too: of the exact fits it is the flattest, and a
    solver would pick any sphere through their circle); collinear or coincident points raise
    :class:`~cgalab.errors.DegenerateError`.
    """
    x, w = dask_or_checked(points, weights, 3 if method != "thesis-linear" else 4, method)
    return _result(x, w, fit_vector(x, w, method, "sphere_or_plane", backend=backend), method)


def dask_or_checked(points: Any, weights: Any, minimum: int, method: str) -> tuple[Any, Any]:
    """The checked points and weights of a fit; a dask array of points (N, 3) passes as it is, to be summed chunk
    by chunk (:func:`~cgalab.fit.accumulate.local_accumulator`), without weights and for the algebraic methods."""
    if not lazy.is_dask(points):
        return check_points(points, weights, minimum=minimum, check_finite=False)
    if weights is not None or method == "geometric":
        raise ParameterError(
            "a dask array of points is fitted without weights, by an algebraic method (not "
            "'geometric', which needs the points in memory)"
        )
    if points.ndim != 2 or points.shape[-1] != 3:
        raise BatchShapeError(f"a dask array of points has shape (N, 3), got {points.shape}")
    if points.shape[0] < minimum:
        raise ParameterError(f"at least {minimum} points are needed, got {points.shape[0]}")
    return points.astype(float), None


def best_plane(points: Any, weights: Any = None, backend: str = "auto") -> FitResult:
    """The orthogonal-regression plane through points (..., N, 3): least squared distances, through the centroid.

    Points on one line (or coincident) raise :class:`~cgalab.errors.DegenerateError`. This is the plane that
    Pratt's and the geometric fit give for flat data; :func:`~cgalab.fit.ransac` refits planes with it. A dask
    array of points (N, 3), without weights, is fitted by tree sums as :func:`sphere` does.
    """
    x, w = dask_or_checked(points, weights, 3, "pratt")
    return _result(x, w, fit_vector(x, w, "pratt", "plane", backend=backend), "plane")
