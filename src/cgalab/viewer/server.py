"""The local server of ``cgalab view``: the page, its bundle, and the script runs, on 127.0.0.1 only.

Every request must name the server itself in its ``Host`` header (``127.0.0.1:PORT`` or ``localhost:PORT``, so
that a DNS-rebound name cannot reach it); every API request must also carry the session's token
(``X-Cgalab-Token``, given in the page's URL) and, when the browser sends an ``Origin``, come from the page's own
origin, so another web page cannot drive the server. Each run is a fresh interpreter (``cgalab.clu.run``) under a
step and time limit: clients share nothing, and a script that loops forever is stopped and reported as an error.

API (JSON in, JSON out):

* ``GET /api/script`` -> ``{"source", "path", "inputs"}``: the script the server was started on (or last saved)
  and the inputs given with ``--set``;
* ``POST /api/run`` ``{"source", "inputs", "time", "event", "session"}`` -> ``{"prints", "scene", "animate",
  "widgets", "free", "handles", "events", "background", "error"}``: ``error`` is null or ``{"message", "line",
  "column"}``; ``background`` the RGB of the script's ``_BGColor`` (null where it sets none);
  ``free`` lists the free variables; ``handles`` the points that can be dragged (:func:`cgalab.clu.handles.handles`);
  ``widgets`` the script's tools (:class:`cgalab.clu.widgets.Widget` records: sliders, check boxes, buttons,
  choices, inputs, text inputs), which the page shows as controls; ``events`` whether the script reads its
  event or makes tools (:func:`~cgalab.viewer.sessions.reacts_to_events`). ``event`` says why the script runs,
  as CLUCalc tells a script (:mod:`cgalab.clu.events`): ``{"exec_mode", "dtime", "tool_name", "tools",
  "mouse"}``, the
  ``ExecMode`` flags (EM_CHANGE after an edit, EM_ANIMATE per animation frame, EM_TOOL with ``tool_name`` when a
  widget changed, EM_KEYDOWN/EM_KEYUP with the key as ``tool_name``, EM_USER for a drag), the seconds since the
  last frame, the values of the script's tools by name and the mouse modes' values (``{"1": {"rotation": [3
  angles in radians], "translation": [3 numbers]}, ...}``, what ``Mouse``/``GetMouseValue`` read); without it a
  run is a first run (EM_NEW |
  EM_CHANGE). ``session``, an id the page makes, keeps the script's variables from one run of a text to the
  next, as CLUCalc does (:mod:`cgalab.viewer.sessions`); a run with no variables kept is a first run after
  reading the script, and its ExecMode has EM_CHANGE whatever the page sent;
* ``POST /api/kernel`` ``{"source", "inputs", "time"}`` -> ``{"kernel": {"name", "js", "inputs", "layout"}}``
  or ``{"kernel": null, "why"}``: the script's scene compiled to JavaScript
  (:func:`cgalab.clu.compile.compile_scene`), so that the page animates it and follows its sliders without a
  run on the server per frame (none for a script that reads its event or makes tools: its scene depends on its
  runs before);
* ``POST /api/save`` ``{"source"}`` -> ``{"saved": path}``: writes the script back to its file (below).

Started on a robot (``cgalab view --robot FILE.urdf``, :class:`~cgalab.viewer.robot.Robot`), the server serves
the robot's page at ``/`` and (otherwise 404):

* ``GET /api/robot`` -> the robot's description (:meth:`~cgalab.viewer.robot.Robot.description`: joints,
  slider ranges, home configuration, mesh URLs);
* ``POST /api/robot/pose`` ``{"q"}`` -> the drawing at joint values q (:func:`~cgalab.viewer.robot.pose`);
* ``POST /api/robot/solve`` ``{"position", "quaternion", "q0", "position_only"}`` -> inverse kinematics from q0
  to the target pose (``chain.solve``; :func:`~cgalab.viewer.robot.solve`): ``{"q", "success", ..., "pose"}``;
* ``POST /api/robot/analytic`` ``{"position", "quaternion", "swivel", "branch", "q"}`` -> the closed-form IK of
  a robot of a known family (``chain.solve_all``; :func:`~cgalab.viewer.robot.analytic`): one branch's joint
  values and pose, all eight branches' reachable and valid flags, and for an SRS arm (the iiwa) the feasible
  swivel intervals of each branch and the elbow circle; 409 for a robot without one (``chain.family`` None);
* ``GET /api/robot/mesh/K`` -> the K-th mesh file the URDF names (the description's ``meshes`` map the URDF's
  file names to these URLs): a client names an index, never a path, so nothing else on disk can be read.

A POST body is one JSON object of at most :data:`MAX_BODY` bytes, sent with a ``Content-Length`` (no chunked
bodies). For the script routes: ``source`` a string (required; valid Unicode, it is stored as UTF-8), ``inputs`` an
object of finite numbers and ``time`` a finite number (both optional); ``event`` an object with ``exec_mode`` an
integer of the ``EM_`` flags (0 .. 1023), ``dtime`` a finite number from 0, ``tool_name`` a string of at most
:data:`MAX_NAME` characters and ``tools`` an object of at most :data:`MAX_TOOLS` values (finite numbers or strings
of at most :data:`MAX_TOOL_TEXT` characters) and ``mouse`` an object of mouse modes "1" to "9", each with
``rotation`` and ``translation`` of 3 finite numbers, each optional; ``session`` a string of 1 to 64 letters, digits,
``-`` and ``_`` (optional); for the robot's: ``q`` and ``q0`` arrays of
one finite number per joint, within its limits, ``position`` 3 and ``quaternion`` (w, x, y, z) 4 finite numbers,
``position_only`` a boolean (optional); for the analytic route ``swivel`` a finite number, ``branch`` an integer
from 0 and ``q`` the current joint values, each optional (or null). Every failure, of the request or of the server,
is answered, never a dropped connection: a 4xx or 500 status with ``{"error": {"message"}}``, and the connection
then closes (:class:`RequestError`). A connection that stays idle, or sends half a request, for ``request_timeout``
seconds is closed (408 where a body was on its way), so that it holds no thread; the time counts for the whole
request, so a client that sends a byte now and then is cut off too.

The save checks the whole body first, then replaces the file atomically with :func:`cgalab.files.write_atomic`
(a temporary file in the same folder, fsync, ``os.replace``): a reader, or a crash at any instant, sees the old
file or the new one, never an empty or partial one. The path is resolved once, when the server starts: a symlink
that was there then is written through (its target is replaced, the link stays). A target that has since become
a directory answers 409, one that cannot be written (permissions, a removed folder) 500, each with a message
naming the path; the file is then left as it was. The server's ``source`` changes only once the file is written.
"""

from __future__ import annotations

import dataclasses
import functools
import io
import json
import math
import pathlib
import secrets
import socket
import sys
import threading
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any
from urllib.parse import parse_qs, urlparse

from cgalab import clu
from cgalab.clu.compile import free_variables
from cgalab.clu.dialects import resolve
from cgalab.clu.events import EM_CHANGE, EM_NEW, MODES, Event
from cgalab.clu.handles import handles  # the script's analysis is clu's; imported from here too, as before
from cgalab.clu.limits import Budget
from cgalab.clu.parser import parse
from cgalab.errors import CGAError
from cgalab.files import remove_stale_partials, write_atomic
from cgalab.viewer.robot import MESH_ROUTE, Robot
from cgalab.viewer.sessions import Sessions, StateTooLarge, reacts_to_events

STATIC = pathlib.Path(__file__).resolve().parent / "static"
PAGE = pathlib.Path(__file__).resolve().parent / "web" / "index.html"
ROBOT_PAGE = PAGE.with_name("robot.html")
MAX_BODY = 1 << 20
RUN_TIME_LIMIT = 2.0  # seconds per run: the page re-runs on every edit
REQUEST_TIMEOUT = 5.0  # seconds a connection may stay idle or take to send a request
MAX_TOOLS = 256  # tools' values in one run's event
MAX_NAME = 256  # characters of a tool's name, of ToolName
MAX_TOOL_TEXT = 1 << 16  # characters of a text tool's value
ALL_MODES = sum(MODES.values())  # every ExecMode flag
LOCAL_NAMES = ("127.0.0.1", "localhost")  # the names the server answers to, with its port
TYPES = {".js": "text/javascript", ".css": "text/css", ".map": "application/json", ".html": "text/html"}
DEFAULT_SOURCE = """// cgalab view: edit the script, the view follows (CLUScript, docs/clu.md)
DefVarsN3();
:Red;
:s1 = VecN3(0, 0, 0) - 0.5*einf;
:Blue;
:s2 = VecN3(x, 0, 0) - 0.5*einf;
:Green;
:z = s1^s2;
?z;
"""


def evaluate(
    source: str,
    inputs: dict[str, Any],
    time_: float,
    time_limit: float = RUN_TIME_LIMIT,
    event: Event | None = None,
    state: dict[str, Any] | None = None,
    folder: str | None = None,
) -> dict[str, Any]:
    """One run of a script for the page: its result, or its error with line and column. ``event`` why it runs
    (else its first run at ``time_``), ``state`` the variables its last run left, ``folder`` where its images
    and its includes (``//# include``) may be read (the script's folder); CLUCalc's or GAALOP's meanings as
    :func:`cgalab.clu.dialects.resolve` picks them. The variables this run leaves are under the key ``"variables"`` (not
    JSON: the caller keeps them and takes them out), absent where it failed."""
    started = time.perf_counter()
    response: dict[str, Any] = {
        "prints": [],
        "scene": [],
        "animate": False,
        "widgets": [],
        "error": None,
        "free": [],
        "handles": [],
        "events": False,
    }
    budget = Budget(time_limit)  # one deadline for all the work of the request
    try:
        program = parse(source, budget, resolve(source, "auto"), folder)  # its includes from its folder
        response["free"] = free_variables(program)
        response["handles"] = handles(source, program, budget)
        response["events"] = reacts_to_events(program)
        result = clu.execute(
            program,
            source,
            inputs={k: v for k, v in inputs.items() if k in response["free"]},
            time=time_,
            budget=budget,
            event=event or Event(time=time_),
            state=state,
            folder=folder,
        )
        response.update(result.to_json())
        response["background"] = background(result.variables)
        response["variables"] = result.variables
    except clu.ScriptError as error:
        response["error"] = {"message": error.message, "line": error.line, "column": error.column, "text": str(error)}
    response["seconds"] = time.perf_counter() - started
    return response


def background(variables: dict[str, Any]) -> list[float] | None:
    """The view's background colour the script set, ``_BGColor = White;`` (RGB in [0, 1]), or None (the page's
    own, near CLUCalc's default black: CLUCalc's ``COGLWin`` sets black when it loads a script)."""
    rgba = getattr(variables.get("_BGColor"), "rgba", None)
    if not callable(rgba):
        return None
    rgb = [float(c) for c in rgba()[:3]]
    return [min(max(c, 0.0), 1.0) if math.isfinite(c) else 0.0 for c in rgb]


def scene_kernel(
    source: str, inputs: tuple[tuple[str, float], ...], time_: float, time_limit: float = RUN_TIME_LIMIT
) -> dict[str, Any]:
    """The JavaScript of a script's compiled scene, or why there is none; all of the work (both runs of the
    script, the optimisation passes) within ``time_limit`` seconds."""
    from cgalab.errors import CGAError

    try:
        return _scene_kernel(source, inputs, time_, time_limit)
    except CGAError as error:  # ScriptError and TracingError among them: the page keeps asking the server
        return {"kernel": None, "why": str(error).splitlines()[0]}


@functools.lru_cache(maxsize=16)
def _scene_kernel(
    source: str, inputs: tuple[tuple[str, float], ...], time_: float, time_limit: float
) -> dict[str, Any]:
    """A cache: a script is compiled once per edit. A compile stopped by the deadline raises, so that it is not
    cached (the next request, on a less busy machine, may finish)."""
    from cgalab.clu.compile import compile_scene
    from cgalab.errors import CGAError

    budget = Budget(time_limit)
    try:
        if reacts_to_events(parse(source, budget)):
            return {
                "kernel": None,
                "why": "the script reads its event (ExecMode, dTime, ToolName) or makes tools: "
                "the server runs it on each event",
            }
        kernel, layout = compile_scene(source, dict(inputs), time_, budget=budget)
        js = kernel.source("js")
    except CGAError as error:
        if budget.expired():
            raise
        return {"kernel": None, "why": str(error).splitlines()[0]}
    return {
        "kernel": {
            "name": kernel.name,
            "js": js,
            "layout": layout,
            "inputs": [leaf.name for leaf in kernel.graph.inputs],
        }
    }


class RequestError(Exception):
    """A request the server refuses or cannot serve: answered with ``status`` and ``{"error": {"message"}}``.

    Raised anywhere in a route; :meth:`_Handler._answer` turns it into the response.
    """

    def __init__(self, status: int, message: str):
        super().__init__(message)
        self.status = HTTPStatus(status)
        self.message = message


@dataclass(frozen=True)
class ScriptRequest:
    """The body of every script POST, checked: the script's text, its inputs, the animation time, why it runs
    (None: a first run) and the page's session (None: no variables kept)."""

    source: str
    inputs: dict[str, float]
    time: float
    event: Event | None = None
    session: str | None = None


@dataclass(frozen=True)
class PoseRequest:
    """The body of ``/api/robot/pose``: joint values (their number and limits are the robot's to check)."""

    q: tuple[float, ...]


@dataclass(frozen=True)
class SolveRequest:
    """The body of ``/api/robot/solve``: the target pose, the configuration to start from, and whether only the
    target's position counts."""

    position: tuple[float, ...]
    quaternion: tuple[float, ...]
    q0: tuple[float, ...]
    position_only: bool


@dataclass(frozen=True)
class AnalyticRequest:
    """The body of ``/api/robot/analytic``: the target pose, and the swivel angle, the branch and the current
    configuration where the page gives them (None where not)."""

    position: tuple[float, ...]
    quaternion: tuple[float, ...]
    swivel: float | None
    branch: int | None
    q: tuple[float, ...] | None


def _object(body: bytes) -> dict[str, Any]:
    """A POST body as a JSON object; :class:`RequestError` (400) otherwise."""
    try:
        value = json.loads(body)
    except ValueError as error:  # not JSON, not UTF-8, or an integer of thousands of digits
        raise RequestError(HTTPStatus.BAD_REQUEST, f"the body is not JSON: {error}") from None
    if not isinstance(value, dict):
        raise RequestError(HTTPStatus.BAD_REQUEST, f"the body must be a JSON object, not {_kind(value)}")
    return value


def parse_request(body: bytes) -> ScriptRequest:
    """Check a script route's body in one place: a JSON object with a ``source`` string that encodes as UTF-8,
    ``inputs`` an object of finite numbers and ``time`` a finite number; :class:`RequestError` (400) otherwise."""
    value = _object(body)
    source = value.get("source")
    if not isinstance(source, str):
        raise RequestError(HTTPStatus.BAD_REQUEST, f"'source' must be a string, not {_kind(source)}")
    try:
        source.encode("utf-8")
    except UnicodeEncodeError as error:  # a lone surrogate such as "\ud800"
        raise RequestError(
            HTTPStatus.BAD_REQUEST, f"'source' is not valid Unicode text ({error.reason} at character {error.start})"
        ) from None
    inputs = value.get("inputs", {})
    if not isinstance(inputs, dict):
        raise RequestError(HTTPStatus.BAD_REQUEST, f"'inputs' must be an object, not {_kind(inputs)}")
    time_ = _finite("'time'", value.get("time", 0.0))
    event = None if value.get("event") is None else _event(value["event"], time_)
    session = value.get("session")
    if session is not None and not (
        isinstance(session, str)
        and 0 < len(session) <= 64
        and session.isascii()
        and session.replace("-", "").replace("_", "").isalnum()
    ):
        raise RequestError(HTTPStatus.BAD_REQUEST, "'session' must be 1 to 64 letters, digits, '-' or '_'")
    return ScriptRequest(
        source, {name: _finite(f"inputs[{name!r}]", v) for name, v in inputs.items()}, time_, event, session
    )


def _event(value: Any, time_: float) -> Event:
    """A run's ``event`` object as a :class:`cgalab.clu.events.Event` at ``time_``; :class:`RequestError` (400)."""
    if not isinstance(value, dict):
        raise RequestError(HTTPStatus.BAD_REQUEST, f"'event' must be an object, not {_kind(value)}")
    mode = value.get("exec_mode", EM_NEW | EM_CHANGE)
    if isinstance(mode, bool) or not isinstance(mode, int) or not 0 <= mode <= ALL_MODES:
        raise RequestError(
            HTTPStatus.BAD_REQUEST,
            f"'exec_mode' must be an integer of the EM_ flags, 0 to {ALL_MODES}, not {_shown(repr(mode))}",
        )
    dtime = _finite("'dtime'", value.get("dtime", 0.0))
    if dtime < 0:
        raise RequestError(HTTPStatus.BAD_REQUEST, "'dtime' must not be negative")
    tool_name = value.get("tool_name", "")
    if not isinstance(tool_name, str) or len(tool_name) > MAX_NAME:
        raise RequestError(HTTPStatus.BAD_REQUEST, f"'tool_name' must be a string of at most {MAX_NAME} characters")
    tools = value.get("tools", {})
    if not isinstance(tools, dict) or len(tools) > MAX_TOOLS:
        raise RequestError(HTTPStatus.BAD_REQUEST, f"'tools' must be an object of at most {MAX_TOOLS} values")
    checked: dict[str, Any] = {}
    for name, tool in tools.items():
        if len(name) > MAX_NAME:
            raise RequestError(HTTPStatus.BAD_REQUEST, f"a tool's name has at most {MAX_NAME} characters")
        if isinstance(tool, str):
            if len(tool) > MAX_TOOL_TEXT:
                raise RequestError(HTTPStatus.BAD_REQUEST, f"tools[{_shown(name)}] has over {MAX_TOOL_TEXT} characters")
            checked[name] = tool
        else:
            checked[name] = _finite(f"tools[{_shown(name)}]", tool)
    for text in [tool_name, *checked, *(t for t in checked.values() if isinstance(t, str))]:
        try:
            text.encode("utf-8")
        except UnicodeEncodeError as error:
            raise RequestError(
                HTTPStatus.BAD_REQUEST, f"the event's text is not valid Unicode ({error.reason})"
            ) from None
    return Event(mode, time_, dtime, tool_name, tuple(checked.items()), _mouse(value.get("mouse", {})))


def _triple(name: str, value: Any) -> tuple[float, float, float]:
    x, y, z = _numbers(name, value, 3)
    return x, y, z


def _mouse(value: Any) -> tuple[tuple[int, tuple[float, float, float], tuple[float, float, float]], ...]:
    """The event's ``mouse``: ``{"1": {"rotation": [3 numbers], "translation": [3 numbers]}, ...}``, modes "1" to
    "9", as :class:`~cgalab.clu.events.Event`'s (mode, rotation, translation); :class:`RequestError` (400)."""
    if not isinstance(value, dict) or not all(isinstance(k, str) and k in "123456789" and len(k) == 1 for k in value):
        raise RequestError(HTTPStatus.BAD_REQUEST, "'mouse' must be an object of mouse modes '1' to '9'")
    modes = []
    for mode, values in sorted(value.items()):
        if not isinstance(values, dict):
            raise RequestError(HTTPStatus.BAD_REQUEST, f"mouse[{mode!r}] must be an object, not {_kind(values)}")
        modes.append(
            (
                int(mode),
                _triple(f"mouse[{mode!r}].rotation", values.get("rotation", [0, 0, 0])),
                _triple(f"mouse[{mode!r}].translation", values.get("translation", [0, 0, 0])),
            )
        )
    return tuple(modes)


def parse_pose(body: bytes) -> PoseRequest:
    """``{"q": [numbers]}``, each finite; :class:`RequestError` (400) otherwise."""
    return PoseRequest(_numbers("q", _object(body).get("q")))


def parse_solve(body: bytes) -> SolveRequest:
    """``{"position": [3 numbers], "quaternion": [4 numbers], "q0": [numbers], "position_only": bool}``, the
    numbers finite; :class:`RequestError` (400) otherwise."""
    value = _object(body)
    position_only = value.get("position_only", False)
    if not isinstance(position_only, bool):
        raise RequestError(HTTPStatus.BAD_REQUEST, f"'position_only' must be a boolean, not {_kind(position_only)}")
    return SolveRequest(
        _numbers("position", value.get("position"), 3),
        _numbers("quaternion", value.get("quaternion"), 4),
        _numbers("q0", value.get("q0")),
        position_only,
    )


def parse_analytic(body: bytes) -> AnalyticRequest:
    """``{"position": [3 numbers], "quaternion": [4 numbers], "swivel": number, "branch": integer >= 0, "q":
    [numbers]}``, the last three optional (or null), the numbers finite; :class:`RequestError` (400) otherwise."""
    value = _object(body)
    swivel, branch, q = value.get("swivel"), value.get("branch"), value.get("q")
    if branch is not None and (isinstance(branch, bool) or not isinstance(branch, int) or branch < 0):
        raise RequestError(HTTPStatus.BAD_REQUEST, f"'branch' must be an integer from 0, not {_shown(repr(branch))}")
    return AnalyticRequest(
        _numbers("position", value.get("position"), 3),
        _numbers("quaternion", value.get("quaternion"), 4),
        None if swivel is None else _finite("'swivel'", swivel),
        branch,
        None if q is None else _numbers("q", q),
    )


def _numbers(name: str, value: Any, length: int | None = None) -> tuple[float, ...]:
    """An array of finite numbers (of ``length`` entries where given) as floats; :class:`RequestError` otherwise."""
    if not isinstance(value, list):
        raise RequestError(HTTPStatus.BAD_REQUEST, f"'{name}' must be an array of numbers, not {_kind(value)}")
    if length is not None and len(value) != length:
        raise RequestError(HTTPStatus.BAD_REQUEST, f"'{name}' must have {length} numbers, got {len(value)}")
    return tuple(_finite(f"{name}[{k}]", x) for k, x in enumerate(value))


def _finite(name: str, value: Any) -> float:
    """``value`` as a float, or a :class:`RequestError` if it is not a number or not finite as a float."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise RequestError(HTTPStatus.BAD_REQUEST, f"{name} must be a number, not {_kind(value)}")
    try:
        number = float(value)
    except OverflowError:  # an integer beyond the floats
        number = math.inf
    if not math.isfinite(number):
        raise RequestError(HTTPStatus.BAD_REQUEST, f"{name} must be a finite number")
    return number


def _kind(value: Any) -> str:
    """The JSON name of a value's type, for messages."""
    names = {dict: "an object", list: "an array", str: "a string", bool: "a boolean", type(None): "null"}
    return names.get(type(value), "a number")


def _shown(text: str, limit: int = 80) -> str:
    """A client's text quoted for a message, cut to ``limit`` characters."""
    return repr(text if len(text) <= limit else text[:limit] + "...")


class ViewerServer(ThreadingHTTPServer):
    """The server of one ``cgalab view`` session (bound to 127.0.0.1; ``port=0`` picks a free port).

    ``script`` is resolved once, here: saves go to that file (through a symlink present now). ``request_timeout``
    is the seconds a connection may stay idle or take to send a request before it is closed. ``robot``: serve
    the robot's page and routes (module docstring) instead of the editor's page.
    """

    daemon_threads = True
    allow_reuse_address = True

    def __init__(
        self,
        script: str | pathlib.Path | None = None,
        port: int = 0,
        inputs: dict[str, Any] | None = None,
        token: str | None = None,
        time_limit: float = RUN_TIME_LIMIT,
        request_timeout: float = REQUEST_TIMEOUT,
        robot: Robot | None = None,
    ):
        self.robot = robot
        self.script = pathlib.Path(script) if script else None
        self.target = self.script.resolve() if self.script else None
        self.source = self.target.read_text(encoding="utf-8") if self.target else DEFAULT_SOURCE
        if self.target:
            remove_stale_partials(self.target)  # what saves of a server that was killed left beside the file
        self.inputs = dict(inputs or {})
        self.token = token or secrets.token_urlsafe(24)
        self.time_limit = time_limit
        self.request_timeout = request_timeout
        self.save_lock = threading.Lock()
        self.sessions = Sessions()  # the variables each page's last run left
        super().__init__(("127.0.0.1", port), _Handler)

    @property
    def port(self) -> int:
        return self.server_address[1]

    @property
    def origin(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    @property
    def hosts(self) -> tuple[str, ...]:
        """The ``Host`` headers the server answers: its names with its port (or without, when that is 80)."""
        bare = LOCAL_NAMES if self.port == 80 else ()
        return tuple(f"{name}:{self.port}" for name in LOCAL_NAMES) + bare

    @property
    def url(self) -> str:
        return f"{self.origin}/?token={self.token}"

    def handle_error(self, request: Any, client_address: Any) -> None:
        """A client that resets its connection is no error of the server's; print the rest (socketserver's way)."""
        if not isinstance(sys.exception(), ConnectionError):
            super().handle_error(request, client_address)

    def save(self, source: str) -> pathlib.Path:
        """Replace the script's file by ``source`` (UTF-8) atomically, then make it the server's source.

        :class:`RequestError` where there is no file (409), the target is now a directory (409) or cannot be
        written (500); the file is then left as it was.
        """
        if self.target is None:
            raise RequestError(HTTPStatus.CONFLICT, "started without a file: nothing to save to")
        data = source.encode("utf-8")
        with self.save_lock:
            try:
                write_atomic(self.target, data)
            except IsADirectoryError:
                raise RequestError(HTTPStatus.CONFLICT, f"cannot save: {self.target} is a directory") from None
            except OSError as error:
                raise RequestError(
                    HTTPStatus.INTERNAL_SERVER_ERROR, f"cannot save {self.target}: {error.strerror or error}"
                ) from None
            self.source = source
        return self.target


def _run(server: ViewerServer, request: ScriptRequest) -> dict[str, Any]:
    """A run for the page: with the variables its session's last run of this text left (and EM_CHANGE where
    there are none: the first run after reading the script), keeping what this one leaves."""
    event, state = request.event, None
    if request.session is not None:
        state = server.sessions.take(request.session, request.source)
        if state is None and event is not None:
            event = dataclasses.replace(event, exec_mode=event.exec_mode | EM_CHANGE)
    folder = str(server.target.parent) if server.target else None
    response = evaluate(request.source, request.inputs, request.time, server.time_limit, event, state, folder)
    variables = response.pop("variables", None)
    if request.session is not None and variables is not None:
        try:
            server.sessions.keep(request.session, request.source, variables)
        except StateTooLarge as error:
            response["error"] = {"message": str(error), "line": 0, "column": 0, "text": str(error)}
    return response


def _kernel(server: ViewerServer, request: ScriptRequest) -> dict[str, Any]:
    return scene_kernel(request.source, tuple(sorted(request.inputs.items())), request.time, server.time_limit)


def _save(server: ViewerServer, request: ScriptRequest) -> dict[str, Any]:
    return {"saved": str(server.save(request.source))}


def _robot(server: ViewerServer) -> Robot:
    if server.robot is None:
        raise RequestError(HTTPStatus.NOT_FOUND, "no robot: this server was started without --robot")
    return server.robot


def _pose(server: ViewerServer, request: PoseRequest) -> dict[str, Any]:
    robot = _robot(server)
    try:
        return robot.pose(request.q)
    except CGAError as error:  # the number of joint values, their limits
        raise RequestError(HTTPStatus.BAD_REQUEST, str(error)) from None


def _solve(server: ViewerServer, request: SolveRequest) -> dict[str, Any]:
    robot = _robot(server)
    try:
        return robot.solve(request.position, request.quaternion, request.q0, request.position_only)
    except CGAError as error:  # q0's length and limits, a zero quaternion
        raise RequestError(HTTPStatus.BAD_REQUEST, str(error)) from None


def _analytic(server: ViewerServer, request: AnalyticRequest) -> dict[str, Any]:
    robot = _robot(server)
    if robot.chain.family is None:
        raise RequestError(
            HTTPStatus.CONFLICT,
            f"{robot.chain.name} has no closed-form inverse kinematics "
            "(chain.family is None): drag its target for the numeric IK "
            "(/api/robot/solve)",
        )
    try:
        return robot.analytic(request.position, request.quaternion, request.swivel, request.branch, request.q)
    except CGAError as error:  # q's length and limits, a zero quaternion, a branch beyond the eighth
        raise RequestError(HTTPStatus.BAD_REQUEST, str(error)) from None


#: each POST route: the parser that checks its body (a typed record, or RequestError 400) and what answers it
POST_ROUTES: dict[str, tuple[Callable[[bytes], Any], Callable[[ViewerServer, Any], dict[str, Any]]]] = {
    "/api/run": (parse_request, _run),
    "/api/kernel": (parse_request, _kernel),
    "/api/save": (parse_request, _save),
    "/api/robot/pose": (parse_pose, _pose),
    "/api/robot/solve": (parse_solve, _solve),
    "/api/robot/analytic": (parse_analytic, _analytic),
}


class _DeadlineReader(io.RawIOBase):
    """The socket as the handler reads it: each receive waits at most until the handler's ``deadline``, and
    past it raises TimeoutError (which http.server answers by closing the connection, and a body read by 408)."""

    def __init__(self, connection: socket.socket, handler: _Handler):
        self.connection, self.handler = connection, handler

    def readable(self) -> bool:
        return True

    def readinto(self, buffer: Any) -> int:
        remaining = self.handler.deadline - time.monotonic()
        if remaining <= 0:
            raise TimeoutError("the request took too long to arrive")
        self.connection.settimeout(remaining)
        return self.connection.recv_into(buffer)


class _Handler(BaseHTTPRequestHandler):
    server: ViewerServer
    protocol_version = "HTTP/1.1"
    # a request line that is not HTTP/1.x (garbage, or the bytes after a GET that had a body but no length) is
    # answered as HTTP/1.1: http.server's default, 0.9, sends the error without a status line or headers
    default_request_version = "HTTP/1.1"

    def log_message(self, format: str, *args: Any) -> None:  # quiet: the terminal shows the URL only
        pass

    def setup(self) -> None:
        self.timeout = self.server.request_timeout  # type: ignore[misc]  # the socket's timeout, read per handler
        self.limit: float = self.server.request_timeout  # (the same, typed): idle and half-sent requests end
        self._responded = False  # per request: whether its answer has begun
        self._failed = False  # per connection: whether it ends in an error answer
        self.deadline = time.monotonic() + self.limit
        super().setup()
        self.rfile = io.BufferedReader(_DeadlineReader(self.connection, self), 1 << 16)

    def handle_one_request(self) -> None:
        """One request, which must arrive whole (request line, headers, body) within ``request_timeout`` of
        when the server began to wait for it: a client sending a byte now and then cannot hold the thread."""
        self.deadline = time.monotonic() + self.limit
        super().handle_one_request()

    def finish(self) -> None:
        super().finish()
        if self._failed:
            self._close_gently()

    def _close_gently(self) -> None:
        """After an error answer, stop sending and drop what the client still sends (at most 16 MB, for at most
        ``request_timeout``): a socket closed with unread data resets the connection, and the client could lose
        the answer before it reads it (a too large body, a body after a refused header)."""
        try:
            self.connection.shutdown(socket.SHUT_WR)
            deadline = time.monotonic() + self.limit
            left = 16 * MAX_BODY
            while left > 0 and (remaining := deadline - time.monotonic()) > 0:
                self.connection.settimeout(remaining)
                chunk = self.connection.recv(1 << 16)
                if not chunk:
                    break
                left -= len(chunk)
        except OSError:  # the client has gone, or is too slow: close anyway
            pass

    # -------------------------------------------------------------------------------------------- responses
    def _send(self, status: int, body: bytes, content_type: str = "application/json") -> None:
        self._responded = True
        self.send_response(status)
        self.send_header("Content-Type", content_type)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("X-Content-Type-Options", "nosniff")
        if self.close_connection:
            self.send_header("Connection", "close")
        self.end_headers()
        self.wfile.write(body)

    def _json(self, status: int, value: Any) -> None:
        self._send(status, json.dumps(value, allow_nan=False).encode())

    def send_error(self, code: int, message: str | None = None, explain: str | None = None) -> None:
        """Every error response, ours and http.server's (a bad request line, an unknown method), as
        ``{"error": {"message"}}``; the connection then closes, since the rest of the request is unread."""
        status = HTTPStatus(code)
        self.close_connection = self._failed = True
        self._json(status, {"error": {"message": message or f"{status.phrase}: {status.description}"}})

    def _answer(self, route: Callable[[], None]) -> None:
        """Run one route; answer every failure with a JSON error, so that no request ends in a dropped connection."""
        self._responded = False
        try:
            self._check_host()
            route()
        except RequestError as error:
            self._fail(error.status, error.message)
        except TimeoutError:
            self._fail(HTTPStatus.REQUEST_TIMEOUT, f"the request took longer than {self.timeout} s to arrive")
        except ConnectionError:  # the client has gone: nobody to answer
            self.close_connection = True
        except Exception as error:  # a bug: report it here, answer it there
            traceback.print_exc(file=sys.stderr)
            self._fail(HTTPStatus.INTERNAL_SERVER_ERROR, f"internal error: {type(error).__name__}: {error}")

    def _fail(self, status: int, message: str) -> None:
        """Send an error response, unless one has already begun (then only close the connection)."""
        if self._responded:
            self.close_connection = True
            return
        try:
            self.send_error(status, message)
        except OSError:  # the client does not read (a timeout) or has gone
            self.close_connection = True

    # -------------------------------------------------------------------------------------------- checks
    def _check_host(self) -> None:
        """The ``Host`` must be the server itself (``127.0.0.1:PORT`` or ``localhost:PORT``): a page of another
        name that a DNS server rebinds to 127.0.0.1 sends its own name and is refused."""
        hosts = self.headers.get_all("Host") or []
        if len(hosts) != 1:
            raise RequestError(HTTPStatus.BAD_REQUEST, "a request needs one Host header")
        if hosts[0].strip().lower() not in self.server.hosts:
            raise RequestError(
                HTTPStatus.FORBIDDEN,
                f"wrong host {_shown(hosts[0])}: this server answers to {' and '.join(self.server.hosts)} only",
            )

    def _authorize(self, token: str | None) -> None:
        """The session's token, and the page's own origin where the browser names one; 403 otherwise."""
        origin = self.headers.get("Origin")
        if origin is not None and origin not in [f"http://{host}" for host in self.server.hosts]:
            raise RequestError(HTTPStatus.FORBIDDEN, f"foreign origin {_shown(origin)}")
        given = (token or "").encode("utf-8", "surrogatepass")  # bytes: any text compares, none crashes
        if not given or not secrets.compare_digest(given, self.server.token.encode()):
            raise RequestError(HTTPStatus.FORBIDDEN, "missing or wrong session token")

    def _body(self) -> bytes:
        """The request's body, read only when it is framed plainly: one ``Content-Length`` of at most MAX_BODY."""
        if "Transfer-Encoding" in self.headers:
            raise RequestError(HTTPStatus.LENGTH_REQUIRED, "chunked bodies are not accepted: send a Content-Length")
        lengths = set(self.headers.get_all("Content-Length") or [])
        if not lengths:
            raise RequestError(HTTPStatus.LENGTH_REQUIRED, "a POST needs a Content-Length")
        text = lengths.pop().strip()
        if lengths or not (text.isascii() and text.isdigit()):
            raise RequestError(HTTPStatus.BAD_REQUEST, f"bad Content-Length {_shown(text)}")
        if len(text) > 18 or int(text) > MAX_BODY:  # read by _close_gently, after the answer
            raise RequestError(HTTPStatus.REQUEST_ENTITY_TOO_LARGE, f"request too large (over {MAX_BODY} bytes)")
        return self._read(int(text))

    def _read(self, length: int) -> bytes:
        """``length`` bytes of body, by the request's deadline (TimeoutError otherwise: :class:`_DeadlineReader`)."""
        chunks, left = [], length
        while left:
            chunk = self.rfile.read1(min(left, 1 << 16))
            if not chunk:
                raise RequestError(HTTPStatus.BAD_REQUEST, f"the body ended after {length - left} of {length} bytes")
            chunks.append(chunk)
            left -= len(chunk)
        return b"".join(chunks)

    # -------------------------------------------------------------------------------------------- routes
    def do_GET(self) -> None:  # noqa: N802 - the http.server protocol
        self._answer(self._get)

    def do_POST(self) -> None:  # noqa: N802 - the http.server protocol
        self._answer(self._post)

    def _get(self) -> None:
        if "Transfer-Encoding" in self.headers or self.headers.get("Content-Length", "0").strip() != "0":
            self.close_connection = True  # a body that is never read must not be taken for the next request
        url = urlparse(self.path)
        if url.path == "/":
            self._authorize(parse_qs(url.query).get("token", [None])[0])
            page = (ROBOT_PAGE if self.server.robot else PAGE).read_text(encoding="utf-8")
            page = page.replace("{{TOKEN}}", self.server.token)
            self._send(HTTPStatus.OK, page.encode(), "text/html; charset=utf-8")
        elif url.path.startswith("/static/"):
            name = url.path.removeprefix("/static/")
            path = (STATIC / name).resolve()
            if STATIC.resolve() not in path.parents or not path.is_file():
                hint = " (the bundle is built by `make demo` / `make test`)" if name.startswith("app.") else ""
                raise RequestError(HTTPStatus.NOT_FOUND, f"no file {name}{hint}")
            self._send(HTTPStatus.OK, path.read_bytes(), TYPES.get(path.suffix, "application/octet-stream"))
        elif url.path == "/favicon.ico":
            self._send(HTTPStatus.NO_CONTENT, b"", "image/x-icon")
        elif url.path == "/api/script":
            self._authorize(self.headers.get("X-Cgalab-Token"))
            self._json(
                HTTPStatus.OK,
                {
                    "source": self.server.source,
                    "inputs": self.server.inputs,
                    "path": str(self.server.script) if self.server.script else None,
                },
            )
        elif url.path == "/api/robot":
            self._authorize(self.headers.get("X-Cgalab-Token"))
            self._json(HTTPStatus.OK, _robot(self.server).description())
        elif url.path.startswith(MESH_ROUTE):
            self._authorize(self.headers.get("X-Cgalab-Token"))
            self._mesh(url.path.removeprefix(MESH_ROUTE))
        else:
            raise RequestError(HTTPStatus.NOT_FOUND, f"no page {url.path}")

    def _mesh(self, index: str) -> None:
        """The mesh file of that index in the robot's list (only digits name one: no path reaches the disk)."""
        meshes = _robot(self.server).meshes
        if not (index.isascii() and index.isdigit() and len(index) < 6 and int(index) < len(meshes)):
            raise RequestError(HTTPStatus.NOT_FOUND, f"no mesh {_shown(index)}: the robot has {len(meshes)}")
        mesh = meshes[int(index)]
        try:
            data = mesh.path.read_bytes()
        except OSError as error:  # removed or unreadable since the server started
            raise RequestError(HTTPStatus.NOT_FOUND, f"cannot read {mesh.filename}: {error.strerror}") from None
        self._send(HTTPStatus.OK, data, mesh.media_type)

    def _post(self) -> None:
        url = urlparse(self.path)
        self._authorize(self.headers.get("X-Cgalab-Token"))
        route = POST_ROUTES.get(url.path)
        if route is None:
            raise RequestError(HTTPStatus.NOT_FOUND, f"no API {url.path}")
        if url.path.startswith("/api/robot/"):
            _robot(self.server)  # 404 without a robot, whatever the body
        parse, answer = route
        self._json(HTTPStatus.OK, answer(self.server, parse(self._body())))
