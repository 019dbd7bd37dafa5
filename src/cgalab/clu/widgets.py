"""CLUCalc's interactive tools (``Slider``, ``CheckBox``, ``Button``, ``Choice``, ``Input``, ``InputText``,
``Stepper``) and mouse values, as a run without a window has them.

Each call returns the tool's value: the one the run was given for it by name (``Event.tools``, ``cgalab run
--tool NAME=VALUE``, the viewer's widgets), else its initial value; and it records a :class:`Widget` in the
run's ``Result.widgets`` (once per name, the last call's parameters), which the viewer shows. The signatures are
CLUCalc's:

=========================================================  =======================================
``Slider(Name, Min, Max, Step, Init[, ToolTip])``           a number in [Min, Max], steps of Step
``Stepper(Name, Min, Max, Step, LargeStep, Init[, Tip])``   a number, with a small and a large step
``CheckBox(Name[, Init[, ToolTip]])``                       1 or 0
``Button(Name[, ToolTip])``                                 no value (a press runs the script with
                                                            ``ExecMode & EM_TOOL`` and ``ToolName``)
``Choice(Name, Entries, Init[, ToolTip])``                  the index (from 1) of the chosen entry
``Input(Name, Min, Max, Init[, ToolTip])``                  a number in [Min, Max]
``InputText(Name, Callback, Text[, ToolTip])``              a string
``Slider(Name)`` ... (the name alone)                       the value of a tool made before
=========================================================  =======================================

The mouse (CLUCalc 4.3's ``CCLUCodeBase::Mouse`` and ``GetMouseValueFunc``): ``Mouse(Mode, Button, Axis)`` is
mouse mode Mode's (1 .. 9) rotation angle about Axis (1 .. 3) in radians for Button 1 (a drag with the left
button) or its translation along Axis for Button 2 (the right button); ``GetMouseValue(Mode, Button)`` the list of
the three. They are the run's ``Event.mouse`` values (the viewer's drags in that mode), 0 where the mode was not
dragged (``cgalab run``); a mode or button out of range is an error, as in CLUCalc. ``SetMouseMode``,
``GetMouseMode`` (0), ``SetMouseSens``, ``GetMouseSens`` (1) and ``SetMouseValue`` record nothing.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

from cgalab.clu.limits import HeldList
from cgalab.clu.values import OperandError, as_text, describe, is_number


@dataclass
class Widget:
    """A tool of the script for the viewer: ``kind`` ("slider", "stepper", "checkbox", "button", "choice",
    "input", "text"), ``name`` (its title, also its key in ``Event.tools``), ``value`` (this run's), ``default``
    (its initial value), ``minimum``/``maximum``/``step``/``large_step`` (numbers, where the kind has them),
    ``options`` (a choice's entries, as text), ``tooltip`` and the ``line`` of the call that made it."""

    kind: str
    name: str
    value: Any
    default: Any
    minimum: float | None = None
    maximum: float | None = None
    step: float | None = None
    large_step: float | None = None
    options: list[str] = field(default_factory=list)
    tooltip: str = ""
    line: int = 0

    def to_json(self) -> dict[str, Any]:
        """The widget as plain JSON types."""
        return asdict(self)


#: a tool's kind and the parameters after its name (None: no value), with how many of them are required
SIGNATURES: dict[str, tuple[str, tuple[str, ...], int]] = {
    "Slider": ("slider", ("minimum", "maximum", "step", "default", "tooltip"), 4),
    "Stepper": ("stepper", ("minimum", "maximum", "step", "large_step", "default", "tooltip"), 5),
    "CheckBox": ("checkbox", ("default", "tooltip"), 0),
    "Button": ("button", ("tooltip",), 0),
    "Choice": ("choice", ("options", "default", "tooltip"), 1),
    "Input": ("input", ("minimum", "maximum", "default", "tooltip"), 3),
    "InputText": ("text", ("callback", "default", "tooltip"), 0),
}

MOUSE: dict[str, Any] = {
    "Mouse": lambda *a: 0.0,
    "GetMouseValue": lambda *a: HeldList([0.0, 0.0, 0.0]),
    "SetMouseMode": lambda *a: None,
    "GetMouseMode": lambda *a: 0.0,
    "SetMouseSens": lambda *a: None,
    "GetMouseSens": lambda *a: 1.0,
    "SetMouseValue": lambda *a: None,
}
#: how many arguments each mouse function takes
MOUSE_ARITIES: dict[str, tuple[int, ...]] = {
    "Mouse": (3,),
    "GetMouseValue": (2,),
    "SetMouseMode": (1, 2),
    "GetMouseMode": (0, 1),
    "SetMouseSens": (1, 2),
    "GetMouseSens": (0, 1),
    "SetMouseValue": (3, 4, 5),
}
NAMES = frozenset(SIGNATURES) | frozenset(MOUSE)


class Tools:
    """The tools of one run: their values from ``given`` (by name), the :class:`Widget` records in order, and the
    mouse modes' values from ``mouse`` (``Event.mouse``: (mode, rotation, translation) triples)."""

    def __init__(self, given: dict[str, Any] | None = None, mouse: Any = ()):
        self.given = dict(given or {})
        self.widgets: dict[str, Widget] = {}
        self.mouse = {int(mode): (tuple(rotation), tuple(translation)) for mode, rotation, translation in mouse}

    def mouse_value(self, mode: Any, button: Any) -> tuple[float, float, float]:
        """Mouse mode ``mode``'s rotation (button 1, radians) or translation (button 2); 0s where not dragged."""
        if not (is_number(mode) and is_number(button)):
            raise OperandError(f"the mouse mode and button are numbers, got {describe(mode)} and {describe(button)}")
        mode, button = int(mode), int(button)
        if not 1 <= mode <= 9:
            raise OperandError(f"the mouse mode has to be in the range 1 to 9, got {mode}")
        if button not in (1, 2):
            raise OperandError(f"the mouse button is 1 (left: rotation) or 2 (right: translation), got {button}")
        rotation, translation = self.mouse.get(mode, ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0)))
        x, y, z = (float(v) for v in (rotation if button == 1 else translation))
        return x, y, z

    def call(self, function: str, arguments: list[Any], line: int = 0) -> Any:
        """The value of ``function(*arguments)`` (a tool or a mouse function), recording the tool."""
        if function in MOUSE:
            if len(arguments) not in MOUSE_ARITIES[function]:
                wanted = " or ".join(map(str, MOUSE_ARITIES[function]))
                raise OperandError(f"{function} takes {wanted} arguments, got {len(arguments)}")
            if function == "Mouse":
                if not is_number(arguments[2]) or int(arguments[2]) not in (1, 2, 3):
                    raise OperandError(f"the mouse axis is 1, 2 or 3, got {describe(arguments[2])}")
                return self.mouse_value(arguments[0], arguments[1])[int(arguments[2]) - 1]
            if function == "GetMouseValue":
                return HeldList(self.mouse_value(*arguments))
            return MOUSE[function](*arguments)
        kind, parameters, required = SIGNATURES[function]
        if not arguments or not isinstance(arguments[0], str):
            raise OperandError(
                f"{function}'s first argument is the tool's name (a string), got "
                f"{describe(arguments[0]) if arguments else 'nothing'}"
            )
        name, rest = arguments[0], arguments[1:]
        if not rest and kind != "button" and (name in self.widgets or required):
            # Slider("Radius"): the value of the tool made before (0 where there is none yet)
            return self.widgets[name].value if name in self.widgets else self.given.get(name, 0.0)
        if len(rest) < required or len(rest) > len(parameters):
            raise OperandError(
                f"{function} takes a name and {required}"
                f"{'' if required == len(parameters) else f' to {len(parameters)}'} more arguments, "
                f"got {len(rest)}"
            )
        given = dict(zip(parameters, rest))
        widget = Widget(kind, name, None, None, line=line)
        for key, value in given.items():
            if key == "tooltip":
                widget.tooltip = value if isinstance(value, str) else as_text(value)
            elif key == "options":
                if not isinstance(value, list):
                    raise OperandError(f"{function}'s entries must be a list, got {describe(value)}")
                widget.options = [as_text(x) for x in value]
            elif key == "callback":
                continue
            elif key == "default":
                widget.default = value
            else:
                if not is_number(value):
                    raise OperandError(f"{function}'s {key} must be a number, got {describe(value)}")
                setattr(widget, key, float(value))
        widget.default = _default(kind, widget.default)
        widget.value = self._value(widget)
        self.widgets[name] = widget
        return None if kind == "button" else widget.value

    def _value(self, widget: Widget) -> Any:
        if widget.name not in self.given or widget.kind == "button":
            return widget.default
        value = self.given[widget.name]
        if widget.kind == "text":
            return value if isinstance(value, str) else as_text(value)
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise OperandError(f"the tool {widget.name!r} takes a number, got {value!r}") from None
        if widget.kind == "checkbox":
            return 1.0 if number else 0.0
        low = widget.minimum if widget.minimum is not None else -float("inf")
        high = widget.maximum if widget.maximum is not None else float("inf")
        if widget.kind == "choice":
            low, high = 1.0, float(max(len(widget.options), 1))
        return min(max(number, low), high)


def _default(kind: str, value: Any) -> Any:
    """A tool's initial value: the one given (a number, 0/1 for a check box, text for a text input) or 0/""."""
    if kind == "button":
        return None
    if kind == "text":
        return value if isinstance(value, str) else ("" if value is None else as_text(value))
    if value is None:
        return 1.0 if kind == "choice" else 0.0
    if not is_number(value):
        raise OperandError(f"a {kind}'s initial value must be a number, got {describe(value)}")
    return (1.0 if value else 0.0) if kind == "checkbox" else float(value)
