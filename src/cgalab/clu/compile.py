"""A CLUScript as a compiled kernel: its free variables become inputs and its ``?`` values outputs.

The script runs once with symbolic numbers for its free variables (the compiler's tracing, sec. 2.13.2-2.13.3),
so the interpreter's operations on them build the compiler's expression graph; what the script prints is what
the kernel returns. Drawing, colours and modes do nothing while tracing. A script that branches on an input
(``if (x > 0)``) cannot be compiled; use the library's functions for such choices.
"""

from __future__ import annotations

from typing import Any

from cgalab.algebra import CGA, MultiVector
from cgalab.clu import builtins, syntax as s
from cgalab.clu.errors import ScriptError
from cgalab.clu.events import Event
from cgalab.clu.interpreter import Interpreter
from cgalab.clu.limits import TIME_LIMIT, Budget
from cgalab.clu.parser import parse
from cgalab.compiler.graph import is_leaf_name

#: the names every run predefines (the event's, ``true``, ``false``): never free variables
PREDEFINED = frozenset(Event().names()) | {"true", "false", "_P"}


def free_variables(program: tuple[Any, ...]) -> list[str]:
    """Names read before the script assigns them that are not predefined, in order of first use."""
    assigned: set[str] = set()
    found: list[str] = []
    macros = {node.name for node in program if isinstance(node, s.MacroDefinition)}

    def visit(node: Any, local: set[str] | None) -> None:
        match node:
            case s.Name():
                known = assigned | (local or set())
                if (
                    node.name not in known
                    and node.name not in builtins.CONSTANTS
                    and node.name not in PREDEFINED
                    and node.name not in macros
                    and node.name not in found
                ):
                    found.append(node.name)
            case s.Assign():
                visit(node.value, local)
                (local if local is not None and not node.is_global else assigned).add(node.name)
            case s.MacroDefinition():  # its body's assignments are its own
                body_locals: set[str] = set()
                for statement in node.body:
                    visit(statement, body_locals)
            case _:
                for child in s.children(node):
                    visit(child, local)

    for statement in program:
        visit(statement, None)
    return found


def compile_script(source: str, name: str = "script", backend: str = "auto", time: float = 0.0) -> Any:
    """The :class:`~cgalab.compiler.CompiledFunction` of a script: scalar inputs named after its free variables,
    outputs the values it prints (a dict by name, in order)."""
    from cgalab.compiler import CompiledFunction

    program = parse(source)
    inputs = free_variables(program)

    def kernel(**values: Any) -> dict[str, Any]:
        interpreter = Interpreter(values, time, tracing=True)
        try:
            interpreter.run(program)
        except ScriptError as error:
            raise error.located(source) from None
        outputs: dict[str, Any] = {}
        for printed, value in interpreter.result.values:
            outputs[printed if is_leaf_name(printed) else f"out{len(outputs)}"] = value
        if not outputs:
            raise ScriptError("the script prints nothing (?x = ...;): a compiled script returns what it prints")
        return outputs

    kernel.__name__ = name
    return CompiledFunction(kernel, {n: "scalar" for n in inputs}, backend=backend, name=name)


def reads_time(program: tuple[Any, ...]) -> bool:
    """Whether the script reads ``Time`` (an animation)."""

    def visit(node: Any) -> bool:
        if isinstance(node, s.Name):
            return node.name == "Time"
        return any(visit(child) for child in s.children(node))

    return any(visit(statement) for statement in program)


def compile_scene(
    source: str,
    inputs: dict[str, Any] | None = None,
    time: float = 0.0,
    backend: str = "numpy",
    max_steps: int = 20_000,
    budget: Budget | None = None,
) -> tuple[Any, list[dict[str, Any]]]:
    """The scene of a script as a kernel of its free variables and ``Time``, for the viewer's page.

    The script runs once as given (``inputs``, ``time``): that fixes what it draws and each drawable's kind. It
    then runs traced, and for each drawable the kernel returns the parameters of that kind
    (:func:`cgalab.cga.classify.parameters`, branch-free): output ``d{k}_{name}`` for the k-th draw. Returns the
    kernel and the layout: for each scene entry of the run, its draw ``k`` and parameter names. A script that draws
    an E3 or P3 value is not compiled (ScriptError: the viewer runs it on the server). Scripts that run
    more than ``max_steps`` steps (a loop drawing thousands of objects) are refused: their trace would be huge.
    ``budget`` (:class:`~cgalab.clu.limits.Budget`) is a deadline for all of it: both runs, the classification
    and the optimisation passes (the viewer's request limit).
    """
    from cgalab.cga.classify import classify, parameters
    from cgalab.compiler import CompiledFunction

    budget = budget or Budget(TIME_LIMIT)
    program = parse(source, budget)
    free = free_variables(program)
    budget.allow_steps(max_steps)
    plain = Interpreter(inputs, time, budget=budget)
    try:
        plain.run(program)
    except ScriptError as error:
        raise error.located(source) from None
    layout, kinds = [], {}
    for k, draw in enumerate(plain.draws):
        budget.pace(draw.line, 1)
        if not isinstance(draw.value, MultiVector) or draw.value.batch_shape != ():
            continue
        if draw.value.algebra is not CGA:  # the page pairs the layout with the scene's entries one to one
            raise ScriptError(
                f"a {draw.value.algebra.name} value is drawn ({draw.name}): only N3 (CGA) scenes are compiled",
                draw.line,
            ).located(source)
        reading = "standard" if draw.representation == "IPNS" else "direct"
        found = classify(draw.value, reading)  # as the scene classifies it (cgalab.clu.scene)
        if found.kind == "none":
            continue
        names = list(parameters(draw.value, found.kind, found.grade, reading))
        kinds[k] = (found.kind, found.grade, reading)
        layout.append({"draw": k, "parameters": names})
    animated = reads_time(program)

    def scene_kernel(**values: Any) -> dict[str, Any]:
        budget.allow_steps(max_steps)
        traced = Interpreter(
            {n: values[n] for n in free}, values["Time"] if animated else time, tracing=True, budget=budget
        )
        try:
            traced.run(program)
        except ScriptError as error:
            raise error.located(source) from None
        if len(traced.draws) != len(plain.draws):
            raise ScriptError(
                "the script draws a different number of objects for other inputs: its scene cannot be compiled"
            )
        outputs = {}
        for k, (kind, grade, reading) in kinds.items():
            value = traced.draws[k].value
            if not isinstance(value, MultiVector):
                raise ScriptError("a drawn value is not a multivector for other inputs: not compiled")
            for name, parameter in parameters(value, kind, grade, reading).items():
                outputs[f"d{k}_{name}"] = parameter
        return outputs

    specs = {n: "scalar" for n in free} | ({"Time": "scalar"} if animated else {})
    try:
        kernel = CompiledFunction(scene_kernel, specs, backend=backend, name="scene", check=budget.check)
    except ScriptError as error:
        raise error.located(source) from None
    return kernel, layout
