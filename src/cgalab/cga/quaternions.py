"""Complex numbers and quaternions inside CGA (thesis sec. 3.1-3.2).

The quaternion units are the bivectors i = e3^e2, j = e1^e3, k = e2^e1 (i^2 = j^2 = k^2 = ijk = -1, CONVENTIONS.md).
A unit quaternion Q = w + x i + y j + z k applied as Q X ~Q is the Hamilton quaternion (w, x, y, z): it turns
like ``scipy.spatial.transform.Rotation.from_quat([x, y, z, w])`` (scalar-last there, scalar-first here).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from cgalab.algebra import CGA, MultiVector
from cgalab.algebra.multivector import to_rows, unwrap
from cgalab.algebra.numeric import as_float, checks_apply, is_symbolic, where
from cgalab.cga.basis import TOLERANCE, coefficients, euclidean_part, require_cga, restrict, scalars
from cgalab.errors import BatchShapeError, DegenerateError, ParameterError, batch_entries

#: Quaternion units (eq. 3.12): i = e3^e2, j = e1^e3, k = e2^e1.
QUATERNION_UNITS = ("e3^e2", "e1^e3", "e2^e1")
_QUATERNION = ("1", *QUATERNION_UNITS)
#: The imaginary unit of the embedded complex numbers (sec. 3.1), i = e3^e2.
COMPLEX_UNIT = "e3^e2"


def complex_number(z: Any) -> MultiVector:
    """The complex number a + b i as a + b (e3^e2) (sec. 3.1); z may be a complex array."""
    z = np.asarray(z)
    if z.dtype.kind not in "biufc":
        raise ParameterError(f"z must be complex or real numbers, got an array of dtype {z.dtype}")
    z = z.astype(complex)
    return CGA.multivector(np.stack([z.real, z.imag], axis=-1), blades=("1", COMPLEX_UNIT))


def to_complex(x: MultiVector) -> Any:
    """The complex number a + b i of a + b (e3^e2)."""
    x = restrict(require_cga(x, "x"), ("1", COMPLEX_UNIT), "not a complex number a + b e3^e2")
    value = np.asarray(x["1"]) + 1j * np.asarray(x[COMPLEX_UNIT])
    return complex(value) if value.ndim == 0 else value


def quaternion(wxyz: Any) -> MultiVector:
    """The CGA versor w + x i + y j + z k of Hamilton quaternions (..., 4) in scalar-first order (eq. 3.36).

    Examples
    --------
    >>> import numpy as np
    >>> q = quaternion([np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4)])  # 90 degrees about z
    >>> q
    0.707107 - 0.707107e1^e2
    """
    q = as_float(wxyz, "wxyz")
    if q.ndim == 0 or q.shape[-1] != 4:
        raise BatchShapeError(f"quaternions have shape (..., 4) in (w, x, y, z) order, got {q.shape}")
    if checks_apply(q) and not np.all(np.isfinite(q)):
        raise ParameterError("quaternion contains non-finite values")
    w, x, y, z = to_rows(q)  # i = e3^e2 = -e2^e3, j = e1^e3, k = e2^e1 = -e1^e2 on the canonical blades
    return CGA.from_rows(np.stack([w, -z, y, -x]), ("1", "e1^e2", "e1^e3", "e2^e3"))


def to_quaternion(q: MultiVector) -> np.ndarray:
    """The (w, x, y, z) array of a rotor about the origin (a quaternion versor); other blades must vanish."""
    q = restrict(require_cga(q, "q"), _QUATERNION, "not a quaternion (a rotor about the origin)")
    return coefficients(q, _QUATERNION)


def to_matrix(q: MultiVector) -> np.ndarray:
    """The rotation matrix (..., 3, 3) of a quaternion versor: column i is Q e_i ~Q / (Q ~Q).

    Any non-zero scale of Q is the same rotation; a zero quaternion is none: :class:`DegenerateError`.
    """
    wxyz = to_quaternion(q)
    q = quaternion(wxyz)
    columns = [euclidean_part(q.sandwich(CGA.blade(name))) for name in ("e1", "e2", "e3")]
    return np.stack(columns, axis=-1) / rotation_norm2(wxyz)[..., None, None]


def rotation_norm2(wxyz: np.ndarray) -> np.ndarray:
    """Q ~Q = w^2 + x^2 + y^2 + z^2 of quaternions (..., 4), checked: zero ones raise :class:`DegenerateError`."""
    norm2 = np.sum(wxyz * wxyz, axis=-1)
    if np.any(norm2 == 0):
        raise DegenerateError(f"a zero quaternion is no rotation{batch_entries(norm2 == 0)}")
    return norm2


def from_matrix(matrix: Any) -> MultiVector:
    """The unit quaternion versor (w >= 0) of rotation matrices (..., 3, 3), by Shepperd's stable method."""
    m = as_float(matrix, "matrix")
    if m.shape[-2:] != (3, 3):
        raise BatchShapeError(f"rotation matrices have shape (..., 3, 3), got {m.shape}")
    if not np.allclose(m @ np.swapaxes(m, -1, -2), np.eye(3), atol=1e-6) or np.any(np.linalg.det(m) <= 0):
        raise ParameterError("from_matrix needs proper rotation matrices (orthonormal, determinant +1)")
    return quaternion(shepperd(m))


def shepperd(m: Any) -> Any:
    """Unit quaternions (w, x, y, z) (..., 4), w >= 0, of rotation matrices m (..., 3, 3) by Shepperd's method:
    4 w_c q from the row of the largest of (w, x, y, z), chosen by selects (so it traces: numbers, arrays or
    traced entries alike; no checks)."""
    e = [[unwrap(m[..., i, j]) for j in range(3)] for i in range(3)]  # (a traced 0-d array compares as booleans)
    d0, d1, d2 = e[0][0], e[1][1], e[2][2]
    trace = d0 + d1 + d2
    rows = [
        [1 + trace, e[2][1] - e[1][2], e[0][2] - e[2][0], e[1][0] - e[0][1]],
        [e[2][1] - e[1][2], 1 + 2 * d0 - trace, e[0][1] + e[1][0], e[0][2] + e[2][0]],
        [e[0][2] - e[2][0], e[0][1] + e[1][0], 1 + 2 * d1 - trace, e[1][2] + e[2][1]],
        [e[1][0] - e[0][1], e[0][2] + e[2][0], e[1][2] + e[2][1], 1 + 2 * d2 - trace],
    ]
    first = (trace >= d0) & (trace >= d1) & (trace >= d2)  # w is the largest: the first row, and so on
    second = ~first & (d0 >= d1) & (d0 >= d2)
    third = ~first & ~second & (d1 >= d2)
    q = [unwrap(where(first, a, where(second, b, where(third, c, e)))) for a, b, c, e in zip(*rows)]
    size = np.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    flip = unwrap(where(q[0] < 0, -1.0, 1.0)) / size
    out = [v * flip for v in q]
    return np.array(out, dtype=object) if is_symbolic(size) else np.stack(out, axis=-1)


def from_rotation(rotation: Any) -> MultiVector:
    """The quaternion versor of a ``scipy.spatial.transform.Rotation`` (single or stacked)."""
    xyzw = np.asarray(rotation.as_quat())  # scipy is scalar-last by default
    return quaternion(np.concatenate([xyzw[..., 3:], xyzw[..., :3]], axis=-1))


def to_rotation(q: MultiVector):
    """The ``scipy.spatial.transform.Rotation`` of a quaternion versor (scipy is needed for this one)."""
    from scipy.spatial.transform import Rotation

    wxyz = to_quaternion(q)
    return Rotation.from_quat(np.concatenate([wxyz[..., 1:], wxyz[..., :1]], axis=-1))


def slerp(q1: MultiVector, q2: MultiVector, t: Any) -> MultiVector:
    """Spherical linear interpolation Q1 (~Q1 Q2)^t = Q1 exp(t log(~Q1 Q2)), along the shorter arc."""
    a = quaternion(to_quaternion(q1))
    b = quaternion(to_quaternion(q2))
    relative = ~a * b
    relative = relative * np.where(np.asarray(relative.scalar()) < 0, -1.0, 1.0)
    t = scalars(t, "t")
    return a * (relative.log() * (t if np.ndim(t) else float(t))).exp()


def half_angle_quaternion(cos_angle: Any, axis: MultiVector, sign: Any = 1.0) -> MultiVector:
    """The trig-free quaternion of eq. 7.6-7.9: sqrt((1 + c)/2) + s sqrt((1 - c)/2) L for cos(phi) = c.

    ``axis`` is the unit rotation bivector L (e.g. a quaternion unit), ``sign`` the sign s of the sine, which
    the thesis leaves to the application. c is clipped to [-1, 1] against round-off; a c further outside
    (by more than TOLERANCE) is no cosine: :class:`~cgalab.errors.ParameterError`.
    """
    c = scalars(cos_angle, "cos_angle")
    outside = np.abs(c) > 1 + TOLERANCE
    if np.any(outside):
        raise ParameterError(f"cos_angle must lie in [-1, 1] (a cosine), got {np.ravel(c[outside])[0]}")
    c = np.clip(c, -1.0, 1.0)
    s = np.sign(scalars(sign, "sign"))
    return require_cga(axis, "axis") * (s * np.sqrt((1 - c) / 2)) + np.sqrt((1 + c) / 2)


def rotation_between(p1: MultiVector, p2: MultiVector) -> MultiVector:
    """The quaternion that turns point P1 into P2 about the origin (sec. 7.1.1, eq. 7.1-7.4).

    Both points must have the same distance from the origin. The rotation is by pi about the middle line
    L_m = pi_e ^ pi_m of the middle plane pi_m = P1 - P2 and the plane pi_e* = e0 ^ P1 ^ P2 ^ einf, so
    Q = L_m / |L_m| (eq. 7.4); it is undefined when P1 and P2 are opposite or equal (DegenerateError).
    """
    from cgalab.cga.basis import e0, einf

    p1, p2 = require_cga(p1, "p1"), require_cga(p2, "p2")
    middle_plane = p1 - p2  # eq. 7.1
    plane_through_origin = (e0 ^ p1 ^ p2 ^ einf).dual()  # eq. 7.2
    middle_line = plane_through_origin ^ middle_plane  # eq. 7.3
    norm = np.asarray(abs(middle_line), dtype=float)
    size = p1.coefficient_norm() * p2.coefficient_norm()
    if np.any(norm <= 1e-12 * size):
        raise DegenerateError("rotation_between: the points are equal or opposite; the rotation is not unique")
    return restrict(
        middle_line / norm, _QUATERNION, "rotation_between needs two points at the same distance from the origin"
    )
