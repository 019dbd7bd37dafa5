"""Serial robot chains in CGA: joints as lines, links as motors, forward kinematics as one product of motors.

A chain of ``dof`` moving joints is a list of link motors O_0 ... O_dof and joint axes. Joint i sits at the origin
O_i of the frame before it (fixed joints folded in); its axis is the line L_i (the normalised standard form of
:func:`cgalab.cga.axis_line`, so that exp(q L_i / 2) = cos(q/2) + sin(q/2) L_i turns by +q right-handedly; the
thesis's eq. 2.36 writes the oppositely oriented line, exp(-q L / 2)). A revolute joint moves by that rotor, a
prismatic one by the translator 1 - (q/2) u einf along its unit direction u (eq. 2.38). The pose of the link after
joint k in the base frame is

    M_k(q) = O_0 J_0(q_0) O_1 J_1(q_1) ... O_k J_k(q_k),        the tip: M(q) = M_{dof-1}(q) O_dof.

Written with the axis in the parent frame, O_i J_i = J_i' O_i with J_i' the same motion about O_i L_i ~O_i
(:attr:`Chain.axes`). The product is written once (:func:`forward_kernel`): interpreted for small batches and
compiled by :func:`cgalab.compile` for large ones, the chain's numbers being constants of the trace.

The Jacobian (:meth:`Chain.jacobian`, :func:`jacobian_kernel`) reuses those partial products: joint k's line (or
a prismatic joint's direction u einf) carried to the base by M_k is the twist of its column.
"""

from __future__ import annotations

import functools
import hashlib
import math
import pickle
from collections.abc import Sequence
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from cgalab.algebra import CGA, MultiVector
from cgalab.algebra.numeric import as_float
from cgalab.cga.basis import coefficients
from cgalab.cga.dual_quaternions import from_matrix4
from cgalab.cga.versors import axis_line
from cgalab.compiler import compile as compile_, dispatch, lazy
from cgalab.compiler.compiled import check_out
from cgalab.compiler.dispatch import asks_for_c
from cgalab.errors import BatchShapeError, ParameterError
from cgalab.kinematics import analytic, ik
from cgalab.kinematics.products import MOTOR, assemble, choose, forward_kernel, jacobian_rows, on_motor, pose_matrix

KINDS = ("revolute", "continuous", "prismatic")
BACKENDS = dispatch.BACKENDS
FRAMES = ("world", "local", "local_world_aligned")  # the Jacobian's reference frames (pinocchio's)


_new = object.__new__


class Pose:
    """Rigid poses (a batch): the CGA motor M = T R and its readings as matrix, position and quaternion.

    ``Pose(motor)`` from a batch of motors; the chain's kernels make one from the motor's coefficients on
    :data:`MOTOR` (..., 8) and the matrices they computed beside it, and the multivector is built on first use.
    """

    __slots__ = ("_motor", "_coefficients", "_matrix")
    # one of _motor and _coefficients is always set (__init__ checks it); the other is made from it on first use
    _motor: MultiVector | None
    _coefficients: np.ndarray | None
    _matrix: np.ndarray | None

    def __init__(
        self,
        motor: MultiVector | None = None,
        *,
        coefficients: np.ndarray | None = None,
        matrix: np.ndarray | None = None,
    ):
        if (motor is None) == (coefficients is None):
            raise ParameterError("a Pose is made from a motor or from its coefficients on MOTOR, one of them")
        self._motor, self._coefficients, self._matrix = motor, coefficients, matrix

    @classmethod
    def of(cls, coefficients: np.ndarray, matrix: np.ndarray) -> Pose:
        """A Pose of motor coefficients on :data:`MOTOR` and their matrices as a kernel computed them (unchecked:
        the one-configuration fast path, where a keyword call costs as much as the kernel)."""
        pose = object.__new__(cls)
        pose._motor, pose._coefficients, pose._matrix = None, coefficients, matrix
        return pose

    @property
    def motor(self) -> MultiVector:
        """The motors, a batch on the blades :data:`MOTOR`."""
        if self._motor is None:
            assert self._coefficients is not None  # (one of the two is set)
            self._motor = CGA.from_rows(np.moveaxis(self._coefficients, -1, 0), MOTOR)
        return self._motor

    @property
    def coefficients(self) -> np.ndarray:
        """(..., 8) the motors' coefficients on :data:`MOTOR`."""
        if self._coefficients is None:  # (C-contiguous: a kernel can write it, out=)
            assert self._motor is not None  # (one of the two is set)
            self._coefficients = np.ascontiguousarray(coefficients(self._motor, MOTOR))
        return self._coefficients

    @property
    def shape(self) -> tuple[int, ...]:
        """The batch shape."""
        return self.coefficients.shape[:-1]

    @property
    def matrix(self) -> np.ndarray:
        """(..., 4, 4) homogeneous matrices [[R, t], [0, 1]] (:func:`pose_matrix`)."""
        if self._matrix is None:
            self._matrix = np.ascontiguousarray(
                assemble(pose_matrix(list(np.moveaxis(self.coefficients, -1, 0))), self.shape)
            )
        return self._matrix

    @property
    def position(self) -> np.ndarray:
        """(..., 3) translations t."""
        return self.matrix[..., :3, 3]

    @property
    def quaternion(self) -> np.ndarray:
        """(..., 4) unit quaternions (w, x, y, z) of the rotations, with w >= 0 (q and -q are one rotation)."""
        c = self.coefficients
        q = np.stack([c[..., 0], -c[..., 4], c[..., 2], -c[..., 1]], axis=-1)  # 1, e3^e2, e1^e3, e2^e1
        q = q / np.linalg.norm(q, axis=-1, keepdims=True)
        return q * np.where(q[..., :1] < 0, -1.0, 1.0)

    def __repr__(self) -> str:
        return f"Pose(batch shape {self.shape})"


def _readonly(x: Any) -> np.ndarray:
    x = np.array(x, dtype=float)
    x.flags.writeable = False
    return x


@dataclass(frozen=True, eq=False)
class Chain:
    """A serial manipulator: ``dof`` moving joints between a base and a tip link (immutable).

    Build one with :meth:`from_urdf` or :meth:`from_dh`. ``origins`` (dof + 1, 4, 4): O_i is the pose of joint i's
    frame in the frame of the link before it, O_dof the tip's in the last joint's; ``directions`` (dof, 3): each
    joint's unit axis in its own frame; ``kinds``: "revolute", "continuous" or "prismatic".

    Examples
    --------
    >>> import numpy as np
    >>> arm = Chain.from_dh([(1.0, 0, 0, 0), (1.0, 0, 0, 0)])       # a planar 2R arm, links of length 1
    >>> (np.round(arm.forward([np.pi / 2, -np.pi / 2]).position, 12) + 0.0).tolist()
    [1.0, 1.0, 0.0]
    """

    joint_names: tuple[str, ...]
    kinds: tuple[str, ...]
    origins: np.ndarray
    directions: np.ndarray
    position_limits: np.ndarray  # (dof, 2)
    velocity_limits: np.ndarray  # (dof,)
    effort_limits: np.ndarray  # (dof,)
    link_names: tuple[str, ...] = ()  # the link after each joint, then the tip
    base: str = "base"
    tip: str = "tip"
    name: str = "chain"
    _kernels: dict = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        dof = len(self.joint_names)
        for key in ("origins", "directions", "position_limits", "velocity_limits", "effort_limits"):
            object.__setattr__(self, key, _readonly(getattr(self, key)))
        if not self.link_names:
            object.__setattr__(self, "link_names", tuple(f"link{k + 1}" for k in range(dof)) + (self.tip,))
        shapes = {
            "origins": (dof + 1, 4, 4),
            "directions": (dof, 3),
            "position_limits": (dof, 2),
            "velocity_limits": (dof,),
            "effort_limits": (dof,),
        }
        for key, shape in shapes.items():
            if getattr(self, key).shape != shape:
                raise BatchShapeError(
                    f"{key} of a chain of {dof} joints has shape {shape}, got {getattr(self, key).shape}"
                )
        unknown = sorted(set(self.kinds) - set(KINDS))
        if len(self.kinds) != dof or unknown:
            raise ParameterError(f"joint kinds must be {KINDS}, one per joint; got {self.kinds}")
        if len(self.link_names) != dof + 1:
            raise ParameterError(f"link_names names the link after each joint and the tip: {dof + 1} names")

    # --- construction -------------------------------------------------------------------------------------------
    @classmethod
    def from_urdf(cls, source: Any, base: str | None = None, tip: str | None = None) -> Chain:
        """The chain from ``base`` to ``tip`` (default: the root link and the one leaf below it) of a URDF file
        (a path, or the XML text). Needs the optional extra: ``pip install 'cgalab[robots]'`` (yourdfpy).

        Fixed joints are folded into the origin of the next moving joint or the tip. Mimic, floating and planar
        joints raise :class:`~cgalab.errors.NotSupportedError`; a tip not below the base, an unknown link or a
        branching tree without ``tip`` a :class:`~cgalab.errors.ParameterError`.
        """
        from cgalab.kinematics import urdf

        name, base, tip, joints, offset = urdf.read(source, base, tip)
        origins = [joint.origin for joint in joints] + [offset]
        return cls(
            tuple(j.name for j in joints),
            tuple(j.kind for j in joints),
            np.array(origins),
            np.array([j.axis for j in joints]).reshape(-1, 3),
            np.array([(j.lower, j.upper) for j in joints]).reshape(-1, 2),
            np.array([j.velocity for j in joints]),
            np.array([j.effort for j in joints]),
            tuple(j.child for j in joints) + (tip,),
            base,
            tip,
            name,
        )

    @classmethod
    def from_dh(
        cls, rows: Any, modified: bool = False, limits: Any = None, tool: Any = None, names: Sequence[str] | None = None
    ) -> Chain:
        """A chain of revolute joints from a Denavit-Hartenberg table, rows (a, alpha, d, theta).

        Classic DH (``modified=False``): frame i = frame i-1 Rz(q_i + theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i).
        Modified DH (Craig, ``modified=True``): frame i = frame i-1 Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i)
        Tz(d_i) Rz(q_i), the row i holding (a_{i-1}, alpha_{i-1}, d_i, theta_i). ``tool`` (4, 4): the tip's pose in
        the last frame (default the identity); ``limits`` (dof, 2): position limits (default +-pi).
        """
        rows = as_float(rows, "rows")
        if rows.ndim != 2 or rows.shape[1] != 4 or not rows.shape[0]:
            raise BatchShapeError(f"a DH table has rows (a, alpha, d, theta), shape (dof, 4); got {rows.shape}")
        if not np.all(np.isfinite(rows)):
            raise ParameterError("the DH table has non-finite entries")
        dof = len(rows)
        links = [_dh_link(a, alpha, d, theta, modified) for a, alpha, d, theta in rows]
        origins = links + [np.eye(4)] if modified else [np.eye(4)] + links
        origins[-1] = origins[-1] @ (np.eye(4) if tool is None else as_float(tool, "tool"))
        limits = np.tile([-np.pi, np.pi], (dof, 1)) if limits is None else as_float(limits, "limits")
        names = tuple(names) if names is not None else tuple(f"joint{k + 1}" for k in range(dof))
        return cls(
            names,
            ("revolute",) * dof,
            np.array(origins),
            np.tile([0.0, 0, 1], (dof, 1)),
            limits,
            np.full(dof, np.inf),
            np.full(dof, np.inf),
        )

    @classmethod
    def human_arm(cls, d1: float, d2: float) -> Chain:
        """The human arm of :mod:`cgalab.kinematics.arm7` (thesis ch. 7) as a chain of family "srs": shoulder
        joints about z, y, x at the origin, the elbow about x at d1 e3, the wrist about z, y, x at (d1 + d2) e3,
        the tip at the wrist, every joint within +-pi.

        Its analytic solver (:meth:`solve_all`) is :func:`arm7.solve_pose <cgalab.kinematics.arm7.solve_pose>`
        read as joint angles: the same elbow construction (:func:`~cgalab.kinematics.arm7.swivel_elbow`, the same
        swivel angle), R1 R2 R3 = Qs and R5 R6 R7 = Qw on the branches whose elbow angle is -theta4 (Qe turns by
        -theta4 about x). arm7 itself stays the quaternion solver, with link lengths per batch entry (a chain's
        are constants of its kernel).
        """
        d1, d2 = float(as_float(d1, "d1")), float(as_float(d2, "d2"))
        if not (d1 > 0 and d2 > 0 and math.isfinite(d1 + d2)):
            raise ParameterError("the link lengths d1 and d2 must be positive and finite")
        origins = np.tile(np.eye(4), (8, 1, 1))
        origins[3, 2, 3], origins[4, 2, 3] = d1, d2
        axes = np.array([[0.0, 0, 1], [0, 1, 0], [1, 0, 0], [1, 0, 0], [0, 0, 1], [0, 1, 0], [1, 0, 0]])
        names = ("shoulder_z", "shoulder_y", "shoulder_x", "elbow", "wrist_z", "wrist_y", "wrist_x")
        return cls(
            names,
            ("revolute",) * 7,
            origins,
            axes,
            np.tile([-np.pi, np.pi], (7, 1)),
            np.full(7, np.inf),
            np.full(7, np.inf),
            name="human_arm",
        )

    # --- description --------------------------------------------------------------------------------------------
    @property
    def dof(self) -> int:
        """The number of moving joints."""
        return len(self.joint_names)

    @property
    def limits(self) -> np.ndarray:
        """(dof, 2) position limits (lower, upper): radians or metres; (-inf, inf) for a continuous joint."""
        return self.position_limits

    @functools.cached_property
    def link_motors(self) -> MultiVector:
        """The link motors O_0 ... O_dof (a batch of dof + 1): O_i the pose of joint i's frame (O_dof: the tip)."""
        return from_matrix4(self.origins)

    @functools.cached_property
    def axes(self) -> MultiVector:
        """Each joint's axis as a CGA line (standard form, normalised) in the frame of the link before it:
        O_i L_i ~O_i, with L_i the line through the origin along ``directions[i]``."""
        own = axis_line(self.directions)
        return self.link_motors[: self.dof].sandwich(own).grade(2) if self.dof else own

    def random(self, n: int | tuple[int, ...], rng: Any = None) -> np.ndarray:
        """Configurations (n, dof) drawn uniformly within the position limits ([-pi, pi] where unbounded)."""
        rng = np.random.default_rng(rng)
        low, high = self.position_limits[:, 0], self.position_limits[:, 1]
        low, high = np.where(np.isfinite(low), low, -np.pi), np.where(np.isfinite(high), high, np.pi)
        shape = (n,) if np.ndim(n) == 0 else tuple(n)  # type: ignore[arg-type]  # np.ndim does not narrow n to a tuple
        return low + (high - low) * rng.random(shape + (self.dof,))

    # --- forward kinematics -------------------------------------------------------------------------------------
    def forward(self, q: Any, backend: str = "auto", out: Pose | None = None) -> Pose:
        """The tip's pose in the base frame for joint values ``q`` (..., dof): the product of link and joint
        motors (module docstring), with its matrix computed beside it.

        ``backend``: as :mod:`cgalab.compiler.dispatch`, except that ``"auto"`` compiles a kernel where a C
        compiler exists for a batch of at least 4096 configurations or at its 16th call
        (:func:`~cgalab.kinematics.products.choose`): traced once per chain and process, built in a few seconds
        (cached on disk), one configuration then costs microseconds; before that, calls run interpreted.
        ``out``: a Pose of the same batch shape (an earlier result, say) whose coefficient and matrix arrays the
        kernel writes instead of new ones; it is returned (a :class:`~cgalab.errors.BatchShapeError` for
        another shape)."""
        if out is None and asks_for_c(backend):  # one configuration, the kernel built: its CPython entry point
            pose = self._one_entry("forward", q)
            if pose is not None:
                return pose
        if lazy.is_dask(q):
            return self._lazy_pose(q, backend, "forward", out)
        q, batch, backend = self._check(q, backend, "forward")
        return self._posed(q, batch, backend, "forward", batch, out)

    def frames(self, q: Any, backend: str = "auto", out: Pose | None = None) -> Pose:
        """The poses of the link after every joint and of the tip: a Pose of batch shape (..., dof + 1); ``out``
        as :meth:`forward`."""
        if out is None and asks_for_c(backend):
            pose = self._one_entry("frames", q)
            if pose is not None:
                return pose
        if lazy.is_dask(q):
            return self._lazy_pose(q, backend, "frames", out)
        q, batch, backend = self._check(q, backend, "frames")
        return self._posed(q, batch, backend, "frames", batch + (self.dof + 1,), out)

    def _one_entry(self, what: str, q: Any) -> Pose | None:
        """The Pose of one configuration through the built C kernel's checked entry point, or None where there is
        none yet or ``q`` is not one finite float64 configuration (the caller's general path answers then)."""
        entry = self._kernels.get(("entry", what))
        found = None if entry is None else entry(q)
        if found is None:
            return None
        pose = _new(Pose)  # (Pose.of, inlined: a call costs as much here as the kernel)
        pose._motor, (pose._coefficients, pose._matrix) = None, found
        return pose

    def _lazy_pose(self, q: Any, backend: str, what: str, out: Pose | None) -> Pose:
        """:meth:`forward` or :meth:`frames` of a dask array: dask arrays of the coefficients and matrices, each
        chunk computed by the same method on a worker (:func:`cgalab.compiler.lazy.map_entries`; the chain
        travels pickled, without its kernels)."""
        if out is not None:
            raise ParameterError("out= needs joint values in memory (a NumPy array), not a dask array")
        self._check_lazy(q)
        extra = () if what == "forward" else (self.dof + 1,)
        motor, matrix = lazy.map_entries(
            _pose_chunk, [q], [1], [(extra + (8,), "f"), (extra + (4, 4), "f")], chain=self, what=what, backend=backend
        )
        return Pose(coefficients=motor, matrix=matrix)

    def _check_lazy(self, q: Any) -> None:
        """The shape of a dask array of joint values (its numbers are checked chunk by chunk, on the workers)."""
        if q.ndim == 0 or q.shape[-1] != self.dof:
            raise BatchShapeError(
                f"q must have shape (..., {self.dof}) for the {self.dof} joints of {self.name!r}, got {q.shape}"
            )

    def __reduce__(self) -> Any:
        """Pickled (for a Dask worker, say) without its kernels: a chain's compiled functions stay in their process."""
        names = [f.name for f in fields(self) if f.name != "_kernels"]
        return (_chain_of, (type(self), {name: getattr(self, name) for name in names}))

    def _posed(
        self, q: np.ndarray, batch: tuple[int, ...], backend: str, what: str, shape: tuple[int, ...], out: Pose | None
    ) -> Pose:
        """The Pose of :meth:`forward` or :meth:`frames`, written into ``out`` where given."""
        arrays = None
        if out is not None:
            if not isinstance(out, Pose):
                raise ParameterError(f"out must be a Pose (an earlier result of {what}), got {type(out).__name__}")
            arrays = check_out([out.coefficients, out.matrix], [shape + (8,), shape + (4, 4)], f"{what}(out=...)")
        if backend == "interpreted" or not self.dof:
            rows = list(np.moveaxis(q, -1, 0))
            if what == "forward":
                pose = Pose(on_motor(forward_kernel(self, rows), batch))
            else:
                motors = forward_kernel(self, rows, frames=True)
                pose = Pose(CGA.from_rows(np.stack([on_motor(m, batch).values for m in motors], axis=-1), MOTOR))
            if arrays is None:
                return pose
            arrays[0][...], arrays[1][...] = pose.coefficients, pose.matrix
        else:
            motor, matrix = self._call(backend, what, q, arrays)
            if arrays is None:
                return Pose(coefficients=motor, matrix=matrix)
        assert out is not None  # (arrays are out's)
        out._motor = None  # (made again from the new coefficients on use)
        return out

    def jacobian(self, q: Any, frame: str = "world", backend: str = "auto", link: str | None = None) -> np.ndarray:
        """The Jacobian (..., 6, dof) of the tip (or of ``link``, a name of :attr:`link_names`) for joint values
        ``q`` (..., dof): rows (linear; angular), one column per joint, in pinocchio's conventions
        (``pin.getFrameJacobian`` of that frame):

        * ``"world"`` (``pin.WORLD``): the spatial twist in the base frame, its linear part the velocity of the
          point of the moving body at the base origin; a revolute column is (p x u; u) for the joint's world axis
          through p along u, a prismatic one (u; 0);
        * ``"local_world_aligned"`` (``pin.LOCAL_WORLD_ALIGNED``): the base frame's axes at the frame's origin t,
          the linear part the origin's velocity: (p x u + u x t; u), (u; 0);
        * ``"local"`` (``pin.LOCAL``): the frame's own axes, the local-world-aligned columns rotated by R^T.

        The columns of the joints after ``link`` are zero. Each column is a joint's line carried to the base by
        the partial motor products of :meth:`forward` (:func:`jacobian_kernel`): its moment and direction are
        the linear and angular parts (a prismatic joint's column is its direction u einf). ``backend``: as
        :meth:`forward`.

        >>> arm = Chain.from_dh([(1.0, 0, 0, 0), (1.0, 0, 0, 0)])       # the planar 2R arm, stretched along x
        >>> (arm.jacobian([0.0, 0.0], frame="local_world_aligned")[[1, 5]] + 0.0).round(12).tolist()  # v_y, w_z
        [[2.0, 1.0], [1.0, 1.0]]
        """
        if frame not in FRAMES:
            raise ParameterError(f"frame must be one of {FRAMES}, got {frame!r}")
        at = self.dof if link is None else self.link_index(link)
        if lazy.is_dask(q):
            self._check_lazy(q)
            return lazy.map_entries(
                _jacobian_chunk, [q], [1], [((6, self.dof), "f")], chain=self, frame=frame, link=link, backend=backend
            )[0]
        q, batch, backend = self._check(q, backend, ("jacobian", frame, at))
        if not self.dof:
            return np.zeros(batch + (6, 0))
        if backend == "interpreted":
            return assemble(jacobian_rows(self, list(np.moveaxis(q, -1, 0)), frame, at), batch)
        return self._call(backend, ("jacobian", frame, at), q)[0]

    def link_index(self, link: str) -> int:
        """The position of ``link`` in :attr:`link_names` (k: the link after joint k; dof: the tip)."""
        try:
            return self.link_names.index(link)
        except ValueError:
            raise ParameterError(
                f"{link!r} is not a link of the chain {self.name!r}: its links are {', '.join(self.link_names)}"
            ) from None

    def solve(
        self,
        target: Any,
        q0: Any = None,
        *,
        position_only: bool = False,
        tolerance: float = 1e-10,
        seeds: int = 20,
        max_iterations: int = 100,
        rng: Any = None,
        backend: str = "auto",
    ) -> Any:
        """Inverse kinematics: joint values within the limits that put the tip at ``target``, an
        :class:`~cgalab.kinematics.ik.IKResult` (``q``, ``success``, ``position_error``, ``orientation_error``,
        ``iterations``), batched over the target's leading dimensions.

        ``target``: (..., 4, 4) matrices, a :class:`Pose` or a (position (..., 3), quaternion (..., 4)) tuple.
        Damped least squares on the 6-vector (position error; rotation vector of R* R^T) with the
        "local_world_aligned" Jacobian, clipped to the limits, restarting stalled entries from random
        configurations up to ``seeds`` times (:mod:`cgalab.kinematics.ik`). An entry succeeds when its position
        error (metres) and orientation error (radians) are at most ``tolerance``; ``position_only`` asks for the
        position alone. An unreachable target gives ``success`` False and the best configuration found.
        Each entry draws its random starts from ``rng``'s seed and its index in the batch
        (:func:`~cgalab.kinematics.ik.starts`), so a target of dask arrays (matrices, a Pose of them, a tuple;
        ``q0`` too) is solved chunk by chunk into an IKResult of dask arrays equal to the in-memory one to the
        last bit, whatever the chunks.

        >>> arm = Chain.from_dh([(1.0, 0, 0, 0), (1.0, 0, 0, 0)])
        >>> result = arm.solve(arm.forward([0.3, 0.5]), rng=0)
        >>> bool(result.success), bool(np.allclose(arm.forward(result.q).position, arm.forward([0.3, 0.5]).position))
        (True, True)
        """
        return ik.solve(
            self,
            target,
            q0,
            position_only=position_only,
            tolerance=tolerance,
            seeds=seeds,
            max_iterations=max_iterations,
            rng=rng,
            backend=backend,
        )

    # --- analytic inverse kinematics ----------------------------------------------------------------------------
    @property
    def family(self) -> str | None:
        """The analytic family of the chain, read from its joint lines (:mod:`cgalab.kinematics.families`):
        ``"srs"`` (7 joints, spherical shoulder and wrist: the iiwa), ``"spherical_wrist"`` (6, the PUMA 560,
        KUKA KR), ``"ur"`` (6, lines 2-4 parallel: UR3/5/10) or None (only the numeric :meth:`solve`)."""
        try:
            return analytic.solvable(self).family
        except analytic.NotAnalyticError:
            return None

    def solve_all(
        self, target: Any, swivel: Any = None, backend: str = "auto", out: analytic.AnalyticIK | None = None
    ) -> analytic.AnalyticIK:
        """Every branch of the analytic inverse kinematics of ``target`` (:mod:`cgalab.kinematics.analytic`): an
        :class:`~cgalab.kinematics.analytic.AnalyticIK` with ``q`` (..., 8, dof), ``reachable`` and ``valid``
        (..., 8), for the chain's :attr:`family` (else a :class:`~cgalab.kinematics.analytic.NotAnalyticError`).

        ``target`` as :meth:`solve` takes it; ``swivel`` (...): the swivel angle of an ``"srs"`` chain (default
        0: the elbow in the plane of the shoulder-wrist line and the first joint's axis), given for no other
        family. Branch k = 4 s + 2 e + w for the shoulder, elbow and wrist choices (``AnalyticIK.branches``).
        ``backend``: as :meth:`forward` (the compiled kernel computes all branches in one pass). ``out``: an
        earlier AnalyticIK of the same batch whose arrays the kernel writes instead of new ones (it is returned).

        >>> import numpy as np
        >>> arm = Chain.from_dh([(0, np.pi / 2, 0.3, 0), (0.4, 0, 0, 0), (0, np.pi / 2, 0, 0),
        ...                      (0, -np.pi / 2, 0.4, 0), (0, np.pi / 2, 0, 0), (0, 0, 0.1, 0)])
        >>> arm.family
        'spherical_wrist'
        >>> q = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
        >>> solutions = arm.solve_all(arm.forward(q), backend="interpreted")
        >>> bool(np.any(np.all(np.abs(solutions.q - q) < 1e-9, axis=-1)))
        True
        """
        return analytic.solve_all(self, target, swivel, backend, out=out)

    def swivel_intervals(self, target: Any) -> list[list[tuple[float, float]]]:
        """The swivel angles at which each branch of :meth:`solve_all` reaches one ``target`` pose within the
        joint limits ("srs" chains), in closed form (:mod:`cgalab.kinematics.swivel`): one list per branch of
        intervals (start, end) in [0, 2 pi), an interval through 0 with start > end, the whole circle
        [(0, 2 pi)], none []."""
        from cgalab.kinematics import swivel

        return swivel.intervals(self, target)

    def elbow_circle(self, target: Any) -> analytic.ElbowCircle:
        """The circle the elbow of an "srs" chain sweeps over the swivel angles for ``target``
        (:func:`cgalab.kinematics.analytic.elbow_circle`)."""
        return analytic.elbow_circle(self, target)

    def swivel(self, q: Any) -> np.ndarray:
        """The swivel angles in [0, 2 pi) of configurations ``q`` (..., 7) of an "srs" chain: ``solve_all(
        forward(q), swivel(q))`` has q among its branches."""
        return analytic.swivel(self, q)

    def _check(self, q: Any, backend: str, what: Any) -> tuple[np.ndarray, tuple[int, ...], str]:
        q = as_float(q, "q")
        if q.ndim == 0 or q.shape[-1] != self.dof:
            raise BatchShapeError(
                f"q must have shape (..., {self.dof}) for the {self.dof} joints of {self.name!r}, got {q.shape}"
            )
        if not (all(map(math.isfinite, q.tolist())) if q.ndim == 1 else np.isfinite(q).all()):  # the first:
            raise ParameterError("q has non-finite joint values")  # a few times cheaper for one configuration
        return q, q.shape[:-1], choose(backend, self._kernels, what, q.size // max(self.dof, 1))

    def _call(self, backend: str, what: Any, q: np.ndarray, out: list[np.ndarray] | None = None) -> list[np.ndarray]:
        """The outputs of the compiled kernel ``what`` (:meth:`kernel`) for checked joint values, through
        :meth:`~cgalab.compiler.compiled.CompiledFunction.run_entries` (no per-call argument handling in C: the
        fast path of single calls)."""
        kernel = self.kernel(what, backend)
        if backend == "c" and q.ndim == 1 and what in ("forward", "frames"):
            # the next call of one configuration goes through the entry point (None: answered by the checks
            # above first, so that an input it declines, NaN say, gets their error)
            self._kernels[("entry", what)] = kernel.entry(checked=True)
        return kernel.run_entries([np.ascontiguousarray(q)], out=out)

    def kernel(self, what: Any, backend: str = "c") -> Any:
        """The compiled kernel of this chain (cached on the chain: traced once per backend) for ``what``:
        ``"forward"`` (outputs ``motor`` (8,) and ``matrix`` (4, 4)), ``"frames"`` (the same per link, (dof + 1,
        ...)) or ``("jacobian", frame, link index)`` (output ``jacobian`` (6, dof))."""
        found = self._kernels.get((backend, what))
        if found is not None:  # (the one-configuration calls come here first: no tracing set-up to make)
            return found
        if what == "forward":
            fn, name = functools.partial(_traced_forward, self, frames=False), "chain_forward"
        elif what == "frames":
            fn, name = functools.partial(_traced_forward, self, frames=True), "chain_frames"
        else:
            _, frame, at = what
            fn, name = functools.partial(_traced_jacobian, self, frame=frame, at=at), f"chain_jacobian_{frame}"
        return self.compiled(what, fn, {"q": (self.dof,)}, backend, name)

    def compiled(
        self, what: Any, fn: Any, inputs: dict[str, Any], backend: str, name: str, carry: dict[str, str] | None = None
    ) -> Any:
        """``fn`` compiled by :func:`cgalab.compile`, cached on the chain under ``(backend, what)`` (an algorithm
        whose constants are this chain's numbers: traced once per chain and backend)."""
        key = (backend, what)
        found = self._kernels.get(key)
        if found is None:
            found = self._kernels[key] = compile_(fn, inputs=inputs, backend=backend, name=name, carry=carry)
        return found


def _chain_of(kind: type, values: dict[str, Any]) -> Chain:
    """A pickled chain, unpickled: the one this process already made of the same numbers, with its compiled
    kernels, where there is one (a Dask worker gets the chain with every task: each would trace its kernels
    again, a second or more per task)."""
    key = hashlib.sha256(pickle.dumps((kind.__module__, kind.__qualname__, values), protocol=4)).hexdigest()
    found = _UNPICKLED.get(key)
    if found is None:
        found = kind(**values)
        if len(_UNPICKLED) >= 64:  # (bounded: a process that unpickles many chains keeps the latest)
            _UNPICKLED.pop(next(iter(_UNPICKLED)))
        _UNPICKLED[key] = found
    return found


_UNPICKLED: dict[str, Chain] = {}  # cache: content digest -> the chain unpickled from it


def _jacobian_chunk(q: np.ndarray, chain: Chain, frame: str, link: str | None, backend: str) -> list[np.ndarray]:
    return [chain.jacobian(q, frame=frame, backend=backend, link=link)]


def _pose_chunk(q: np.ndarray, chain: Chain, what: str, backend: str) -> list[np.ndarray]:
    pose = getattr(chain, what)(q, backend=backend)
    return [pose.coefficients, pose.matrix]


def _dh_link(a: float, alpha: float, d: float, theta: float, modified: bool) -> np.ndarray:
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    rz = np.array([[ct, -st, 0, 0], [st, ct, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    rx = np.array([[1.0, 0, 0, 0], [0, ca, -sa, 0], [0, sa, ca, 0], [0, 0, 0, 1]])
    tz, tx = np.eye(4), np.eye(4)
    tz[2, 3], tx[0, 3] = d, a
    return rx @ tx @ rz @ tz if modified else rz @ tz @ tx @ rx


def _traced_forward(chain: Chain, q: Any, frames: bool) -> dict[str, Any]:
    motors = forward_kernel(chain, [q[k] for k in range(chain.dof)], frames)
    coefficients = [motors[b] for b in MOTOR] if not frames else [[m[b] for b in MOTOR] for m in motors]
    matrix = pose_matrix(coefficients) if not frames else [pose_matrix(c) for c in coefficients]
    return {"motor": _entries(coefficients), "matrix": _entries(matrix)}


def _traced_jacobian(chain: Chain, q: Any, frame: str, at: int) -> dict[str, Any]:
    return {"jacobian": _entries(jacobian_rows(chain, [q[k] for k in range(chain.dof)], frame, at))}


def _entries(nested: Any) -> np.ndarray:
    """Nested lists of traced values as one array output (a list would be a structure of outputs)."""
    return np.array(nested, dtype=object)
