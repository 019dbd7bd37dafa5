"""The ``cgalab`` command line."""

from __future__ import annotations

import argparse
from collections.abc import Sequence


def demo() -> None:
    """Print the thesis's worked examples: the sphere translation (eq. 2.40-2.45) and a circle intersection."""
    from cgalab import cga

    e1, einf, e0 = cga.e1, cga.einf, cga.e0
    print("cgalab demo: the conformal algebra G(4,1) on e1, e2, e3, einf, e0 (thesis Table 2.4)\n")
    sphere = -einf + e0
    translator = 1 - 2 * e1 * einf
    print("Translation of a sphere (thesis eq. 2.40-2.45)")
    print(f"  S = {sphere}            the sphere of radius sqrt(2) at the origin, S = P - r^2/2 einf (eq. 2.24)")
    print(f"  T = {translator}         translator by t = 4 e1, T = 1 - t einf / 2 (eq. 2.42)")
    moved = cga.apply(translator, sphere)
    found = cga.classify(moved)
    print(f"  T S ~T = {moved}  (eq. 2.45: a {found.kind} of radius {found.radius:.6g} at {_clean(found.center)})\n")

    s1 = cga.sphere([0, 0, 0], 1.0)
    s2 = cga.sphere([1, 0, 0], 1.0)
    circle = s1 ^ s2
    print("Intersection of two spheres: Z = S1 ^ S2 (thesis eq. 2.28)")
    print(f"  S1 = {s1}")
    print(f"  S2 = {s2}")
    print(f"  Z  = {circle}")
    z = cga.classify(circle)
    print(
        f"  classify(Z): {z.kind}, centre {_clean(z.center)}, radius {z.radius:.6g} (sqrt(3)/2), "
        f"normal {_clean(z.normal)}"
    )
    on_circle = cga.point([0.5, 3**0.5 / 2, 0])
    off_circle = cga.point([0.5, 0, 0])
    print(f"  P(0.5, sqrt(3)/2, 0) | Z = {(on_circle | circle).prune(1e-12)}   (on the circle: zero)")
    print(f"  P(0.5, 0, 0) | Z         = {(off_circle | circle).prune(1e-12)}   (inside it: not zero)")
    plane = cga.plane([0, 0, 1], 0.0)
    pair = circle ^ plane
    first, second = cga.dissect(pair)
    print(
        f"  Z ^ (plane z = 0) is a point pair (eq. 2.33) at {_clean(cga.down(first))} and "
        f"{_clean(cga.down(second))} (eq. 6.11)"
    )


def _clean(values) -> list[float]:
    """Coordinates rounded for printing, without negative zeros."""
    import numpy as np

    return (np.round(values, 6) + 0.0).tolist()


#: algorithms of the library that ``cgalab compile`` knows by name
BUILTIN_KERNELS = ("arm7",)


def read_script(file: str) -> str:
    """The text of a script file (an OSError where it is missing or a folder, UnicodeDecodeError if not UTF-8)."""
    with open(file, encoding="utf-8") as f:
        return f.read()


def write_output(file: str, text: str) -> None:
    """Write ``text`` to ``file`` atomically: a failed write (a missing folder, a full disk) leaves no half file."""
    from cgalab.files import write_atomic

    try:
        write_atomic(file, text.encode("utf-8"))
    except OSError as error:
        if error.strerror:
            error.filename = file  # not the temporary file beside it
        raise


def compile_command(file: str, target: str, output: str | None, function: str | None) -> int:
    """``cgalab compile FILE``: emit the C, NumPy or JavaScript of a compiled algorithm.

    FILE is a Python file defining ``cgalab.compile``-d functions (``--function`` picks one when there are
    several), a CLUScript (``.clu``: its free variables become inputs and its ``?`` values outputs, see
    :mod:`cgalab.clu.compile`), or the name of a library algorithm (``arm7``: the 7-DOF arm IK of sec. 7.2).
    """
    import sys

    kernel = _kernel_of(file, function)
    text = kernel.source(target)
    if output:
        write_output(output, text)
        counts = ", ".join(f"{v} {k}" for k, v in kernel.operations().items())
        print(f"wrote {output}: {kernel.name}, {len(kernel.graph.nodes)} nodes ({counts})")
    else:
        sys.stdout.write(text)
    return 0


def _kernel_of(file: str, function: str | None):
    """The compiled function that ``cgalab compile FILE`` emits."""
    import pathlib
    import re
    import runpy

    from cgalab.compiler import CompiledFunction
    from cgalab.compiler.graph import is_kernel_name
    from cgalab.errors import ParameterError

    if file in BUILTIN_KERNELS:
        from cgalab.kinematics import arm7

        return arm7._compiled(False, "numpy")
    source = read_script(file)  # a missing, folder or non-UTF-8 file fails here, for .py files too
    if file.endswith(".clu"):
        from cgalab.clu.compile import compile_script

        stem = re.sub(r"\W", "_", pathlib.Path(file).stem)
        return compile_script(source, name=stem if is_kernel_name(stem) else "script", backend="numpy")
    namespace = runpy.run_path(file)
    kernels = {k: v for k, v in namespace.items() if isinstance(v, CompiledFunction)}
    if function is not None:
        if function not in kernels:
            raise ParameterError(f"{file} has no compiled function {function!r} (it has: {sorted(kernels)})")
        return kernels[function]
    if len(kernels) == 1:
        return next(iter(kernels.values()))
    raise ParameterError(
        f"{file} defines {len(kernels)} compiled functions {sorted(kernels)}: choose one with --function"
        if kernels
        else f"{file} defines no function made with cgalab.compile"
    )


def run_command(
    file: str,
    inputs: dict[str, str],
    time: float,
    as_json: bool,
    dialect: str = "auto",
    exec_mode: int = 3,
    dtime: float = 0.0,
    tools: dict[str, str] | None = None,
    tool_name: str = "",
) -> int:
    """``cgalab run FILE``: run a CLUScript; print its ``?`` values and its scene (or both as JSON). The run is
    the event ``exec_mode`` (CLUCalc's ExecMode, EM_NEW | EM_CHANGE by default: a first run) at ``time``,
    with the ``tools`` (sliders,
    check boxes ... by name) set to the values given, the others at their initial values."""
    import json
    import pathlib
    import sys

    from cgalab import clu

    source = read_script(file)
    event = clu.Event(exec_mode, time, dtime, tool_name, tuple((tools or {}).items()))
    try:
        result = clu.run(
            source,
            inputs=inputs,
            time=time,
            dialect=dialect,
            event=event,
            folder=str(pathlib.Path(file).resolve().parent),
        )
    except clu.ScriptError as error:
        print(f"{file}: {error}", file=sys.stderr)
        return 1
    for warning in result.warnings:
        print(f"{file}: warning: {warning}", file=sys.stderr)
    if as_json:
        print(json.dumps(result.to_json(), indent=1))
        return 0
    for name, text in result.prints:
        print(f"{name} = {text}")
    for entry in result.scene:
        where = entry.get("center") or entry.get("support") or ""
        print(
            f"draw {entry['kind']:<10} {entry['name']:<12} line {entry['line']:<4} "
            f"{'' if entry.get('real', True) else '(imaginary) '}{where}"
        )
    for widget in result.widgets:
        value = "" if widget.value is None else clu.values.as_text(widget.value)
        print(f"tool {widget.kind:<10} {widget.name!r} = {value}")
    return 0


def view_command(
    file: str | None,
    port: int,
    open_browser: bool,
    inputs: dict[str, float],
    robot: str | None = None,
    base: str | None = None,
    tip: str | None = None,
    home: list[float] | None = None,
) -> int:
    """``cgalab view [FILE]``: serve the editor, 3D view and output pane until interrupted; ``--robot FILE.urdf``:
    the robot's chain from ``base`` to ``tip`` instead, shown first at ``home`` (read before the server starts:
    a bad file, an unknown link or a bad ``home`` is an error of the command)."""
    from cgalab.viewer import Robot, serve

    model = Robot.load(robot, base, tip, home) if robot else None
    try:
        serve(file, port, open_browser, inputs, model)
    except OSError as error:
        if error.filename is None:  # not the script: the address (a port in use, or one below 1024)
            error.filename = f"127.0.0.1:{port}"
        raise
    return 0


def _numbers(text: str) -> list[float]:
    """``--home Q1,Q2,...`` of ``cgalab view --robot``: numbers separated by commas."""
    try:
        return [float(x) for x in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"takes numbers separated by commas, got {text!r}") from None


def _setting(text: str) -> tuple[str, str]:
    """``--set NAME=VALUE`` of ``cgalab run`` (checked by argparse: a bad one is a usage error)."""
    name, equals, value = text.partition("=")
    if not equals or not name.strip().isidentifier():
        raise argparse.ArgumentTypeError(f"takes NAME=VALUE (a number or an expression), got {text!r}")
    return name.strip(), value


def _tool_setting(text: str) -> tuple[str, str]:
    """``--tool NAME=VALUE`` of ``cgalab run``: a tool's name (any text without '=') and its value."""
    name, equals, value = text.rpartition("=")
    if not equals or not name.strip():
        raise argparse.ArgumentTypeError(f"takes NAME=VALUE, got {text!r}")
    return name.strip(), value


def _exec_mode(text: str) -> int:
    """``--exec-mode FLAGS`` of ``cgalab run``: CLUCalc's ExecMode flags by name or number."""
    from cgalab.clu.events import exec_mode

    try:
        return exec_mode(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def _number_setting(text: str) -> tuple[str, float]:
    """``--set NAME=NUMBER`` of ``cgalab view``: the starting value of a slider."""
    name, value = _setting(text)
    try:
        return name, float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"takes NAME=NUMBER, got {text!r}") from None


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="cgalab", description="Conformal Geometric Algebra toolkit")
    commands = parser.add_subparsers(dest="command", required=True)
    commands.add_parser("demo", help="print the thesis's worked examples")
    compiler = commands.add_parser("compile", help="emit C, NumPy or JavaScript for an algorithm")
    compiler.add_argument(
        "file", help=f"a Python file with cgalab.compile-d functions, a CLUScript (.clu), or one of {BUILTIN_KERNELS}"
    )
    compiler.add_argument("--target", choices=("c", "numpy", "js"), default="c")
    compiler.add_argument("-o", "--output", help="write here instead of standard output (replaced atomically)")
    compiler.add_argument("--function", help="which compiled function of FILE")
    runner = commands.add_parser("run", help="run a CLUScript: its printed values and its scene")
    runner.add_argument("file", help="a CLUScript (.clu)")
    runner.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        type=_setting,
        help="a free variable of the script: a number or an expression such as 'VecN3(1,0,0)' (repeatable)",
    )
    runner.add_argument("--time", type=float, default=0.0, help="the value of Time, for animated scripts")
    runner.add_argument(
        "--json", action="store_true", help='print {"prints": [...], "scene": [...], "widgets": [...]} as JSON'
    )
    runner.add_argument(
        "--dialect",
        choices=("auto", "clucalc", "gaalop"),
        default="auto",
        help="CLUCalc 4.3's meanings or GAALOP's (auto: GAALOP's where a line starts with #pragma)",
    )
    runner.add_argument(
        "--exec-mode",
        type=_exec_mode,
        default=3,
        metavar="FLAGS",
        help="CLUCalc's ExecMode for this run, e.g. EM_TOOL (default EM_NEW|EM_CHANGE, a first run)",
    )
    runner.add_argument("--dtime", type=float, default=0.0, help="the value of dTime (seconds since the last frame)")
    runner.add_argument(
        "--tool",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        type=_tool_setting,
        help="the value of a tool (Slider, CheckBox, Input ...) by its name (repeatable)",
    )
    runner.add_argument("--tool-name", default="", help="the value of ToolName (the tool that changed)")
    viewer = commands.add_parser("view", help="the editor, 3D view and output pane in the browser")
    viewer.add_argument("file", nargs="?", help="a CLUScript to open (default: a small example)")
    viewer.add_argument("--port", type=int, default=0, help="the port on 127.0.0.1 (default: a free one)")
    viewer.add_argument("--no-browser", action="store_true", help="only print the URL")
    viewer.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=NUMBER",
        type=_number_setting,
        help="the starting value of a free variable (a slider in the page)",
    )
    viewer.add_argument(
        "--robot",
        metavar="FILE.urdf",
        help="show a robot instead of a script: a slider per joint and an IK target to drag",
    )
    viewer.add_argument("--base", metavar="LINK", help="the robot's base link (default: the URDF's root)")
    viewer.add_argument("--tip", metavar="LINK", help="the robot's tip link (default: the one leaf below the base)")
    viewer.add_argument(
        "--home",
        metavar="Q1,Q2,...",
        type=_numbers,
        help="the robot's joint values shown first (default: the middle of every joint's range)",
    )
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """The ``cgalab`` command: its exit status (0; 1 for an error in a script it ran; 2 for a usage error).

    Every error of the library (:class:`~cgalab.errors.CGAError`) and of the files and ports a command uses
    (OSError, UnicodeDecodeError) is one line ``cgalab: error: ...`` and status 2, as argparse reports bad
    arguments, here in one place rather than in each command.
    """
    import sys

    from cgalab.errors import CGAError

    parser = _parser()
    args = parser.parse_args(argv)
    if args.command == "view" and args.robot is None and (args.base or args.tip or args.home):
        parser.error("--base, --tip and --home are options of a --robot")
    if args.command == "view" and args.robot is not None and (args.file or args.set):
        parser.error("--robot shows a robot, not a script: give no FILE and no --set with it")
    try:
        if args.command == "demo":
            demo()
            return 0
        if args.command == "run":
            return run_command(
                args.file,
                dict(args.set),
                args.time,
                args.json,
                args.dialect,
                args.exec_mode,
                args.dtime,
                dict(args.tool),
                args.tool_name,
            )
        if args.command == "compile":
            return compile_command(args.file, args.target, args.output, args.function)
        return view_command(
            args.file, args.port, not args.no_browser, dict(args.set), args.robot, args.base, args.tip, args.home
        )
    except BrokenPipeError:  # `cgalab compile ... | head`: the reader has what it wanted; say nothing, as cat does
        import os

        try:  # no second error when Python flushes standard output at exit
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        except (OSError, ValueError, AttributeError):  # standard output is no file (a capture)
            pass
        return 141  # 128 + SIGPIPE, the shell's status for a writer whose reader went away
    except (CGAError, OSError, UnicodeDecodeError) as error:
        file = getattr(args, "robot", None) or getattr(args, "file", None)
        print(f"cgalab: error: {_describe(error, file)}", file=sys.stderr)
        return 2


def _describe(error: Exception, file: str | None) -> str:
    """One line for an error: ``FILE: No such file or directory`` rather than ``[Errno 2] ...: 'FILE'``."""
    if isinstance(error, UnicodeDecodeError):
        return f"{file}: not UTF-8 text ({error.reason} at byte {error.start})"
    if isinstance(error, OSError) and error.strerror:
        return f"{error.filename}: {error.strerror}" if error.filename is not None else error.strerror
    return str(error) or type(error).__name__  # a compiler's diagnostics follow on the next lines
