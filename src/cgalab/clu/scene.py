"""The scene a script draws: an ordered list of drawables, the JSON that the viewer consumes.

Each ``:`` statement whose value is a geometric entity adds one drawable, a dict::

    {"kind": "sphere", "name": "s1", "line": 3, "color": [1, 0, 0, 1], "real": true,
     "representation": "IPNS", "style": "SOLID", "imaginary": "SHOW",
     "center": [0, 0, 0], "radius": 1.0, ...}

``kind`` is one of :data:`cgalab.cga.KINDS` (never "none": non-geometric values are not drawn), ``name`` the
variable assigned (or the expression's text where there is none), ``line`` the script line, ``color`` RGBA in
[0, 1] (CLUCalc's colours with alpha beyond [0, 1], ``Alpha`` alone, are clamped), ``real`` False for imaginary
rounds, ``representation`` how the value was read ("IPNS": standard form, "OPNS": direct form, CLUCalc's
``:IPNS;``/``:OPNS;``), ``style`` "SOLID" or "WIRE", ``imaginary`` "SHOW" or "HIDE". The kind's parameters follow
with :class:`cgalab.cga.Classification`'s names and meanings: ``center``, ``radius``, ``radius_squared``,
``normal``, ``distance``, ``direction``, ``moment``, ``support``, ``points`` (lists of numbers; only those that
apply).

Values of the other algebras draw as CLUCalc's E3 and P3 filters draw them (always as OPNS, CLUCalc's default for
them): an E3 (G3) vector as a line from the origin with a point at its tip (``E3_DRAW_VEC_AS_LINE``, the default),
an ``arrow`` or a ``point`` (``E3_DRAW_VEC_AS_ARROW``/``_POINT``); an E3 bivector as a ``disk`` of area |B| about
the origin in its plane (``E3_DRAW_PLANE_AS_DISK``, the default) or a square ``polygon`` of that area
(``E3_DRAW_PLANE_AS_RECT``); a trivector as a cube (``box``) of volume |I|; a rotor (grades 0 and 2) as a
``rotor`` (its ``axis`` and ``angle``). A P3 vector is a ``point`` (e4 != 0) or a ``direction``, a bivector a
``line``, a trivector a ``plane``, with the parameters an N3 entity of that kind has. A C2 (conic space) value
draws in the plane z = 0 as CLUCalc's C2 filter reads it (:mod:`cgalab.clu.conics`; OPNS until the script says
``:IPNS``, which a :class:`State` with ``representation`` records): a ``point``, the ``point`` entries of an
intersection, a ``line`` (two for a pair of lines) or the conic sampled as ``polyline`` entries (an ellipse
closed, each branch of a hyperbola and a parabola open); an imaginary ellipse or pair of parallel lines carries
``real`` false.

The drawing built-ins (:mod:`cgalab.clu.builtins_draw`) add shapes of further kinds: ``segment`` (``start``,
``end``), ``arrow`` (``start``, ``end``), ``polygon`` (``vertices``, filled: DrawPlane, DrawTriangle),
``polyline`` (``vertices``, ``closed``: DrawArc, DrawEllipse, DrawPointList), ``disk``
(``center``, ``normal``, ``radius``), ``box`` (``center``, ``axes``: three edge vectors), ``cone`` (``base``,
``axis``: base to apex, ``radius``), ``cylinder`` (``base``, ``axis``, ``radius``), ``text`` (``position``,
``text``, ``latex``, ``align``, ``scale``), ``image`` (``position``, ``width``, ``height``, ``align``, ``scale``,
``data``: a PNG data URL), ``circle_surface`` (``centers``, ``normals``, ``radii``: the surface through those
circles, DrawCircleSurface), ``point_surface`` (``rows``, ``cols``, ``vertices``: rows x cols points, one row
after the other, ``normals``: a unit normal per point; CLUCalc joins each row to the next with a triangle strip:
DrawPointSurface, Plot over two ranges), ``segments`` (``vertices``: pairs, each a line from the first to the
second: a point surface's normal lines, DrawPointGrid's grid lines) and ``setting`` entries (``setting``,
``arguments``): a rendering setting the script made (lights, textures, the view), the last call of each (of each
light), at the end of the scene, for the viewer to apply or ignore.

The draws list of a run is a log in the script's order: besides the values drawn it holds :class:`Shape` (what a
drawing built-in drew), :class:`State` (a change of the drawing frame, point size, line width or draw mode, from
then on) and :class:`Setting`. Every position is mapped by the frame in effect when it was drawn (CLUCalc's
PushFrame/TranslateFrame/RotateFrame, a rigid motion): N3 values are transformed by its motor before they are
classified. Entries drawn after ``SetPointSize``/``SetLineWidth``/``:DRAW_POINT_AS_SPHERE;`` carry
``point_size``, ``line_width``, ``point_as``.

A ``polyline`` (DrawPointList), ``segments``, ``circle_surface`` or ``point_surface`` may carry ``colors``, an
RGBA colour per vertex (per circle), which it is drawn in instead of ``color`` (CLUCalc blends between them).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from cgalab import cga
from cgalab.algebra import C2, CGA, G3, P3, MultiVector
from cgalab.clu import conics
from cgalab.clu.limits import Budget
from cgalab.errors import CGAError

PARAMETERS = ("center", "radius", "radius_squared", "normal", "distance", "direction", "moment", "support", "points")

#: the fields of an entry that are positions, lists of positions, and directions (what a frame maps)
POSITIONS = ("center", "support", "start", "end", "base", "position")
POSITION_LISTS = ("points", "vertices", "centers")
DIRECTIONS = ("normal", "direction", "axis")
DIRECTION_LISTS = ("axes", "normals")


def _plain(value: Any) -> Any:
    array = np.asarray(value, dtype=float)
    if array.ndim == 0:
        number = float(array)
        return number if math.isfinite(number) else None
    return [_plain(v) for v in array]


@dataclass(frozen=True)
class Draw:
    """A value a ``:`` statement drew, with how: classified when the run ends (:func:`drawables`)."""

    value: Any
    name: str
    line: int
    colour: list[float]
    representation: str
    style: str
    imaginary: str


IDENTITY = np.eye(4)


@dataclass(frozen=True, eq=False)
class State:
    """A change of the drawing state in the draws log: the ``changes`` apply to what is drawn after it. Keys:
    ``frame`` (a 4x4 rigid motion, local to world), ``point_size``, ``line_width``, ``point_as`` ("dot",
    "sphere"), ``e3_vector`` ("line", "arrow", "point"), ``e3_plane`` ("disk", "rect"), ``representation``
    ("IPNS", "OPNS": the script's last ``:IPNS``/``:OPNS``, which C2 values are read in)."""

    changes: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class DrawMode:
    """A drawing mode value (``E3_DRAW_VEC_AS_POINT``, ``DRAW_POINT_AS_SPHERE`` ...): drawn with ``:``, it changes
    the state from then on as a :class:`State` does (not a :class:`cgalab.clu.values.Mode`, whose names the
    interpreter reads itself)."""

    name: str
    key: str
    setting: str

    def __repr__(self) -> str:
        return self.name


@dataclass(frozen=True, eq=False)
class Shape:
    """What a drawing built-in drew: an entry of ``kind`` with ``parameters`` (positions in the frame then).

    It is also the value of CLUCalc's vertex lists (DrawPointList, DrawCircleSurface, DrawPointSurface give them):
    drawn with ``:``, the entry in the colour and frame of that ``:``."""

    kind: str
    parameters: dict[str, Any]

    def __repr__(self) -> str:
        count = len(self.parameters.get("vertices", self.parameters.get("centers", ())))
        return f"VertexList({self.kind}, {count} vertices)"


@dataclass(frozen=True)
class Setting:
    """A rendering setting the script made (``SetAmbientLight(...)``, ``SetTexture(...)``, ``SetFrameOrigin``)."""

    name: str
    arguments: tuple[Any, ...]


#: a group of draws of one blade set this large is classified as one batch (a loop drawing 1,000 spheres)
BATCH_FROM = 8

_DEFAULT_STATE: dict[str, Any] = {
    "frame": IDENTITY,
    "point_size": None,
    "line_width": None,
    "point_as": None,
    "e3_vector": "line",
    "e3_plane": "disk",
    "overlay": False,
    "image_position": (0.0, 0.0, 0.0),
    "image_align": (0.0, 0.0),
    "image_scale": 1.0,
}


@dataclass(frozen=True, eq=False)
class Image:
    """An image a script read (``ReadImg``): its file name, size in pixels and a PNG data URL. Drawn with ``:``
    or ``DrawImg``, an ``image`` entry at the image position, alignment and scale then in effect."""

    name: str
    width: int
    height: int
    data: str

    def __repr__(self) -> str:
        return f"Image({self.name!r}, {self.width} x {self.height})"


def drawable(draw: Draw) -> dict[str, Any] | None:
    """The scene entry of a drawn value, or None when it has no geometric meaning (a number, a non-blade)."""
    entries = drawables([draw])
    return entries[0] if entries else None


def drawables(draws: list[Draw], budget: Budget | None = None) -> list[dict[str, Any]]:
    """The scene entries of a run's draws, in order; draws of one blade set and representation are classified
    together, in one batched call, where there are many. ``budget`` (the run's
    :class:`~cgalab.clu.limits.Budget`) is paced per draw: classifying is part of the run's time."""
    pace = budget.pace if budget is not None else (lambda line=0, column=0, amount=1: None)
    entries: list[list[dict[str, Any]]] = [[] for _ in draws]
    groups: dict[tuple[Any, str], list[int]] = {}
    values: dict[int, MultiVector] = {}  # the N3 values to classify, in world coordinates
    states: list[dict[str, Any]] = [_DEFAULT_STATE] * len(draws)
    settings: dict[str, tuple[Draw, Setting]] = {}
    sent: set[str] = set()  # the images whose data an entry carries already
    state = _DEFAULT_STATE
    for k, draw in enumerate(draws):
        value = draw.value
        if isinstance(value, State):
            state = {**state, **value.changes}
            continue
        if isinstance(value, DrawMode):
            state = {**state, value.key: value.setting}
            continue
        if isinstance(value, Setting):
            key = value.name
            if value.name.startswith(("SetLight", "EnableLight")) and value.arguments:
                key = f"{value.name}({value.arguments[0]})"  # one per light
            settings.pop(key, None)
            settings[key] = (draw, value)
            continue
        states[k] = state
        pace(draw.line, 1)
        if isinstance(value, Shape):
            entries[k] = [_shape_entry(draw, value.kind, value.parameters)]
        elif isinstance(value, Image):
            entries[k] = [_shape_entry(draw, "image", _image(value, state, value.name not in sent))]
            sent.add(value.name)
        elif isinstance(value, MultiVector) and value.batch_shape == ():
            if value.algebra is CGA:
                if state["frame"] is not IDENTITY:
                    value = cga.apply(cga.from_matrix4(state["frame"]), value)
                values[k] = value
                groups.setdefault((value.type, _reading(draw)), []).append(k)
            elif value.algebra is G3:
                entries[k] = [_shape_entry(draw, kind, parameters) for kind, parameters in _e3(value, state)]
            elif value.algebra is P3:
                entries[k] = [_shape_entry(draw, kind, parameters) for kind, parameters in _p3(value)]
            elif value.algebra is C2:
                conic = conics.read(value, state.get("representation", conics.DEFAULT_REPRESENTATION))
                entries[k] = [_shape_entry(draw, kind, parameters) for kind, parameters in conics.shapes(conic)]
    for (blades, reading), members in groups.items():
        pace(draws[members[0]].line, 1, len(members))
        found = None
        if len(members) >= BATCH_FROM:
            batch = CGA.from_rows(np.stack([values[k].values for k in members], axis=-1), blades)
            try:
                found = cga.classify(batch, reading)
            except CGAError:  # entries whose grades differ beyond rounding: one at a time
                found = None
        for position, k in enumerate(members):
            pace(draws[k].line, 1)
            if found is not None:
                entry = _entry(draws[k], found, position)
            else:
                entry = _entry(draws[k], cga.classify(values[k], reading), None)
            entries[k] = [entry] if entry is not None else []
    scene = []
    for k, group in enumerate(entries):
        for entry in group:
            if (
                entry["kind"]
                not in (
                    "point",
                    "sphere",
                    "plane",
                    "circle",
                    "line",
                    "point_pair",
                    "flat_point",
                    "tangent",
                    "direction",
                )
                or k not in values
            ):
                entry = _mapped(entry, states[k]["frame"])  # (N3 values were mapped before classifying)
            scene.append(_styled(entry, states[k]))
    for draw, setting in settings.values():
        scene.append(
            {**_common(draw), "kind": "setting", "setting": setting.name, "arguments": list(setting.arguments)}
        )
    return scene


def _reading(draw: Draw) -> str:
    return "standard" if draw.representation == "IPNS" else "direct"


def _colour(colour: list[float]) -> list[float]:
    """RGBA clamped to [0, 1] (CLUCalc's Alpha colours have a negative alpha: they are added to a colour)."""
    return [min(max(float(c), 0.0), 1.0) if math.isfinite(float(c)) else 1.0 for c in colour]


def _common(draw: Draw) -> dict[str, Any]:
    return {
        "name": draw.name,
        "line": draw.line,
        "color": _colour(draw.colour),
        "real": True,
        "representation": draw.representation,
        "style": draw.style,
        "imaginary": draw.imaginary,
    }


def _shape_entry(draw: Draw, kind: str, parameters: dict[str, Any]) -> dict[str, Any]:
    entry: dict[str, Any] = {"kind": kind, **_common(draw)}
    for key, value in parameters.items():
        entry[key] = value if isinstance(value, (str, bool)) or value is None else _plain(value)
    return entry


def _styled(entry: dict[str, Any], state: dict[str, Any]) -> dict[str, Any]:
    for key in ("point_size", "line_width", "point_as"):
        if state[key] is not None:
            entry[key] = state[key]
    if state["overlay"]:
        entry["overlay"] = True  # between StartOverlay() and EndOverlay(): screen coordinates 0 .. 100
    return entry


def _image(image: Image, state: dict[str, Any], with_data: bool) -> dict[str, Any]:
    entry = {
        "position": state["image_position"],
        "width": image.width,
        "height": image.height,
        "align": list(state["image_align"]),
        "scale": state["image_scale"],
        "source": image.name,
    }
    return {**entry, "data": image.data} if with_data else entry


def _mapped(entry: dict[str, Any], frame: np.ndarray) -> dict[str, Any]:
    """The entry with its positions and directions mapped by the rigid ``frame`` (4x4, local to world)."""
    if frame is IDENTITY:
        return entry
    rotation, shift = frame[:3, :3], frame[:3, 3]

    def position(p: Any) -> Any:
        return _plain(rotation @ np.asarray(p, dtype=float) + shift) if p is not None else None

    def direction(d: Any) -> Any:
        return _plain(rotation @ np.asarray(d, dtype=float)) if d is not None else None

    mapped = dict(entry)
    for key in POSITIONS:
        if key in entry:
            mapped[key] = position(entry[key])
    for key in POSITION_LISTS:
        if key in entry:
            mapped[key] = [position(p) for p in entry[key]]
    for key in DIRECTIONS:
        if key in entry:
            mapped[key] = direction(entry[key])
    for key in DIRECTION_LISTS:
        if key in entry:
            mapped[key] = [direction(d) for d in entry[key]]
    if "moment" in entry and "support" in mapped and "direction" in mapped:
        mapped["moment"] = _plain(np.cross(mapped["support"], mapped["direction"]))
    if "distance" in entry and "normal" in mapped and "support" in mapped:
        mapped["distance"] = float(np.dot(mapped["normal"], mapped["support"]))
    return mapped


def _entry(draw: Draw, found: Any, position: int | None) -> dict[str, Any] | None:
    """The entry of one draw from its classification (``position``: its index in a batched one)."""
    pick = (lambda v: v) if position is None else (lambda v: np.asarray(v)[position])
    kind = str(pick(found.kind))
    if kind == "none":
        return None
    entry: dict[str, Any] = {"kind": kind, **_common(draw), "real": bool(pick(found.real))}
    for key in PARAMETERS:
        parameter = getattr(found, key)
        if parameter is None or isinstance(parameter, MultiVector):
            continue
        value = np.asarray(pick(parameter), dtype=float)
        if position is not None and not np.any(np.isfinite(value)):
            continue  # a parameter of another kind in the batch
        entry[key] = _plain(value)
    return entry


# ------------------------------------------------------------------------------------------------ E3 and P3
#: coefficients below this (relative to the largest) are rounding noise when a value is analysed for drawing
NOISE = 1e-10


def _parts(x: MultiVector) -> dict[int, np.ndarray]:
    """The dense coefficients of each grade of ``x`` present beyond rounding noise: grade -> coefficients in the
    order of ``x.algebra.blade_names`` restricted to that grade."""
    dense = np.zeros(x.algebra.size)
    for name in x.type.names:
        dense[x.algebra.blade_names.index(name)] = float(x[name])
    scale = float(np.max(np.abs(dense))) if dense.size else 0.0
    parts: dict[int, np.ndarray] = {}
    if scale == 0 or not math.isfinite(scale):
        return parts
    grades = np.array([_grade(n) for n in x.algebra.blade_names])
    for grade in sorted(set(grades.tolist())):
        coefficients = dense[grades == grade]
        if np.max(np.abs(coefficients)) > NOISE * scale:
            parts[int(grade)] = coefficients
    return parts


def _grade(blade_name: str) -> int:
    return 0 if blade_name == "1" else blade_name.count("^") + 1


def _e3(x: MultiVector, state: dict[str, Any]) -> list[tuple[str, dict[str, Any]]]:
    """What CLUCalc's E3 filter draws for ``x`` (OPNS): see the module's description."""
    parts = _parts(x)
    grades = set(parts)
    origin = [0.0, 0.0, 0.0]
    if grades == {1}:
        tip = parts[1]
        how = state["e3_vector"]
        if how == "point":
            return [("point", {"center": tip})]
        if how == "arrow":
            return [("arrow", {"start": origin, "end": tip})]
        return [("segment", {"start": origin, "end": tip}), ("point", {"center": tip})]
    if grades == {2}:
        b12, b13, b23 = parts[2]  # G3's order: e1^e2, e1^e3, e2^e3
        normal = np.array([b23, -b13, b12])  # B = |B| n I: the dual of B
        area = float(np.linalg.norm(normal))
        normal = normal / area
        u, v = _plane_basis(normal)
        if state["e3_plane"] == "rect":
            side = math.sqrt(area) / 2
            corners = [side * (su * u + sv * v) for su, sv in ((1, 1), (-1, 1), (-1, -1), (1, -1))]
            return [("polygon", {"vertices": corners, "normal": normal})]
        return [("disk", {"center": origin, "normal": normal, "radius": math.sqrt(area / math.pi)})]
    if grades == {3}:
        side = abs(float(parts[3][0])) ** (1 / 3)
        return [("box", {"center": origin, "axes": [[side, 0, 0], [0, side, 0], [0, 0, side]]})]
    if grades == {0, 2}:  # a rotor cos(a/2) - sin(a/2) n I
        scalar = float(parts[0][0])
        b12, b13, b23 = parts[2]
        sine_axis = -np.array([b23, -b13, b12])
        size = float(np.linalg.norm(sine_axis))
        return [("rotor", {"center": origin, "axis": sine_axis / size, "angle": 2 * math.atan2(size, scalar)})]
    return []


def _plane_basis(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two orthonormal vectors u, v with u x v = normal (unit)."""
    helper = np.array([1.0, 0, 0]) if abs(normal[0]) < 0.9 else np.array([0, 1.0, 0])
    u = np.cross(helper, normal)
    u /= np.linalg.norm(u)
    return u, np.cross(normal, u)


def _p3(x: MultiVector) -> list[tuple[str, dict[str, Any]]]:
    """What CLUCalc's P3 filter draws for ``x`` (OPNS; e4 is the homogeneous coordinate, P3's ``e0`` here)."""
    parts = _parts(x)
    if set(parts) == {1}:
        x1, x2, x3, x4 = parts[1]  # e1 e2 e3 e4
        if abs(x4) > NOISE * max(abs(x1), abs(x2), abs(x3), abs(x4)):
            return [("point", {"center": np.array([x1, x2, x3]) / x4})]
        return [("direction", {"direction": np.array([x1, x2, x3])})]
    if set(parts) == {2}:
        # P3's order: e1^e2, e1^e3, e1^e4, e2^e3, e2^e4, e3^e4; for P ^ Q of points p + e4, q + e4:
        # p^q + (p - q)^e4, so the direction q - p is minus the e_i^e4 coefficients, the moment p x q the dual
        b12, b13, b14, b23, b24, b34 = parts[2]
        direction = -np.array([b14, b24, b34])
        moment = np.array([b23, -b13, b12])
        size = float(np.dot(direction, direction))
        if size <= (NOISE * float(np.max(np.abs(parts[2])))) ** 2:
            return []  # a line at infinity
        support = np.cross(direction, moment) / size
        return [
            ("line", {"direction": direction / math.sqrt(size), "moment": moment / math.sqrt(size), "support": support})
        ]
    if set(parts) == {3}:
        dual = x.dual()  # X ^ T = 0  <=>  X . T* = 0: for X = x + e4, n . x + d4 = 0
        coefficients = np.array([float(dual[n]) if n in dual.type.names else 0.0 for n in ("e1", "e2", "e3", "e0")])
        normal, offset = coefficients[:3], coefficients[3]
        size = float(np.linalg.norm(normal))
        if size <= NOISE * float(np.max(np.abs(coefficients))):
            return []  # the plane at infinity
        normal, distance = normal / size, -offset / size
        return [("plane", {"normal": normal, "distance": distance, "support": distance * normal})]
    return []
