"""Input checks, normalisation and the 5x5 accumulator of the conformal least-squares fits (thesis sec. 5.2-5.3).

For a point P_i = x_i + x_i^2/2 einf + e0 and a sphere or plane S with coefficients s on (e1, e2, e3, einf, e0),
P_i . S = w_i . s with w_i = G P_i, G the conformal metric (eq. 5.19, 5.26). The least-squares objective
sum_i (P_i . S)^2 is then s^T B s with the accumulator B = sum_i w_i w_i^T = G (sum_i P_i P_i^T) G (eq. 5.28):
one pass over the points and a 5x5 matrix, whatever their number.

Numerical care: the fits other than "thesis-eigen" run on data moved to a local frame (an origin near the
centroid, a scale near the RMS radius) and the result is mapped back. The entries of B grow like |x|^4, so for
data far from the origin or in large units B loses most of its significant digits before the eigenproblem
starts; the local frame keeps it well conditioned. The Pratt and Kasa fits are invariant under moves and
scaling, so any frame of about the data's position and size serves: :func:`local_accumulator` takes one from a
subsample and accumulates in one pass over the points, and checks the frame with the moments that B itself
holds (a second pass where it was off, for data with outliers). "thesis-eigen" normalises s^T s = 1 on the raw
data, faithful to sec. 5.3, and therefore depends on the origin and the units.

The accumulation is the conformal algorithm below (:func:`point_moments`: points, inner products, products),
summed by a compiled kernel (``cgalab.compile(..., reduce=...)``) or, interpreted, by NumPy over the batch.
"""

from __future__ import annotations

import functools
from functools import cache
from typing import Any

import numpy as np

from cgalab.algebra import Algebra
from cgalab.algebra.numeric import as_float
from cgalab.cga import point
from cgalab.cga.basis import VECTOR, coefficients
from cgalab.compiler import dispatch, lazy
from cgalab.compiler.compiled import check_out
from cgalab.errors import BatchShapeError, DegenerateError, ParameterError, batch_entries

#: the points whose mean is the first origin (a strided sample)
FRAME_SAMPLE = 64
# a second pass where the data's centroid is further than this many RMS radii from the first origin
_FRAME_SHIFT = 0.5
# a spread below this fraction of the distance from the origin is (numerically) coincident points
_COINCIDENT = 1e-13
_UPPER = np.triu_indices(5)


@cache
def conformal_metric(dimension: int) -> np.ndarray:
    """The metric of the conformal model of ``dimension``-D space on (e1 .. e_d, einf, e0): einf . e0 = -1."""
    return Algebra.conformal(dimension).metric.copy()


def check_points(
    points: Any, weights: Any, minimum: int, dimension: int = 3, check_finite: bool = True
) -> tuple[np.ndarray, np.ndarray | None]:
    """Points (..., N, d) and weights (..., N) (None: all 1) as float arrays, or a :class:`CGAError` naming the problem.

    ``check_finite=False`` leaves the check of the points for later (:func:`check_finite`): the accumulator is
    finite exactly when they are, so the fast fits check it instead of reading the points once more.
    """
    x = as_float(points, "points")
    if x.ndim < 2 or x.shape[-1] != dimension:
        raise BatchShapeError(f"points must have shape (..., N, {dimension}), got {x.shape}")
    if x.shape[-2] < minimum:
        raise DegenerateError(f"this fit needs at least {minimum} points, got {x.shape[-2]}")
    if check_finite:
        check_finite_points(x)
    if weights is None:
        w = None
    else:
        w = as_float(weights, "weights")
        try:
            w = np.broadcast_to(w, x.shape[:-1])
        except ValueError:
            raise BatchShapeError(f"weights of shape {w.shape} do not match points of shape {x.shape}") from None
        if not np.all(np.isfinite(w)) or np.any(w < 0):
            raise ParameterError("weights must be finite and non-negative")
        if np.any(np.sum(w > 0, axis=-1) < minimum):
            raise DegenerateError(f"this fit needs at least {minimum} points of non-zero weight")
    return x, w


def check_finite_points(x: np.ndarray) -> None:
    if not np.all(np.isfinite(x)):
        raise ParameterError("points contain non-finite values (NaN or infinity)")


def ones(x: np.ndarray, w: np.ndarray | None) -> np.ndarray:
    """The weights, all 1 where none were given."""
    return np.ones(x.shape[:-1]) if w is None else w


def frame(x: np.ndarray, w: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """The weighted centroid m (..., d) and RMS distance sigma (...) from it: the exact local frame."""
    w = ones(x, w)
    total = np.sum(w, axis=-1)
    mean = np.einsum("...n,...ni->...i", w, x) / total[..., None]
    local = x - mean[..., None, :]
    spread = np.sqrt(np.einsum("...n,...ni,...ni->...", w, local, local) / total)
    if np.any(spread == 0):  # (the rank 0 of :mod:`cgalab.fit.span`, found here where it would divide by 0)
        raise DegenerateError(
            f"the points coincide{batch_entries(spread == 0)}: they determine no sphere, plane or circle"
        )
    return mean, spread


def normalise(x: np.ndarray, w: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(x - m) / sigma with m the weighted centroid and sigma the weighted RMS distance from it."""
    mean, spread = frame(x, w)
    return (x - mean[..., None, :]) / spread[..., None, None], mean, spread


def conformal_rows(x: np.ndarray) -> np.ndarray:
    """The coefficients (d + 2, ..., N) of the conformal points x + x^2/2 einf + e0 (Table 5.1, erratum)."""
    if x.shape[-1] == 3:
        return point(x).values  # the conformal model's own points, stored blade-first
    rows = np.empty((x.shape[-1] + 2,) + x.shape[:-1])
    rows[:-2] = np.moveaxis(x, -1, 0)
    rows[-2] = 0.5 * np.sum(x * x, axis=-1)
    rows[-1] = 1.0
    return rows


def accumulator(x: np.ndarray, w: np.ndarray | None, out: np.ndarray | None = None) -> np.ndarray:
    """B = sum_i w_i G P_i P_i^T G (eq. 5.28), shape (..., d + 2, d + 2), on the points as given; written into
    ``out`` where given (:func:`check_accumulator_out`)."""
    out = check_accumulator_out(out, x.shape[:-2], x.shape[-1], "accumulator")
    rows = np.moveaxis(conformal_rows(x), 0, -2)  # (..., d + 2, N)
    weighted = rows if w is None or np.all(w == 1) else rows * w[..., None, :]
    moments = weighted @ np.swapaxes(rows, -1, -2)  # sum_i w_i P_i P_i^T: one BLAS pass
    metric = conformal_metric(x.shape[-1])
    return np.matmul(metric @ moments, metric, out=out)


def check_accumulator_out(out: np.ndarray | None, batch: tuple[int, ...], d: int, what: str) -> np.ndarray | None:
    """``out`` for an accumulator B of ``batch`` and points of dimension ``d``: a float64, C-contiguous, writable
    array (..., d + 2, d + 2) (:func:`~cgalab.compiler.compiled.check_out` names a wrong one), or None."""
    return None if out is None else check_out([out], [batch + (d + 2, d + 2)], f"{what}(out=...)")[0]


def point_moments(x: Any, origin: Any, w: Any = 1.0) -> Any:
    """The upper triangle (15,) of w P P^T for the conformal point P of x - origin (eq. 2.20).

    Summed over the points and taken between the metric, G (sum_i w_i P_i P_i^T) G, it is B (eq. 5.28).
    Written with the conformal model, it is what the compiled accumulation kernel is traced from.
    """
    table = coefficients(point(x - origin), VECTOR)
    rows = [table[..., k] for k in range(5)]
    weighted = [w * r for r in rows]
    return np.array([weighted[a] * rows[b] for a, b in zip(*_UPPER)], dtype=rows[0].dtype)


def _symmetric(upper: np.ndarray) -> np.ndarray:
    """The 5x5 matrices (..., 5, 5) of their upper triangles (..., 15)."""
    b = np.empty(upper.shape[:-1] + (5, 5))
    b[..., _UPPER[0], _UPPER[1]] = upper
    b[..., _UPPER[1], _UPPER[0]] = upper
    return b


_INPUTS = (("x", "vector"), ("origin", "vector"))


def accumulate(
    x: np.ndarray,
    w: np.ndarray | None,
    origin: np.ndarray,
    scale: Any,
    backend: str = "auto",
    out: np.ndarray | None = None,
) -> np.ndarray:
    """B (..., 5, 5) of the points (x - origin) * scale of (..., N, 3), weights (..., N) or None, in one pass.

    Compiled (``backend`` as in :mod:`cgalab.compiler.dispatch`), one kernel sums :func:`point_moments` of
    x - origin while it reads every point once; interpreted, :func:`accumulator` makes the conformal points of
    the whole batch and sums their products with one matrix product. Scaling is exact afterwards (:func:`_dilate`).
    ``out``: a float64, C-contiguous, writable array (..., 5, 5) that B is written into and returned as.
    """
    out = check_accumulator_out(out, x.shape[:-2], 3, "accumulate")
    backend = dispatch.choose(backend, x.shape[-2] * int(np.prod(x.shape[:-2])))
    if backend == "interpreted":
        check_finite_points(x)
        b = accumulator(x - origin[..., None, :], w, out)
        return b if np.ndim(scale) == 0 and scale == 1.0 else _dilate(b, scale, b)
    if w is None:
        upper = dispatch.kernel(point_moments, _INPUTS, backend, "fit_moments", ("x",))(x, origin)
    else:
        upper = dispatch.kernel(
            point_moments, _INPUTS + (("w", "scalar"),), backend, "fit_weighted_moments", ("x", "w")
        )(x, origin, w)
    metric = conformal_metric(3)
    with np.errstate(invalid="ignore"):  # non-finite points give non-finite sums: the caller checks them
        b = np.matmul(metric @ _symmetric(upper), metric, out=out)
    return b if np.ndim(scale) == 0 and scale == 1.0 else _dilate(b, scale, b)


def local_accumulator(x: Any, w: np.ndarray | None, backend: str = "auto") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """B of the points in a local frame, the frame's origin (..., 3) and scale (...): x_local = (x - origin) / scale.

    The origin is the mean of a few points (a strided sample): one pass accumulates about it, and B's own
    entries (the weighted sums of 1, x and x^2/2) give the data's centroid and RMS radius sigma relative to it,
    the scale. Where the centroid is further than sigma / 2 from the origin (outliers in the sample), a second
    pass accumulates about the centroid. Non-finite points raise a :class:`CGAError` (B is finite exactly when
    they are) and coincident points a :class:`DegenerateError`.

    ``x`` may be a dask array of points (N, 3), chunked along N (no weights): then each chunk is read once, in one
    pass with no sample of the whole (that would decode most chunks of a compressed store): each chunk's B about
    the mean of a sample of its own rows, and the tree that sums them moves its children's B to their common
    centroid (read off each B) exactly
    (:func:`original_accumulator`, the translator's matrix) before adding them, so that the root's B is about
    the data's centroid and no second pass follows.
    """
    source = _DaskPoints(x, backend) if lazy.is_dask(x) else _Points(x, w, backend)
    origin, b = source.first_pass()
    for attempt in range(2):
        if attempt:
            b = source.accumulate(origin, 1.0)
        if not np.all(np.isfinite(b)):
            source.check_finite()  # raises for NaN or infinity; else the sums overflowed, about the wrong origin
            return source.exact_frame()
        total = b[..., 3, 3]  # sum w (P . einf)^2 = sum w
        shift = -b[..., :3, 3] / total[..., None]  # sum w (x - origin) / sum w
        variance = 2 * b[..., 3, 4] / total - np.sum(shift * shift, axis=-1)  # sum w |x - origin|^2 / sum w - ...
        spread = np.sqrt(np.maximum(variance, 0.0))
        if attempt == 1 or np.all(np.linalg.norm(shift, axis=-1) <= _FRAME_SHIFT * spread):
            break
        origin = origin + shift
    if not np.all(spread > _COINCIDENT * np.linalg.norm(origin + shift, axis=-1)):
        return source.exact_frame()  # (nearly) coincident points: decide exactly, raising if they coincide
    return _dilate(b, 1.0 / spread), origin, spread


def exact_local_accumulator(x: Any, backend: str = "auto") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """B of a dask array of points (N, d) about their exact centroid, scaled by their RMS radius (the frame of
    :func:`normalise`), with that origin and scale: three tree sums (centroid, radius, B). Non-finite points
    raise a :class:`CGAError`, coincident ones a :class:`DegenerateError`."""
    source = _DaskPoints(x, backend)
    b, origin, spread = source.exact_frame()
    if not np.all(np.isfinite(b)):
        source.check_finite()
    return b, origin, spread


class _Points:
    """Points in memory as :func:`local_accumulator` reads them."""

    def __init__(self, x: np.ndarray, w: np.ndarray | None, backend: str):
        self.x, self.w, self.backend = x, w, backend

    def first_pass(self) -> tuple[np.ndarray, np.ndarray]:
        """(an origin near the centroid, B about it): the mean of a strided sample, then one pass."""
        step = max(1, self.x.shape[-2] // FRAME_SAMPLE)
        origin = np.mean(self.x[..., ::step, :][..., :FRAME_SAMPLE, :], axis=-2)
        return origin, self.accumulate(origin, 1.0)

    def accumulate(self, origin: np.ndarray, scale: Any) -> np.ndarray:
        return accumulate(self.x, self.w, origin, scale, self.backend)

    def check_finite(self) -> None:
        check_finite_points(self.x)

    def exact_frame(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """B about the exact centroid, scaled by the exact RMS radius (:func:`frame`), with that frame."""
        origin, spread = frame(self.x, self.w)
        return self.accumulate(origin, 1.0 / spread), origin, spread


class _DaskPoints(_Points):
    """A dask array of points (N, d) chunked along N (d = 3, or 2: the circle fit's in-plane points): each pass
    a tree sum of the chunks' accumulators."""

    x: Any  # a dask array (dask ships no type information)

    def __init__(self, x: Any, backend: str):
        if x.ndim != 2 or x.shape[-1] not in (2, 3):
            raise BatchShapeError(f"a dask array of points has shape (N, 3), got {x.shape}")
        super().__init__(x.rechunk({1: x.shape[-1]}), None, backend)

    def first_pass(self) -> tuple[np.ndarray, np.ndarray]:
        """(the points' centroid, B about it) in one pass: each chunk's B about a point near its own centroid
        (:func:`_centred_chunk`), combined up a tree by :func:`_centred_sum`."""
        import dask.array as da

        d = self.x.shape[-1] + 2
        packed = da.reduction(
            self.x,
            functools.partial(_centred_chunk, backend=self.backend),
            _centred_sum,
            combine=_centred_sum,
            axis=0,
            keepdims=False,
            concatenate=False,
            dtype=float,
            meta=np.empty((0, 0)),
            output_size=(d + 1) * d,
        )
        centred = np.asarray(packed.compute()).reshape(d + 1, d)
        return centred[d, : d - 2], centred[:d]

    def accumulate(self, origin: np.ndarray, scale: Any) -> np.ndarray:
        d = self.x.shape[-1] + 2
        parts = self.x.map_blocks(
            _chunk_accumulator,
            origin,
            float(scale),
            self.backend,
            dtype=float,
            chunks=((1,) * self.x.numblocks[0], (d,), (d,)),
            new_axis=2,
        )
        return np.asarray(parts.sum(axis=0).compute())

    def check_finite(self) -> None:
        import dask.array as da

        if not bool(da.isfinite(self.x).all().compute()):
            raise ParameterError("points contain non-finite values (NaN or infinity)")

    def exact_frame(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        origin = np.asarray(self.x.mean(axis=0).compute())
        spread = float(np.sqrt((((self.x - origin) ** 2).sum(axis=1)).mean().compute()))
        if spread == 0:
            raise DegenerateError("the points coincide: they determine no sphere, plane or circle")
        return self.accumulate(origin, 1.0 / spread), origin, np.asarray(spread)


def _centred_chunk(x: np.ndarray, axis: Any = None, keepdims: bool = False, backend: str = "auto") -> np.ndarray:
    """One chunk's B about a point c near its centroid (the mean of a strided sample of its rows, as in memory:
    a mean of the whole chunk would be a second pass over it), packed with c: ((d + 3) (d + 2),) numbers, B's rows
    then c (a chunk of no points: zeros, which :func:`_centred_sum` skips)."""
    x = np.asarray(x, dtype=float)
    d = x.shape[-1] + 2
    packed = np.zeros((d + 1, d))
    if len(x):
        centre = x[:: max(1, len(x) // FRAME_SAMPLE)][:FRAME_SAMPLE].mean(axis=0)
        packed[:d] = accumulate(x, None, centre, 1.0, backend)
        packed[d, : d - 2] = centre
    return packed.ravel()


def _centred_sum(parts: Any, axis: Any = None, keepdims: bool = False) -> np.ndarray:
    """Packed B's (of :func:`_centred_chunk`) about their own centroids, as one about their common centroid: each
    moved there exactly (:func:`original_accumulator`) and added. The weights and centroids are B's own entries
    (sum w = B[einf, einf], sum w (x - c) = -B[e_i, einf])."""
    parts = [np.asarray(p, dtype=float) for p in (parts if isinstance(parts, list) else [parts])]
    flat = np.stack([p.reshape(-1) for p in _leaves(parts)])
    size = flat.shape[-1]
    d = int(round((-1 + (1 + 4 * size) ** 0.5) / 2))  # size = (d + 1) d
    packed = flat.reshape(-1, d + 1, d)
    b, centre = packed[:, :d], packed[:, d, : d - 2]
    total = b[:, d - 2, d - 2]
    used = total > 0
    result = np.zeros((d + 1, d))
    if np.any(used):
        b, centre, total = b[used], centre[used], total[used]
        centroid = centre - b[:, : d - 2, d - 2] / total[:, None]  # each part's exact centroid
        common = np.sum(total[:, None] * centroid, axis=0) / np.sum(total)
        result[:d] = np.sum(original_accumulator(b, centre - common, 1.0), axis=0)
        result[d, : d - 2] = common
    return result.ravel()


def _leaves(parts: list[Any]) -> list[np.ndarray]:
    """The arrays of a (nested) list of dask's reduction parts."""
    found: list[np.ndarray] = []
    for p in parts:
        found.extend(_leaves(list(p)) if isinstance(p, (list, tuple)) else [np.asarray(p)])
    return found


def _chunk_accumulator(x: np.ndarray, origin: np.ndarray, scale: float, backend: str) -> np.ndarray:
    """One chunk's B (1, d + 2, d + 2) of its points (x - origin) * scale (what a dask task of :class:`_DaskPoints`
    returns): 3D points as :func:`accumulate` sums them, others as the in-memory fits do (:func:`accumulator`)."""
    x = np.asarray(x, dtype=float)
    if x.shape[-1] == 3:
        return accumulate(x, None, origin, scale, backend)[None]
    return accumulator((x - origin) * scale, None)[None]


def original_accumulator(b: np.ndarray, origin: np.ndarray, scale: Any) -> np.ndarray:
    """B of the points x = origin + scale y from B of y (the local frame's): exact, without a pass over them.

    The dilation first (:func:`_dilate`), then the translation by t = origin, which acts on G P linearly:
    G P(y + t) = C G P(y) with C = [[I, -t, 0], [0, 1, 0], [-t^T, t^2/2, 1]] on (e1 .. e_d, einf, e0), the
    translator's matrix (eq. 2.42-2.45), so that B = C B_y C^T.
    """
    b = _dilate(b, scale)
    t = np.asarray(origin, dtype=float)
    d = t.shape[-1]
    c = np.zeros(t.shape[:-1] + (d + 2, d + 2))
    c[..., :d, :d] = np.eye(d)
    c[..., :d, d] = -t
    c[..., d, d] = 1.0
    c[..., d + 1, :d] = -t
    c[..., d + 1, d] = 0.5 * np.sum(t * t, axis=-1)
    c[..., d + 1, d + 1] = 1.0
    return c @ b @ np.swapaxes(c, -1, -2)


def _dilate(b: np.ndarray, scale: Any, out: np.ndarray | None = None) -> np.ndarray:
    """B of the points scaled by ``scale`` about the origin: G P(s y) = diag(s, .., s, 1, s^2) G P(y) (into
    ``out`` where given, which may be b)."""
    s = np.asarray(scale, dtype=float)[..., None]
    d = np.concatenate([np.broadcast_to(s, s.shape[:-1] + (b.shape[-1] - 2,)), np.ones_like(s), s * s], axis=-1)
    scaled = np.multiply(b, d[..., :, None], out=out)
    return np.multiply(scaled, d[..., None, :], out=scaled)
