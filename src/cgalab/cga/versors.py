"""Versors: rotors, translators, motors and screws, their twists, interpolation and application (sec. 2.9).

Orientation convention (CONVENTIONS.md): ``rotor(line_through(a, b), phi)`` turns by +phi right-handedly about
the direction from a to b. With L the normalised standard form of that line, this is R = exp(+phi/2 L) =
cos(phi/2) + sin(phi/2) L; the thesis's eq. 2.36 writes exp(-phi/2 L) for the oppositely oriented line.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from cgalab.algebra import CGA, MultiVector
from cgalab.cga.basis import LINE, TOLERANCE, coefficients, coordinates, require_cga, restrict, scalars
from cgalab.cga.entities import line_through
from cgalab.errors import DegenerateError, GradeError, ParameterError


def translator(t: Any) -> MultiVector:
    """T = 1 - (t/2) einf = exp(-t einf / 2) (eq. 2.38-2.39): T X ~T moves X by t.

    Examples
    --------
    >>> translator([4, 0, 0])     # eq. 2.42
    1 - 2e1^einf
    """
    t = coordinates(t, "t")
    rows = np.empty((4,) + t.shape[:-1], dtype=t.dtype)  # (object: traced by the compiler)
    rows[0] = 1.0
    rows[1:] = -0.5 * np.moveaxis(t, -1, 0)
    return CGA.from_rows(rows, ("1", "e1^einf", "e2^einf", "e3^einf"))


def axis_line(axis: Any) -> MultiVector:
    """The normalised standard form L (L^2 = -1) of an axis: a line in either form, or a direction (3,) through
    the origin."""
    if isinstance(axis, MultiVector):
        axis = require_cga(axis, "axis")
        if axis.grades <= {3}:
            line = axis.dual()
        elif axis.grades <= {2}:
            line = axis
        else:
            raise GradeError(
                f"an axis is a line (a bivector in standard or a trivector in direct form), "
                f"got grades {sorted(axis.grades)}"
            )
    else:
        direction = coordinates(axis, "axis")
        if np.any(np.linalg.norm(direction, axis=-1) == 0):
            raise DegenerateError("a rotation axis needs a non-zero direction")
        line = line_through(np.zeros(direction.shape), direction).dual()
    line = restrict(line, LINE, "the axis is not a line")
    norm2 = np.asarray(line.norm2(), dtype=float)  # L ~L = -L^2 = |direction|^2 for a line
    size = line.coefficient_norm()
    if np.any(norm2 <= (TOLERANCE * size) ** 2):
        raise DegenerateError("the rotation axis has zero length (or is not a line)")
    return line / np.sqrt(norm2)


def rotor(axis: Any, angle: Any) -> MultiVector:
    """The rotor turning by ``angle`` right-handedly about ``axis`` (any line, eq. 2.36-2.37).

    ``axis`` is a line in direct (``line_through(a, b)``: direction a -> b) or standard form, or a direction
    vector (3,) for an axis through the origin. Batches of axes and angles broadcast.

    Examples
    --------
    >>> import numpy as np
    >>> from cgalab.cga import point, apply, down
    >>> R = rotor([0, 0, 1], np.pi / 2)
    >>> np.round(down(apply(R, point([1, 0, 0]))), 12).tolist()
    [0.0, 1.0, 0.0]
    """
    line = axis_line(axis)
    half = scalars(angle, "angle") / 2
    return line * np.sin(half) + np.cos(half)


def motor(rotor: MultiVector, translator: MultiVector) -> MultiVector:
    """The motor M = T R (eq. 2.47 with the order made explicit): M X ~M rotates X by R, then translates by T."""
    return require_cga(translator, "translator") * require_cga(rotor, "rotor")


def screw(axis: Any, angle: Any, displacement: Any) -> MultiVector:
    """The screw motion turning by ``angle`` about ``axis`` and moving ``displacement`` along it (eq. 2.48-2.49).

    M = exp(angle/2 L - (displacement/2) u einf) with L the normalised axis and u its unit direction; the two parts
    commute, so M = T R = R T.
    """
    line = axis_line(axis)
    # the unit direction u of the axis: L's Euclidean bivector part is -u e123, i.e. u = (-L23, L13, -L12)
    direction = coefficients(line, ("e2^e3", "e1^e3", "e1^e2")) * np.array([-1.0, 1.0, -1.0])
    shift = scalars(displacement, "displacement")
    return translator(direction * shift[..., None]) * rotor(line, angle)


def apply(versor: MultiVector, x: MultiVector) -> MultiVector:
    """V X ~V (eq. 2.35): transform any object X (point, sphere, line, another versor...) by the versor V.

    A versor preserves grades, so the result is kept on X's grades: terms of other grades that the blade sets
    allow are exactly zero for a versor and are dropped.
    """
    x = require_cga(x, "x")
    return require_cga(versor, "versor").sandwich(x).grade(*x.grades)


def twist(m: MultiVector) -> MultiVector:
    """The twist (logarithm) W of a motor, M = exp(W) (sec. 2.9.4)."""
    return require_cga(m, "motor").log()


def from_twist(w: MultiVector) -> MultiVector:
    """The motor exp(W) of a twist W (eq. 2.51), in closed form."""
    return require_cga(w, "twist").exp()


def interpolate(m1: MultiVector, m2: MultiVector, t: Any, method: str = "twist") -> MultiVector:
    """Motion between two motors at parameter t in [0, 1].

    ``method="twist"``: the thesis's interpolation of twists, exp((1 - t) W1 + t W2) (eq. 2.50-2.51).
    ``method="relative"``: M1 exp(t log(~M1 M2)), the constant-velocity screw from M1 to M2 (it stays on the
    shortest screw path even when the two twists are far apart).
    """
    m1, m2 = require_cga(m1, "m1"), require_cga(m2, "m2")
    t = scalars(t, "t")
    if method == "twist":
        w1, w2 = m1.log(), m2.log()
        return (w1 * (1 - t) + w2 * t).exp() if np.ndim(t) else (w1 * (1 - float(t)) + w2 * float(t)).exp()
    if method == "relative":
        relative = ~m1 * m2
        relative = relative * np.where(np.asarray(relative.scalar()) < 0, -1.0, 1.0)
        step = relative.log() * t if np.ndim(t) else relative.log() * float(t)
        return m1 * step.exp()
    raise ParameterError(f"method must be 'twist' or 'relative', got {method!r}")


__all__ = ["apply", "axis_line", "from_twist", "interpolate", "motor", "rotor", "screw", "translator", "twist"]
