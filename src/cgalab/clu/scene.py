"""The scene a script draws: an ordered list of drawables, the JSON that the viewer consumes.

Each ``:`` statement whose value is a geometric entity adds one drawable, a dict::

    {"kind": "sphere", "name": "s1", "line": 3, "color": [1, 0, 0, 1], "real": true,
     "representation": "IPNS", "style": "SOLID", "imaginary": "SHOW",
     "center": [0, 0, 0], "radius": 1.0, ...}

``kind`` is one of :data:`cgalab.cga.KINDS` (never "none": non-geometric values are not drawn), ``name`` the
variable assigned (or the expression's text where there is none), ``line`` the script line, ``color`` RGBA in
[0, 1], ``real`` False for imaginary rounds, ``representation`` how the value was read ("IPNS": standard form,
"OPNS": direct form, CLUCalc's ``:IPNS;``/``:OPNS;``), ``style`` "SOLID" or "WIRE", ``imaginary`` "SHOW" or
"HIDE". The kind's parameters follow with :class:`cgalab.cga.Classification`'s names and meanings: ``center``,
``radius``, ``radius_squared``, ``normal``, ``distance``, ``direction``, ``moment``, ``support``, ``points``
(lists of numbers; only those that apply).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from cgalab import cga
from cgalab.algebra import MultiVector
from cgalab.clu.limits import Budget
from cgalab.errors import CGAError

PARAMETERS = ("center", "radius", "radius_squared", "normal", "distance", "direction", "moment", "support", "points")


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


#: a group of draws of one blade set this large is classified as one batch (a loop drawing 1,000 spheres)
BATCH_FROM = 8


def drawable(draw: Draw) -> dict[str, Any] | None:
    """The scene entry of a drawn value, or None when it has no geometric meaning (a number, a non-blade)."""
    if not isinstance(draw.value, MultiVector) or draw.value.batch_shape != ():
        return None
    return _entry(draw, cga.classify(draw.value, _reading(draw)), None)


def drawables(draws: list[Draw], budget: Budget | None = None) -> list[dict[str, Any]]:
    """The scene entries of a run's draws, in order; draws of one blade set and representation are classified
    together, in one batched call, where there are many. ``budget`` (the run's
    :class:`~cgalab.clu.limits.Budget`) is paced per draw: classifying is part of the run's time."""
    pace = budget.pace if budget is not None else (lambda line=0, column=0, amount=1: None)
    entries: list[dict[str, Any] | None] = [None] * len(draws)
    groups: dict[tuple[Any, str], list[int]] = {}
    for k, draw in enumerate(draws):
        if isinstance(draw.value, MultiVector) and draw.value.batch_shape == ():
            groups.setdefault((draw.value.type, _reading(draw)), []).append(k)
    for (blades, reading), members in groups.items():
        pace(draws[members[0]].line, 1, len(members))
        found = None
        if len(members) >= BATCH_FROM:
            batch = draws[members[0]].value.algebra.from_rows(
                np.stack([draws[k].value.values for k in members], axis=-1), blades)
            try:
                found = cga.classify(batch, reading)
            except CGAError:  # entries whose grades differ beyond rounding: one at a time
                found = None
        for position, k in enumerate(members):
            pace(draws[k].line, 1)
            entries[k] = (_entry(draws[k], found, position) if found is not None else drawable(draws[k]))
    return [entry for entry in entries if entry is not None]


def _reading(draw: Draw) -> str:
    return "standard" if draw.representation == "IPNS" else "direct"


def _entry(draw: Draw, found: Any, position: int | None) -> dict[str, Any] | None:
    """The entry of one draw from its classification (``position``: its index in a batched one)."""
    pick = (lambda v: v) if position is None else (lambda v: np.asarray(v)[position])
    kind = str(pick(found.kind))
    if kind == "none":
        return None
    entry: dict[str, Any] = {"kind": kind, "name": draw.name, "line": draw.line, "color": draw.colour,
                             "real": bool(pick(found.real)), "representation": draw.representation,
                             "style": draw.style, "imaginary": draw.imaginary}
    for key in PARAMETERS:
        parameter = getattr(found, key)
        if parameter is None or isinstance(parameter, MultiVector):
            continue
        value = np.asarray(pick(parameter), dtype=float)
        if position is not None and not np.any(np.isfinite(value)):
            continue  # a parameter of another kind in the batch
        entry[key] = _plain(value)
    return entry
