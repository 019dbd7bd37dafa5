"""The 7-DOF arm IK the conventional way (as IKAN does it), in NumPy: law of cosines, the swivel circle,
rotation matrices, then a matrix-to-quaternion conversion. Same inputs, outputs and conventions as
``cgalab.kinematics.arm7.solve`` (CONVENTIONS.md, chapter 7), written independently of it.
"""

from __future__ import annotations

import numpy as np


def matrix_to_quaternion(m: np.ndarray) -> np.ndarray:
    """(w, x, y, z) with w >= 0 of rotation matrices (..., 3, 3), Shepperd's method."""
    trace = np.trace(m, axis1=-2, axis2=-1)
    d = np.diagonal(m, axis1=-2, axis2=-1)
    cand = np.stack([
        np.stack([1 + trace, m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]], -1),
        np.stack([m[..., 2, 1] - m[..., 1, 2], 1 + 2 * d[..., 0] - trace, m[..., 0, 1] + m[..., 1, 0],
                  m[..., 0, 2] + m[..., 2, 0]], -1),
        np.stack([m[..., 0, 2] - m[..., 2, 0], m[..., 0, 1] + m[..., 1, 0], 1 + 2 * d[..., 1] - trace,
                  m[..., 1, 2] + m[..., 2, 1]], -1),
        np.stack([m[..., 1, 0] - m[..., 0, 1], m[..., 0, 2] + m[..., 2, 0], m[..., 1, 2] + m[..., 2, 1],
                  1 + 2 * d[..., 2] - trace], -1),
    ], axis=-2)
    best = np.argmax(np.concatenate([trace[..., None], d], axis=-1), axis=-1)
    q = np.take_along_axis(cand, best[..., None, None], axis=-2)[..., 0, :]
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    return q * np.where(q[..., :1] < 0, -1.0, 1.0)


def solve(wrist: np.ndarray, swivel: np.ndarray, d1: float, d2: float):
    """(shoulder quaternion, elbow quaternion, elbow point) for reachable targets."""
    w = np.asarray(wrist, dtype=float)
    r = np.linalg.norm(w, axis=-1)
    u = w / r[..., None]
    # the elbow circle: centre along u (law of cosines), radius rho, reference a = e3 projected
    along = (d1 * d1 - d2 * d2 + r * r) / (2 * r)
    rho = np.sqrt(np.maximum(d1 * d1 - along * along, 0.0))
    z = np.array([0.0, 0.0, 1.0])
    a = z - u * u[..., 2:3]
    a_len = np.linalg.norm(a, axis=-1, keepdims=True)
    a = np.where(a_len > 1e-9, a / np.where(a_len > 0, a_len, 1), np.array([1.0, 0, 0]) - u * u[..., :1])
    a /= np.linalg.norm(a, axis=-1, keepdims=True)
    b = np.cross(u, a)
    phi = np.asarray(swivel, dtype=float)[..., None]
    elbow = u * along[..., None] + rho[..., None] * (np.cos(phi) * a + np.sin(phi) * b)
    # elbow joint: the law of cosines gives the bend theta4 (0 when stretched), a rotation about -x
    c4 = np.clip((r * r - d1 * d1 - d2 * d2) / (2 * d1 * d2), -1, 1)
    half = np.arccos(c4) / 2
    elbow_q = np.stack([np.cos(half), -np.sin(half), np.zeros_like(half), np.zeros_like(half)], axis=-1)
    # shoulder: the frame whose z axis is the upper arm and whose y axis leans towards the forearm
    ez = elbow / d1
    fore = (w - elbow) / d2
    ey = fore - ez * np.sum(fore * ez, axis=-1, keepdims=True)
    ey /= np.linalg.norm(ey, axis=-1, keepdims=True)
    ex = np.cross(ey, ez)
    shoulder_m = np.stack([ex, ey, ez], axis=-1)
    return matrix_to_quaternion(shoulder_m), elbow_q, elbow
