"""The one degeneracy check of the fits: how many directions a point set spans (spheres, planes, circles, RANSAC).

A sphere is determined by points that do not all lie in one plane, a plane or a circle by points that do not all
lie on one line; coincident points determine nothing. Every fit method asks the same question, before its
solver: the weighted covariance C of the points (d x d) has the variances along the principal directions as
its eigenvalues, and the points span as many directions as there are eigenvalues above the noise level. A
solver left to find out for itself gives an arbitrary answer with zero residuals instead (the eigenvector of
a repeated eigenvalue: all spheres through the circle of concyclic points fit them exactly, and for points that
all coincide every sphere through them does).

C is read off the accumulator B of the fit's local frame, which holds sum w, -sum w x and sum w x x^T
(eq. 5.28: G P = x - einf - x^2/2 e0 in the coefficients used there): a d x d eigenproblem per point set, no
further pass over the points.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cgalab.errors import DegenerateError, batch_entries

_WORDS = ("coincide", "are collinear", "are coplanar")
#: The thinnest spread, relative to the RMS radius, that counts as a direction. A variance read off B carries
#: B's rounding (a few eps of the largest variance), so a thickness below about sqrt(eps) is not resolved; B's
#: solvers see the curvature of the data no better.
THICKNESS = 1e-7
# rounding of the coordinates themselves, relative to their size: the floor of a thickness that means "zero"
_ROUNDING = 16 * np.finfo(float).eps


@dataclass(frozen=True)
class Span:
    """How a point set (or a batch of them) spreads.

    Attributes
    ----------
    rank : (...) int
        The number of directions the points span: 0 (they coincide) to d.
    normal : (..., d)
        The unit direction of least spread: the normal of the best plane through the points.
    distance : (...)
        That plane through the centroid, x . normal = distance, in the original coordinates.
    """

    rank: np.ndarray
    normal: np.ndarray
    distance: np.ndarray


def span(b: np.ndarray, origin: np.ndarray, scale: np.ndarray) -> Span:
    """The span of the points whose accumulator in the local frame x = origin + scale y is ``b`` (..., d+2, d+2).

    A direction counts where its standard deviation exceeds :data:`THICKNESS` times the points' RMS radius,
    plus the rounding of coordinates of size |origin| (16 eps |origin| / scale in local units), so that exactly
    coplanar data far from the origin are still coplanar.
    """
    d = b.shape[-1] - 2
    total = b[..., d, d]
    mean = -b[..., :d, d] / total[..., None]
    covariance = b[..., :d, :d] / total[..., None, None] - mean[..., :, None] * mean[..., None, :]
    variances, directions = np.linalg.eigh(covariance)
    radius2 = np.maximum(np.sum(variances, axis=-1), 0.0)  # trace C: the squared RMS radius about the centroid
    with np.errstate(divide="ignore", invalid="ignore"):
        noise = THICKNESS + _ROUNDING * np.linalg.norm(origin, axis=-1) / scale
    rank = np.sum(variances > (noise * noise * radius2)[..., None], axis=-1)
    rank = np.where(radius2 > 0, rank, 0)
    normal = directions[..., :, 0]
    distance = scale * np.einsum("...i,...i->...", normal, mean) + np.einsum("...i,...i->...", normal, origin)
    return Span(rank, normal, distance)


def require(found: Span, needed: int, what: str, model: str, flat_hint: str = "") -> None:
    """Raise :class:`~cgalab.errors.DegenerateError` where the points span fewer than ``needed`` directions.

    The message names the fit (``what``), how the points are degenerate (the lowest rank found), how many
    entries of a batch are, and ``flat_hint`` where they span all directions but one, e.g.
    "fit.sphere (pratt): the points are coplanar: they determine no sphere (...)".
    """
    short = found.rank < needed
    if np.any(short):
        lowest = int(np.min(found.rank))
        hint = flat_hint if lowest == found.normal.shape[-1] - 1 else ""
        raise DegenerateError(
            f"{what}: the points {_WORDS[lowest]}{batch_entries(short)}: they determine no {model}{hint}"
        )
