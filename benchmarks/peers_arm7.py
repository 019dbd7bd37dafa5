"""The arm IK of thesis sec. 7.2 written with kingdon (array coefficients), step by step as cgalab.kinematics.arm7
does it, for the peer comparison of benchmarks/arm7.py. Not part of the library."""

from __future__ import annotations

import numpy as np


class KingdonArm:
    def __init__(self):
        from kingdon import Algebra

        self.alg = alg = Algebra(4, 1)  # e1..e4 square +1, e5 -1
        self.einf = alg.vector(e4=1.0, e5=1.0)
        self.eo = alg.vector(e4=-0.5, e5=0.5)
        self.e1 = alg.vector(e1=1.0)
        self.i = alg.bivector(e23=-1.0)  # i = e3^e2
        self.k = alg.bivector(e12=-1.0)  # k = e2^e1

    def up(self, x):
        v = self.alg.vector(e1=x[..., 0], e2=x[..., 1], e3=x[..., 2])
        return v + 0.5 * (v | v) * self.einf + self.eo

    @staticmethod
    def scalar(x):
        return x.e if hasattr(x, "e") else 0.0

    def magnitude(self, x):
        return np.sqrt(np.abs(self.scalar(x * ~x)))

    def solve(self, wrist, phi, d1, d2, second=True):
        einf, eo = self.einf, self.eo
        p_w = self.up(wrist)
        p_z = self.up(np.broadcast_to(np.array([0.0, 0.0, 1.0]), wrist.shape))
        l_sw = (eo ^ p_w ^ einf).dual()  # eq. 7.10
        q_sw = np.cos(phi / 2) + l_sw * (np.sin(phi / 2) / self.magnitude(l_sw))  # eq. 7.11
        swivel = q_sw >> (eo ^ p_z ^ p_w ^ einf).dual()  # eq. 7.13-7.14
        s1 = p_w - (0.5 * d2 * d2) * einf  # eq. 7.15
        s2 = eo - (0.5 * d1 * d1) * einf
        x = ((s1 ^ s2) ^ swivel).dual()  # eq. 7.16-7.17, direct form
        root = np.sqrt(np.maximum(self.scalar(x | x), 0.0))  # eq. 6.11
        v = einf | x
        w = v / self.scalar(v | v)
        middle = (x * w).grade(1)
        p_e = middle + root * w if second else middle - root * w
        p_e = p_e / -self.scalar(p_e | einf)
        upper = (eo ^ p_e ^ einf).dual()  # eq. 7.18-7.22
        fore = (p_e ^ p_w ^ einf).dual()
        c4 = np.clip(-self.scalar(upper | fore) / (d1 * d2), -1, 1)
        q_e = np.sqrt((1 + c4) / 2) - np.sqrt((1 - c4) / 2) * self.i
        p_ze = self.up(np.broadcast_to(np.array([0.0, 0.0, 1.0]), wrist.shape) * d1)  # eq. 7.23-7.27
        middle_line = (eo ^ p_ze ^ p_e ^ einf).dual() ^ (p_ze - p_e)
        q12 = middle_line / self.magnitude(middle_line)
        plane_yz2 = q12 >> self.e1  # eq. 7.28-7.32
        c3 = np.clip(self.scalar(plane_yz2 | swivel) / self.magnitude(swivel), -1, 1)
        side = -np.sign(self.scalar(plane_yz2 | p_w))
        q3 = np.sqrt((1 + c3) / 2) + side * np.sqrt((1 - c3) / 2) * self.k
        q_s = q12 * q3  # eq. 7.33
        elbow = np.stack([p_e.e1, p_e.e2, p_e.e3], axis=-1)
        return q_s, q_e, elbow


class CliffordArm:
    """The same steps with clifford's conformal model (g3c). clifford has no batch type: one target per call."""

    def __init__(self):
        from clifford import g3c

        self.g = g3c
        self.i = -g3c.e23  # i = e3^e2
        self.k = -g3c.e12  # k = e2^e1

    def solve(self, wrist, phi, d1, d2):
        g = self.g
        einf, eo = g.einf, g.eo
        p_w = g.up(wrist[0] * g.e1 + wrist[1] * g.e2 + wrist[2] * g.e3)
        p_z = g.up(g.e3)
        l_sw = (eo ^ p_w ^ einf).dual()  # eq. 7.10
        q_sw = np.cos(phi / 2) + l_sw * (np.sin(phi / 2) / abs(l_sw))  # eq. 7.11
        swivel = q_sw * (eo ^ p_z ^ p_w ^ einf).dual() * ~q_sw  # eq. 7.13-7.14
        s1 = p_w - 0.5 * d2 * d2 * einf  # eq. 7.15
        s2 = eo - 0.5 * d1 * d1 * einf
        x = ((s1 ^ s2) ^ swivel).dual()  # eq. 7.16-7.17
        root = np.sqrt(max(float((x | x)[()]), 0.0))  # eq. 6.11
        v = einf | x
        w = v / float((v | v)[()])
        middle = (x * w)(1)
        p_e = middle - root * w
        p_e = p_e / -float((p_e | einf)[()])
        upper = (eo ^ p_e ^ einf).dual()  # eq. 7.18-7.22
        fore = (p_e ^ p_w ^ einf).dual()
        c4 = min(max(-float((upper | fore)[()]) / (d1 * d2), -1.0), 1.0)
        q_e = np.sqrt((1 + c4) / 2) - np.sqrt((1 - c4) / 2) * self.i
        p_ze = g.up(d1 * g.e3)  # eq. 7.23-7.27
        middle_line = (eo ^ p_ze ^ p_e ^ einf).dual() ^ (p_ze - p_e)
        q12 = middle_line / abs(middle_line)
        plane_yz2 = q12 * g.e1 * ~q12  # eq. 7.28-7.32
        c3 = min(max(float((plane_yz2 | swivel)[()]) / abs(swivel), -1.0), 1.0)
        side = -np.sign(float((plane_yz2 | p_w)[()]))
        q3 = np.sqrt((1 + c3) / 2) + side * np.sqrt((1 - c3) / 2) * self.k
        q_s = q12 * q3  # eq. 7.33
        return q_s, q_e, p_e.value[1:4]
