"""Exponential and logarithm of bivectors: rotors, translators, motors and screws (thesis sec. 2.9).

**exp.** A bivector B of an algebra of up to 5 dimensions splits into two commuting 2-blades,
B = B1 + B2 with B1 B2 = B2 B1 = B1 ^ B2 (the invariant decomposition). Their squares are the scalars

    lambda_{1,2} = (s +- sqrt(s^2 - W^2)) / 2,   s = <B B>_0,   W = B ^ B,

and exp(Bi) = C(lambda_i) + S(lambda_i) Bi with C = cosh(sqrt(lambda)), S = sinh(sqrt(lambda)) / sqrt(lambda)
(cos and sin for lambda < 0, the rotors of eq. 2.36; 1 and 1 for lambda = 0, the translators of eq. 2.39).
Eliminating B1 = (lambda1 - W/2) B / (lambda1 - lambda2) gives, with no decomposition at all,

    exp(B) = C1 C2 + (S1 S2 / 2) W + D1 B - (D2 / 2) <W B>_2,
    D1 = (C2 lambda1 S1 - C1 lambda2 S2) / (lambda1 - lambda2),   D2 = (C2 S1 - C1 S2) / (lambda1 - lambda2),

where D1 and D2 are written with divided differences of C, S and lambda S, evaluated by their derivatives
when lambda1 and lambda2 (nearly) coincide. This covers rotors, translators, motors and general screws
(eq. 2.48-2.49) in closed form. Above 5 dimensions a scaling-and-squaring series is used.

**log.** For an even versor M = exp(B) (a rotor or a motor): the bivector part <M>_2 decomposes into the same
commuting blades, C_j exp(Bi) = <M>_0 + (the part of <M>_2 along Bi), so each simple factor is recovered
and its logarithm taken in closed form (atan2 for rotations, 1/c for translations, asinh for boosts).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from cgalab.algebra.numeric import as_float, is_symbolic, where
from cgalab.errors import DegenerateError, GradeError, ImaginaryError, NotInvertibleError, NotSupportedError

if TYPE_CHECKING:
    from cgalab.algebra.multivector import MultiVector


def _require_numeric(a: MultiVector, what: str) -> None:
    if is_symbolic(a.values):
        raise NotSupportedError(f"{what} needs numeric coefficients; symbolic exp/log are handled by the compiler")


def _scalar(x: MultiVector):
    value = x.scalar()
    return np.asarray(value)


def _C(lam):
    return np.cosh(np.sqrt(lam))


def _S(lam):
    root = np.sqrt(lam)
    with np.errstate(all="ignore"):
        value = np.sinh(root) / root
    return np.where(np.abs(lam) < 1e-12, 1.0 + lam / 6.0, value)


def _dS(lam):
    with np.errstate(all="ignore"):
        value = (_C(lam) - _S(lam)) / (2.0 * lam)
    series = 1.0 / 6.0 + lam / 60.0 + lam**2 / 2520.0 + lam**3 / 181440.0
    return np.where(np.abs(lam) < 1e-3, series, value)


def _divided(f1, f2, derivative_mid, lam1, lam2, close):
    with np.errstate(all="ignore"):
        direct = (f1 - f2) / (lam1 - lam2)
    return np.where(close, derivative_mid, direct)


def exp(a: MultiVector) -> MultiVector:
    """exp(A) for A a bivector plus an optional scalar, in closed form (module docstring).

    Examples
    --------
    >>> from cgalab.algebra import CGA
    >>> T = (-0.5 * (2 * CGA.e1) * CGA.einf).exp()    # translator by 2 e1, eq. 2.39
    >>> T
    1 - e1^einf
    """
    if not a.grades <= {0, 2}:
        raise GradeError(
            f"exp is defined here for bivectors (plus a scalar), got {a._describe()} with grades {sorted(a.grades)}"
        )
    if is_symbolic(a.values):  # traced by the compiler
        scale = np.exp(as_float(a.scalar())) if 0 in a.grades else None
        result = _exp_simple(a.grade(2))
        return result if scale is None else result * scale
    scale = np.exp(_scalar(a)) if 0 in a.grades else None
    bivector = a.grade(2)
    if a.algebra.dimension > 5:
        result = _exp_series(bivector)
    else:
        result = _exp_closed_form(bivector)
    return result if scale is None else result * scale


def _exp_simple(b: MultiVector) -> MultiVector:
    """exp(B) = C + S B for a 2-blade B (B ^ B = 0: a rotor's, a translator's or a boost's generator), with
    lam = <B B>_0: C = cos(sqrt(-lam)), S = sin(sqrt(-lam)) / sqrt(-lam) for lam < 0, cosh and sinh for lam > 0,
    C = S = 1 at lam = 0 (eq. 2.36-2.39). Branch-free: the form a compiled algorithm uses, where the coefficients
    are traced and B ^ B = 0 cannot be checked (the interpreted path handles every bivector).
    """
    lam = as_float(b.scalar_product(b).scalar())
    root = np.sqrt(np.abs(lam))
    grow, shrink = np.exp(root), np.exp(-root)
    c = where(lam < 0, np.cos(root), (grow + shrink) * 0.5)
    s = where(root > 0, where(lam < 0, np.sin(root), (grow - shrink) * 0.5) / where(root > 0, root, 1.0), 1.0)
    return b * s + c


def _exp_closed_form(b: MultiVector) -> MultiVector:
    s = _scalar(b * b) + 0j
    w = b ^ b
    has_w = len(w.type) > 0
    w2 = _scalar(w * w) + 0j if has_w else np.zeros_like(s)
    root = np.sqrt(s * s - w2)
    lam1, lam2 = (s + root) / 2, (s - root) / 2
    mid = (lam1 + lam2) / 2
    close = np.abs(lam1 - lam2) <= 1e-6 * np.maximum(1.0, np.abs(mid))
    c1, c2, s1, s2 = _C(lam1), _C(lam2), _S(lam1), _S(lam2)
    dd_c = _divided(c1, c2, _S(mid) / 2, lam1, lam2, close)
    dd_s = _divided(s1, s2, _dS(mid), lam1, lam2, close)
    dd_g = _divided(lam1 * s1, lam2 * s2, (_S(mid) + _C(mid)) / 2, lam1, lam2, close)
    coef_b = -lam1 * s1 * dd_c + c1 * dd_g
    result = b * np.real(coef_b) + np.real(c1 * c2)
    if has_w:
        coef_wb = (s1 * dd_c - c1 * dd_s) / 2
        result = result + w * np.real(s1 * s2 / 2) + (w * b).grade(2) * np.real(coef_wb)
    return result


def _exp_series(b: MultiVector) -> MultiVector:
    norm = np.max(np.abs(b.values)) if b.values.size else 0.0
    squarings = max(0, int(np.ceil(np.log2(max(norm * len(b.type), 1e-300)))) + 2)
    x = b / 2.0**squarings
    term = x * 1.0 + 1.0
    result = term
    power = x
    for k in range(2, 20):
        power = power * x / k
        result = result + power
    for _ in range(squarings):
        result = result * result
    return result


def log(m: MultiVector) -> MultiVector:
    """The bivector B (plus log|M| as scalar when M is not unit) with exp(B) = M, for rotors and motors.

    Raises :class:`GradeError` for odd or non-versor elements and :class:`CGAError` where the logarithm is
    not unique (an isoclinic double rotation).

    Examples
    --------
    >>> import numpy as np
    >>> from cgalab.algebra import CGA
    >>> R = np.cos(0.25) - np.sin(0.25) * (CGA.e1 ^ CGA.e2)
    >>> R.log()
    -0.25e1^e2
    """
    _require_numeric(m, "log")
    if not m.grades <= {0, 2, 4} or m.algebra.dimension > 5:
        raise GradeError(
            f"log is defined for rotors and motors (grades 0, 2, 4 in up to 5 dimensions), got {m._describe()}"
        )
    norm2 = np.asarray(m.norm2())
    if np.any(norm2 <= 0):
        raise NotInvertibleError(f"log needs <M ~M>_0 > 0 (a rotor or motor), got {m._describe()}")
    rho = np.sqrt(norm2)
    unit = m / rho
    m0 = _scalar(unit)
    m2 = unit.grade(2)
    first, second = _split_bivector(m2)
    n1 = m0 * m0 - _scalar(first * first)
    n2 = m0 * m0 - _scalar(second * second)
    pick = n1 >= n2
    along = _where(pick, first, second)
    n_pick = np.where(pick, n1, n2)
    if np.any(n_pick <= 0):
        raise GradeError(f"{m._describe()} is not the exponential of a bivector (no rotor factor found)")
    factor_c, factor_a = m0 / np.sqrt(n_pick), along / np.sqrt(n_pick)
    factor = factor_a + factor_c
    rest = factor.reverse() * unit
    rest_c, rest_a = _scalar(rest), rest.grade(2)
    flip = (rest_c < 0) & (_scalar(rest_a * rest_a) >= -1e-12)
    sign = np.where(flip, -1.0, 1.0)
    result = _log_simple(factor_c * sign, factor_a * sign) + _log_simple(rest_c * sign, rest_a * sign)
    log_rho = np.log(rho)
    if np.any(np.abs(log_rho) > 1e-12):
        result = result + log_rho
    return result


def _where(condition, a: MultiVector, b: MultiVector) -> MultiVector:
    union = a.algebra.blade_set(a.type.indices + b.type.indices)
    values = np.where(np.asarray(condition), a.embed(union).values, b.embed(union).values)
    return a._new(union, values)


def _split_bivector(b: MultiVector) -> tuple[MultiVector, MultiVector]:
    """The two commuting blades of a bivector (the second zero for a simple bivector)."""
    if not len((b ^ b).type):
        return b, b * 0.0
    # The split is homogeneous: do it on b scaled to unit size, so tiny and huge inputs neither under- nor
    # overflow, and scale back.
    magnitude = b.max_abs()
    magnitude = np.where(magnitude > 0, magnitude, 1.0)
    first, second = _split_unit_bivector(b / magnitude)
    return first * magnitude, second * magnitude


def _split_unit_bivector(b: MultiVector) -> tuple[MultiVector, MultiVector]:
    w = b ^ b
    s = _scalar(b * b)
    w2 = _scalar(w * w)
    disc = s * s - w2  # (lambda1 - lambda2)^2
    size = b.max_abs() ** 2
    # W = 2 B1 B2 can be a null 4-vector (a screw: rotation plus translation along the axis), so simplicity is
    # judged on W's coefficients, not on W^2.
    simple = w.max_abs() <= 1e-12 * np.maximum(size, 1e-300)
    # lambda1 - lambda2 = sqrt(disc) is compared with the lambdas themselves (|s|, sqrt|W^2|), not with |B|^2:
    # a translation with a tiny rotation has tiny lambdas that are still well apart.
    spread = 1e-12 * np.maximum(s * s, np.abs(w2))
    if np.any(~simple & (disc < -spread)):
        raise ImaginaryError("this bivector has no real decomposition into commuting blades; log is not defined here")
    if np.any(~simple & (np.abs(disc) <= spread)):
        raise DegenerateError(
            "the bivector part has two commuting blades of equal square (e.g. an isoclinic double "
            "rotation); its logarithm is not unique"
        )
    root = np.sqrt(np.maximum(disc, 0.0))
    lam1, lam2 = (s + root) / 2, (s - root) / 2
    with np.errstate(all="ignore"):
        first = (((w * -0.5) + lam1) * b).grade(2) / np.where(simple, 1.0, lam1 - lam2)
    first = _where(simple, b, first)
    second = (b - first).grade(2)
    return first, second


def _log_simple(c, a: MultiVector) -> MultiVector:
    """log(c + A) for a 2-blade A with c^2 - A^2 = 1: rotation (A^2 < 0), translation (0) or boost (> 0)."""
    a2 = _scalar(a * a)
    r = np.sqrt(np.abs(a2))
    tol = 1e-12 * np.maximum(1.0, np.abs(c))
    with np.errstate(all="ignore"):
        elliptic = np.arctan2(r, c) / r
        hyperbolic = np.arcsinh(r) / r
        null = 1.0 / c
    factor = np.where(a2 < -tol, elliptic, np.where(a2 > tol, hyperbolic, null))
    factor = np.where(r < 1e-150, null, factor)
    return a * factor
