"""The motor products of a serial chain (:class:`~cgalab.kinematics.Chain`), written once for NumPy arrays and
for the tracer: forward kinematics, the partial products, the Jacobian's twists and rows, the matrix of a motor.

:mod:`cgalab.kinematics.chain` runs them (interpreted, or compiled per chain) and :mod:`cgalab.kinematics.ik`
builds its step on them; the chain's numbers are constants (sparse multivectors made once per chain).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from cgalab.algebra import CGA, MultiVector
from cgalab.algebra.numeric import as_float
from cgalab.cga.basis import euclidean
from cgalab.cga.dual_quaternions import from_matrix4
from cgalab.cga.versors import axis_line
from cgalab.compiler import dispatch, jit

if TYPE_CHECKING:
    from cgalab.kinematics.chain import Chain

MOTOR = ("1", "e1^e2", "e1^e3", "e1^einf", "e2^e3", "e2^einf", "e3^einf", "e1^e2^e3^einf")  # canonical order
# a twist's coefficients as the Jacobian's rows (linear; angular): v = -(B_e1inf, B_e2inf, B_e3inf), w = -(B_e23,
# -B_e13, B_e12) for the standard-form line B of a direction w (cgalab.cga.axis_line)
_READ = (("e1^einf", -1.0), ("e2^einf", -1.0), ("e3^einf", -1.0), ("e2^e3", -1.0), ("e1^e3", 1.0), ("e1^e2", -1.0))


def pose_matrix(m: Sequence[Any]) -> list[list[Any]]:
    """The entries of [[R, t], [0, 1]] of a motor given by its coefficients on :data:`MOTOR` (numbers, arrays
    or traced values: one source for the interpreted and the compiled path).

    Read in closed form from the motor's dual quaternion (q_r, q_d) = (w + x i + y j + z k, -(M_e123inf +
    M_e1inf i + M_e2inf j + M_e3inf k)), q_d = t q_r / 2 (eq. 3.37-3.45): R is the rotation of q_r and
    t = 2 q_d ~q_r / |q_r|^2, as :func:`cgalab.cga.to_matrix4` computes it with products of multivectors.
    """
    w, z, y, a1, x, a2, a3, a0 = m
    z, x, a0, a1, a2, a3 = -z, -x, -a0, -a1, -a2, -a3  # i = e3^e2, k = e2^e1; q_d = -(dual part)
    r = 1.0 / (w * w + x * x + y * y + z * z)
    # t = 2 vec(q_d conj(q_r)) / n2 = 2 (w a - a0 v - a x v) / n2, v = (x, y, z), a = (a1, a2, a3)
    return [
        [
            (w * w + x * x - y * y - z * z) * r,
            2 * (x * y - w * z) * r,
            2 * (x * z + w * y) * r,
            2 * (w * a1 - a0 * x - (a2 * z - a3 * y)) * r,
        ],
        [
            2 * (x * y + w * z) * r,
            (w * w - x * x + y * y - z * z) * r,
            2 * (y * z - w * x) * r,
            2 * (w * a2 - a0 * y - (a3 * x - a1 * z)) * r,
        ],
        [
            2 * (x * z - w * y) * r,
            2 * (y * z + w * x) * r,
            (w * w - x * x - y * y + z * z) * r,
            2 * (w * a3 - a0 * z - (a1 * y - a2 * x)) * r,
        ],
        [0.0, 0.0, 0.0, 1.0],
    ]


def assemble(nested: Any, batch: tuple[int, ...]) -> np.ndarray:
    """A nested list of entries (numbers, or arrays of the batch shape) as one array of shape batch + nesting."""
    shape = []
    probe = nested
    while isinstance(probe, (list, tuple)):
        shape.append(len(probe))
        probe = probe[0] if len(probe) else None
    flat = list(_leaves(nested))
    out = np.empty(tuple(shape) + batch)
    for position, value in zip(np.ndindex(*shape), flat):
        out[position] = value
    return np.moveaxis(out, tuple(range(len(shape))), tuple(range(len(batch), len(batch) + len(shape))))


def _leaves(nested: Any) -> Any:
    if isinstance(nested, (list, tuple)):
        for item in nested:
            yield from _leaves(item)
    else:
        yield nested


#: ``"auto"`` compiles a chain's kernel at its HOT-th call (or for a batch of dispatch.COMPILE_FROM entries)
HOT = 16


def choose(backend: str, calls: dict | None = None, what: Any = None, entries: int = 1) -> str:
    """The backend of a chain's kernel ``what``: ``"auto"`` is ``"c"`` where a C compiler exists and the
    kernel is built, or the batch has at least :data:`cgalab.compiler.dispatch.COMPILE_FROM` entries, or this
    is its :data:`HOT`-th call (counted in ``calls``, the chain's cache); else ``"interpreted"`` (a build costs
    seconds once, an interpreted call on a few configurations milliseconds); the others as
    :func:`cgalab.compiler.dispatch.check`. Without ``calls``: ``"c"`` where a compiler exists."""
    backend = dispatch.check(backend)
    if backend != "auto":
        return backend
    if calls is not None and ("c", what) in calls:  # built: a compiler exists (and PATH is not read again)
        return "c"
    if not jit.find_compiler():
        return "interpreted"
    if calls is None or entries >= dispatch.COMPILE_FROM:
        return "c"
    count = calls[("calls", what)] = calls.get(("calls", what), 0) + 1
    return "c" if count >= HOT else "interpreted"


def on_motor(m: MultiVector, batch: tuple[int, ...]) -> MultiVector:
    """m on exactly the motor blades, broadcast to the batch."""
    rows = np.stack([np.broadcast_to(as_float(m[b]), batch) for b in MOTOR])
    return CGA.from_rows(rows, MOTOR)


def forward_kernel(chain: Chain, q: Sequence[Any], frames: bool = False) -> Any:
    """M(q) = O_0 J_0(q_0) O_1 ... J_{dof-1}(q_{dof-1}) O_dof, one motor product (the algorithm that
    :meth:`Chain.forward` interprets or compiles); with ``frames`` the list of the partial products M_k and the tip.

    The joint motors: J = cos(q/2) + sin(q/2) L about the joint's own axis line L (revolute, continuous), or
    J = 1 - (q/2) u einf along its direction u (prismatic). The link motors are constants (exact zeros dropped,
    so that the compiled kernel skips them).
    """
    links = _constants(chain)
    if not chain.dof:
        return links[0] if not frames else [links[0]]
    partial = _partials(chain, q)
    tip = partial[-1] * links[chain.dof]
    return partial + [tip] if frames else tip


def _partials(chain: Chain, q: Sequence[Any]) -> list[Any]:
    """The partial products M_k = O_0 J_0 ... O_k J_k, k = 0 ... dof - 1 (shared by the FK and the Jacobian)."""
    links = _constants(chain)
    motor = links[0]
    partial = []
    for k in range(chain.dof):
        line, kind = _joint_constants(chain)[k], chain.kinds[k]
        if kind == "prismatic":
            joint = line * (-0.5 * q[k]) + 1.0
        else:
            joint = line * np.sin(0.5 * q[k]) + np.cos(0.5 * q[k])
        motor = motor * joint if k == 0 else motor * links[k] * joint
        partial.append(motor)
    return partial


def jacobian_rows(chain: Chain, q: Sequence[Any], frame: str = "world", at: int | None = None) -> list[list[Any]]:
    """The Jacobian (6 rows of dof entries) of the link ``at`` (default: the tip), read from the twists of
    :func:`jacobian_kernel`: the rows (linear; angular) are -(B_e1inf, B_e2inf, B_e3inf, B_e23, -B_e13, B_e12)
    of each column's bivector B; the joints after the link have zero columns."""
    at = chain.dof if at is None else at
    columns = jacobian_kernel(chain, q, frame, at)
    return [[sign * columns[k][blade] if k <= at else 0.0 for k in range(chain.dof)] for blade, sign in _READ]


def jacobian_kernel(chain: Chain, q: Sequence[Any], frame: str = "world", at: int | None = None) -> list[Any]:
    """The Jacobian's columns as twists (bivectors, one per joint) for the link ``at`` (default: the tip), the
    algorithm that :meth:`Chain.jacobian` interprets or compiles: the columns of the joints up to ``at``.

    Joint k's generator G_k (its line L_k for a revolute joint, -u_k einf for a prismatic one: d J_k / d q_k =
    G_k J_k / 2) carried to the world by the partial product M_k = O_0 J_0 ... O_k J_k (J_k commutes with G_k):
    B_k = M_k G_k ~M_k, so that 2 (dM / dq_k) ~M = B_k. ``frame`` "world" keeps B_k; "local_world_aligned"
    moves it to the frame's origin t, ~T B_k T for the translator T by t, which for a line is B_k + (t . E_k) ^
    einf (E_k the Euclidean part of B_k: einf^2 = 0 ends the expansion); "local" also turns it into the frame's
    axes, ~R (~T B_k T) R = ~M B_k M for the frame's motor M = T R.
    """
    at = chain.dof if at is None else at
    partial = _partials(chain, q)
    columns = [m * g * m.reverse() for m, g in zip(partial[: at + 1], _generators(chain))]
    if frame == "world":
        return columns
    tip = partial[-1] * _constants(chain)[chain.dof] if at == chain.dof else partial[at]
    matrix = pose_matrix([tip[b] for b in MOTOR])
    t = CGA.from_rows([matrix[0][3], matrix[1][3], matrix[2][3]], ("e1", "e2", "e3"))
    aligned = [b + ((t | CGA.from_rows([b[e] for e in _EUCLIDEAN], _EUCLIDEAN)) ^ CGA.einf) for b in columns]
    if frame == "local_world_aligned":
        return aligned
    rotor = CGA.from_rows([tip[b] for b in ROTOR], ROTOR)
    return [rotor.reverse() * b * rotor for b in aligned]


_EUCLIDEAN = ("e1^e2", "e1^e3", "e2^e3")
ROTOR = ("1", "e1^e2", "e1^e3", "e2^e3")  # the blades of a rotor (a quaternion), canonical order


def _generators(chain: Chain) -> list[MultiVector]:
    """Each joint's generator in its own frame: the line L (revolute, continuous) or -u einf (prismatic)."""
    return [-line if kind == "prismatic" else line for line, kind in zip(_joint_constants(chain), chain.kinds)]


def _sparse(m: MultiVector, blades: Sequence[str]) -> MultiVector:
    """A constant multivector on the blades where it is not (almost) zero."""
    values = {b: float(as_float(m[b])) for b in blades}
    scale = max(abs(v) for v in values.values())
    kept = [b for b, v in values.items() if abs(v) > 1e-15 * scale]
    return CGA.multivector([values[b] for b in kept], blades=kept)


def _constants(chain: Chain) -> list[MultiVector]:
    """The link motors O_0 ... O_dof as sparse constants (made once per chain)."""
    key = "links"
    if key not in chain._kernels:
        links = [_sparse(from_matrix4(origin), MOTOR) for origin in chain.origins]
        chain._kernels[key] = links
    return chain._kernels[key]


def _joint_constants(chain: Chain) -> list[MultiVector]:
    """Each joint's own line L (revolute) or its u einf (prismatic), sparse constants."""
    key = "joints"
    if key not in chain._kernels:
        out = []
        for direction, kind in zip(chain.directions, chain.kinds):
            if kind == "prismatic":
                out.append(_sparse(euclidean(direction) ^ CGA.einf, ("e1^einf", "e2^einf", "e3^einf")))
            else:
                line = axis_line(direction)
                out.append(_sparse(line, line.type.names))
        chain._kernels[key] = out
    return chain._kernels[key]
