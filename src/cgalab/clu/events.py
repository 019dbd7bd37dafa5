"""CLUCalc's event model: why a script runs (``ExecMode``), its clock (``Time``, ``dTime``) and the tool it came from.

CLUCalc runs a script again on every event and tells it why through ``ExecMode``, a sum of bit flags (the values
of CLUCalc 4.3's ``CLUCodeBase.h``): ``EM_NEW`` the first run of a script, ``EM_CHANGE`` after an edit,
``EM_ANIMATE`` an animation frame, ``EM_USER`` a drag with the mouse, ``EM_TOOL`` a tool (slider, button ...)
changed, ``EM_AGAIN`` the script asked to run again, ``EM_KEYDOWN``/``EM_KEYUP`` a key, ``EM_RESHAPE`` the window
changed size, ``EM_LINK`` a link in the info text. Scripts test them with ``&``: ``if (ExecMode & EM_NEW) {...}``.

``Time`` is the animation time in seconds, ``dTime`` the time since the last frame, ``ToolName`` the name of the
tool that changed, or the key pressed for ``EM_KEYDOWN``/``EM_KEYUP`` (``""`` otherwise). The mouse values are
those of CLUCalc's mouse modes 1 to 9: with a mode chosen, a drag with the left button turns that mode's rotation
angles and one with the right button moves its translation (``CLUDrawBase::Mouse``), and the script reads them with
``Mouse(mode, 1 | 2, axis)`` and ``GetMouseValue(mode, 1 | 2)`` (:mod:`cgalab.clu.widgets`). :class:`Event`
carries them into a run; ``cgalab run`` is the first run of a
script: ``EM_NEW | EM_CHANGE`` (as CLUCalc's first run of a script it has just read) at ``Time`` 0. Variables
persist from one run to the next where a run is given the previous
one's (``Result.variables``) as its ``state``, as CLUCalc keeps them between executions.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

EM_NEW = 0x0001
EM_CHANGE = 0x0002
EM_ANIMATE = 0x0004
EM_USER = 0x0008
EM_TOOL = 0x0010
EM_AGAIN = 0x0020
EM_KEYDOWN = 0x0040
EM_KEYUP = 0x0080
EM_RESHAPE = 0x0100
EM_LINK = 0x0200

#: the flags by name (the predefined names of CLUScript)
MODES: dict[str, int] = {
    "EM_NEW": EM_NEW,
    "EM_CHANGE": EM_CHANGE,
    "EM_ANIMATE": EM_ANIMATE,
    "EM_USER": EM_USER,
    "EM_TOOL": EM_TOOL,
    "EM_AGAIN": EM_AGAIN,
    "EM_KEYDOWN": EM_KEYDOWN,
    "EM_KEYUP": EM_KEYUP,
    "EM_RESHAPE": EM_RESHAPE,
    "EM_LINK": EM_LINK,
}


@dataclass(frozen=True)
class Event:
    """Why and when a script runs: ``exec_mode`` (a sum of the ``EM_`` flags), ``time`` and ``dtime`` (seconds),
    ``tool_name`` (the tool that changed), ``tools`` (the values of the script's tools by name: sliders,
    check boxes ... as the viewer has them; a tool not named here takes its initial value), ``mouse`` (per mouse
    mode dragged so far: ``(mode, rotation, translation)``, the rotation angles in radians and the translation as
    three numbers each; a mode not named here is all 0)."""

    exec_mode: int = EM_NEW | EM_CHANGE
    time: Any = 0.0
    dtime: float = 0.0
    tool_name: str = ""
    tools: tuple[tuple[str, Any], ...] = ()
    mouse: tuple[tuple[int, tuple[float, float, float], tuple[float, float, float]], ...] = ()

    def names(self) -> dict[str, Any]:
        """The predefined names this event gives a script: ``ExecMode``, ``Time``, ``dTime``, ``ToolName`` and
        the ``EM_`` flags."""
        names: dict[str, Any] = {k: float(v) for k, v in MODES.items()}
        names.update(ExecMode=float(self.exec_mode), Time=self.time, dTime=float(self.dtime), ToolName=self.tool_name)
        return names


def exec_mode(text: str) -> int:
    """An ``ExecMode`` from its flags' names (``"EM_CHANGE|EM_TOOL"``, ``"change"``) or a number."""
    total = 0
    for part in text.replace("+", "|").split("|"):
        part = part.strip()
        if not part:
            continue
        if part.isdigit():
            total |= int(part)
            continue
        key = part.upper() if part.upper().startswith("EM_") else "EM_" + part.upper()
        if key not in MODES:
            raise ValueError(f"unknown ExecMode flag {part!r}: one of {', '.join(MODES)}")
        total |= MODES[key]
    return total
