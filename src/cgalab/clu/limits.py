"""The limits of one script run: a step count, a deadline and a size budget that all of its work respects.

A :class:`Budget` is made when a request starts (``clu.run``, ``cgalab run``, one request of the viewer) and is
handed to every step that does work for it: the lexer and the parser, the interpreter's loop, the printing of
values, the classification of what it draws and the viewer's drag handles. Each of them calls :meth:`Budget.pace`
in its loops, so the time limit is a deadline for the whole request, not only for interpretation.

The size budget bounds the values a script holds. Values whose size a step does not bound are lists and strings
(``a = a + a`` doubles them) and batched multivectors; :func:`flat_size` gives their bytes (8 per list entry,
1 per character, the coefficient array of a batch). A step that would build such a value first checks that it
fits beside what the script holds (:meth:`Budget.reserve`); once built, a value of :data:`TRACKED` bytes or more
is counted as held until Python frees it (:meth:`Budget.track`, with :func:`weakref.finalize`), so the count is
what the script holds now, not all it ever built, and ``a = [1]; loop { a = a + a; }`` ends in a
:class:`ScriptError` long before it can exhaust the host. Smaller values are bounded by the step limit.
"""

from __future__ import annotations

import time
import weakref
from typing import Any

from cgalab.clu.errors import ScriptError

MAX_STEPS = 1_000_000
TIME_LIMIT = 5.0  # seconds
MAX_BYTES = 256 << 20
#: values this large (bytes, :func:`flat_size`) are counted while the script holds them
TRACKED = 256
#: the work between two looks at the clock (steps, tokens, entries printed ...)
PACE = 1024


class Budget:
    """What one run may still spend: ``max_steps`` interpreter steps, ``time_limit`` seconds from now (a
    deadline on the monotonic clock) and ``max_bytes`` of values held (see :func:`flat_size`).

    An error carries the position it is given, else that of the last interpreter step (printing or drawing
    runs after the step that asked for it)."""

    def __init__(self, time_limit: float = TIME_LIMIT, max_steps: int = MAX_STEPS, max_bytes: int = MAX_BYTES):
        self.time_limit, self.max_steps, self.max_bytes = float(time_limit), int(max_steps), int(max_bytes)
        self.deadline = time.perf_counter() + self.time_limit
        self.steps = 0
        self.work = 0
        self.held = 0  # bytes of the tracked values alive now
        self.line = self.column = 0  # where the last step was

    def expired(self) -> bool:
        return time.perf_counter() > self.deadline

    def check(self, line: int = 0, column: int = 0) -> None:
        """A :class:`ScriptError` at ``line``, ``column`` when the deadline has passed."""
        if self.expired():
            raise ScriptError(f"the script ran longer than {self.time_limit:g} s", *self._where(line, column))

    def pace(self, line: int = 0, column: int = 0, amount: int = 1) -> None:
        """Count ``amount`` units of work; look at the clock once every :data:`PACE` units (cheap in loops)."""
        self.work += amount
        if self.work >= PACE:
            self.work = 0
            self.check(line, column)

    def step(self, line: int, column: int) -> None:
        """One interpreter step: against the step limit, and the deadline now and then."""
        self.line, self.column = line, column
        self.steps += 1
        if self.steps > self.max_steps:
            raise ScriptError(f"the script ran more than {self.max_steps} steps (an endless loop?)", line, column)
        self.pace(line, column)

    def allow_steps(self, count: int) -> None:
        """From now on, at most ``count`` more steps (a request that runs a script twice gives each run its own
        step limit under the one deadline)."""
        self.max_steps = self.steps + int(count)

    def _where(self, line: int, column: int) -> tuple[int, int]:
        return (line, column) if line else (self.line, self.column)

    def reserve(self, nbytes: int, line: int, column: int) -> None:
        """Refuse, before it is built, a value of ``nbytes`` that would not fit beside what the script holds."""
        if self.held + nbytes > self.max_bytes:
            raise self._exceeded(line, column)

    def track(self, value: Any, line: int, column: int) -> Any:
        """``value``, counted as held until it is freed where it is :data:`TRACKED` bytes or more (a plain list
        or string comes back as a :class:`Held` one: weak references need a subclass); an error past the budget.
        """
        nbytes = flat_size(value)
        if nbytes < TRACKED:
            return value
        if type(value) in _HELD:  # (the operators build Held ones: no copy)
            value = _HELD[type(value)](value)
        target = value if isinstance(value, (HeldList, HeldStr)) else value.values  # a batch: its array
        self.reserve(nbytes, line, column)
        self.held += nbytes
        weakref.finalize(target, self._release, nbytes)
        return value

    def grow(self, value: Any, nbytes: int, line: int, column: int) -> None:
        """``value``, a list the script changes in place (``L << x``), grew by ``nbytes``: refused past the budget,
        else counted as held until the list is freed (a plain list, which cannot be followed, only checked)."""
        self.reserve(nbytes, line, column)
        if not isinstance(value, HeldList):
            return
        cell = getattr(value, "_held_cell", None)
        if cell is None:
            cell = value._held_cell = [0]
            weakref.finalize(value, self._release_cell, cell)
        cell[0] += nbytes
        self.held += nbytes

    def _release_cell(self, cell: list[int]) -> None:
        self.held -= cell[0]

    def _release(self, nbytes: int) -> None:
        self.held -= nbytes

    def _exceeded(self, line: int, column: int) -> ScriptError:
        return ScriptError(
            f"the script's values exceed {self.max_bytes / (1 << 20):g} MB (a list, string or "
            "batch that grows without bound?)",
            *self._where(line, column),
        )


class HeldList(list):
    """A list whose bytes a :class:`Budget` can count until it is freed (a plain list has no weak references)."""

    _held_cell: list[int]  # (set by Budget.grow: the bytes counted for it, released when it is freed)


class HeldStr(str):
    """A string whose bytes a :class:`Budget` can count until it is freed."""


_HELD: dict[type, type] = {list: HeldList, str: HeldStr}


def flat_size(value: Any) -> int:
    """The bytes of a value beyond a fixed size, not counting what it refers to: 8 per list entry, 1 per character
    of a string, the coefficient array of a batched multivector; 0 for numbers, single multivectors, colours."""
    if isinstance(value, str):
        return len(value)
    if isinstance(value, list):
        return 8 * len(value)
    values = getattr(value, "values", None)
    if getattr(value, "batch_shape", ()) != () and values is not None and hasattr(values, "nbytes"):
        return int(values.nbytes)
    return 0
