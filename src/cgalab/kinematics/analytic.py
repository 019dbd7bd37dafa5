"""Analytic inverse kinematics of the industrial arm families in CGA: every solution branch of a pose.

A chain whose joint lines have one of the shapes of :mod:`cgalab.kinematics.families` is solved in closed form,
with the product-of-exponentials form M(q) = J_1(q_1) ... J_n(q_n) M(0) and the subproblems of
:mod:`cgalab.kinematics.subproblems` (turning a point about a joint's line; circles, spheres and planes meeting
in point pairs). For the target motor M* the solvers work on G = M* ~M(0) = J_1 ... J_n: a point X0 that the
last joints leave fixed (the wrist centre W0) goes to G X0 ~G.

Spherical wrist (PUMA 560, KUKA KR, ABB IRB 140): lines 4, 5, 6 meet in W0, lines 2 and 3 are parallel (to u2).

1. The wrist centre W* = G W0 ~G = J_1 J_2 J_3 W0. J_2, J_3 turn about lines along u2 and keep a point's height
   along u2, so W' = ~J_1 W* J_1 lies on the plane Pi through W0 orthogonal to u2, and on the circle W* sweeps
   about line 1: W' is a point of the pair (circle ^ Pi), q1 = turn(L1, W', W*) (**shoulder** branch).
2. In Pi the elbow E (line 3's point, E0 at q = 0) is at |E0 - C2| from C2 (line 2's point) and at |W0 - E0| from W':
   a point of the pair sphere ^ sphere ^ Pi (eq. 6.12-6.14: the thesis's 5-DOF robot), q2 = turn(L2, E0, E),
   q3 = turn(L3, W0, ~J_2 W' J_2) (**elbow** branch).
3. The wrist: H = ~J_3 ~J_2 ~J_1 G = J_4 J_5 J_6 turns about W0; subproblem 2
   (:func:`~cgalab.kinematics.subproblems.spherical`) gives q4, q5 from a point of line 6 (**wrist** branch), and
   q6 = turn(L6, R, ~J_5 ~J_4 H R ~H J_4 J_5) for a point R off line 6.

UR (UR3/5/10): lines 2, 3, 4 parallel (to u2), lines 5 and 6 meet in W0.

1. q1 as above, for W0 (J_5, J_6 fix it and J_2 J_3 J_4 keep its height along u2) (**shoulder**).
2. A point T0 of line 6: K = ~J_1 G = J_2 J_3 J_4 J_5 J_6, and T' = K T0 ~K has the height along u2 of J_5 T0 ~J_5:
   a point of the pair (circle T0 sweeps about line 5) ^ (the plane through T' orthogonal to u2), q5 = turn
   (**wrist**). q6: J_2 J_3 J_4 keeps the direction u2, so J_6 takes the point W0 + ~K (u2) to ~J_5 (W0 + u2) J_5.
3. F = K ~J_6 ~J_5 = J_2 J_3 J_4: the point P4 of line 4 moves to F P4 ~F = J_2 J_3 P4 ~J_3 ~J_2, and q2, q3
   follow as step 2 of the spherical wrist with P4 for W0 (**elbow**); q4 = turn(L4, R, ~J_3 ~J_2 F R ~F J_2 J_3).

SRS (KUKA LBR iiwa; the thesis's ch. 7 arm): lines 1, 2, 3 meet in the shoulder S, lines 5, 6, 7 in W0.

1. |W* - S| = |J_4 W0 ~J_4 - S| (the shoulder joints keep distances from S): Y = J_4 W0 ~J_4 is a point of the
   pair (circle W0 sweeps about line 4) ^ (sphere about S through W*), q4 = turn(L4, W0, Y) (**elbow**).
2. The elbow point F (the point of line 4 nearest S) goes to E on the circle of the spheres about S (radius
   |F - S|) and W* (radius |F - W0|); the swivel angle phi picks E on it by the thesis's construction
   (:func:`cgalab.kinematics.arm7.swivel_elbow`, eq. 7.10-7.17) in the shoulder frame whose e3 is line 1's
   direction: at phi = 0 the elbow lies in the half-plane of the shoulder-wrist line and line 1's direction, and
   phi turns it right-handedly about the direction from S to W*.
3. The shoulder rotation R_s about S takes Y to W* and F to E: the half turn about the line from S through the
   midpoint of Y and W* (eq. 7.4's middle line), then the turn about the line S W* that brings F where E is.
   Subproblem 2 on lines 1, 2 (a point of line 3) gives q1, q2 (**shoulder** branch), q3 = turn on line 3.
4. The wrist: H = ~J_4 ~R_s G = J_5 J_6 J_7, as step 3 of the spherical wrist (**wrist** branch).

Branches: k = 4 s + 2 e + w for the shoulder, elbow and wrist choices s, e, w in {0, 1}, each the first or the
second point of its point pair (the order of eq. 6.11, which moves continuously with the pose: a trajectory that
keeps k stays on one branch away from singular poses). :data:`BRANCHES` names them.

Singular poses have a finite answer, never NaN for a reachable target: where a point to be turned lies on the
joint's line (within 1e-9 of the arm's size), that joint's angle is 0 and the next joint of its group takes the
whole turn (e.g. a target whose wrist centre is exactly on line 1 of an arm without shoulder offset: q1 = 0); a
point pair whose radius is 0 up to rounding (a stretched or folded elbow, two circles that touch) is its one double
point (:data:`~cgalab.kinematics.subproblems.PAIR_SLACK`). The point pair of subproblem 2 has a double point at
the wrist's (and the SRS shoulder's) singularity, where its square root would lose half the digits of the middle
joint's angle; that angle is read from the cross and dot products of the lines it sets apart instead
(:meth:`_Joints.middle`), so every branch reaches its pose to about 1e-15 of the arm's size, singular poses
included, and at an exactly singular pose the split between the aligned joints follows the rounding. Joint values
are in (-pi, pi], moved by 2 pi into the joint's limits where that brings them inside; ``valid`` is reachable and
within the limits (up to 1e-9, :data:`LIMIT_SLACK`).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from cgalab.algebra import CGA, MultiVector
from cgalab.algebra.multivector import unwrap
from cgalab.algebra.numeric import as_float, clip, finite_entries, isfinite, where
from cgalab.cga.quaternions import quaternion, shepperd
from cgalab.compiler import lazy
from cgalab.compiler.compiled import check_out
from cgalab.errors import BatchShapeError, ParameterError, batch_entries
from cgalab.kinematics import arm7
from cgalab.kinematics.families import Geometry, describe, geometry
from cgalab.kinematics.products import MOTOR, assemble, choose, pose_matrix
from cgalab.kinematics.subproblems import Turn, across, moved, orbit, pair, sphere, spherical, turned

if TYPE_CHECKING:
    from cgalab.kinematics.chain import Chain

EINF = CGA.einf
BRANCHES = tuple(
    f"shoulder {'AB'[s]}, elbow {'AB'[e]}, wrist {'AB'[w]}" for s in range(2) for e in range(2) for w in range(2)
)
#: a point within TINY * scale of a joint's line is on it (its angle about the line is then 0)
TINY = 1e-9


class NotAnalyticError(ParameterError):
    """The chain has no analytic solver (it belongs to none of the families)."""


@dataclass(frozen=True)
class AnalyticIK:
    """Every branch of the analytic inverse kinematics of a batch of poses (batch shape ``...``)."""

    q: np.ndarray  #: (..., 8, dof) joint values of each branch (:data:`BRANCHES`); NaN where not reachable
    reachable: np.ndarray  #: (..., 8) the branch reaches the pose (its point pairs are real)
    valid: np.ndarray  #: (..., 8) reachable and within the joint limits
    swivel: np.ndarray | None  #: (...) the swivel angle of an "srs" chain, else None
    family: str  #: the chain's family
    branches: tuple[str, ...] = BRANCHES  #: the branches' names, in order

    def best(self, near: Any) -> np.ndarray:
        """(..., dof) the valid branch nearest to ``near`` (..., dof) (the largest cos of the joint differences
        summed), else the nearest reachable one; NaN where none is reachable."""
        near = np.asarray(near, dtype=float)[..., None, :]
        with np.errstate(invalid="ignore"):
            closeness = np.sum(np.cos(self.q - near), axis=-1)
        closeness = np.where(self.valid, closeness + 2 * self.q.shape[-1] + 1, closeness)
        closeness = np.where(self.reachable, closeness, -np.inf)
        k = np.argmax(closeness, axis=-1)
        return np.take_along_axis(self.q, k[..., None, None], axis=-2)[..., 0, :]


def solvable(chain: Chain) -> Geometry:
    """The chain's geometry for the analytic solver (cached on the chain), or a :class:`NotAnalyticError`."""
    key = "analytic geometry"
    if key not in chain._kernels:
        chain._kernels[key] = geometry(chain)
    found = chain._kernels[key]
    if found is None:
        raise NotAnalyticError(describe(chain))
    return found


def solve_all(
    chain: Chain,
    target: Any,
    swivel: Any = None,
    backend: str = "auto",
    limits: Any = None,
    out: AnalyticIK | None = None,
) -> AnalyticIK:
    """Every branch for ``target`` (see :meth:`Chain.solve_all`); ``limits`` (dof, 2) in place of the chain's
    (the kernel takes them as inputs: no new trace).

    ``out``: an earlier AnalyticIK of the same batch shape (``q`` float64 and C-contiguous, ``reachable`` and
    ``valid`` bool, all writable) whose arrays are overwritten, by the C kernel itself where it runs
    (:meth:`~cgalab.compiler.compiled.CompiledFunction.call_into`); the result returned holds them (and the new
    swivel angles). Shape, dtype and layout errors are named before anything is written; a target that is no
    rigid motion raises after out was written.
    """
    shape = solvable(chain)
    matrix = target_matrix(target)
    if shape.family != "srs" and swivel is not None:
        raise ParameterError(f"a swivel angle is for 'srs' chains; {chain.name!r} is {shape.family!r}")
    if lazy.any_dask(matrix, swivel):
        if out is not None:
            raise ParameterError("solve_all(out=...) needs the targets in memory (NumPy arrays), not dask arrays")
        return _solve_all_lazy(chain, shape, matrix, swivel, backend, limits)
    batch = matrix.shape[:-2]
    n = math.prod(batch)
    inputs: list[np.ndarray] = [matrix.reshape((n, 4, 4))]
    phi = None
    if shape.family == "srs":
        phi = np.zeros(batch) if swivel is None else as_float(swivel, "swivel")
        if not np.isfinite(phi).all():
            raise ParameterError("the swivel angles must be finite")
        if phi.shape != batch:
            try:
                phi = np.broadcast_to(phi, batch)
            except ValueError:
                raise BatchShapeError(f"swivel {phi.shape} does not broadcast to the target's batch {batch}") from None
        inputs.append(phi.reshape(n))
    backend = choose(backend, chain._kernels, "analytic", n)
    bounds = chain.limits if limits is None else np.asarray(limits, dtype=float)
    low, high = bounds[:, 0], bounds[:, 1]
    if out is not None:
        return _solve_all_into(out, chain, shape, matrix, phi, low, high, backend, limits)
    if backend == "interpreted":
        if not np.isfinite(matrix).all():  # (the compiled kernel's rigid check finds non-finite entries itself)
            raise ParameterError("the target matrix has non-finite entries")
        with np.errstate(all="ignore"):
            found = kernel(chain, inputs[0], inputs[1] if len(inputs) > 1 else None, low=list(low), high=list(high))
        q, reachable, valid, rigid = (assemble(found[key], (n,)) for key in ("q", "reachable", "valid", "rigid"))
    elif n == 1:  # one pose: the runner's fast path, the limits as one entry
        rows = _limit_rows(chain) if limits is None else (low[None].copy(), high[None].copy())
        arrays = [a if a.flags.c_contiguous else np.ascontiguousarray(a) for a in inputs] + list(rows)
        q, reachable, valid, rigid = compiled(chain, backend).run_entries(arrays)
    else:
        found = compiled(chain, backend)(*[np.ascontiguousarray(a, dtype=float) for a in inputs], low, high)
        q, reachable, valid, rigid = (np.asarray(found[key]) for key in ("q", "reachable", "valid", "rigid"))
    _require_rigid(rigid, batch)  # (q C-contiguous: a later call can write it, out=)
    return AnalyticIK(
        np.ascontiguousarray(q.reshape(batch + q.shape[1:])),
        reachable.reshape(batch + (8,)) != 0,
        valid.reshape(batch + (8,)) != 0,
        phi,
        shape.family,
    )


def _solve_all_into(
    out: AnalyticIK,
    chain: Chain,
    shape: Geometry,
    matrix: np.ndarray,
    phi: np.ndarray | None,
    low: np.ndarray,
    high: np.ndarray,
    backend: str,
    limits: Any,
) -> AnalyticIK:
    """:func:`solve_all` written into ``out``'s arrays (checked first): by the C kernel's :meth:`call_into`, else
    solved and copied."""
    batch = matrix.shape[:-2]
    if not isinstance(out, AnalyticIK):
        raise ParameterError(f"out must be an AnalyticIK (an earlier result of solve_all), got {type(out).__name__}")
    check_out([out.q], [batch + (8, chain.dof)], "solve_all(out=...): q")
    for name in ("reachable", "valid"):
        array = getattr(out, name)
        if (
            not isinstance(array, np.ndarray)
            or array.dtype != bool
            or array.shape != batch + (8,)
            or not array.flags.writeable
        ):
            raise BatchShapeError(
                f"solve_all(out=...): {name} must be a writable bool array of shape {batch + (8,)}, "
                f"got {getattr(array, 'dtype', type(array).__name__)} {np.shape(array)}"
            )
    kernel = None if backend == "interpreted" else compiled(chain, backend)
    if kernel is not None and kernel.backend == "c":
        rigid = np.empty(batch + (1,), dtype=bool)
        inputs = [np.ascontiguousarray(matrix, dtype=float)] + ([] if phi is None else [phi])
        kernel.call_into(
            {"q": out.q, "reachable": out.reachable, "valid": out.valid, "rigid": rigid},
            *inputs,
            np.ascontiguousarray(low),
            np.ascontiguousarray(high),
        )
        _require_rigid(rigid, batch)
    else:
        found = solve_all(chain, matrix, phi, backend, limits)
        out.q[...], out.reachable[...], out.valid[...] = found.q, found.reachable, found.valid
    return out if phi is None or out.swivel is phi else replace(out, swivel=phi)


def _solve_all_lazy(chain: Chain, shape: Geometry, matrix: Any, swivel: Any, backend: str, limits: Any) -> AnalyticIK:
    """:func:`solve_all` of dask arrays: dask arrays of every output, each chunk solved by :func:`solve_all` on a
    worker (:func:`cgalab.compiler.lazy.map_entries`; the chain travels pickled, without its kernels)."""
    arrays, ndims = [matrix], [2]
    if shape.family == "srs":
        arrays.append(0.0 if swivel is None else swivel)
        ndims.append(0)
    q, reachable, valid = lazy.map_entries(
        _solve_all_chunk,
        arrays,
        ndims,
        [((8, chain.dof), "f"), ((8,), "b"), ((8,), "b")],
        chain=chain,
        backend=backend,
        limits=limits,
    )
    return AnalyticIK(q, reachable, valid, swivel if shape.family == "srs" else None, shape.family)


def _solve_all_chunk(
    matrix: np.ndarray, swivel: np.ndarray | None = None, *, chain: Chain, backend: str, limits: Any
) -> list[np.ndarray]:
    found = solve_all(chain, matrix, swivel, backend, limits)
    return [found.q, found.reachable, found.valid]


def _require_rigid(rigid: Any, batch: tuple[int, ...]) -> None:
    """A ParameterError naming the entries whose target is no rigid motion (:func:`_rigid`), if any."""
    if not np.all(rigid):
        raise ParameterError(
            "the target is not a rigid motion [[R, t], [0, 1]] with R a finite rotation (within "
            "1e-6)" + batch_entries(~np.asarray(rigid, dtype=bool).reshape(batch))
        )


def _limit_rows(chain: Chain) -> tuple[np.ndarray, np.ndarray]:
    """The chain's lower and upper limits as one kernel entry each, (1, dof) (cached on the chain)."""
    key = "analytic limit rows"
    if key not in chain._kernels:
        chain._kernels[key] = (
            np.ascontiguousarray(chain.limits[None, :, 0]),
            np.ascontiguousarray(chain.limits[None, :, 1]),
        )
    return chain._kernels[key]


def target_matrix(target: Any) -> np.ndarray:
    """A target as (..., 4, 4) float matrices: a Pose's, a (position (..., 3), quaternion (..., 4)) tuple's
    (the quaternion normalised) or matrices themselves (checked to be rigid motions inside the kernel); a dask
    array of matrices stays one (its shape checked)."""
    if hasattr(type(target), "motor") and hasattr(type(target), "matrix"):  # a chain.Pose (not imported: no
        # cycle; asked of the class, as the instance would build its motor on the question)
        return target.matrix
    if isinstance(target, tuple):
        from cgalab.kinematics.ik import target_parts

        position, quaternion = target_parts(target)
        w, x, y, z = np.moveaxis(quaternion, -1, 0)
        rows = pose_matrix([w, -z, y, 0.0 * w, -x, 0.0 * w, 0.0 * w, 0.0 * w])  # the rotor on MOTOR: R alone
        matrix = assemble(rows, position.shape[:-1])
        matrix[..., :3, 3] = position
        return matrix
    matrix = target if lazy.is_dask(target) else as_float(target, "target")
    if matrix.ndim < 2 or matrix.shape[-2:] != (4, 4):
        raise BatchShapeError(f"a target matrix has shape (..., 4, 4), got {matrix.shape}")
    return matrix


def compiled(chain: Chain, backend: str) -> Any:
    """The chain's analytic kernel compiled (traced once per chain and backend, cached on the chain)."""
    shape = solvable(chain)
    inputs: dict[str, tuple[int, ...] | str] = {"target": (4, 4)}
    inputs |= {"swivel": "scalar"} if shape.family == "srs" else {}
    inputs |= {"low": (chain.dof,), "high": (chain.dof,)}  # the limits: inputs, so that a chain's kernel serves
    # any limits (the same source, one build in the disk cache) where its geometry is folded in
    return chain.compiled("analytic", functools.partial(_traced, chain), inputs, backend, f"analytic_{shape.family}")


def _traced(chain: Chain, target: Any, swivel: Any = None, *, low: Any, high: Any) -> dict[str, Any]:
    out = kernel(chain, target, swivel, low=list(low), high=list(high))
    return {key: np.array(value, dtype=object) for key, value in out.items()}


def kernel(chain: Chain, target: Any, swivel: Any = None, *, low: list[Any], high: list[Any]) -> dict[str, Any]:
    """Every branch for the target matrices (..., 4, 4) (numbers, or traced) and swivel angles (...),
    written once for arrays and the tracer: ``q`` (8 lists of dof values), ``reachable`` and ``valid`` (8 values
    each) within the limits ``low``, ``high`` (dof values each; infinite for none), and ``rigid``: whether the
    target is a rigid motion (finite, R^T R = I and det R > 0 within 1e-6, last row (0, 0, 0, 1)).

    The target's rotor by Shepperd's method (:func:`cgalab.cga.quaternions.shepperd`), its motor T R, and G =
    M* ~M(0) for the solver of the chain's family."""
    shape = solvable(chain)
    out: dict[str, list[Any]] = {"q": [], "reachable": [], "valid": []}
    for q, real in SOLVERS[shape.family](_Joints(shape), _goal(shape, target), swivel):
        q, inside = _into_limits(q, low, high)
        entry = finite_entries({"q": _last(q)}, real)  # reachable: real point pairs and finite joint values
        out["q"].append(list(np.moveaxis(entry["q"], -1, 0)))
        out["reachable"].append(entry["valid"])
        out["valid"].append(entry["valid"] & inside)
    out["rigid"] = [_rigid(target)]
    return out


def _goal(shape: Geometry, m: Any) -> MultiVector:
    """G = M* ~M(0) for target matrices (..., 4, 4) (numbers or traced): the motor T R of M* (R by Shepperd's
    method, :func:`cgalab.cga.quaternions.shepperd`) times the reversed home motor."""
    translation = 1.0 - 0.5 * _vector([unwrap(m[..., k, 3]) for k in range(3)]) * EINF
    return translation * quaternion(shepperd(m[..., :3, :3])) * CGA.from_rows(list(shape.home), MOTOR).reverse()


def _rigid(m: Any) -> Any:
    """Whether matrices (..., 4, 4) are rigid motions within 1e-6 (and finite: a NaN fails every comparison)."""
    r = [[unwrap(m[..., i, j]) for j in range(3)] for i in range(3)]
    ok: Any = True
    for i in range(3):
        for j in range(i, 3):
            dot = r[0][i] * r[0][j] + r[1][i] * r[1][j] + r[2][i] * r[2][j]
            ok = ok & (np.abs(dot - (1.0 if i == j else 0.0)) <= 1e-6)
    det = (
        r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
        - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
        + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0])
    )
    ok = ok & (det > 0) & isfinite(unwrap(m[..., 0, 3]) + unwrap(m[..., 1, 3]) + unwrap(m[..., 2, 3]))
    for j, value in enumerate((0.0, 0.0, 0.0, 1.0)):
        ok = ok & (np.abs(unwrap(m[..., 3, j]) - value) <= 1e-6)
    return ok


def _last(values: list[Any]) -> np.ndarray:
    """Values (arrays of one batch shape, or traced) stacked on a last axis: (..., len(values))."""
    if any(not isinstance(v, (np.ndarray, float, int)) for v in values):
        return np.array(values, dtype=object)
    return np.stack(np.broadcast_arrays(*values), axis=-1)


def _cross(a: list[Any], u: np.ndarray) -> list[Any]:
    """a x u for a list of three values and a constant vector."""
    return [a[1] * u[2] - a[2] * u[1], a[2] * u[0] - a[0] * u[2], a[0] * u[1] - a[1] * u[0]]


def _vector(x: list[Any]) -> MultiVector:
    return CGA.from_rows(list(x), ("e1", "e2", "e3"))


#: a joint value this far outside a limit (radians) is taken as at the limit: rounding of an angle that a
#: configuration at its limit gives back
LIMIT_SLACK = 1e-9


def _into_limits(q: list[Any], low: list[Any], high: list[Any]) -> tuple[list[Any], Any]:
    """Each angle moved by 2 pi into its joint's limits where that brings it inside (within LIMIT_SLACK, then
    clipped onto the limit), and whether all are inside (comparisons with infinite limits are plain)."""
    inside: Any = True
    out = []
    for value, lower, upper in zip(q, low, high):
        value = unwrap(value)  # (a traced 0-d array compares as booleans)
        floor, ceiling = lower - LIMIT_SLACK, upper + LIMIT_SLACK
        up, down = value + 2 * np.pi, value - 2 * np.pi
        value = unwrap(where((value < floor) & (up <= ceiling), up, value))
        value = unwrap(where((value > ceiling) & (down >= floor), down, value))
        within = (value >= floor) & (value <= ceiling)
        value = unwrap(where(within, clip(value, lower, upper), value))
        inside = inside & within
        out.append(value)
    return out, inside


class _Joints:
    """A chain's constant lines, points and directions as the solvers use them."""

    def __init__(self, shape: Geometry):
        self.shape = shape
        self.lines = shape.lines
        self.u = shape.directions
        self.p = shape.points
        self.scale = shape.scale
        self.tiny = (TINY * shape.scale) ** 2

    def point(self, x: Any) -> MultiVector:
        return _point(np.asarray(x, dtype=float))

    def turn(self, k: int, a: MultiVector, b: MultiVector) -> Turn:
        return turned(self.lines[k], a, b, self.tiny)

    def foot(self, k: int, x: np.ndarray) -> np.ndarray:
        """The point of line k nearest x."""
        return self.p[k] + self.u[k] * np.dot(x - self.p[k], self.u[k])

    def in_plane(self, k: int, x: np.ndarray, normal: np.ndarray) -> np.ndarray:
        """Line k's point on the plane through x orthogonal to ``normal`` (line k along ``normal``)."""
        return self.p[k] + self.u[k] * (np.dot(x - self.p[k], normal) / np.dot(self.u[k], normal))

    def off(self, k: int, at: np.ndarray) -> MultiVector:
        """A point at the arm's scale from ``at`` (a point of line k), orthogonal to line k."""
        u = self.u[k]
        other = np.eye(3)[int(np.argmin(np.abs(u)))]
        v = np.cross(u, other)
        return self.point(at + self.scale * v / np.linalg.norm(v))

    def wrist_points(self, a: int, center: np.ndarray) -> tuple[MultiVector, MultiVector]:
        """The two points the wrist joints a, a + 1, a + 2 (lines through ``center``) are solved from: P on line
        a + 2 and R off it, both at the arm's scale from the centre (:meth:`wrist` takes them moved by the
        wrist's motion)."""
        return self.point(center + self.scale * self.u[a + 2]), self.off(a + 2, center)

    def wrist(self, a: int, center: np.ndarray, q: MultiVector, r_moved: MultiVector) -> list[tuple[Any, ...]]:
        """Joints a, a + 1, a + 2 whose lines meet at ``center``, for the motion h = J_a J_a+1 J_a+2 about it given
        by what it does to :meth:`wrist_points` P and R: Q = h P ~h and h R ~h. Both solutions (q_a, q_a+1,
        q_a+2, real): subproblem 2, then q_a+2 = turn(L_a+2, R, ~J_a+1 ~J_a (h R ~h) J_a J_a+1).

        (Points are carried through the joints one rotor at a time, cheaper than composing motors.) For a
        perpendicular triple the middle angle is made accurate (:meth:`middle`) and the second solution is the
        first one flipped, (q_a + pi, 2 q0 - q_b, q_c + pi): R_a(pi) R_b(x) = R_b(-x) R_a(pi) as u_b is
        orthogonal to u_a, and R_a(pi) R_c(pi) = R_b(2 q0) for the two half turns about lines q0 apart."""
        c = self.point(center)
        p, r = self.wrist_points(a, center)
        solutions = spherical(
            (self.lines[a], self.u[a]), (self.lines[a + 1], self.u[a + 1]), p, q, c, self.scale, self.tiny
        )
        out = []
        for ta, tb, real, x in solutions:
            accurate = self.middle(a, a + 1, a + 2, center, _coordinates(q), x)
            if accurate is not None:
                tb, q0 = accurate
                ta = self.turn(a, moved(tb.motor, p), q)
            back = moved(tb.motor.reverse(), moved(ta.motor.reverse(), r_moved))
            out.append((ta.angle, tb.angle, self.turn(a + 2, r, back).angle, real))
            if accurate is not None:  # the other solution is the flip of this one
                qa, qb, qc, _ = out[0]
                return out + [(_half_turned(qa), _wrapped(2 * q0 - qb), _half_turned(qc), real)]
        return out

    def middle(
        self, a: int, b: int, c: int, center: np.ndarray, reached: list[Any], x: MultiVector
    ) -> tuple[Turn, float] | None:
        """Joint b's turn when it sets the angle between lines a and c (joint c's line, through ``center``, taken
        to the point ``reached`` at the arm's scale): u_a . R_b(q) u_c = u_a . v, v = (reached - center) / scale.

        For a perpendicular triple (u_a, u_c orthogonal to u_b: every arm of the families) that is
        cos(q - q0) = cos(psi), q0 the angle about u_b from u_c to u_a and psi the angle between u_a and v, read
        from their cross and dot products (accurate where psi is small: the point pair's square root near its
        double point, the joints' singularity, loses half the digits); the sign is the side of the pair's point
        x. Returns the turn and q0; None for other triples (the pair's angle stands)."""
        ua, ub, uc = self.u[a], self.u[b], self.u[c]
        if abs(ua @ ub) > 1e-12 or abs(uc @ ub) > 1e-12:
            return None
        q0 = float(np.arctan2(ub @ np.cross(uc, ua), uc @ ua))
        v = [(value - at) / self.scale for value, at in zip(reached, center)]
        cross = _cross(v, ua)
        psi = np.arctan2(
            np.sqrt(cross[0] * cross[0] + cross[1] * cross[1] + cross[2] * cross[2]),
            v[0] * ua[0] + v[1] * ua[1] + v[2] * ua[2],
        )
        normal = np.cross(ub, ua)  # (x - center) . (u_b x u_a) = sign * sin(psi) * scale
        side = sum((value - at) * n for value, at, n in zip(_coordinates(x), center, normal))
        angle = _wrapped(q0 + unwrap(where(side < 0, -1.0, 1.0)) * psi)
        return Turn(angle, self.lines[b] * np.sin(0.5 * angle) + np.cos(0.5 * angle)), q0

    def plane_pair(
        self, a: int, b: int, target: MultiVector, x0: np.ndarray, normal: np.ndarray
    ) -> list[tuple[Any, Turn, Any, MultiVector]]:
        """Two parallel joints a, b (along ``normal``) that take the point x0 (on the plane through x0 orthogonal
        to ``normal``) to ``target`` on that plane: both solutions (q_a, turn b, real, J_a), eq. 6.12-6.14."""
        plane = across(normal, self.point(x0))
        c2, e0 = self.in_plane(a, x0, normal), self.in_plane(b, x0, normal)
        elbows = pair(
            sphere(self.point(c2), float(np.linalg.norm(e0 - c2)))
            ^ sphere(target, float(np.linalg.norm(x0 - e0)))
            ^ plane,
            self.scale,
        )
        out = []
        for e in elbows[:2]:
            ta = self.turn(a, self.point(e0), e)
            tb = self.turn(b, self.point(x0), moved(ta.motor.reverse(), target))
            out.append((ta.angle, tb, elbows[2], ta.motor))
        return out

    def shoulder(self, g: MultiVector, w0: np.ndarray) -> list[tuple[Turn, Any, MultiVector]]:
        """Joint 1 for a point w0 that joints 2, 3 (, 4) move in the plane orthogonal to u2: both (turn 1, real,
        W')."""
        target = moved(g, self.point(w0))
        plane = across(self.u[1], self.point(w0))
        x1, x2, real = pair(orbit(self.u[0], self.point(self.p[0]), target) ^ plane, self.scale)
        return [(self.turn(0, x, target), real, x) for x in (x1, x2)]


def _point(x: Any) -> MultiVector:
    """The conformal point of coordinates (3,) (constants) or of a list of three values (arrays, traced)."""
    x = list(x)
    return CGA.from_rows(x + [0.5 * (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]), 1.0], ("e1", "e2", "e3", "einf", "e0"))


def _wrapped(angle: Any) -> Any:
    """An angle in (-3 pi, 3 pi] as the same angle in (-pi, pi]."""
    angle = unwrap(angle)
    angle = unwrap(where(angle > np.pi, angle - 2 * np.pi, angle))
    return unwrap(where(angle <= -np.pi, angle + 2 * np.pi, angle))


def _half_turned(angle: Any) -> Any:
    """angle + pi in (-pi, pi] for an angle in (-pi, pi]."""
    angle = unwrap(angle)
    return unwrap(where(angle > 0, angle - np.pi, angle + np.pi))


def _vector_of(p: MultiVector, origin: MultiVector) -> list[Any]:
    """The coordinates of the point p relative to the point ``origin`` (both normalised)."""
    return [a - b for a, b in zip(_coordinates(p), _coordinates(origin))]


def _coordinates(p: MultiVector) -> list[Any]:
    """The coordinates of a normalised conformal point (e0 coefficient 1)."""
    return [p["e1"], p["e2"], p["e3"]]


def _spherical_wrist(j: _Joints, g: MultiVector, swivel: Any) -> list[tuple[list[Any], Any]]:
    w0 = j.shape.wrist
    p, r = (moved(g, x) for x in j.wrist_points(3, w0))  # G P ~G, G R ~G: shared by every branch
    branches: list[tuple[list[Any], Any]] = []
    for (q1, j1), real1, x in j.shoulder(g, w0):
        p1, r1 = (moved(j1.reverse(), v) for v in (p, r))
        for q2, (q3, j3), real2, j2 in j.plane_pair(1, 2, x, w0, j.u[1]):
            p3, r3 = (moved(j3.reverse(), moved(j2.reverse(), v)) for v in (p1, r1))  # H = ~J3 ~J2 ~J1 G
            for q4, q5, q6, real3 in j.wrist(3, w0, p3, r3):
                branches.append(([q1, q2, q3, q4, q5, q6], real1 & real2 & real3))
    return branches


def _ur(j: _Joints, g: MultiVector, swivel: Any) -> list[tuple[list[Any], Any]]:
    w0 = j.shape.wrist
    t0 = j.point(w0 + j.scale * j.u[5])
    p4 = j.foot(3, w0)
    r4 = j.off(3, p4)
    lifted = j.point(w0 + j.scale * j.u[1])
    t_moved = moved(g, t0)
    branches: dict[int, tuple[list[Any], Any]] = {}
    for s, ((q1, j1), real1, x) in enumerate(j.shoulder(g, w0)):
        t_level = moved(j1.reverse(), t_moved)  # K T0 ~K, K = ~J1 G
        level = across(j.u[1], t_level)
        y1, y2, real5 = pair(orbit(j.u[4], j.point(w0), t0) ^ level, j.scale)
        up = moved(g.reverse(), moved(j1, _point([a + j.scale * b for a, b in zip(_coordinates(x), j.u[1])])))
        for w, y in enumerate((y1, y2)):
            accurate = j.middle(1, 4, 5, w0, [value + at for value, at in zip(_vector_of(t_level, x), w0)], y)
            q5, j5 = accurate[0] if accurate is not None else j.turn(4, t0, y)
            q6, j6 = j.turn(5, up, moved(j5.reverse(), lifted))
            # F V ~F for F = K ~J6 ~J5 = J2 J3 J4
            p4_moved, r4_moved = (
                moved(j1.reverse(), moved(g, moved(j6.reverse(), moved(j5.reverse(), v)))) for v in (j.point(p4), r4)
            )
            for e, (q2, (q3, j3), real2, j2) in enumerate(j.plane_pair(1, 2, p4_moved, p4, j.u[1])):
                q4 = j.turn(3, r4, moved(j3.reverse(), moved(j2.reverse(), r4_moved))).angle
                branches[4 * s + 2 * e + w] = ([q1, q2, q3, q4, q5, q6], real1 & real5 & real2)
    return [branches[k] for k in range(8)]


def _srs(j: _Joints, g: MultiVector, swivel: Any) -> list[tuple[list[Any], Any]]:
    s_at, w0 = j.shape.shoulder, j.shape.wrist
    assert s_at is not None  # (an "srs" geometry has its shoulder)
    s_pt, w0_pt = j.point(s_at), j.point(w0)
    f_at, d1, d2 = _elbow(j.shape)
    target = moved(g, w0_pt)
    w_rel = [a - b for a, b in zip(_coordinates(target), s_at)]
    reach = np.sqrt(w_rel[0] * w_rel[0] + w_rel[1] * w_rel[1] + w_rel[2] * w_rel[2])
    # 1. the elbow joint: Y = J_4 W0 ~J_4 at the wrist target's distance from the shoulder
    ys = pair(orbit(j.u[3], j.point(f_at), w0_pt) ^ (s_pt - EINF * (0.5 * reach * reach)), j.scale)
    # 2. the elbow point at the swivel angle, in the shoulder frame whose e3 is line 1's direction
    frame = _frame(j.u[0])
    unit = max(d1, d2)
    local = [sum(frame[r][c] * w_rel[c] for c in range(3)) / unit for r in range(3)]
    reach_local = clip(reach / unit, abs(d1 - d2) / unit, (d1 + d2) / unit)
    local_target = _last(local)
    at_shoulder = reach_local * 0.0 > 1.0  # (False: the wrist at the shoulder is beyond an SRS arm's reach)
    elbow = arm7.swivel_elbow(local_target, reach_local, at_shoulder, swivel, d1 / unit, d2 / unit).point
    elbow_world = [s_at[r] + unit * sum(frame[c][r] * elbow[..., c] for c in range(3)) for r in range(3)]
    e_pt = _point(elbow_world)
    line_sw = _line(s_at, w_rel)
    wrist_moved = [moved(g, v) for v in j.wrist_points(4, w0)]
    branches: dict[int, tuple[list[Any], Any]] = {}
    for e, y in enumerate(ys[:2]):
        q4, j4 = j.turn(3, w0_pt, y)
        # 3. the shoulder rotation: the half turn taking Y to W*, then the turn about S W* that brings F to E
        y_rel = [a - b for a, b in zip(_coordinates(y), s_at)]
        middle = [a + b for a, b in zip(y_rel, w_rel)]
        size = middle[0] * middle[0] + middle[1] * middle[1] + middle[2] * middle[2]
        across_y = _cross(y_rel, j.u[3])  # (Y opposite W*: any axis across Y)
        axis = [where(size > j.tiny, m, a) for m, a in zip(middle, across_y)]
        half = _line(s_at, axis)
        f_moved = moved(half, j.point(f_at))
        rotation = turned(line_sw, f_moved, e_pt, j.tiny).motor * half
        shoulder = [moved(rotation, v) for v in j.wrist_points(0, s_at)]
        wrist = [moved(j4.reverse(), moved(rotation.reverse(), v)) for v in wrist_moved]  # H = ~J4 ~R_s G
        for s, (q1, q2, q3, real_s) in enumerate(j.wrist(0, s_at, *shoulder)):
            for w, (q5, q6, q7, real_w) in enumerate(j.wrist(4, w0, *wrist)):
                branches[4 * s + 2 * e + w] = ([q1, q2, q3, q4, q5, q6, q7], ys[2] & real_s & real_w)
    return [branches[k] for k in range(8)]


def _elbow(shape: Geometry) -> tuple[np.ndarray, float, float]:
    """An SRS arm's elbow point F (line 4's point nearest the shoulder, fixed by joint 4) and its distances d1
    from the shoulder and d2 from the wrist centre."""
    shoulder = shape.shoulder
    assert shoulder is not None  # (an "srs" geometry has its shoulder)
    foot = _Joints(shape).foot(3, shoulder)
    return foot, float(np.linalg.norm(foot - shoulder)), float(np.linalg.norm(foot - shape.wrist))


def _frame(u: np.ndarray) -> np.ndarray:
    """The shoulder frame: a rotation matrix whose third row is u, rows (a, b, u) right-handed, a the unit part
    of the base axis least aligned with u orthogonal to u (the identity for u = e3: then the swivel angle is
    arm7's, fallback included)."""
    other = np.eye(3)[int(np.argmin(np.abs(u)))]
    a = other - u * np.dot(other, u)
    a /= np.linalg.norm(a)
    return np.array([a, np.cross(u, a), u])


def _line(at: np.ndarray, direction: list[Any]) -> MultiVector:
    """The normalised standard-form line through the constant point ``at`` along ``direction``."""
    p, q = _point(list(at)), _point([a + d for a, d in zip(at, direction)])
    line = (p ^ q ^ EINF).dual()
    size = np.sqrt(np.abs(as_float(line.scalar_product(line).scalar())))
    return line * (1.0 / where(size > 0, size, 1.0))


SOLVERS = {"spherical_wrist": _spherical_wrist, "ur": _ur, "srs": _srs}


@dataclass(frozen=True)
class ElbowCircle:
    """The circle the elbow of an "srs" chain sweeps as the swivel angle turns, for one wrist target:
    elbow(phi) = center + radius (cos(phi) reference + sin(phi) normal x reference)."""

    center: np.ndarray  #: (..., 3)
    normal: np.ndarray  #: (..., 3) the unit direction from the shoulder to the wrist centre
    radius: np.ndarray  #: (...)
    reference: np.ndarray  #: (..., 3) the unit direction of the elbow at phi = 0


def elbow_circle(chain: Chain, target: Any) -> ElbowCircle:
    """The elbow circle of an "srs" chain for ``target`` (CONVENTIONS.md: c u + rho (cos(phi) a + sin(phi) u x a),
    a the unit projection of line 1's direction orthogonal to u, the frame's first axis where u is along it); NaN
    radius where the wrist centre is out of reach."""
    shape = _srs_shape(chain)
    m = target_matrix(target)
    _require_rigid(_rigid(m), m.shape[:-2])
    wrist = np.moveaxis(np.array(_coordinates(moved(_goal(shape, m), _point(shape.wrist))), dtype=float), 0, -1)
    _, d1, d2 = _elbow(shape)
    w = wrist - shape.shoulder
    reach = np.linalg.norm(w, axis=-1)
    u = w / reach[..., None]
    c = (d1 * d1 - d2 * d2 + reach * reach) / (2 * reach)
    with np.errstate(invalid="ignore"):
        radius = np.sqrt(d1 * d1 - c * c)
    frame = _frame(shape.directions[0])
    axis = np.where((np.linalg.norm(np.cross(u, frame[2]), axis=-1) < 1e-9)[..., None], frame[0], frame[2])
    a = axis - u * np.sum(axis * u, axis=-1, keepdims=True)
    a /= np.linalg.norm(a, axis=-1, keepdims=True)
    return ElbowCircle(shape.shoulder + u * c[..., None], u, radius, a)


def swivel(chain: Chain, q: Any) -> np.ndarray:
    """The swivel angle in [0, 2 pi) of configurations ``q`` (..., 7) of an "srs" chain: where the elbow point
    (line 4's point nearest the shoulder) lies on the :func:`elbow_circle` of the pose that q reaches."""
    shape = _srs_shape(chain)
    q = as_float(q, "q")
    frames = chain.frames(q, backend="interpreted").matrix
    home = chain.frames(np.zeros(chain.dof), backend="interpreted").matrix
    f_at = _elbow(shape)[0]
    # F is fixed in the link after joint 3 (joint 4 turns about a line through it): E = F_3(q) F_3(0)^-1 F
    relative = frames[..., 2, :, :] @ np.linalg.inv(home[2])
    elbow = relative[..., :3, :3] @ f_at + relative[..., :3, 3]
    circle = elbow_circle(chain, frames[..., -1, :, :])  # (the last frame is the tip's pose)
    e = elbow - circle.center
    phi = np.arctan2(
        np.sum(e * np.cross(circle.normal, circle.reference), axis=-1), np.sum(e * circle.reference, axis=-1)
    )
    return np.mod(phi, 2 * np.pi)


def _srs_shape(chain: Chain) -> Geometry:
    shape = solvable(chain)
    if shape.family != "srs":
        raise NotAnalyticError(
            f"the swivel angle and the elbow circle are for 'srs' chains; {chain.name!r} is {shape.family!r}"
        )
    return shape
