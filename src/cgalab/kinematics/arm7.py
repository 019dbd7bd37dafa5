"""Inverse kinematics of the 7-DOF human arm that outputs quaternions (thesis ch. 7, sec. 7.2).

The shoulder is at the origin; at rest the upper arm (length d1) and the forearm (length d2) point along +e3 and
the elbow turns about the local x axis. Forward kinematics (CONVENTIONS.md):

    elbow = Qs (d1 e3) ~Qs,        wrist = Qs (d1 e3 + Qe (d2 e3) ~Qe) ~Qs.

``solve`` follows sec. 7.2 step by step, in CGA: the swivel plane (eq. 7.10-7.14), the elbow circle of two
spheres and its point pair with the swivel plane (eq. 7.15-7.17, 6.11), the elbow quaternion from the
trig-free half angles (eq. 7.18-7.22), Q12 from the middle line (eq. 7.23-7.27) and Q3 from the rotated
yz-plane (eq. 7.28-7.33), with the consistent signs of the chapter 7 erratum in CONVENTIONS.md. The swivel angle
phi sweeps the whole elbow circle: elbow(phi) = c + rho (cos(phi) a + sin(phi) (u x a)), with u the unit
shoulder-wrist direction and a the unit projection of e3 orthogonal to u.

The same construction solves serial SRS chains (the KUKA iiwa) in :mod:`cgalab.kinematics.analytic`; this arm as
such a chain is :meth:`Chain.human_arm <cgalab.kinematics.Chain.human_arm>`, whose joint-angle branches are
:func:`solve_pose`'s quaternions (a test checks it).

Documented fallbacks, each without NaN:

* wrist on the e3 axis (a undefined): the swivel reference is e1 instead of e3;
* elbow at its rest position (P_e = d1 e3): Q12 = 1; elbow opposite it (P_e = -d1 e3): Q12 = i (pi about e1);
* fully stretched or folded arm: the elbow circle has radius 0 and the elbow is its centre, the elbow angle
  0 or pi exactly;
* wrist at the shoulder (reachable when d1 = d2, the arm folded): the shoulder-wrist direction is e3, so the
  elbow circle is the circle of radius d1 about the shoulder in the plane x3 = 0.

The solution does not depend on the unit of length: it is computed in units of the longer link, so that no
square over- or underflows. ``valid`` is True exactly where the target is reachable and every output is finite,
on every backend (one check, :func:`~cgalab.algebra.numeric.finite_entries`, inside the kernel).

Accuracy: the trig-free half angles sqrt((1 -+ c)/2) of eq. 7.8-7.9 lose half the digits when an angle is
near 0 or pi (the square root of a rounding error is about 1e-8), so forward(solve(x)) is exact to about 1e-15
for general targets and to about 1e-8 in those configurations (e.g. the elbow within 1e-8 of hanging straight
down).
"""

from __future__ import annotations

import functools
import operator
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from cgalab.algebra import CGA, MultiVector
from cgalab.algebra.multivector import unwrap
from cgalab.algebra.numeric import all_finite, as_float, clip, finite_entries, maximum, needs, norm, sign, where
from cgalab.cga import apply, dissect, down, e0, e1, e3, einf, point, quaternion, to_quaternion
from cgalab.cga.basis import coordinates, euclidean, euclidean_part, scalars
from cgalab.compiler import compile as compile_, dispatch, lazy
from cgalab.errors import BatchShapeError, ImaginaryError, ParameterError, batch_entries

I_UNIT = CGA.blade("e3^e2")  # quaternion i: rotation about x (eq. 3.12)
K_UNIT = CGA.blade("e2^e1")  # quaternion k: rotation about z
QUATERNION_BLADES = ("1", "e3^e2", "e1^e3", "e2^e1")  # (w, x, y, z): NaN entries allowed for invalid targets


@dataclass(frozen=True)
class ArmSolution:
    """Joint quaternions of a solved arm, as (w, x, y, z) arrays and as CGA versors."""

    shoulder: np.ndarray  #: (..., 4) shoulder quaternion Qs = Q12 Q3 (eq. 7.33)
    elbow: np.ndarray  #: (..., 4) elbow quaternion Qe (eq. 7.22)
    elbow_point: np.ndarray  #: (..., 3) position of the elbow
    elbow_angle: Any  #: theta4 in [0, pi]: 0 for a stretched arm
    valid: Any  #: False where the target was out of reach (entries NaN)

    @functools.cached_property
    def shoulder_versor(self) -> MultiVector:
        """Qs as a CGA rotor (made on first use: a batch of 10**6 costs as much as the compiled solve)."""
        return CGA.multivector(self.shoulder, blades=QUATERNION_BLADES)

    @functools.cached_property
    def elbow_versor(self) -> MultiVector:
        """Qe as a CGA rotor."""
        return CGA.multivector(self.elbow, blades=QUATERNION_BLADES)


BACKENDS = dispatch.BACKENDS


def solve(
    wrist: Any,
    swivel: Any,
    d1: Any,
    d2: Any,
    strict: bool = False,
    clamp: bool = False,
    previous: ArmSolution | None = None,
    backend: str = "auto",
    out: ArmSolution | None = None,
) -> ArmSolution:
    """Shoulder and elbow quaternions that put the wrist at ``wrist`` (..., 3) with swivel angle ``swivel``.

    Out of reach (|wrist| > d1 + d2 or < |d1 - d2|): with ``strict=True`` a :class:`CGAError` giving the
    distance; with ``clamp=True`` the wrist is moved radially onto the reachable shell; otherwise those entries
    are NaN and ``valid`` is False. ``valid`` is True exactly where every output of the entry is finite, on
    every backend (with ``strict=True`` an entry without a finite solution raises instead). Inputs must be real
    and finite, the lengths positive: else a :class:`CGAError` naming the argument. With ``previous`` (the
    solution of the last frame of a motion) the signs of the quaternions are chosen closest to it (q and -q are
    the same rotation), so that SLERP between frames takes the short way.

    ``backend``: ``"interpreted"`` runs the CGA code below through the engine; ``"c"`` and ``"numpy"`` run the
    same code compiled by :func:`cgalab.compile` (traced once per process, the C build cached on disk);
    ``"auto"`` (the default) is ``"c"`` where a C compiler exists, else ``"numpy"``. The environment variable
    ``CGALAB_BACKEND=interpreted`` forces the interpreted path everywhere.

    ``out``: an ArmSolution of the same batch shape (the last frame's, say, which may also be ``previous``)
    whose arrays the compiled kernel writes instead of new ones; it is returned. A batch of one entry or more.

    One target per call (a wrist of shape (3,), numbers for the rest) runs through the C kernel's CPython entry
    point once the kernel is built: microseconds in all (:mod:`cgalab.compiler.emit_cpython`).
    """
    if previous is None and out is None and not strict and dispatch.asks_for_c(backend):
        entry = _ENTRIES.get(clamp)
        found = None if entry is None else entry[0](wrist, swivel, d1, d2)
        if (
            entry is not None and found is not None and d1 > 0 and d2 > 0
        ):  # (None: not one finite target; the checks below say why)
            shoulder, elbow, elbow_point, angle, valid = entry[1](found)
            solution = _new(ArmSolution)  # (the frozen dataclass's __init__ costs more than the solve: its
            solution.__dict__.update(
                shoulder=shoulder,
                elbow=elbow,
                elbow_point=elbow_point,  # fields directly)
                elbow_angle=float(angle),
                valid=bool(valid),
            )
            return solution
    backend = dispatch.check(backend)
    if lazy.any_dask(wrist, swivel, d1, d2):
        return _solve_lazy(wrist, swivel, d1, d2, strict, clamp, previous, backend)
    target = coordinates(wrist, "wrist")
    phi = scalars(swivel, "swivel")
    d1, d2 = scalars(d1, "d1"), scalars(d2, "d2")
    if np.any(d1 <= 0) or np.any(d2 <= 0):
        raise ParameterError("the link lengths d1 and d2 must be positive")
    try:
        shape = np.broadcast_shapes(target.shape[:-1], phi.shape, d1.shape, d2.shape)
    except ValueError:
        raise BatchShapeError(
            f"batch shapes of wrist {target.shape[:-1]}, swivel {phi.shape}, d1 {d1.shape} "
            f"and d2 {d2.shape} do not broadcast"
        ) from None
    if strict:
        reach = np.linalg.norm(target, axis=-1)
        outside = np.broadcast_to(_out_of_reach(reach, d1, d2), shape)
        if np.any(outside):
            where = int(np.argmax(outside.ravel()))
            reach, low, high = (np.broadcast_to(v, shape).ravel()[where] for v in (reach, np.abs(d1 - d2), d1 + d2))
            raise ImaginaryError(
                f"wrist target out of reach: its distance {reach:.6g} from the shoulder "
                f"is outside [{low:.6g}, {high:.6g}] = [|d1 - d2|, d1 + d2]"
            )
    if backend == "interpreted":
        with np.errstate(all="ignore"):
            result = solve_kernel(target, phi, d1, d2, clamp)
    elif out is not None:
        return _solve_into(out, target, phi, d1, d2, shape, strict, clamp, previous, backend)
    elif shape == () and _compiled(clamp, backend).backend == "c":  # one target: the runner's one-entry path
        kernel = _compiled(clamp, backend)  # (no broadcasting to set up)
        entry = kernel.entry(checked=True)
        if entry is not None:  # the next one goes through the entry point, its outputs in ArmSolution's order
            names = [leaf.name for leaf in kernel.graph.outputs]
            _ENTRIES[clamp] = (entry, operator.itemgetter(*(names.index(name) for name in _FIELDS)))
        outputs = kernel.run_entries([target.reshape(1, 3), phi.reshape(1), d1.reshape(1), d2.reshape(1)])
        result = {leaf.name: value[0] for leaf, value in zip(kernel.graph.outputs, outputs)}
        result["valid"] = result["valid"] != 0
    else:
        result = _compiled(clamp, backend)(target, phi, d1, d2)
    if strict and not np.all(result["valid"]):
        raise ParameterError(
            f"no finite solution{batch_entries(~np.asarray(result['valid']))}: the lengths and the "
            "target are too far apart in size for floating point"
        )
    shoulder, elbow = result["shoulder"], result["elbow"]
    if previous is not None:
        shoulder = shoulder * np.where(np.sum(shoulder * previous.shoulder, axis=-1) < 0, -1.0, 1.0)[..., None]
        elbow = elbow * np.where(np.sum(elbow * previous.elbow, axis=-1) < 0, -1.0, 1.0)[..., None]
    return ArmSolution(
        _full(shoulder, shape + (4,)),
        _full(elbow, shape + (4,)),
        _full(result["elbow_point"], shape + (3,)),
        unwrap(_full(result["elbow_angle"], shape)),
        unwrap(_full(result["valid"], shape)),
    )


def _solve_into(
    out: ArmSolution,
    target: np.ndarray,
    phi: np.ndarray,
    d1: np.ndarray,
    d2: np.ndarray,
    shape: tuple[int, ...],
    strict: bool,
    clamp: bool,
    previous: ArmSolution | None,
    backend: str,
) -> ArmSolution:
    """:func:`solve` written into ``out``'s arrays (the C kernel's :meth:`call_into`; the NumPy backend solves
    and copies)."""
    if not isinstance(out, ArmSolution) or not shape:
        raise ParameterError("out must be an ArmSolution of the batch (one entry or more), e.g. the last result")
    arrays = {
        "shoulder": out.shoulder,
        "elbow": out.elbow,
        "elbow_point": out.elbow_point,
        "elbow_angle": out.elbow_angle,
        "valid": out.valid,
    }
    signs = None
    if previous is not None:  # (read before out, which may be previous, is overwritten)
        signs = (np.asarray(previous.shoulder).copy(), np.asarray(previous.elbow).copy())
    for name, entry in (("shoulder", (4,)), ("elbow", (4,)), ("elbow_point", (3,)), ("elbow_angle", ()), ("valid", ())):
        if np.shape(arrays[name]) != shape + entry:
            raise BatchShapeError(f"out.{name} has shape {np.shape(arrays[name])}, not the batch's {shape + entry}")
    kernel = _compiled(clamp, backend)
    if kernel.backend == "c":
        kernel.call_into(arrays, target, phi, d1, d2)
    else:
        solved = solve(target, phi, d1, d2, clamp=clamp, backend=backend)
        for name, into in arrays.items():
            into[...] = getattr(solved, name)
    if strict and not np.all(out.valid):
        raise ParameterError(
            f"no finite solution{batch_entries(~out.valid)}: the lengths and the target are too "
            "far apart in size for floating point"
        )
    if signs is not None:
        out.shoulder[...] *= np.where(np.sum(out.shoulder * signs[0], axis=-1) < 0, -1.0, 1.0)[..., None]
        out.elbow[...] *= np.where(np.sum(out.elbow * signs[1], axis=-1) < 0, -1.0, 1.0)[..., None]
    for cached in ("shoulder_versor", "elbow_versor"):
        out.__dict__.pop(cached, None)  # (made again from the new quaternions on use)
    return out


def _solve_lazy(
    wrist: Any, swivel: Any, d1: Any, d2: Any, strict: bool, clamp: bool, previous: Any, backend: str
) -> ArmSolution:
    """:func:`solve` of dask arrays: a dask array per output, each chunk solved by :func:`solve` on a worker
    (:func:`cgalab.compiler.lazy.map_entries`)."""
    if strict or previous is not None:
        raise ParameterError("strict=True and previous= need the inputs in memory (NumPy arrays), not dask arrays")
    shoulder, elbow, elbow_point, angle, valid = lazy.map_entries(
        _solve_chunk,
        [wrist, swivel, d1, d2],
        [1, 0, 0, 0],
        [((4,), "f"), ((4,), "f"), ((3,), "f"), ((), "f"), ((), "b")],
        clamp=clamp,
        backend=backend,
    )
    return ArmSolution(shoulder, elbow, elbow_point, angle, valid)


def _solve_chunk(
    wrist: np.ndarray, swivel: np.ndarray, d1: np.ndarray, d2: np.ndarray, clamp: bool, backend: str
) -> list[np.ndarray]:
    arm = solve(wrist, swivel, d1, d2, clamp=clamp, backend=backend)
    return [arm.shoulder, arm.elbow, arm.elbow_point, arm.elbow_angle, arm.valid]


def _full(value: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """``value`` as a writable array of the whole batch shape (an output that did not depend on every input)."""
    return value if np.shape(value) == shape else np.array(np.broadcast_to(value, shape))


def _out_of_reach(reach: Any, d1: Any, d2: Any) -> Any:
    """|wrist| > d1 + d2 or < |d1 - d2|, with a relative slack of 1e-12 for targets on the boundary."""
    slack = 1e-12 * (d1 + d2)
    return (reach > d1 + d2 + slack) | (reach < np.abs(d1 - d2) - slack)


_new = object.__new__
_ENTRIES: dict[bool, tuple[Any, Any]] = {}  # cache: clamp -> (the C kernel's entry point, its outputs' order)
_FIELDS = ("shoulder", "elbow", "elbow_point", "elbow_angle", "valid")


@functools.lru_cache(maxsize=None)
def _compiled(clamp: bool, backend: str) -> Any:
    """:func:`solve_kernel` compiled (a cache: traced once per process and flag)."""
    return compile_(
        functools.partial(solve_kernel, clamp=clamp),
        inputs={"target": "vector", "phi": "scalar", "d1": "scalar", "d2": "scalar"},
        backend=backend,
        name="arm7_solve_clamped" if clamp else "arm7_solve",
    )


def solve_kernel(target: Any, phi: Any, d1: Any, d2: Any, clamp: bool = False) -> dict[str, Any]:
    """Sec. 7.2 step by step for checked inputs: the algorithm that :func:`solve` runs or compiles.

    Branch-free where it is traced (the fix-ups of the documented fallbacks are computed for every entry and
    chosen per entry by ``where``); interpreted, a fix-up is skipped when no entry needs it.
    Returns ``shoulder`` (4), ``elbow`` (4), ``elbow_point`` (3), ``elbow_angle`` and ``valid``.
    """
    ez = np.array([0.0, 0.0, 1.0])
    unit = maximum(d1, d2)  # the solution does not depend on the unit of length: the longer link's is used, so
    scaled = target / unit[..., None]  # that no square over- or underflows (elbow_point is scaled back at the end)
    d1, d2 = d1 / unit, d2 / unit
    reach = norm(scaled)
    if clamp:  # (the direction of the target itself: |target / unit| may overflow)
        reach = clip(reach, np.abs(d1 - d2), d1 + d2)
        target = _direction(target) * reach[..., None]
        valid = np.ones(np.shape(reach), bool)
    else:
        target = scaled
        valid = ~_out_of_reach(reach, d1, d2)
        if needs(~valid):  # placeholders keep the arithmetic finite; those entries become NaN at the end
            target = where(valid[..., None], target, ez * (0.5 * (d1 + d2))[..., None])
            reach = where(valid, reach, 0.5 * (d1 + d2))
    at_shoulder = reach == 0  # (reachable when d1 = d2: the arm folded, the elbow anywhere at distance d1)

    p_w = point(target)
    elbow = swivel_elbow(target, reach, at_shoulder, phi, d1, d2)
    swivel_plane, c, p_e, elbow_point, degenerate = (
        elbow.swivel_plane,
        elbow.c,
        elbow.p_e,
        elbow.point,
        elbow.degenerate,
    )
    # 7.2.3 the elbow quaternion from the angle between upper arm and forearm
    upper = (e0 ^ p_e ^ einf).dual()  # eq. 7.18
    fore = (p_e ^ p_w ^ einf).dual()  # eq. 7.19
    c4 = clip(-as_float((upper | fore).scalar()) / (d1 * d2), -1.0, 1.0)  # eq. 7.20 (erratum sign)
    along = degenerate | at_shoulder
    if needs(along):  # the arm along the shoulder-wrist line: stretched (c4 = 1) or folded (-1), exactly
        c4 = where(along, where((c > 0) & (reach > c), 1.0, -1.0), c4)
    q_e = I_UNIT * -np.sqrt((1 - c4) / 2) + np.sqrt((1 + c4) / 2)  # eq. 7.22
    # 7.2.4 rotate the arm at rest to the elbow: pi about the middle line of P_ze and P_e
    rest = ez * as_float(d1)[..., None]  # the elbow of the arm at rest
    p_ze = point(rest)  # eq. 7.23
    middle = (e0 ^ p_ze ^ p_e ^ einf).dual() ^ (p_ze - p_e)  # eq. 7.24-7.26
    size = as_float(abs(middle))
    at_rest = np.sum((elbow_point - rest) ** 2, axis=-1) <= (1e-9 * d1) ** 2
    opposite = np.sum((elbow_point + rest) ** 2, axis=-1) <= (1e-9 * d1) ** 2
    plain = ~(at_rest | opposite) & (size > 0)
    q12_coefficients = to_quaternion(middle / where(plain, size, 1.0))  # eq. 7.27: a line through the origin, pure
    if needs(~plain):
        q12_coefficients = where(
            plain[..., None],
            q12_coefficients,
            where(opposite[..., None], np.array([0.0, 1.0, 0, 0]), np.array([1.0, 0, 0, 0])),
        )
    q12 = quaternion(q12_coefficients)
    # 7.2.5 rotate about the local z axis until the forearm reaches the wrist
    plane_yz2 = apply(q12, e1)  # eq. 7.28-7.29
    c3 = clip(as_float((plane_yz2 | swivel_plane).scalar()) / as_float(abs(swivel_plane)), -1.0, 1.0)
    side = -sign(as_float((plane_yz2 | p_w).scalar()))  # eq. 7.32's sign
    side = where(side == 0, 1.0, side)
    q3 = K_UNIT * (side * np.sqrt((1 - c3) / 2)) + np.sqrt((1 + c3) / 2)
    q_s = q12 * q3  # eq. 7.33

    outputs = {
        "shoulder": to_quaternion(q_s),
        "elbow": to_quaternion(q_e),
        "elbow_point": elbow_point,
        "elbow_angle": np.arccos(c4),
    }
    result = finite_entries(outputs, valid, scalars=("elbow_angle",))  # valid: reachable, every output finite
    result["elbow_point"] = result["elbow_point"] * unit[..., None]  # back from units of the longer link
    return result


class Elbow(NamedTuple):
    """The elbow of sec. 7.2.1-7.2.2 for a swivel angle (:func:`swivel_elbow`)."""

    swivel_plane: MultiVector  #: the swivel plane (standard form, eq. 7.14)
    c: Any  #: the elbow circle's plane x . u = c (its centre c u)
    p_e: MultiVector  #: the elbow as a conformal point
    point: Any  #: (..., 3) the elbow
    degenerate: Any  #: the circle has radius 0 (stretched or folded arm): the elbow is its centre


def swivel_elbow(target: Any, reach: Any, at_shoulder: Any, phi: Any, d1: Any, d2: Any) -> Elbow:
    """The elbow at swivel angle ``phi`` for the wrist at ``target`` (..., 3) relative to the shoulder, |target|
    = ``reach``, with upper arm ``d1`` and forearm ``d2`` (sec. 7.2.1-7.2.2, eq. 7.10-7.17), the reference plane
    through the e3 axis: elbow(phi) = c u + rho (cos(phi) a + sin(phi) (u x a)) (CONVENTIONS.md), a the unit
    projection of e3 orthogonal to u = target / reach (e1 where u is on the e3 axis). The one construction of
    the elbow that :func:`solve_kernel` and the analytic solver of SRS chains
    (:mod:`cgalab.kinematics.analytic`) share; traceable, for reachable (or placeholder) targets.
    """
    ez = np.array([0.0, 0.0, 1.0])
    # 7.2.1 the swivel plane through e0, P_z and P_w, turned by phi about the shoulder-wrist line. e0 ^ P ^ einf
    # depends only on the direction of P, so P_u, the point of the unit direction u, stands for P_w: the same
    # line and plane, also defined for the wrist at the shoulder, where e3 serves as u
    u = where(at_shoulder[..., None], ez, target / where(at_shoulder, 1.0, reach)[..., None])
    p_u = point(u)
    off_axis = np.cross(u, ez)
    on_axis = np.sum(off_axis * off_axis, axis=-1) < 1e-18  # |u x e3| < 1e-9
    p_z = point(where(on_axis[..., None], np.array([1.0, 0, 0]), ez))  # eq. 7.12 (e1 instead of e3 on the axis)
    shoulder_wrist = (e0 ^ p_u ^ einf).dual()  # eq. 7.10
    q_swivel = shoulder_wrist * (np.sin(phi / 2) / abs(shoulder_wrist)) + np.cos(phi / 2)  # eq. 7.11
    swivel_plane = apply(q_swivel, (e0 ^ p_z ^ p_u ^ einf).dual())  # eq. 7.13-7.14
    # 7.2.2 the elbow: the circle of the spheres S1 about the wrist and S2 about the shoulder (eq. 7.15-7.16),
    # S1 ^ S2 = (S1 - S2) ^ S2 = |w| (u + c einf) ^ S2, on the plane x . u = c = (d1^2 - d2^2 + |w|^2) / (2 |w|)
    # (c = 0 at the shoulder, the limit for d1 = d2; |c| <= d1 against round-off, where the plane touches S2),
    # then its point pair with the swivel plane (eq. 7.17)
    c = where(at_shoulder, 0.0, (d1 * d1 - d2 * d2 + reach * reach) / (2 * where(at_shoulder, 1.0, reach)))
    c = clip(c, -d1, d1)
    s2 = e0 - einf * (0.5 * d1 * d1)  # eq. 7.15
    pair = ((euclidean(u) + einf * c) ^ s2) ^ swivel_plane  # eq. 7.16-7.17
    _, p_e = dissect(pair, strict=False)  # eq. 6.11: the point whose swivel angle is phi
    elbow_point = down(p_e)
    # stretched/folded: a circle of radius 0, or one whose radius^2 = d1^2 - c^2 is below the rounding of c^2
    degenerate = ~all_finite(elbow_point) | (d1 * d1 - c * c <= 1e-15 * d1 * d1)
    if needs(degenerate):
        elbow_point = where(degenerate[..., None], u * c[..., None], elbow_point)
        p_e = point(elbow_point)
    return Elbow(swivel_plane, c, p_e, elbow_point, degenerate)


def _direction(v: Any) -> Any:
    """The unit vectors (..., 3) of v, e3 for v = 0: v / |v| computed on v / max|v_i|, so that |v| cannot
    overflow (a target 1e200 arm lengths away still has its direction)."""
    size = maximum(maximum(np.abs(v[..., 0]), np.abs(v[..., 1])), np.abs(v[..., 2]))
    nonzero = size > 0
    scaled = v / where(nonzero, size, 1.0)[..., None]
    return where(nonzero[..., None], scaled / norm(scaled)[..., None], np.array([0.0, 0.0, 1.0]))


def solve_pose(wrist: Any, hand: Any, swivel: Any, d1: Any, d2: Any, **options: Any) -> tuple[ArmSolution, np.ndarray]:
    """A full goal pose: the arm for the wrist position (:func:`solve`) and the wrist joint's quaternion.

    ``hand`` is the hand's orientation in the shoulder frame, (w, x, y, z) (..., 4). The spherical wrist joint
    turns the forearm frame Qs Qe onto it: Qw = ~(Qs Qe) Qh, so that Qs Qe Qw = Qh (the thesis leaves the hand's
    orientation out, sec. 7.2; this is the wrist's 3 DOF as IKAN solves them). ``hand`` is normalised; a zero
    quaternion has no orientation: :class:`~cgalab.errors.ParameterError`.
    """
    arm = solve(wrist, swivel, d1, d2, **options)
    goal = quaternion(_unit_quaternion(hand, "hand"))
    forearm = quaternion(np.nan_to_num(arm.shoulder)) * quaternion(np.nan_to_num(arm.elbow))
    wrist_q = to_quaternion(~forearm * goal)
    wrist_q = wrist_q * np.where(wrist_q[..., :1] < 0, -1.0, 1.0)
    return arm, wrist_q * np.where(np.asarray(arm.valid)[..., None], 1.0, np.nan)


def _unit_quaternion(q: Any, name: str) -> np.ndarray:
    """Real, finite quaternions (..., 4) scaled to unit length; zero ones raise a ParameterError naming ``name``."""
    q = as_float(q, name)
    if q.ndim == 0 or q.shape[-1] != 4:
        raise BatchShapeError(f"{name} must be quaternions (w, x, y, z) of shape (..., 4), got {q.shape}")
    size = np.max(np.abs(q), axis=-1, keepdims=True)  # first, so that |q| cannot overflow
    if not np.all(np.isfinite(q)) or np.any(size == 0):
        raise ParameterError(f"{name} must be finite, non-zero quaternions (a zero quaternion is no orientation)")
    q = q / size
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def euler_zyx(q: Any) -> np.ndarray:
    """Intrinsic z-y'-x'' (yaw, pitch, roll) angles (..., 3) of unit quaternions (w, x, y, z) (..., 4).

    The documented joint-angle convention for the shoulder and wrist: R = Rz(yaw) Ry(pitch) Rx(roll), as
    ``scipy.spatial.transform.Rotation.as_euler("ZYX")``. The elbow is one angle, ``ArmSolution.elbow_angle``.
    Quaternions are normalised first; NaN entries (unsolved targets) and zero quaternions give NaN angles.
    """
    q = as_float(q, "q")
    if q.ndim == 0 or q.shape[-1] != 4:
        raise BatchShapeError(f"q must be quaternions (w, x, y, z) of shape (..., 4), got {q.shape}")
    with np.errstate(invalid="ignore", divide="ignore"):  # NaN entries (invalid solutions) and zeros stay NaN
        q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = (q[..., k] for k in range(4))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    return np.stack([yaw, pitch, roll], axis=-1)


def interpolate(start: ArmSolution, end: ArmSolution, t: Any) -> tuple[np.ndarray, np.ndarray]:
    """Shoulder and elbow quaternions (..., 4) between two IK solutions by SLERP (sec. 7.2.5, ref. [86])."""
    from cgalab.cga import slerp

    shoulder = to_quaternion(slerp(start.shoulder_versor, end.shoulder_versor, t))
    elbow = to_quaternion(slerp(start.elbow_versor, end.elbow_versor, t))
    return shoulder, elbow


def forward(shoulder: Any, elbow: Any, d1: Any, d2: Any) -> tuple[np.ndarray, np.ndarray]:
    """Elbow and wrist points (..., 3) of shoulder and elbow quaternions ((..., 4) arrays or versors)."""
    q_s = shoulder if isinstance(shoulder, MultiVector) else quaternion(shoulder)
    q_e = elbow if isinstance(elbow, MultiVector) else quaternion(elbow)
    d1, d2 = scalars(d1, "d1"), scalars(d2, "d2")
    upper = e3 * d1
    fore = apply(q_e, e3 * d2)
    elbow_point = euclidean_part(apply(q_s, upper))
    wrist_point = euclidean_part(apply(q_s, upper + fore))
    return elbow_point, wrist_point
