"""The state that CLUCalc's built-ins keep during one run of a script: its vector space, drawing frame and settings.

CLUCalc's built-ins are not pure: ``DefVarsE3()`` switches what ``e1`` means, ``TranslateFrame`` moves what is
drawn next, ``DrawPoint`` draws, ``SetRanSeed`` restarts the random numbers, ``ReadImg`` reads a file next to the
script (the session counts what the run read and wrote, :mod:`cgalab.clu.script_files`). A :class:`Session`
holds that state for one run: the built-ins that need it are marked ``needs_interpreter`` in
:data:`cgalab.clu.builtins.FUNCTIONS`, the interpreter calls them with itself first, and :func:`session_of` gives
the run's session (made on first use, kept on the interpreter: one per run).

What the built-ins draw goes into the interpreter's own list of draws (``interpreter.draws``), in order with what
``:`` draws, so that the scene keeps the script's order: shapes (:class:`cgalab.clu.scene.Shape`) and markers of
state changes (:class:`cgalab.clu.scene.State`, :class:`cgalab.clu.scene.Setting`) that
:func:`cgalab.clu.scene.drawables` replays.
"""

from __future__ import annotations

import pathlib
import random
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from cgalab.clu.scene import IDENTITY, Draw, Setting, Shape, State
from cgalab.clu.values import OperandError

#: lists and matrices a built-in makes have at most this many entries (before the run's size budget counts them)
MAX_ENTRIES = 1 << 22


@dataclass
class Session:
    """One run's built-in state. ``interpreter`` gives the draws list, the current colour and drawing modes and
    the budget (for the line of the call and the size of what a built-in builds); ``folder`` is the script's
    folder (the only place its files are read from and written to, :mod:`cgalab.clu.script_files`; None: no
    files)."""

    interpreter: Any = None
    folder: pathlib.Path | None = None
    space: str = "N3"  # the names e1, e2, ... mean: "N3" (CGA), "E3" (G3), "P3" (P3)
    state: dict[str, Any] = field(default_factory=dict)  # what set_state changed, as now
    stack: list[np.ndarray] = field(default_factory=list)  # PushFrame's frames
    rng: random.Random = field(default_factory=lambda: random.Random(0))
    settings: dict[str, Any] = field(default_factory=dict)
    images: dict[str, Any] = field(default_factory=dict)  # ReadImg's images by file name
    read_bytes: int = 0  # the bytes of the files read so far (cgalab.clu.script_files)
    written_bytes: int = 0  # ... and written, in how many files
    written_files: int = 0
    pixel_bytes: int = 0  # the bytes of the images' pixels made so far (cgalab.clu.builtins_images)
    mouse: dict[int, tuple[float, float, float]] = field(default_factory=dict)  # mouse objects the viewer moved
    gauss: tuple[float, float] = (0.0, 1.0)
    latex_align: tuple[float, float] = (0.0, 0.0)
    latex_scale: float = 1.0
    draws: list[Draw] = field(default_factory=list)  # without an interpreter (tests): the draws go here

    # ------------------------------------------------------------------------------------------ drawing state
    def _log(self) -> list[Draw]:
        return self.interpreter.draws if self.interpreter is not None else self.draws

    def line(self) -> int:
        budget = getattr(self.interpreter, "budget", None)
        return max(int(getattr(budget, "line", 1) or 1), 1)

    def colour(self) -> list[float]:
        colour = getattr(self.interpreter, "colour", None)
        return colour.rgba() if colour is not None else [0.6, 0.6, 0.6, 1.0]

    def _draw(self, value: Any, name: str) -> None:
        interpreter = self.interpreter
        representation = getattr(interpreter, "representation", "IPNS")
        style = getattr(interpreter, "style", "SOLID")
        imaginary = getattr(interpreter, "imaginary", "SHOW")
        self._log().append(Draw(value, name, self.line(), self.colour(), representation, style, imaginary))

    def current_state(self) -> dict[str, Any]:
        return self.state

    def frame(self) -> np.ndarray:
        """The drawing frame now (4x4, local to world)."""
        return self.state.get("frame", IDENTITY)

    def set_state(self, **changes: Any) -> None:
        """Change the drawing state (frame, point size ...) for what is drawn from now on."""
        self.state = {**self.state, **changes}
        self._draw(State(dict(changes)), "")

    def shape(self, kind: str, name: str | None = None, **parameters: Any) -> None:
        """Draw a shape of ``kind`` with its parameters (positions in the current frame)."""
        self._draw(Shape(kind, parameters), name or kind)

    def record(self, name: str, *arguments: Any) -> None:
        """Record a rendering setting the scene passes on (lights, textures, the view ...): the last call of each
        name is what the viewer sees."""
        self.settings[name] = arguments
        self._draw(Setting(name, tuple(_plain(a) for a in arguments)), name)

    def push(self) -> None:
        if len(self.stack) >= 256:
            raise OperandError("PushFrame: more than 256 frames pushed (a PushFrame without PopFrame in a loop?)")
        self.stack.append(self.frame())

    def pop(self) -> None:
        if self.stack:  # CLUCalc ignores a PopFrame without a PushFrame
            self.set_state(frame=self.stack.pop())

    def reserve(self, entries: int, what: str) -> None:
        """Refuse, before it is built, a list or matrix of ``entries`` entries beyond :data:`MAX_ENTRIES` or the
        run's size budget."""
        if entries > MAX_ENTRIES:
            raise OperandError(f"{what}: {entries} entries is more than the {MAX_ENTRIES} a built-in may make")
        budget = getattr(self.interpreter, "budget", None)
        if budget is not None:
            budget.reserve(8 * entries, budget.line, budget.column)


def _plain(value: Any) -> Any:
    """A setting's argument as JSON (numbers, strings, lists; a multivector as its coefficients by blade)."""
    if isinstance(value, (bool, np.bool_)):
        return int(value)
    if isinstance(value, (int, float, np.integer, np.floating)):
        number = float(value)
        return number if np.isfinite(number) else None
    if isinstance(value, str):
        return str(value)[:1000]
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in list(value)[:1000]]
    if hasattr(value, "rgba"):
        return value.rgba()
    if hasattr(value, "algebra") and getattr(value, "batch_shape", None) == ():
        return {name: _plain(value[name]) for name in value.type.names}
    return str(value)[:1000]


def session_of(interpreter: Any) -> Session:
    """The run's session of ``interpreter`` (made on first use; the script's folder from its ``folder``)."""
    found = getattr(interpreter, "builtin_session", None)
    if found is None:
        folder = getattr(interpreter, "folder", None)
        found = Session(interpreter, pathlib.Path(folder).resolve() if folder is not None else None)
        interpreter.builtin_session = found
    return found


def is_interpreter(value: Any) -> bool:
    """Whether ``value`` is a running interpreter (what a ``needs_interpreter`` built-in gets first)."""
    return hasattr(value, "draws") and hasattr(value, "budget")


def with_session(name: str, function: Callable[..., Any]) -> Callable[..., Any]:
    """``function(session, *arguments)`` as a built-in the interpreter calls with itself first."""

    def call(interpreter: Any = None, *arguments: Any) -> Any:
        if not is_interpreter(interpreter):
            raise OperandError(
                f"{name} needs the running interpreter (an interpreter that passes itself to the "
                "built-ins marked needs_interpreter)"
            )
        return function(session_of(interpreter), *arguments)

    call.__name__ = getattr(function, "__name__", name)
    call.__doc__ = function.__doc__
    return call


def number(value: Any, what: str) -> Any:
    """A number from a script value (a float, a scalar multivector, True/False; a Python int from a caller),
    else an :class:`OperandError` naming ``what``."""
    from cgalab.clu.values import scalar

    if isinstance(value, (int, np.integer)) and not isinstance(value, bool):
        return float(value)
    return scalar(value, what)


# ------------------------------------------------------------------------------------------------ presentations
#: the most slides a presentation's script list holds
MAX_SLIDES = 1024


def clear_script_list(session: Session) -> None:
    """_ClearScriptList(): empty the presentation's list of slides (CLUCalc's Presentation menu, which steps
    through them). cgalab has no such menu: the list is the scene's setting ``script_list``, [[title, file], ...],
    for a viewer to offer; nothing is read or run."""
    session.record("script_list", [])


def add_script_to_list(session: Session, title: Any, filename: Any) -> None:
    """_AddScriptToList(title, filename): a slide appended to the presentation's list (:func:`clear_script_list`)."""
    if not isinstance(title, str) or not isinstance(filename, str):
        raise OperandError("_AddScriptToList takes a title and a file name, both strings")
    slides = list(session.settings.get("script_list", ([],))[0])
    if len(slides) >= MAX_SLIDES:
        raise OperandError(f"_AddScriptToList: a presentation of more than {MAX_SLIDES} slides")
    session.record("script_list", slides + [[str(title), str(filename)]])
