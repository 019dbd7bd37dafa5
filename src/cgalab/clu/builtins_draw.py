"""CLUCalc's drawing built-ins: shapes, the drawing frame, point size and line width, text, and the rendering
settings, with CLUCalc 4.3's argument forms (CLUDraw's geometry).

Positions and directions are E3 vectors, N3 or P3 points (cast as CLUCalc casts to E3) or [x, y, z] lists; the
forms with numbers take their coordinates in a row. Every function draws in the current colour at the current
frame and gives no value, except those that make CLUCalc's vertex lists (below), whose value is the vertex list.

- ``DrawPoint(P)``; ``DrawLine(A, B)`` (the segment from A to B); ``DrawArrow(A, B)`` (from A to B);
  ``DrawPlane(P, A, B)`` (the parallelogram about P with edges A and B: corners P +- A/2 +- B/2),
  ``DrawPlane(P, A, B, r)`` (a disk of radius r about P in the plane of A and B); ``DrawBox(P, A, B, w)`` (a box
  about P with edges A, B and w along A x B) or ``DrawBox(P, A, B, C)``; ``DrawTriangle(A, B, C)``;
  ``DrawSphere(P, r)``; ``DrawCircle(P, N, r)`` (about P, normal N); ``DrawCone(P, D, r)`` (base about P of radius
  r, apex P + D); ``DrawCylinder(P, D, r)`` (from P to P + D); ``DrawArc(P, A, B, r[, short])`` (the arc of
  radius r about P from the direction of A - P to that of B - P, the short way unless short is 0);
  ``DrawDisk(P, A, B, r[, short])`` (that sector, filled); ``DrawEllipse(C, A, B)`` (C + cos t A + sin t B);
  ``DrawPointList(L[, colours[, draw]])`` (the points joined in order: CLUCalc's line strip);
  ``DrawCircleSurface(L[, colours[, draw]])`` (the surface through a list of N3 circles);
  ``DrawPointSurface(cols, rows, L[, colours[, draw[, negate[, normals[, scale]]]]])`` (the surface through rows
  of points, with its normal lines where scale is not 0): these three give CLUCalc's vertex lists as their value
  (a :class:`~cgalab.clu.scene.Shape`, DrawPointSurface a list of them; ``:`` draws one again, in the colour and
  frame then) and draw now unless ``draw`` is 0; so does ``DrawPointGrid(cols, rows, L[, colours[, draw]])``
  (the grid lines through those rows of points); Plot over two ranges with a function list makes a point
  surface (:func:`plot_surface`);
  ``Offset(X, P[, s])`` (the line X as a segment of length s from P, the plane X as a square about P).
- ``DrawText(P, text)``, ``DrawLatex(P, latex[, name])`` (a ``text`` entry marked ``latex``: the page renders it;
  ``SetLatexAlign(h, v)`` and ``SetLatexMagStep(s)`` set its alignment and size), and the forms with x, y, z.
- Frames (OpenGL's matrix stack): ``TranslateFrame(x, y, z)`` / ``TranslateFrame(V)`` and ``RotateFrame(R)`` (an
  E3 rotor: what is drawn next is turned as R X ~R turns it) multiply the current frame on the right;
  ``PushFrame()`` saves it, ``PopFrame()`` restores it (a PopFrame without a PushFrame is ignored, as in CLUCalc).
- ``SetPointSize(s)``, ``SetLineWidth(w)`` (``GetPointSize()``, ``GetLineWidth()``: the last set, else 1);
  ``StartOverlay()``/``EndOverlay()``: what is drawn between is marked ``overlay`` (screen coordinates 0 .. 100).
- The view and rendering settings are recorded for the viewer, not applied here (a ``setting`` entry, the last
  call of each name): ``SetFrameOrigin``, ``SetFrameRotor``, ``AddFrameOrigin``, ``AddFrameRotor`` (the view's
  origin and rotation: CLUCalc's mouse frame, not the drawing frame), ``TranslateView``, ``RotateView``,
  ``SetViewAngle``, ``StartView``, ``EndView``, the lights (``SetAmbientLight``, ``EnableLight``,
  ``EnableLightFixed``, ``SetLightPos``, ``SetLight...Col``, ``SetLightAttenuation``, ``SetLightSpot...``,
  ``ResetLight``), ``SetTexture``, ``SetTextureRepeat``, ``EnableAbsTexCoords``, ``EnableSmoothLine/Point/Polygon``,
  ``EnableFog``, ``SetFogColor``, ``SetFogDensity``, ``SetArrowShape``, ``EnableRenderLatex``, ``SetTextSize``,
  ``SetTextPrec``, ``SetEvalPrec``, ``SetVisPrec``, ``SetVisWinSize``, ``SetInfoText``, ``SetInfoWidth``,
  ``SetAnimateTimeStep``, ``EnableAnimate``, ``SetPlotMode``, ``SetImgTransparentColor``,
  ``EnableImgTransparency``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from cgalab.algebra import G3, MultiVector
from cgalab.clu import builtins_session
from cgalab.clu.builtins_session import Session, number
from cgalab.clu.builtins_spaces import euclidean
from cgalab.clu.limits import HeldList
from cgalab.clu.scene import Shape
from cgalab.clu.values import Colour, OperandError, describe, integer, is_number, scalar


def _points(args: tuple[Any, ...], count: int, name: str) -> list[np.ndarray]:
    """``count`` positions from ``count`` values or ``3 * count`` numbers."""
    if len(args) == 3 * count and all(is_number(a) for a in args):
        return [np.array([float(number(a, name)) for a in args[3 * k : 3 * k + 3]]) for k in range(count)]
    if len(args) != count:
        raise OperandError(f"{name} takes {count} points or {3 * count} coordinates, got {len(args)} arguments")
    return [euclidean(a, name) for a in args]


def _positive(value: Any, what: str) -> float:
    x = float(number(value, what))
    if not math.isfinite(x) or x < 0:
        raise OperandError(f"{what} must be a finite number >= 0, got {x:g}")
    return x


def draw_point(session: Session, *args: Any) -> None:
    """DrawPoint(P) or DrawPoint(x, y, z)."""
    (p,) = _points(args, 1, "DrawPoint")
    session.shape("point", "DrawPoint", center=p)


def draw_line(session: Session, *args: Any) -> None:
    """DrawLine(A, B) or DrawLine(ax, ay, az, bx, by, bz): the segment from A to B."""
    a, b = _points(args, 2, "DrawLine")
    session.shape("segment", "DrawLine", start=a, end=b)


def draw_arrow(session: Session, *args: Any) -> None:
    """DrawArrow(A, B) or its six coordinates: an arrow from A to B."""
    a, b = _points(args, 2, "DrawArrow")
    session.shape("arrow", "DrawArrow", start=a, end=b)


def _normal(a: np.ndarray, b: np.ndarray, name: str) -> np.ndarray:
    n = np.cross(a, b)
    size = float(np.linalg.norm(n))
    if size == 0:
        raise OperandError(f"{name}: the two directions are parallel (they span no plane)")
    return n / size


def draw_plane(session: Session, *args: Any) -> None:
    """DrawPlane(P, A, B[, r]) or nine coordinates [and r]: the parallelogram P +- A/2 +- B/2, or a disk of radius
    r about P in the plane of A and B."""
    radius = 0.0
    if len(args) in (4, 10):
        radius = _positive(args[-1], "DrawPlane's radius")
        args = args[:-1]
    p, a, b = _points(args, 3, "DrawPlane")
    normal = _normal(a, b, "DrawPlane")
    if radius == 0:
        corners = [p + su * a / 2 + sv * b / 2 for su, sv in ((1, 1), (-1, 1), (-1, -1), (1, -1))]
        session.shape("polygon", "DrawPlane", vertices=corners, normal=normal)
    else:
        session.shape("disk", "DrawPlane", center=p, normal=normal, radius=radius)


def draw_box(session: Session, *args: Any) -> None:
    """DrawBox(P, A, B, w), DrawBox(P, A, B, C) or ten numbers (P, A, B, w): a box about P with edges A, B and
    w along A x B (or C); DrawBox(P, A, B, w, colours): a list of colours for its faces (``colors``)."""
    colours = None
    if len(args) == 5:
        colours = args[4]
        if not isinstance(colours, list) or not all(hasattr(c, "rgba") for c in colours):
            raise OperandError(f"DrawBox's fifth argument is a list of colours, got {describe(colours)}")
        args = args[:4]
    if len(args) == 10:
        p, a, b = _points(args[:9], 3, "DrawBox")
        third: Any = args[9]
    elif len(args) == 4:
        p, a, b = _points(args[:3], 3, "DrawBox")
        third = args[3]
    else:
        raise OperandError(f"DrawBox takes (P, A, B, width), (P, A, B, C) or 10 numbers, got {len(args)} arguments")
    if is_number(third):
        c = _normal(a, b, "DrawBox") * _positive(third, "DrawBox's width")
    else:
        c = euclidean(third, "DrawBox")
    if colours is None:
        session.shape("box", "DrawBox", center=p, axes=[a, b, c])
    else:
        session.shape(
            "box",
            "DrawBox",
            center=p,
            axes=[a, b, c],
            colors=[[min(max(float(v), 0.0), 1.0) for v in c.rgba()] for c in colours],
        )


def draw_triangle(session: Session, *args: Any) -> None:
    """DrawTriangle(A, B, C) or nine coordinates."""
    a, b, c = _points(args, 3, "DrawTriangle")
    session.shape("polygon", "DrawTriangle", vertices=[a, b, c])


def draw_sphere(session: Session, center: Any, radius: Any) -> None:
    """DrawSphere(P, r)."""
    session.shape(
        "sphere", "DrawSphere", center=euclidean(center, "DrawSphere"), radius=_positive(radius, "DrawSphere's radius")
    )


def draw_circle(session: Session, center: Any, normal: Any, radius: Any) -> None:
    """DrawCircle(P, N, r): the circle of radius r about P, normal to N."""
    n = euclidean(normal, "DrawCircle")
    size = float(np.linalg.norm(n))
    if size == 0:
        raise OperandError("DrawCircle needs a non-zero normal")
    session.shape(
        "circle",
        "DrawCircle",
        center=euclidean(center, "DrawCircle"),
        normal=n / size,
        radius=_positive(radius, "DrawCircle's radius"),
    )


def draw_cone(session: Session, base: Any, axis: Any, radius: Any) -> None:
    """DrawCone(P, D, r): the cone with its base of radius r about P and its apex at P + D."""
    session.shape(
        "cone",
        "DrawCone",
        base=euclidean(base, "DrawCone"),
        axis=euclidean(axis, "DrawCone"),
        radius=_positive(radius, "DrawCone's radius"),
    )


def draw_cylinder(session: Session, base: Any, axis: Any, radius: Any, *rest: Any) -> None:
    """DrawCylinder(P, D, r): the cylinder of radius r from P to P + D."""
    session.shape(
        "cylinder",
        "DrawCylinder",
        base=euclidean(base, "DrawCylinder"),
        axis=euclidean(axis, "DrawCylinder"),
        radius=_positive(radius, "DrawCylinder's radius"),
    )


#: CLUCalc draws arcs in steps of this many degrees
ARC_STEP = 5.0


def arc_points(center: np.ndarray, a: np.ndarray, b: np.ndarray, radius: float, short: bool) -> list[np.ndarray]:
    """The points of CLUDraw's arc: radius ``radius`` about ``center`` from the direction of a - center to that of
    b - center, the short way or (``short`` False) the long way round."""
    u, v = a - center, b - center
    nu, nv = float(np.linalg.norm(u)), float(np.linalg.norm(v))
    if nu == 0 or nv == 0:
        raise OperandError("an arc needs its two points apart from its centre")
    u, v = u / nu, v / nv
    angle = math.acos(max(-1.0, min(1.0, float(np.dot(u, v)))))
    if angle == 0:
        raise OperandError("an arc needs two different directions")
    n = np.cross(u, v)
    if np.linalg.norm(n) < 1e-12:  # opposite directions: any normal
        n = np.cross(u, [1.0, 0, 0]) if abs(u[0]) < 0.9 else np.cross(u, [0, 1.0, 0])
    n /= np.linalg.norm(n)
    w = np.cross(n, u)
    sweep = angle if short else angle - 2 * math.pi
    steps = max(1, int(abs(math.degrees(sweep)) / ARC_STEP + 0.5))
    return [center + radius * (math.cos(t) * u + math.sin(t) * w) for t in np.linspace(0.0, sweep, steps + 1)]


def _arc(args: tuple[Any, ...], name: str) -> tuple[np.ndarray, list[np.ndarray]]:
    p, a, b = (euclidean(x, name) for x in args[:3])
    radius = _positive(args[3], f"{name}'s radius")
    short = True if len(args) < 5 else number(args[4], f"{name}'s short") != 0
    return p, arc_points(p, a, b, radius, short)


def draw_arc(session: Session, *args: Any) -> None:
    """DrawArc(P, A, B, r[, short])."""
    _, points = _arc(args, "DrawArc")
    session.shape("polyline", "DrawArc", vertices=points, closed=False)


def draw_disk(session: Session, *args: Any) -> None:
    """DrawDisk(P, A, B, r[, short]): the sector of DrawArc, filled."""
    p, points = _arc(args, "DrawDisk")
    session.shape("polygon", "DrawDisk", vertices=[p, *points])


def draw_ellipse(session: Session, center: Any, a: Any, b: Any) -> None:
    """DrawEllipse(C, A, B): the closed curve C + cos t A + sin t B."""
    c, u, v = (euclidean(x, "DrawEllipse") for x in (center, a, b))
    if np.linalg.norm(np.cross(u, v)) == 0:
        raise OperandError("DrawEllipse needs two axes that are not parallel")
    steps = int(360 / ARC_STEP)
    points = [c + math.cos(t) * u + math.sin(t) * v for t in np.linspace(0, 2 * math.pi, steps, endpoint=False)]
    session.shape("polyline", "DrawEllipse", vertices=points, closed=True)


def _flag(value: Any, what: str) -> bool:
    """A true/false argument (CLUCalc's counters: not 0 is true)."""
    return number(value, what) != 0


def _vertex(value: Any, what: str) -> np.ndarray:
    """A vertex of a vertex list: a point of any space (cast as CLUCalc casts to E3); a number, as in CLUCalc's
    DrawPointList and DrawPointSurface, is the origin."""
    if is_number(value) or (isinstance(value, MultiVector) and not value.grades - {0}):
        return np.zeros(3)
    return euclidean(value, what)


def _vertex_colours(colours: Any, count: int, name: str) -> list[list[float]] | None:
    """A colour per vertex (RGBA clamped to [0, 1], as OpenGL takes them) from a list of colours, its first
    ``count`` (CLUCalc reads the k-th colour for the k-th point: a longer list is fine); None for any other value
    (CLUCalc ignores an optional colour argument that is no list)."""
    if not isinstance(colours, list):
        return None
    if len(colours) < count:
        raise OperandError(f"{name} needs a colour per point: {count} points, {len(colours)} colours")
    rgba = []
    for k, colour in enumerate(colours[:count], 1):
        if not isinstance(colour, Colour):
            raise OperandError(f"{name}'s colour {k} is no colour: {describe(colour)}")
        rgba.append([min(max(float(c), 0.0), 1.0) for c in colour.rgba()])
    return rgba


def _vertex_list(session: Session, kind: str, name: str, draw: bool, **parameters: Any) -> Shape:
    """A CLUCalc vertex list: the :class:`~cgalab.clu.scene.Shape` the script keeps (``:`` draws it in the
    colour and frame then), drawn now where ``draw`` holds (the colour and frame now)."""
    if draw:
        session.shape(kind, name, **parameters)
    return Shape(kind, parameters)


def draw_point_list(
    session: Session, points: Any, colours: Any = None, draw: Any = 1.0, negate: Any = 0.0, normals: Any = None
) -> Shape:
    """DrawPointList(L[, colours[, draw[, negate normals[, normals]]]]): the points of L joined in order (CLUCalc
    draws a line strip: OGLMVFilterBase::DrawPointList), a colour per point from a list of colours; the vertex
    list is the value (``:`` draws it again), drawn now unless ``draw`` is 0. The normals (only lighting reads
    them) are checked, not passed on."""
    if not isinstance(points, list):
        raise OperandError(f"DrawPointList needs a list of points, got {describe(points)}")
    if len(points) > 1_000_000:
        raise OperandError("DrawPointList: more than 10^6 points")
    vertices = [_vertex(p, "DrawPointList") for p in points]
    if normals is not None:
        if not isinstance(normals, list) or len(normals) != len(points):
            raise OperandError("DrawPointList's normals are a list of one normal per point")
        for n in normals:
            euclidean(n, "DrawPointList's normal")
    parameters: dict[str, Any] = {"vertices": vertices, "closed": False}
    rgba = _vertex_colours(colours, len(points), "DrawPointList")
    if rgba is not None:
        parameters["colors"] = rgba
    _flag(negate, "DrawPointList's negate")
    return _vertex_list(session, "polyline", "DrawPointList", _flag(draw, "DrawPointList's draw"), **parameters)


def _grid_normals(vertices: np.ndarray, rows: int, cols: int) -> np.ndarray:
    """CLUCalc's normals of a point surface without given ones (OGLMVFilterBase::DrawPointSurface): at each
    point, (P(right) - P(left))/2 x (P(up) - P(down))/2 of its neighbours along the row and the column (the point
    itself at an edge), normalised (zero where the two differences are parallel)."""
    grid = vertices.reshape(rows, cols, 3)
    left = np.concatenate([grid[:, :1], grid[:, :-1]], axis=1)
    right = np.concatenate([grid[:, 1:], grid[:, -1:]], axis=1)
    down = np.concatenate([grid[:1], grid[:-1]], axis=0)
    up = np.concatenate([grid[1:], grid[-1:]], axis=0)
    n = np.cross(0.5 * (right - left), 0.5 * (up - down)).reshape(-1, 3)
    size = np.linalg.norm(n, axis=1, keepdims=True)
    return np.divide(n, size, out=np.zeros_like(n), where=size > 0)


def point_surface(
    session: Session,
    cols: int,
    rows: int,
    vertices: list[np.ndarray],
    normals: list[np.ndarray] | None,
    colours: list[list[float]] | None,
    negate: bool,
    scale: float,
    draw: bool,
) -> HeldList:
    """CLUCalc's point surface (DrawPointSurface, and Plot over two ranges): ``rows`` rows of ``cols`` vertices
    (row by row) as a ``point_surface`` vertex list with a unit normal per vertex (the given ones, else
    :func:`_grid_normals`; negated where ``negate``), and where ``scale`` is not 0 a second one, ``segments``
    from each vertex along scale times its normal (CLUCalc's NormalLines): the list of them."""
    points = np.array(vertices, dtype=float).reshape(-1, 3)
    if normals is not None:
        n = np.array(normals, dtype=float).reshape(-1, 3)
        size = np.linalg.norm(n, axis=1, keepdims=True)
        n = np.divide(n, size, out=np.zeros_like(n), where=size > 0)
    else:
        n = _grid_normals(points, rows, cols)
    n = -n if negate else n
    surface: dict[str, Any] = {"rows": float(rows), "cols": float(cols), "vertices": list(points), "normals": list(n)}
    if colours is not None:
        surface["colors"] = colours
    shapes = [_vertex_list(session, "point_surface", "DrawPointSurface", draw, **surface)]
    if scale != 0:
        ends = points + scale * n
        pairs = [v for pair in zip(points, ends) for v in pair]
        shapes.append(_vertex_list(session, "segments", "DrawPointSurface", draw, vertices=pairs))
    return HeldList(shapes)


def _point_list(values: Any, count: int, what: str) -> list[np.ndarray]:
    if not isinstance(values, list) or len(values) != count:
        raise OperandError(f"{what} are a list of {count} points (one per point of the surface)")
    return [_vertex(v, what) for v in values]


def draw_point_surface(session: Session, cols: Any, rows: Any, points: Any, *rest: Any) -> HeldList:
    """DrawPointSurface(cols, rows, L[, colours[, draw[, negate[, normals[, scale[, texture]]]]]]): the surface
    through the points of L, ``rows`` rows of ``cols`` points one row after the other, a colour per point from
    a list of colours, its normals (given, else CLUCalc's from the neighbouring points; ``negate`` 1 turns them),
    drawn now unless ``draw`` is 0; with a ``scale`` not 0 also the normal lines, ``scale`` long. The value is
    the list of its vertex lists, [surface] or [surface, normal lines] (CLUCalc's; ``:`` draws them). Texture
    coordinates are checked, not passed on (the scene has no textures on surfaces yet)."""
    if len(rest) > 6:
        raise OperandError("DrawPointSurface takes 3 to 9 arguments")
    colours, draw, negate, normals, scale, texture = [*rest] + [None] * (6 - len(rest))
    c = integer(cols, "DrawPointSurface's columns", 2, builtins_session.MAX_ENTRIES)
    r = integer(rows, "DrawPointSurface's rows", 2, builtins_session.MAX_ENTRIES)
    if not isinstance(points, list):
        raise OperandError(f"DrawPointSurface needs a list of points, got {describe(points)}")
    if len(points) != r * c:
        raise OperandError(f"DrawPointSurface: {len(points)} points do not fill {r} rows of {c}")
    if len(points) > 1_000_000:
        raise OperandError("DrawPointSurface: more than 10^6 points")
    vertices = [_vertex(p, f"DrawPointSurface's point {k}") for k, p in enumerate(points, 1)]
    given = _point_list(normals, len(points), "DrawPointSurface's normals") if isinstance(normals, list) else None
    if isinstance(texture, list):
        _point_list(texture, len(points), "DrawPointSurface's texture coordinates")
    length = float(number(scale, "DrawPointSurface's normal length")) if scale is not None else 0.0
    return point_surface(
        session,
        c,
        r,
        vertices,
        given,
        _vertex_colours(colours, len(points), "DrawPointSurface"),
        negate is not None and _flag(negate, "DrawPointSurface's negate"),
        length,
        draw is None or _flag(draw, "DrawPointSurface's draw"),
    )


def draw_point_grid(session: Session, cols: Any, rows: Any, points: Any, *rest: Any) -> Shape:
    """DrawPointGrid(cols, rows, L[, colours[, draw[, negate[, normals]]]]): the grid lines through ``rows`` rows
    of ``cols`` points of L (one row after the other): each point joined to the next in its row and to the one
    below it in the next row (CLUCalc's GL_LINES of OGLMVFilterBase::DrawPointGrid), as ``segments``, a colour
    per point from a list of colours; the vertex list is the value, drawn now unless ``draw`` is 0 (the normals
    only light it: checked, not passed on)."""
    if len(rest) > 4:
        raise OperandError("DrawPointGrid takes 3 to 7 arguments")
    colours, draw, negate, normals = [*rest] + [None] * (4 - len(rest))
    c = integer(cols, "DrawPointGrid's columns", 1, builtins_session.MAX_ENTRIES)
    r = integer(rows, "DrawPointGrid's rows", 1, builtins_session.MAX_ENTRIES)
    if not isinstance(points, list) or len(points) != r * c:
        raise OperandError(
            f"DrawPointGrid needs a list of {r} rows of {c} points, got {describe(points)}"
            + (f" of {len(points)}" if isinstance(points, list) else "")
        )
    if len(points) > 1_000_000:
        raise OperandError("DrawPointGrid: more than 10^6 points")
    vertices = [_vertex(p, f"DrawPointGrid's point {k}") for k, p in enumerate(points, 1)]
    if normals is not None:
        _point_list(normals, len(points), "DrawPointGrid's normals")
    if negate is not None:
        _flag(negate, "DrawPointGrid's negate")
    rgba = _vertex_colours(colours, len(points), "DrawPointGrid")
    ends = [(k, k + 1) for k in range(r * c) if k % c + 1 < c] + [(k, k + c) for k in range(r * c - c)]
    ends.sort()
    parameters: dict[str, Any] = {"vertices": [vertices[k] for pair in ends for k in pair]}
    if rgba is not None:
        parameters["colors"] = [rgba[k] for pair in ends for k in pair]
    return _vertex_list(
        session, "segments", "DrawPointGrid", draw is None or _flag(draw, "DrawPointGrid's draw"), **parameters
    )


def plot_surface(session: Session, samples: list[list[Any]], scale: float) -> HeldList:
    """Plot's surface (CodeBase's PlotFunc over two ranges): ``samples[i][j]`` the value at the i-th value of
    the first range and the j-th of the second, a point or CLUCalc's function list ``[point, normal or colour,
    normal or colour]`` (a number in place of a normal or colour: none); the point surface of them, not drawn,
    with the first range along each row (CLUCalc's order), normal lines ``scale`` long where it is not 0."""
    cols, rows = len(samples), len(samples[0])
    ordered = [samples[i][j] for j in range(rows) for i in range(cols)]
    points, normals, colours = [], [], []
    for k, sample in enumerate(ordered, 1):
        parts = list(sample) if isinstance(sample, list) else [sample]
        if not parts or len(parts) > 4:
            raise OperandError(f"Plot's function list at step {k} needs 1 to 4 entries")
        if not isinstance(parts[0], MultiVector):
            raise OperandError(f"Plot's value at step {k} is not a multivector: {describe(parts[0])}")
        points.append(_vertex(parts[0], f"Plot's value at step {k}"))
        for extra in parts[1:3]:
            if isinstance(extra, MultiVector):
                normals.append(euclidean(extra, f"Plot's normal at step {k}"))
            elif isinstance(extra, Colour):
                colours.append(extra)
            elif not is_number(extra):
                raise OperandError(
                    f"Plot's function list at step {k}: expected a colour or a normal, got {describe(extra)}"
                )
    count = len(points)
    if normals and len(normals) != count or colours and len(colours) != count:
        raise OperandError("Plot's function list gives a normal or a colour at some steps and not at others")
    return point_surface(
        session,
        cols,
        rows,
        points,
        normals or None,
        _vertex_colours(colours, count, "Plot") if colours else None,
        False,
        scale,
        False,
    )


def _text_arguments(args: tuple[Any, ...], name: str) -> tuple[np.ndarray, Any, tuple[Any, ...]]:
    if len(args) >= 4 and all(is_number(a) for a in args[:3]):
        return np.array([float(number(a, name)) for a in args[:3]]), args[3], args[4:]
    if len(args) >= 2:
        return euclidean(args[0], name), args[1], args[2:]
    raise OperandError(f"{name} takes (P, text) or (x, y, z, text)")


def _text(value: Any) -> str:
    from cgalab.clu.values import as_text

    return value if isinstance(value, str) else as_text(value)


def draw_text(session: Session, *args: Any) -> None:
    """DrawText(P, text) or DrawText(x, y, z, text)."""
    position, text, _ = _text_arguments(args, "DrawText")
    session.shape(
        "text", "DrawText", position=position, text=_text(text)[:10_000], latex=False, align=[0.0, 0.0], scale=1.0
    )


def draw_latex(session: Session, *args: Any) -> None:
    """DrawLatex(P, latex[, name]) or DrawLatex(x, y, z, latex[, name]): a text entry marked latex, at the
    alignment and size SetLatexAlign and SetLatexMagStep set."""
    position, text, rest = _text_arguments(args, "DrawLatex")
    name = rest[0] if rest and isinstance(rest[0], str) else "DrawLatex"
    session.shape(
        "text",
        name,
        position=position,
        text=_text(text)[:10_000],
        latex=True,
        align=list(session.latex_align),
        scale=session.latex_scale,
    )


def set_latex_align(session: Session, horizontal: Any, vertical: Any) -> None:
    """SetLatexAlign(h, v): 0 .. 1, where the text's box sits on its position (0, 0: its lower left)."""
    session.latex_align = (float(number(horizontal, "SetLatexAlign")), float(number(vertical, "SetLatexAlign")))


def set_latex_mag_step(session: Session, step: Any) -> None:
    """SetLatexMagStep(s): LaTeX's magnification step (the text's scale is 1.2^(s - 6), 1 at CLUCalc's default 6)."""
    s = float(number(step, "SetLatexMagStep"))
    if not -20 <= s <= 40:
        raise OperandError(f"SetLatexMagStep takes a step of -20 .. 40, got {s:g}")
    session.latex_scale = 1.2 ** (s - 6)


# ------------------------------------------------------------------------------------------------ frames
def _rotation(rotor: Any, name: str) -> np.ndarray:
    """The 3x3 matrix of the rotation R X ~R of an E3 rotor (or a P3/N3 rotor's Euclidean part)."""
    if not isinstance(rotor, MultiVector):
        raise OperandError(f"{name} needs a rotor, got {describe(rotor)}")

    def coefficient(n: str) -> float:
        return float(rotor[n]) if n in rotor.type.names else 0.0

    r = G3.from_rows(
        [coefficient("1"), coefficient("e1^e2"), coefficient("e1^e3"), coefficient("e2^e3")],
        ["1", "e1^e2", "e1^e3", "e2^e3"],
    )
    size = float((r * r.reverse()).scalar())
    if size <= 0:
        raise OperandError(f"{name} needs a rotor (R ~R > 0)")
    r = r / math.sqrt(size)
    columns = []
    for e in (G3.e1, G3.e2, G3.e3):
        image = r * e * r.reverse()
        columns.append([float(image[n]) if n in image.type.names else 0.0 for n in ("e1", "e2", "e3")])
    return np.array(columns).T


def translate_frame(session: Session, *args: Any) -> None:
    """TranslateFrame(x, y, z) or TranslateFrame(V)."""
    (shift,) = _points(args, 1, "TranslateFrame")
    step = np.eye(4)
    step[:3, 3] = shift
    session.set_state(frame=session.frame() @ step)


def rotate_frame(session: Session, rotor: Any) -> None:
    """RotateFrame(R): what is drawn next is turned as R X ~R turns it (about the frame's origin)."""
    step = np.eye(4)
    step[:3, :3] = _rotation(rotor, "RotateFrame")
    session.set_state(frame=session.frame() @ step)


def push_frame(session: Session) -> None:
    """PushFrame(): saves the frame."""
    session.push()


def pop_frame(session: Session) -> None:
    """PopFrame(): restores the frame PushFrame saved."""
    session.pop()


def set_point_size(session: Session, size: Any) -> None:
    """SetPointSize(s) for what is drawn next."""
    session.set_state(point_size=_positive(size, "SetPointSize"))


def set_line_width(session: Session, width: Any) -> None:
    """SetLineWidth(w) for what is drawn next."""
    session.set_state(line_width=_positive(width, "SetLineWidth"))


def get_point_size(session: Session) -> float:
    """GetPointSize(): the last SetPointSize, else 1."""
    value = session.current_state().get("point_size")
    return float(value) if value is not None else 1.0


def get_line_width(session: Session) -> float:
    """GetLineWidth(): the last SetLineWidth, else 1."""
    value = session.current_state().get("line_width")
    return float(value) if value is not None else 1.0


def start_overlay(session: Session) -> None:
    """StartOverlay(): what is drawn until EndOverlay() is in screen coordinates (0 .. 100), marked overlay."""
    session.set_state(overlay=True)


def end_overlay(session: Session) -> None:
    """EndOverlay()."""
    session.set_state(overlay=False)


def recorded(name: str) -> Any:
    """A rendering setting: accepted, recorded for the viewer (a setting entry), no value."""

    def record(session: Session, *args: Any) -> None:
        session.record(name, *args)
        return None

    record.__doc__ = f"{name}(...): recorded as a setting entry for the viewer; nothing is drawn here."
    return record


def recorded_flag(name: str) -> Any:
    """A setting that takes a number (Enable... (0 or 1), Set...Prec): checked, recorded, no value."""

    def record(session: Session, *args: Any) -> None:
        for a in args:
            scalar(a, f"{name}'s argument")
        session.record(name, *args)
        return None

    record.__doc__ = f"{name}(...): recorded as a setting entry for the viewer; nothing is drawn here."
    return record


#: the settings recorded for the viewer (see the module); any number of arguments (their forms vary in CLUCalc)
SETTINGS: dict[str, range] = {
    name: range(0, 17)
    for name in (
        "SetFrameOrigin",
        "SetFrameRotor",
        "AddFrameOrigin",
        "AddFrameRotor",
        "TranslateView",
        "RotateView",
        "SetViewAngle",
        "StartView",
        "EndView",
        "SetAmbientLight",
        "EnableLight",
        "EnableLightFixed",
        "SetLightPos",
        "SetLightAmbientCol",
        "SetLightDiffuseCol",
        "SetLightSpecularCol",
        "SetLightAttenuation",
        "SetLightSpotDir",
        "SetLightSpotExp",
        "SetLightSpotCutOff",
        "ResetLight",
        "SetTexture",
        "SetTextureRepeat",
        "EnableAbsTexCoords",
        "EnableSmoothLine",
        "EnableSmoothPoint",
        "EnableSmoothPolygon",
        "EnableFog",
        "SetFogColor",
        "SetFogDensity",
        "SetArrowShape",
        "EnableRenderLatex",
        "SetTextSize",
        "SetTextPrec",
        "SetEvalPrec",
        "SetVisPrec",
        "SetVisWinSize",
        "SetInfoText",
        "SetInfoWidth",
        "SetAnimateTimeStep",
        "EnableAnimate",
        "SetPlotMode",
        "SetImgTransparentColor",
        "EnableImgTransparency",
    )
}


def draw_circle_surface(session: Session, circles: Any, colours: Any = None, draw: Any = 1.0) -> Shape:
    """DrawCircleSurface(L[, colours[, draw]]): the surface through the N3 circles of L in their order (a tube or
    a cone's side: a ``circle_surface`` entry of each circle's ``centers``, ``normals`` and ``radii``, a colour
    per circle from a list of colours). A circle is read as the current representation (IPNS/OPNS) says, else
    the other. The vertex list is the value (CLUCalc's; ``:`` draws it), drawn now unless ``draw`` is 0."""
    from cgalab import cga
    from cgalab.algebra import CGA

    if not isinstance(circles, list) or len(circles) < 2:
        raise OperandError(f"DrawCircleSurface needs a list of at least two circles, got {describe(circles)}")
    if len(circles) > 100_000:
        raise OperandError("DrawCircleSurface: more than 10^5 circles")
    first = "standard" if getattr(session.interpreter, "representation", "IPNS") == "IPNS" else "direct"
    readings = (first, "direct" if first == "standard" else "standard")
    centers, normals, radii = [], [], []
    for k, circle in enumerate(circles, 1):
        if not isinstance(circle, MultiVector) or circle.algebra is not CGA or circle.batch_shape != ():
            raise OperandError(f"DrawCircleSurface's entry {k} is no N3 circle: {describe(circle)}")
        for reading in readings:
            found = cga.classify(circle, reading)
            if found.kind == "circle" and bool(found.real):
                break
        else:
            raise OperandError(f"DrawCircleSurface's entry {k} is no real circle")
        centers.append(np.asarray(found.center, dtype=float))
        normals.append(np.asarray(found.normal, dtype=float))
        radii.append(float(found.radius))
    parameters: dict[str, Any] = {"centers": centers, "normals": normals, "radii": radii}
    rgba = _vertex_colours(colours, len(circles), "DrawCircleSurface")
    if rgba is not None:
        parameters["colors"] = rgba
    return _vertex_list(
        session, "circle_surface", "DrawCircleSurface", _flag(draw, "DrawCircleSurface's draw"), **parameters
    )


def offset(session: Session, x: Any, place: Any, size: Any = None) -> None:
    """Offset(X, P[, s]): draws the line X as the segment from P along X's direction, s long (CLUCalc's default:
    the line's own length, here 1), or the plane X as a square of side s (1) about P in X's plane; X of N3 (read
    as the representation in effect) or P3."""
    from cgalab import cga
    from cgalab.algebra import CGA, P3
    from cgalab.clu.scene import _p3

    if not isinstance(x, MultiVector) or x.batch_shape != () or x.algebra not in (CGA, P3):
        raise OperandError(f"Offset needs a line or plane of N3 or P3, got {describe(x)}")
    p = euclidean(place, "Offset")
    length = 1.0 if size is None else _positive(size, "Offset's length")
    if x.algebra is CGA:
        reading = "standard" if getattr(session.interpreter, "representation", "IPNS") == "IPNS" else "direct"
        found = cga.classify(x, reading)
        kind, direction, normal = str(found.kind), found.direction, found.normal
    else:
        entries = _p3(x)
        kind = entries[0][0] if entries else "none"
        direction = entries[0][1].get("direction") if entries else None
        normal = entries[0][1].get("normal") if entries else None
    if kind == "line":
        d = np.asarray(direction, dtype=float)
        session.shape("segment", "Offset", start=p, end=p + length * d / np.linalg.norm(d))
    elif kind == "plane":
        u, v = _basis(np.asarray(normal, dtype=float))
        corners = [p + length / 2 * (su * u + sv * v) for su, sv in ((1, 1), (-1, 1), (-1, -1), (1, -1))]
        session.shape("polygon", "Offset", vertices=corners, normal=np.asarray(normal, dtype=float))
    else:
        raise OperandError(f"Offset draws lines and planes, got a {kind}")


def _basis(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    from cgalab.clu.scene import _plane_basis

    return _plane_basis(normal / np.linalg.norm(normal))
