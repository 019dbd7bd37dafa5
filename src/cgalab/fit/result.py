"""The result of a fit: the CGA vector, its Euclidean parameters and the residuals."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from cgalab.algebra.multivector import unwrap


class FitResult:
    """A fitted sphere, plane or circle. Parameters that do not apply are NaN.

    Attributes
    ----------
    kind : str or ndarray of str
        "sphere", "plane" or "circle" (an array for a batch of fits).
    center, radius : (..., 3), (...)
        Centre and radius of a sphere or circle.
    normal, distance : (..., 3), (...)
        Unit normal and distance of a plane (x . normal = distance), or the normal of a circle's plane.
    vector : MultiVector
        The standard (IPNS) form, carrying that form: a sphere normalised to e0 coefficient 1 (eq. 2.24), a plane
        to a unit normal (eq. 2.26), a circle as sphere ^ plane (eq. 2.28).
    residuals : (..., N)
        Signed geometric distance of every point from the fitted object (computed on first access).
    rms : (...)
        Root-mean-square of the (weighted) residuals (computed on first access).
    method : str
        The method used.
    inliers : (..., N) bool or None
        For :func:`~cgalab.fit.ransac`: which points the model explains.
    """

    __slots__ = (
        "kind",
        "center",
        "radius",
        "normal",
        "distance",
        "_vector",
        "method",
        "inliers",
        "_residual_fn",
        "_weights",
        "_residuals",
    )

    def __init__(
        self,
        kind: Any,
        center: Any,
        radius: Any,
        normal: Any,
        distance: Any,
        vector: Any,
        residuals: Callable[[], np.ndarray] | np.ndarray,
        weights: np.ndarray | None,
        method: str,
        inliers: Any = None,
    ):
        self.kind, self.center, self.radius, self.normal, self.distance = kind, center, radius, normal, distance
        self._vector, self.method, self.inliers = vector, method, inliers
        self._residual_fn: Callable[[], np.ndarray] | None = residuals if callable(residuals) else None
        self._residuals: np.ndarray | None = None if callable(residuals) else residuals
        self._weights = weights

    @property
    def vector(self) -> Any:
        if callable(self._vector):  # made on first access, as the residuals
            self._vector = self._vector()
        return self._vector

    @property
    def residuals(self) -> np.ndarray:
        if self._residuals is None:
            assert self._residual_fn is not None  # __init__ keeps one of the two
            self._residuals = self._residual_fn()
        return self._residuals

    @property
    def rms(self) -> Any:
        w = self._weights
        if w is None:
            return unwrap(np.sqrt(np.mean(self.residuals**2, axis=-1)))
        return unwrap(np.sqrt(np.sum(w * self.residuals**2, axis=-1) / np.sum(w, axis=-1)))

    def __repr__(self) -> str:
        return (
            f"FitResult(kind={self.kind!r}, center={self.center!r}, radius={self.radius!r}, "
            f"normal={self.normal!r}, distance={self.distance!r}, method={self.method!r})"
        )
