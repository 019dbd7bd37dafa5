"""Fitting point sets with spheres, planes and circles (thesis ch. 5, and beyond it).

Written with :mod:`cgalab.cga`: the points are conformal points, the objective is the inner product P . S, and
the 5x5 accumulator is the sum of w_i w_i^T with w_i = G P_i (sec. 5.2-5.3).
"""

from cgalab.fit.circles import circle
from cgalab.fit.ransac import ransac
from cgalab.fit.result import FitResult
from cgalab.fit.spheres import METHODS, sphere, sphere_or_plane

__all__ = ["METHODS", "FitResult", "circle", "ransac", "sphere", "sphere_or_plane"]
