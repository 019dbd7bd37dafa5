"""What a page's runs of a script keep between them: the variables, as CLUCalc keeps them between executions.

CLUCalc 4.3 resets a script's variables when it parses the script (``CParse::Parse`` calls ``ResetVarList``:
an edit, a reload) and keeps them from one execution to the next otherwise, so that an animation frame
(``EM_ANIMATE``), a tool (``EM_TOOL``) or a key (``EM_KEYDOWN``) continues from what the last run left, as
``BrownianMotion.clu`` of its examples grows its lists frame by frame. The viewer's server does the same per page:
a page names its ``session`` (a random id it makes when it loads) in each run, and :class:`Sessions` holds the
variables of that page's last run with the text they belong to. A run of another text starts from no variables
(the parse reset), as does the first run of a page.

Bounds: at most :data:`MAX_SESSIONS` pages are remembered (the least recently run is forgotten first), and the
variables a run leaves may hold at most :data:`MAX_STATE_BYTES` (lists and strings counted as
:func:`cgalab.clu.limits.flat_size` counts them, nested lists included): a script that appends to a list on
every frame is stopped with a clear error instead of growing the server without bound.
"""

from __future__ import annotations

import collections
import threading
from typing import Any

from cgalab.clu import syntax
from cgalab.clu.limits import flat_size
from cgalab.clu.widgets import NAMES as TOOL_NAMES

MAX_SESSIONS = 8
MAX_STATE_BYTES = 64 << 20
#: the predefined names that tell a run why it runs (cgalab.clu.events)
EVENT_NAMES = frozenset({"ExecMode", "dTime", "ToolName"})


def reacts_to_events(program: tuple[Any, ...]) -> bool:
    """Whether a parsed script reads its event (``ExecMode``, ``dTime``, ``ToolName``) or makes tools or reads the
    mouse (``Slider``, ``Mouse`` ...): such a script's scene depends on more than its free variables and ``Time``
    (on its runs before, on its widgets), so the page cannot evaluate it alone from a compiled kernel."""
    stack = list(program)
    while stack:
        node = stack.pop()
        if isinstance(node, syntax.Name) and node.name in EVENT_NAMES:
            return True
        if isinstance(node, syntax.Call) and node.name in TOOL_NAMES:
            return True
        stack.extend(syntax.children(node))
    return False


def state_bytes(variables: dict[str, Any], limit: int) -> int:
    """The bytes the variables hold (:func:`~cgalab.clu.limits.flat_size` of each value and of every list within,
    each list once), counted until the total passes ``limit`` (then a number above it: the walk stops early)."""
    total, seen = 0, set()
    stack = list(variables.values())
    while stack and total <= limit:
        value = stack.pop()
        if isinstance(value, list):
            if id(value) in seen:
                continue
            seen.add(id(value))
            stack.extend(value)
        total += flat_size(value)
    return total


class StateTooLarge(Exception):
    """The variables a run left exceed :data:`MAX_STATE_BYTES`: they are not kept."""


class Sessions:
    """The variables of each page's last run, by session id, with the text of the script that left them."""

    def __init__(self, capacity: int = MAX_SESSIONS, max_bytes: int = MAX_STATE_BYTES):
        self.capacity, self.max_bytes = capacity, max_bytes
        self._states: collections.OrderedDict[str, tuple[str, dict[str, Any]]] = collections.OrderedDict()
        self._lock = threading.Lock()

    def take(self, session: str, source: str) -> dict[str, Any] | None:
        """The variables the session's last run of ``source`` left, or None (no run yet, or of another text: the
        parse resets them). Taken, not copied: the run changes them, and :meth:`keep` stores what it leaves."""
        with self._lock:
            found = self._states.pop(session, None)
        if found is None or found[0] != source:
            return None
        return found[1]

    def keep(self, session: str, source: str, variables: dict[str, Any]) -> None:
        """Remember the variables a run of ``source`` left; :class:`StateTooLarge` past :attr:`max_bytes`."""
        size = state_bytes(variables, self.max_bytes)
        if size > self.max_bytes:
            raise StateTooLarge(
                f"the script's variables kept between runs exceed {self.max_bytes >> 20} MB (a list "
                "that grows on every frame?): they start again from nothing"
            )
        with self._lock:
            self._states[session] = (source, variables)
            self._states.move_to_end(session)
            while len(self._states) > self.capacity:
                self._states.popitem(last=False)

    def __len__(self) -> int:
        return len(self._states)
