"""Inverse kinematics of a :class:`~cgalab.kinematics.Chain`: damped least squares (Levenberg-Marquardt), batched
and compiled.

The error of the current tip pose (R, t) to the target (R*, t*) is the 6-vector e = (t* - t; r), r the rotation
vector of R* R^T (read from the quaternion q* ~q of the poses' rotors), both in the base frame's axes at the
tip's origin: the frame of the "local_world_aligned" Jacobian J (:meth:`Chain.jacobian`), so that e ~ J dq to
first order. (The motor logarithm log(M* ~M) would be a screw about the base origin whose linear part mixes the
position and orientation errors; the 6-vector keeps the two tolerances, metres and radians, separate.)

One step (:func:`step`, written once for arrays and for the tracer) proposes dq = J^T (J J^T + lambda I)^-1 e
(a Cholesky solve of the 6 x 6 system), drops from the step the joints at a limit that it would push outwards
(their columns zeroed, the system solved again), so that the step projected into the limits stays a descent
direction for the others, and keeps q + dq (clipped into the limits) only where the error decreased; lambda
falls by :data:`SHRINK` on success and rises by :data:`GROW` on failure. Compiled with ``carry``
(:func:`cgalab.compile`), the
steps of a round run inside one C call per batch (``NAME_iterate``: the state stays in the kernel's block
buffers); ``backend="interpreted"`` runs the same step on NumPy arrays.

Between rounds of :data:`ROUND` steps, entries whose error fell by less than 1 % over the round, or that spent
``max_iterations`` on one start, restart from a random configuration within the limits, up to ``seeds`` times.
Every entry keeps the best configuration it has seen, so an unreachable target returns success False and that
configuration.

The random starts are drawn per entry (:func:`starts`): uniform in the limits, a counter-based draw (SplitMix64
of the seed, the entry's index in the batch and the start's number), so that an entry's solution depends on its
target and the seed alone, never on the other entries: a dask array of targets is solved chunk by chunk, each
chunk knowing its entries' indices, and gives the in-memory result to the last bit.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from cgalab.algebra import CGA, numeric
from cgalab.algebra.numeric import as_float
from cgalab.cga.quaternions import from_matrix, to_quaternion
from cgalab.compiler import lazy
from cgalab.errors import BatchShapeError, ParameterError
from cgalab.kinematics.products import MOTOR, ROTOR, choose, forward_kernel, jacobian_rows, pose_matrix

if TYPE_CHECKING:
    from cgalab.kinematics.chain import Chain

ROUND = 6  # steps per kernel call; an entry whose error falls by less than 1 % over a round restarts
STALL = 0.99  # ... that is, whose cost (squared error) ends the round above STALL times where it began
LAMBDA0, LAMBDA_MIN, LAMBDA_MAX = 1e-2, 1e-12, 1e8
SHRINK, GROW = 0.3, 10.0  # lambda's factors after an accepted and a refused step


@dataclass(frozen=True)
class IKResult:
    """Solutions of a batch of IK problems (batch shape ``...`` of the target)."""

    q: np.ndarray  #: (..., dof) the best configuration found, within the joint limits
    success: np.ndarray  #: (...) bool: both errors (or the position error alone) within the tolerance
    position_error: np.ndarray  #: (...) metres, |t* - t|
    orientation_error: np.ndarray  #: (...) radians, the angle of R* R^T
    iterations: np.ndarray  #: (...) int, steps spent, all starts together (whole rounds of ROUND steps)


def target_parts(target: Any) -> tuple[np.ndarray, np.ndarray]:
    """(positions (..., 3), unit quaternions (..., 4)) of a target: matrices, a Pose or (position, quaternion)."""
    if hasattr(type(target), "motor") and hasattr(type(target), "quaternion"):  # a chain.Pose (not imported:
        # no cycle; asked of the class, as the instance would build its motor on the question)
        return _finite(target.position, "target position"), _finite(target.quaternion, "target quaternion")
    if isinstance(target, tuple):
        if len(target) != 2:
            raise ParameterError(f"a target tuple is (position, quaternion), got {len(target)} items")
        position = _finite(as_float(target[0], "target position"), "target position")
        quaternion = _finite(as_float(target[1], "target quaternion"), "target quaternion")
        if position.shape[-1:] != (3,) or quaternion.shape[-1:] != (4,):
            raise BatchShapeError(
                f"target position (..., 3) and quaternion (..., 4) expected, got "
                f"{position.shape} and {quaternion.shape}"
            )
        if position.shape[:-1] != quaternion.shape[:-1]:
            raise BatchShapeError(
                f"target position {position.shape} and quaternion {quaternion.shape} have different batch shapes"
            )
        norm = np.linalg.norm(quaternion, axis=-1, keepdims=True)
        if not np.all(np.abs(norm - 1.0) <= 1e-6):
            raise ParameterError("the target quaternion is not a unit quaternion (within 1e-6)")
        return position, quaternion / norm
    matrix = _finite(as_float(target, "target"), "target")
    if matrix.ndim < 2 or matrix.shape[-2:] != (4, 4):
        raise BatchShapeError(f"a target matrix has shape (..., 4, 4), got {matrix.shape}")
    rotation = matrix[..., :3, :3]
    gram = np.swapaxes(rotation, -1, -2) @ rotation
    if (
        not np.all(np.abs(gram - np.eye(3)) <= 1e-6)
        or not np.all(np.abs(np.linalg.det(rotation) - 1) <= 1e-6)
        or not np.all(np.abs(matrix[..., 3, :] - [0, 0, 0, 1]) <= 1e-6)
    ):
        raise ParameterError("the target matrix is not a rigid motion [[R, t], [0, 1]] with R a rotation (within 1e-6)")
    # the rotor R of the motor T R (as Pose.quaternion reads it): (w, x, y, z) on (1, e3^e2, e1^e3, e2^e1)
    return matrix[..., :3, 3].copy(), to_quaternion(from_matrix(rotation))


def _finite(x: np.ndarray, name: str) -> np.ndarray:
    if not np.all(np.isfinite(x)):
        raise ParameterError(f"{name} has non-finite entries")
    return np.asarray(x, dtype=float)


def _spd_solve(a: list[list[Any]], b: list[Any]) -> list[Any]:
    """x with a x = b for a symmetric positive definite matrix a (lists of entries: numbers, arrays or traced
    values), by Cholesky factorisation a = L L^T, unrolled."""
    n = len(b)
    lower: list[list[Any]] = [[0.0] * n for _ in range(n)]
    for j in range(n):
        d = a[j][j] - sum((lower[j][k] * lower[j][k] for k in range(j)), 0.0)
        lower[j][j] = np.sqrt(numeric.maximum(d, 1e-300))  # d > 0 (lambda > 0) but for rounding
        inverse = 1.0 / lower[j][j]
        for i in range(j + 1, n):
            lower[i][j] = (a[i][j] - sum((lower[i][k] * lower[j][k] for k in range(j)), 0.0)) * inverse
    y: list[Any] = []
    for i in range(n):
        y.append((b[i] - sum((lower[i][k] * y[k] for k in range(i)), 0.0)) / lower[i][i])
    x: list[Any] = [0.0] * n
    for i in reversed(range(n)):
        x[i] = (y[i] - sum((lower[k][i] * x[k] for k in range(i + 1, n)), 0.0)) / lower[i][i]
    return x


def _damped(jac: list[list[Any]], e: list[Any], lam: Any) -> list[Any]:
    """dq = J^T (J J^T + lambda I)^-1 e."""
    rows, dof = len(jac), len(jac[0])
    a = [
        [sum(jac[i][k] * jac[j][k] for k in range(dof)) + (lam if i == j else 0.0) for j in range(rows)]
        for i in range(rows)
    ]
    y = _spd_solve(a, e)
    return [sum(jac[i][k] * y[i] for i in range(rows)) for k in range(dof)]


def pose_error(chain: Chain, q: list[Any], position: list[Any], rotor: list[Any]) -> list[Any]:
    """The 6-vector e = (t* - t; r) of joint values q to the target (position t*, unit quaternion q* (w, x, y,
    z)): r = angle * axis of the rotor R* ~R, R the rotor of M(q) = T R (its einf-free part), R* the target's,
    w + x e3^e2 + y e1^e3 + z e2^e1 (i, j, k; no normalisation needed: the angle 2 atan2(|v|, w) and the axis
    v / |v| are scale-free)."""
    motor = forward_kernel(chain, q)
    c = [motor[b] for b in MOTOR]
    t = [row[3] for row in pose_matrix(c)[:3]]
    w1, x1, y1, z1 = rotor
    relative = CGA.from_rows([w1, -z1, y1, -x1], ROTOR) * CGA.from_rows([motor[b] for b in ROTOR], ROTOR).reverse()
    w, v = relative["1"], [relative["e3^e2"], relative["e1^e3"], relative["e2^e1"]]
    flip = numeric.where(w < 0, -1.0, 1.0)  # q and -q: the shorter way round
    s = np.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    angle = 2.0 * np.arctan2(s, w * flip)
    scale = numeric.where(s > 1e-300, angle / numeric.maximum(s, 1e-300), 2.0) * flip  # angle / sin(angle/2)
    return [position[0] - t[0], position[1] - t[1], position[2] - t[2], v[0] * scale, v[1] * scale, v[2] * scale]


def step(
    chain: Chain,
    q: list[Any],
    e: list[Any],
    lam: Any,
    position: list[Any],
    rotor: list[Any],
    position_only: bool = False,
) -> dict[str, Any]:
    """One damped least-squares step (module docstring) for joint values q with error e (:func:`pose_error`)
    and damping lam: the next (q, e, lam). Entries are numbers, arrays of a batch, or traced values."""
    rows = 3 if position_only else 6
    jac = jacobian_rows(chain, q, "local_world_aligned")[:rows]
    dq = _damped(jac, e[:rows], lam)
    low, high = chain.limits[:, 0], chain.limits[:, 1]
    free = [
        numeric.where(((q[k] <= low[k]) & (dq[k] < 0)) | ((q[k] >= high[k]) & (dq[k] > 0)), 0.0, 1.0)
        for k in range(chain.dof)
    ]
    dq = _damped([[row[k] * free[k] for k in range(chain.dof)] for row in jac], e[:rows], lam)
    trial = [numeric.clip(q[k] + dq[k], low[k], high[k]) for k in range(chain.dof)]
    te = pose_error(chain, trial, position, rotor)
    better = sum(x * x for x in te[:rows]) < sum(x * x for x in e[:rows])
    return {
        "q": [numeric.where(better, a, b) for a, b in zip(trial, q)],
        "e": [numeric.where(better, a, b) for a, b in zip(te, e)],
        "lam": numeric.where(
            better, numeric.maximum(lam * SHRINK, LAMBDA_MIN), numeric.minimum(lam * GROW, LAMBDA_MAX)
        ),
    }


class _Steps:
    """Rounds of :func:`step` on entries (n, ...) of a chain: compiled (``carry``: one C call a round) or
    interpreted (NumPy over the entries); and :func:`pose_error` of fresh configurations."""

    def __init__(self, chain: Chain, position_only: bool, backend: str):
        self.chain, self.position_only, self.backend = chain, position_only, backend
        if backend != "interpreted":
            dof = chain.dof
            self.kernel = chain.compiled(
                ("ik_step", position_only),
                functools.partial(_traced_step, chain, position_only=position_only),
                {"q": (dof,), "e": (6,), "lam": "scalar", "position": (3,), "rotor": (4,)},
                backend,
                "chain_ik_step",
                carry={"q": "q", "e": "e", "lam": "lam"},
            )
            self.error = chain.compiled(
                "ik_error",
                functools.partial(_traced_error, chain),
                {"q": (dof,), "position": (3,), "rotor": (4,)},
                backend,
                "chain_ik_error",
            )

    def run(
        self, steps: int, q: np.ndarray, e: np.ndarray, lam: np.ndarray, position: np.ndarray, rotor: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if self.backend != "interpreted":
            return tuple(
                self.kernel.run_entries([np.ascontiguousarray(a) for a in (q, e, lam, position, rotor)], steps)
            )  # the outputs q, e, lam in the traced dict's order
        columns = [list(a.T) for a in (q, e, position, rotor)]
        qs, es, ps, rs = columns
        for _ in range(steps):
            out = step(self.chain, qs, es, lam, ps, rs, self.position_only)
            qs, es, lam = out["q"], out["e"], out["lam"]
        return np.stack(qs, axis=-1), np.stack(es, axis=-1), lam

    def errors(self, q: np.ndarray, position: np.ndarray, rotor: np.ndarray) -> np.ndarray:
        if self.backend != "interpreted":
            return self.error.run_entries([np.ascontiguousarray(a) for a in (q, position, rotor)])[0]
        e = pose_error(self.chain, list(q.T), list(position.T), list(rotor.T))
        return np.stack(np.broadcast_arrays(*e), axis=-1)


def _traced_step(chain: Chain, q: Any, e: Any, lam: Any, position: Any, rotor: Any, position_only: bool) -> Any:
    out = step(chain, list(q), list(e), lam, list(position), list(rotor), position_only)
    return {"q": np.array(out["q"], dtype=object), "e": np.array(out["e"], dtype=object), "lam": out["lam"]}


def _traced_error(chain: Chain, q: Any, position: Any, rotor: Any) -> Any:
    return np.array(pose_error(chain, list(q), list(position), list(rotor)), dtype=object)


_GOLDEN, _MIX1, _MIX2 = np.uint64(0x9E3779B97F4A7C15), np.uint64(0xBF58476D1CE4E5B9), np.uint64(0x94D049BB133111EB)


def splitmix64(state: np.ndarray) -> np.ndarray:
    """The SplitMix64 output (Steele, Lea, Flood 2014; Vigna's reference code) of each uint64 state: the state
    advanced by the golden gamma, then mixed. A bijection of uint64, element-wise."""
    with np.errstate(over="ignore"):
        z = np.asarray(state, dtype=np.uint64) + _GOLDEN
        z = (z ^ (z >> np.uint64(30))) * _MIX1
        z = (z ^ (z >> np.uint64(27))) * _MIX2
    return z ^ (z >> np.uint64(31))


def starts(chain: Chain, seed: int, entries: np.ndarray, start: np.ndarray) -> np.ndarray:
    """Random configurations (len(entries), dof) within the limits ([-pi, pi] where unbounded), one per entry:
    for the entry of index ``entries[i]`` in its batch, its start number ``start[i]`` (0: the first), keyed by
    ``seed``. Each joint's number is a SplitMix64 hash of (seed, entry, start, joint), chained, its top 53 bits
    a uniform in [0, 1): the same entry and start give the same configuration in any batch or chunk."""
    low, high = chain.position_limits[:, 0], chain.position_limits[:, 1]
    low, high = np.where(np.isfinite(low), low, -np.pi), np.where(np.isfinite(high), high, np.pi)
    z = splitmix64(np.uint64(seed) ^ splitmix64(np.asarray(entries, dtype=np.uint64)))
    z = splitmix64(z ^ np.asarray(start, dtype=np.uint64))[:, None]
    z = splitmix64(z ^ np.arange(chain.dof, dtype=np.uint64))
    return low + (high - low) * ((z >> np.uint64(11)).astype(np.float64) * 2.0**-53)


def solve(
    chain: Chain,
    target: Any,
    q0: Any = None,
    *,
    position_only: bool = False,
    tolerance: float = 1e-10,
    seeds: int = 20,
    max_iterations: int = 100,
    rng: Any = None,
    backend: str = "auto",
) -> IKResult:
    """Joint values that put the chain's tip at ``target`` (module docstring); see :meth:`Chain.solve`.

    ``rng`` (a seed or a NumPy Generator, as ``np.random.default_rng`` takes it) gives one seed, from which each
    entry draws its random starts by its index in the batch (:func:`starts`). Targets as dask arrays (matrices,
    a Pose of them, or a (position, quaternion) tuple; ``q0`` NumPy or dask) give an IKResult of dask arrays,
    each chunk solved in memory with its entries' indices: the in-memory result to the last bit, whatever the
    chunks.
    """
    backend = choose(backend)
    tolerance = float(as_float(tolerance, "tolerance"))
    if not tolerance > 0:
        raise ParameterError(f"tolerance must be positive, got {tolerance}")
    if int(seeds) < 0 or int(max_iterations) < 1:
        raise ParameterError(f"seeds >= 0 and max_iterations >= 1 expected, got {seeds}, {max_iterations}")
    seed = int(np.random.default_rng(rng).integers(2**63))
    options: dict[str, Any] = {
        "position_only": position_only,
        "tolerance": tolerance,
        "seeds": int(seeds),
        "max_iterations": int(max_iterations),
        "backend": backend,
    }
    if _is_lazy_target(target) or lazy.is_dask(q0):
        return _solve_lazy(chain, target, q0, seed, options)
    return _solved(chain, target, q0, seed, None, **options)


def _solved(
    chain: Chain,
    target: Any,
    q0: Any,
    seed: int,
    entries: np.ndarray | None,
    position_only: bool,
    tolerance: float,
    seeds: int,
    max_iterations: int,
    backend: str,
) -> IKResult:
    """:func:`solve` in memory, its options checked: ``entries``, the targets' indices in the whole batch that
    they are part of (None: 0, 1, ...), key their random starts."""
    position, quaternion = target_parts(target)
    batch = position.shape[:-1]
    n = int(np.prod(batch, dtype=np.int64))
    position, quaternion = position.reshape(n, 3), quaternion.reshape(n, 4)
    entries = np.arange(n, dtype=np.uint64) if entries is None else entries
    low, high = chain.limits[:, 0], chain.limits[:, 1]
    if q0 is None:
        q = starts(chain, seed, entries, np.zeros(n, dtype=np.uint64))
    else:
        q0 = as_float(q0, "q0")
        if q0.shape[-1:] != (chain.dof,):
            raise BatchShapeError(f"q0 must have shape (..., {chain.dof}), got {q0.shape}")
        if not np.all(np.isfinite(q0)):
            raise ParameterError("q0 has non-finite joint values")
        try:
            q = np.clip(np.broadcast_to(q0, batch + (chain.dof,)).reshape(n, chain.dof), low, high)
        except ValueError:
            raise BatchShapeError(f"q0 {q0.shape} does not broadcast to the target's batch {batch}") from None
    rows = slice(0, 3) if position_only else slice(0, 6)
    steps = _Steps(chain, position_only, backend)

    def measure(e: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(cost, position error, orientation error): the rotation vector's length is its angle."""
        return (np.sum(e[:, rows] ** 2, axis=-1), np.linalg.norm(e[:, :3], axis=-1), np.linalg.norm(e[:, 3:], axis=-1))

    e = steps.errors(q, position, quaternion)
    cost, pe, oe = measure(e)
    best_q, best_cost, best_pe, best_oe = q.copy(), cost.copy(), pe.copy(), oe.copy()
    lam = np.full(n, LAMBDA0)
    on_start = np.zeros(n, dtype=int)
    restarts = np.zeros(n, dtype=int)
    iterations = np.zeros(n, dtype=int)
    given_up = np.zeros(n, dtype=bool)

    def reached() -> np.ndarray:
        ok = best_pe <= tolerance
        return ok if position_only else ok & (best_oe <= tolerance)

    def keep_best(j: np.ndarray) -> None:
        j = j[cost[j] < best_cost[j]]
        best_q[j], best_cost[j], best_pe[j], best_oe[j] = q[j], cost[j], pe[j], oe[j]

    active = ~reached()
    while np.any(active):
        idx = np.flatnonzero(active)
        before = cost[idx]
        q[idx], e[idx], lam[idx] = steps.run(ROUND, q[idx], e[idx], lam[idx], position[idx], quaternion[idx])
        cost[idx], pe[idx], oe[idx] = measure(e[idx])
        iterations[idx] += ROUND
        on_start[idx] += ROUND
        keep_best(idx)
        stalled = np.zeros(n, dtype=bool)
        stalled[idx] = (cost[idx] >= STALL * before) | (on_start[idx] >= max_iterations)
        stuck = stalled & ~reached() & ~given_up
        given_up |= stuck & (restarts >= seeds)
        j = np.flatnonzero(stuck & (restarts < seeds))
        if len(j):
            q[j] = starts(chain, seed, entries[j], restarts[j] + 1)
            e[j] = steps.errors(q[j], position[j], quaternion[j])
            cost[j], pe[j], oe[j] = measure(e[j])
            on_start[j], lam[j] = 0, LAMBDA0
            restarts[j] += 1
            keep_best(j)
        active = ~reached() & ~given_up
    success = reached()
    return IKResult(
        best_q.reshape(batch + (chain.dof,)),
        success.reshape(batch),
        best_pe.reshape(batch),
        best_oe.reshape(batch),
        iterations.reshape(batch),
    )


def _is_lazy_target(target: Any) -> bool:
    """Whether a target (matrices, a Pose or a (position, quaternion) tuple) holds dask arrays."""
    if isinstance(target, tuple):
        return any(lazy.is_dask(part) for part in target)
    if hasattr(type(target), "motor") and hasattr(type(target), "quaternion"):  # a Pose (see target_parts)
        return lazy.is_dask(target.matrix)
    return lazy.is_dask(target)


def _solve_lazy(chain: Chain, target: Any, q0: Any, seed: int, options: dict[str, Any]) -> IKResult:
    """:func:`solve` of dask arrays: one task per chunk (:func:`cgalab.compiler.lazy.map_entries`) solving its
    targets with their indices in the whole batch. The target's arrays, the indices and q0 travel packed in one
    array of a flat entry axis (one entry axis of one size for map_entries)."""
    import dask.array as da

    entries: list[tuple[int, ...]]  # the entry shape of each part
    if isinstance(target, tuple):
        if len(target) != 2:
            raise ParameterError(f"a target tuple is (position, quaternion), got {len(target)} items")
        parts, entries, kind = list(target), [(3,), (4,)], tuple
    elif hasattr(type(target), "motor"):  # a Pose: its coefficients and matrices, made a Pose again per chunk
        parts, entries, kind = [target.coefficients, target.matrix], [(8,), (4, 4)], type(target)
    else:
        parts, entries, kind = [target], [(4, 4)], None
    names = ["target"] * len(parts)
    if q0 is not None:
        parts, entries, names = parts + [q0], entries + [(chain.dof,)], names + ["q0"]
    for part, entry, name in zip(parts, entries, names):
        shape = np.shape(part)
        if len(shape) < len(entry) or shape[len(shape) - len(entry) :] != entry:
            raise BatchShapeError(f"{name} must have shape (..., {', '.join(map(str, entry))}), got {shape}")
    try:
        batch = np.broadcast_shapes(*(np.shape(p)[: np.ndim(p) - len(e)] for p, e in zip(parts, entries)))
    except ValueError:
        raise BatchShapeError(
            f"the target and q0 batch shapes {[np.shape(p) for p in parts]} do not broadcast"
        ) from None
    lead = next(p for p in parts if lazy.is_dask(p))
    chunks = tuple(lead.chunks[: lead.ndim - len(entries[parts.index(lead)])])
    chunks = tuple((size,) for size in batch[: len(batch) - len(chunks)]) + chunks
    n = int(np.prod(batch, dtype=np.int64))
    index = da.arange(n, dtype=float, chunks=max(n, 1)).reshape(batch)  # (exact: fewer than 2**53 entries)
    columns = [
        da.broadcast_to(da.asarray(p), batch + e).reshape(batch + (math.prod(e),)) for p, e in zip(parts, entries)
    ] + [index[..., None]]
    packed = da.concatenate([c.rechunk(chunks + (-1,)) for c in columns], axis=-1)
    q, success, position_error, orientation_error, iterations = lazy.map_entries(
        _solve_chunk,
        [packed],
        [1],
        [((chain.dof,), "f"), ((), "b"), ((), "f"), ((), "f"), ((), "f")],
        chain=chain,
        kind=kind,
        entries=tuple(entries),
        seed=seed,
        options=options,
    )
    return IKResult(q, success, position_error, orientation_error, iterations.astype(int))


def _solve_chunk(
    packed: np.ndarray,
    chain: Chain,
    kind: type | None,
    entries: tuple[tuple[int, ...], ...],
    seed: int,
    options: dict[str, Any],
) -> list[np.ndarray]:
    """One chunk of :func:`_solve_lazy`: its packed targets (``kind``: a tuple or Pose of two arrays, None for
    matrices), q0 where ``entries`` has it, and entry indices, solved in memory."""
    batch, arrays, start = packed.shape[:-1], [], 0
    for entry in entries:
        size = math.prod(entry)
        arrays.append(np.ascontiguousarray(packed[..., start : start + size].reshape(batch + entry)))
        start += size
    count = 1 if kind is None else 2
    target = (
        arrays[0]
        if kind is None
        else (arrays[0], arrays[1])
        if kind is tuple
        else kind(coefficients=arrays[0], matrix=arrays[1])
    )
    q0 = arrays[count] if len(arrays) > count else None
    found = _solved(chain, target, q0, seed, packed[..., -1].reshape(-1).astype(np.uint64), **options)
    return [found.q, found.success, found.position_error, found.orientation_error, found.iterations]
