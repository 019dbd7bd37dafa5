"""The result of a fit: the CGA vector, its Euclidean parameters and the residuals."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass(frozen=True)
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
        The standard (IPNS) form: a sphere normalised to e0 coefficient 1, a plane to a unit normal, a circle as
        sphere ^ plane.
    residuals : (..., N)
        Signed geometric distance of every point from the fitted object.
    rms : (...)
        Root-mean-square of the (weighted) residuals.
    method : str
        The method used.
    inliers : (..., N) bool, optional
        For :func:`~cgalab.fit.ransac`: which points the model explains.
    """

    kind: Any
    center: Any
    radius: Any
    normal: Any
    distance: Any
    vector: Any = field(repr=False)
    residuals: Any = field(repr=False)
    rms: Any
    method: str
    inliers: Any = field(default=None, repr=False)


def scalar_or_array(value: Any) -> Any:
    array = np.asarray(value)
    if array.ndim == 0:
        return str(array) if array.dtype.kind in "US" else float(array)
    return array
