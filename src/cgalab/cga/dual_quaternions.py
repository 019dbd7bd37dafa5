"""Dual numbers, dual quaternions and Pluecker coordinates inside CGA (thesis sec. 3.3-3.5).

With eps = e1^e2^e3^einf (eps^2 = 0), a dual quaternion is Q1 + eps Q2 with quaternions Q1, Q2 (eq. 3.37),
and eps {1, i, j, k} = {e1^e2^e3^einf, e1^einf, e2^einf, e3^einf}: the four blades that a motor T R has
besides its rotor part. The usual 8-number form (q_r, q_d) of the rigid motion x -> R(x) + t has
q_d = t q_r / 2 (Hamilton product, t a pure quaternion); in CGA the same motion is T R = q_r - eps q_d, so
Q2 = -q_d. Conversions here use the usual form on the outside.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from cgalab.algebra import CGA, MultiVector
from cgalab.algebra.numeric import as_float
from cgalab.cga.basis import LINE, coefficients, coordinates, einf, require_cga, restrict, scalars
from cgalab.cga.quaternions import _QUATERNION, from_matrix, quaternion, rotation_norm2, to_matrix
from cgalab.cga.versors import translator
from cgalab.errors import BatchShapeError, DegenerateError, ParameterError

#: The dual unit eps = e1^e2^e3^einf, eps^2 = 0 (Table 3.4).
EPSILON = CGA.blade("e1^e2^e3^einf")
_DUAL_PART = ("e1^e2^e3^einf", "e1^einf", "e2^einf", "e3^einf")  # eps times 1, i, j, k
_MOTOR = _QUATERNION + _DUAL_PART


def dual_number(real: Any, dual: Any) -> MultiVector:
    """The dual number a + b eps (sec. 3.4)."""
    a, b = np.broadcast_arrays(scalars(real, "real"), scalars(dual, "dual"))
    return CGA.multivector(np.stack([a, b], axis=-1), blades=("1", "e1^e2^e3^einf"))


def to_dual_quaternion(m: MultiVector) -> np.ndarray:
    """The 8 numbers (w, x, y, z, w_d, x_d, y_d, z_d) = (q_r, q_d) of a motor, with q_d = t q_r / 2."""
    m = restrict(require_cga(m, "motor"), _MOTOR, "not a motor (a rotor about the origin times a translator)")
    return np.concatenate([coefficients(m, _QUATERNION), -coefficients(m, _DUAL_PART)], axis=-1)


def from_dual_quaternion(dq: Any) -> MultiVector:
    """The CGA motor q_r - eps q_d of dual quaternions (..., 8) in (q_r, q_d) order (eq. 3.37)."""
    dq = as_float(dq, "dq")
    if dq.ndim == 0 or dq.shape[-1] != 8:
        raise BatchShapeError(f"dual quaternions have shape (..., 8) as (q_r, q_d), got {dq.shape}")
    if not np.all(np.isfinite(dq)):
        raise ParameterError("dual quaternion contains non-finite values")
    return CGA.multivector(np.concatenate([dq[..., :4], -dq[..., 4:]], axis=-1), blades=_MOTOR)


def to_matrix4(m: MultiVector) -> np.ndarray:
    """The 4x4 homogeneous matrix [[R, t], [0, 1]] of a motor T R (any non-zero scale; zero: DegenerateError)."""
    m = restrict(require_cga(m, "motor"), _MOTOR, "not a motor (a rotor about the origin times a translator)")
    wxyz = coefficients(m, _QUATERNION)
    rotation = quaternion(wxyz)
    # T = M ~R / (R ~R), and t = -2 (T - 1) / einf: read t from the e_i ^ einf coefficients of M ~R
    t = -2.0 * coefficients(m * ~rotation, ("e1^einf", "e2^einf", "e3^einf")) / rotation_norm2(wxyz)[..., None]
    out = np.zeros(m.batch_shape + (4, 4))
    out[..., :3, :3] = to_matrix(rotation)
    out[..., :3, 3] = t
    out[..., 3, 3] = 1.0
    return out


def from_matrix4(h: Any) -> MultiVector:
    """The motor T R of homogeneous rigid-motion matrices (..., 4, 4)."""
    h = as_float(h, "h")
    if h.shape[-2:] != (4, 4):
        raise BatchShapeError(f"homogeneous matrices have shape (..., 4, 4), got {h.shape}")
    if not np.allclose(h[..., 3, :], [0, 0, 0, 1]):
        raise ParameterError("from_matrix4 needs rigid-motion matrices with last row (0, 0, 0, 1)")
    return translator(h[..., :3, 3]) * from_matrix(h[..., :3, :3])


def plucker(line: MultiVector, representation: str | None = None) -> np.ndarray:
    """Pluecker coordinates (u : m) (..., 6) of a line, read from its standard form L = u e123 + m ^ einf (eq. 3.27).

    For ``line_through(b, a)`` this is u = b - a and m = a x b (eq. 3.26): u points from the line's second
    point to its first, the orientation the dual gives (thesis example eq. 3.31: (0 : 0 : -1 : 0 : 1 : 0)).
    The line is read in ``representation``, else in the form it carries, else by its grade (a direct line is a
    trivector, a standard one a bivector).
    """
    line = require_cga(line, "line")
    if representation not in ("standard", "direct", None):
        raise ParameterError(f"representation must be 'standard' or 'direct', got {representation!r}")
    if representation is None:
        representation = (
            line.form if line.form in ("standard", "direct") else ("direct" if line.grades == {3} else "standard")
        )
    standard = line.dual() if representation == "direct" else line
    standard = restrict(standard, LINE, "not a line")
    b = coefficients(standard, ("e1^e2", "e1^e3", "e2^e3"))
    u = np.stack([b[..., 2], -b[..., 1], b[..., 0]], axis=-1)  # u e123 = u1 e23 - u2 e13 + u3 e12
    m = coefficients(standard, ("e1^einf", "e2^einf", "e3^einf"))
    return np.concatenate([u, m], axis=-1)


def line_from_plucker(coordinates6: Any) -> MultiVector:
    """The standard form u e123 + m ^ einf of Pluecker coordinates (u : m) with u != 0 and u . m = 0 (eq. 3.27),
    carrying the standard form."""
    c = as_float(coordinates6, "coordinates6")
    if c.ndim == 0 or c.shape[-1] != 6:
        raise BatchShapeError(f"Pluecker coordinates have shape (..., 6) as (u, m), got {c.shape}")
    u, m = coordinates(c[..., :3], "u"), coordinates(c[..., 3:], "m")
    length = np.linalg.norm(u, axis=-1)
    if np.any(length == 0):
        raise DegenerateError("Pluecker coordinates need a non-zero direction u")
    if np.any(np.abs(np.einsum("...i,...i->...", u, m)) > 1e-9 * length * np.maximum(np.linalg.norm(m, axis=-1), 1)):
        raise ParameterError("Pluecker coordinates must satisfy u . m = 0 (the Klein quadric)")
    euclidean = CGA.multivector(np.stack([u[..., 2], -u[..., 1], u[..., 0]], axis=-1), blades=LINE[:3])
    return (euclidean + (CGA.multivector(m, blades=("e1", "e2", "e3")) ^ einf)).with_form("standard")
