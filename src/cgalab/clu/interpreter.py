"""Running a parsed CLUScript on cgalab's conformal model: variables, macros, control flow, prints and drawing.

A script runs in one pass over its statements. Variables are global, except that assignments inside a macro
are local to the call (``::name = ...`` assigns the script's variable); reading a name looks in the macro's
locals, then the script's variables, then the inputs (the free variables, given by ``--set`` or the viewer),
then the predefined names of :mod:`cgalab.clu.builtins`. A macro ``Name = { ... }`` is called as ``Name(a, b)``,
sees its arguments as ``_P(1)``, ``_P(2)``, and returns the value of its last statement.

Every step (statement or expression) counts against the run's :class:`~cgalab.clu.limits.Budget`: a step
limit, a deadline and a size budget for the lists, strings and batches it builds, so a script can neither hang
nor exhaust the host; it reaches nothing outside the interpreter (no files, no network, no Python). Whatever
goes wrong comes out as a :class:`ScriptError` with the position of the step that failed.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from cgalab.algebra.numeric import is_symbolic
from cgalab.clu import builtins, syntax as s, values
from cgalab.clu.errors import ScriptError
from cgalab.clu.limits import MAX_STEPS, TIME_LIMIT, Budget, HeldList, flat_size
from cgalab.clu.scene import Draw, drawables
from cgalab.errors import CGAError

MAX_CALL_DEPTH = 30
DEFAULT_COLOUR = values.Colour(0.6, 0.6, 0.6)


@dataclass
class Result:
    """What a script produced: ``prints`` (name, text) in order, the ``scene`` (drawables, see
    :mod:`cgalab.clu.scene`), the final ``variables`` and whether it asked to be animated (``_DoAnimate``)."""

    prints: list[tuple[str, str]] = field(default_factory=list)
    scene: list[dict[str, Any]] = field(default_factory=list)
    values: list[tuple[str, Any]] = field(default_factory=list)  # what was printed, as values
    variables: dict[str, Any] = field(default_factory=dict)
    animate: bool = False

    def to_json(self) -> dict[str, Any]:
        """``{"prints": [[name, text], ...], "scene": [...], "animate": bool}``: plain JSON types only."""
        return {"prints": [list(p) for p in self.prints], "scene": self.scene, "animate": self.animate}


class _Break(Exception):
    pass


class _Frame:
    def __init__(self, name: str, arguments: list[Any]):
        self.name, self.arguments, self.variables = name, arguments, {}


def unparse(node: Any) -> str:
    """An expression's text, for the name of a drawn or printed expression that was not assigned."""
    if isinstance(node, s.Number):
        return f"{node.value:g}"
    if isinstance(node, s.String):
        return f'"{node.value}"'
    if isinstance(node, s.Name):
        return ("::" if node.is_global else "") + node.name
    if isinstance(node, s.Unary):
        return node.op + unparse(node.operand)
    if isinstance(node, s.Binary):
        return f"({unparse(node.left)} {node.op} {unparse(node.right)})" if node.op not in "^." else \
            f"({unparse(node.left)}{node.op}{unparse(node.right)})"
    if isinstance(node, s.Call):
        return f"{node.name}({', '.join(unparse(a) for a in node.arguments)})"
    if isinstance(node, s.ListLiteral):
        return "[" + ", ".join(unparse(a) for a in node.items) + "]"
    return "?"


class Interpreter:
    def __init__(self, inputs: dict[str, Any] | None = None, time: float = 0.0, max_steps: int = MAX_STEPS,
                 time_limit: float = TIME_LIMIT, tracing: bool = False, budget: Budget | None = None):
        self.tracing = tracing  # compiling (cgalab.clu.compile): no drawing
        self.budget = budget or Budget(time_limit, max_steps)
        self.last: Any = None  # the node being run: where a RecursionError is reported
        self.inputs = {name: _input_value(name, value) for name, value in (inputs or {}).items()}
        self.time = time if is_symbolic(time) else values.number(time, "Time")  # symbolic: compiling
        self.variables: dict[str, Any] = {}
        self.macros: dict[str, tuple[Any, ...]] = {}
        self.frames: list[_Frame] = []
        self.result = Result()
        self.colour = DEFAULT_COLOUR
        self.representation, self.style, self.imaginary = "IPNS", "SOLID", "SHOW"
        self.draws: list[Draw] = []
        self.loops = 0

    # ------------------------------------------------------------------------------------------------ running
    def run(self, program: tuple[Any, ...]) -> Result:
        with np.errstate(all="ignore"):
            for statement in program:
                self.execute(statement)
        self.result.variables = dict(self.variables)
        if not self.tracing:
            with np.errstate(all="ignore"):
                self.result.scene = drawables(self.draws, self.budget)
        animate = self.variables.get("_DoAnimate", 0.0)
        self.result.animate = isinstance(animate, float) and animate != 0
        return self.result

    def _tick(self, node: Any) -> None:
        self.last = node
        self.budget.step(node.line, node.column)

    def _built(self, value: Any, node: Any) -> Any:
        """``value``, just built by ``node``, counted against the size budget while the script holds it."""
        return self.budget.track(value, node.line, node.column)

    def block(self, statements: tuple[Any, ...]) -> Any:
        value = None
        for statement in statements:
            value = self.execute(statement)
        return value

    def execute(self, node: Any) -> Any:
        self._tick(node)
        if isinstance(node, s.Assign):
            value = self.evaluate(node.value)
            if value is None:
                raise ScriptError(f"the right-hand side of {node.name} = ... has no value", node.line, node.column)
            (self.variables if node.is_global else self._scope())[node.name] = value
            return value
        if isinstance(node, s.ExpressionStatement):
            return self.evaluate(node.expression)
        if isinstance(node, s.Show):
            return self._show(node)
        if isinstance(node, s.MacroDefinition):
            self.macros[node.name] = node.body
            return None
        if isinstance(node, s.If):
            if self.tracing:
                condition = values.simplify(self._operand(node.condition))
                if is_symbolic(condition):
                    return self._select(node, condition != 0)
                return self.block(node.then if values.truth(condition) else node.otherwise)
            if self._truth(node.condition):
                return self.block(node.then)
            return self.block(node.otherwise)
        if isinstance(node, s.Loop):
            self.loops += 1
            try:
                while True:
                    self._tick(node)
                    self.block(node.body)
            except _Break:
                return None
            finally:
                self.loops -= 1
        if isinstance(node, s.Break):
            if not self.loops:
                raise ScriptError("break outside a loop", node.line, node.column)
            raise _Break
        raise ScriptError(f"cannot run {type(node).__name__}", node.line, node.column)

    def _select(self, node: s.If, condition: Any) -> None:
        """Compiling, an ``if`` on the inputs runs both branches and selects each variable they assign per entry
        (branch-free, as the compiler needs: a select node for every coefficient)."""
        before = dict(self._scope())
        outcomes = []
        for branch in (node.then, node.otherwise):
            self._scope().clear()
            self._scope().update(before)
            printed = len(self.result.values)
            try:
                self.block(branch)
            except _Break:
                raise ScriptError("a break inside an if on the inputs cannot be compiled", node.line,
                                  node.column) from None
            if len(self.result.values) != printed:
                raise ScriptError("a ? inside an if on the inputs cannot be compiled: print after the if",
                                  node.line, node.column)
            outcomes.append(dict(self._scope()))
        merged = dict(before)
        for name in set(outcomes[0]) | set(outcomes[1]):
            a, b = outcomes[0].get(name), outcomes[1].get(name)
            if a is None or b is None:
                raise ScriptError(f"compiling: {name} is assigned in only one branch of an if on the inputs",
                                  node.line, node.column)
            merged[name] = a if a is b else _choose(condition, a, b)
        self._scope().clear()
        self._scope().update(merged)

    def _scope(self) -> dict[str, Any]:
        return self.frames[-1].variables if self.frames else self.variables

    def _truth(self, node: Any) -> bool:
        value = self.evaluate(node)
        try:
            return values.truth(value)
        except CGAError as error:
            raise ScriptError(str(error), node.line, node.column) from None

    def _show(self, node: s.Show) -> Any:
        inner = node.statement
        value = self.execute(inner)
        if isinstance(inner, s.Assign):
            name = inner.name
        else:
            expression = inner.expression
            name = expression.name if isinstance(expression, s.Name) else unparse(expression)
        if node.mode == "?":
            text = values.as_text(value, self.budget) if value is not None else "(no value)"
            self.result.prints.append((name, text))
            if value is not None:
                self.result.values.append((name, value))
            return value
        if isinstance(value, values.Colour):
            self.colour = value
        elif isinstance(value, values.Mode):
            self._set_mode(value)
        elif value is not None:
            self.draws.append(Draw(value, name, node.line, self.colour.rgba(), self.representation, self.style,
                                   self.imaginary))
        return value

    def _set_mode(self, mode: values.Mode) -> None:
        if mode.name in ("IPNS", "OPNS"):
            self.representation = mode.name
        elif mode.name in ("SOLID", "WIRE"):
            self.style = mode.name
        else:
            self.imaginary = mode.name.removesuffix("_IMAG")

    # ------------------------------------------------------------------------------------------------ values
    def lookup(self, node: s.Name) -> Any:
        name = node.name
        if self.frames and not node.is_global and name in self.frames[-1].variables:
            return self.frames[-1].variables[name]
        if name in self.variables:
            return self.variables[name]
        if name == "Time":
            return self.time
        if name in self.inputs:
            return self.inputs[name]
        if name in builtins.CONSTANTS:
            return builtins.CONSTANTS[name]
        if name in self.macros or name in builtins.FUNCTIONS:
            raise ScriptError(f"{name} is a function: call it as {name}(...)", node.line, node.column)
        raise ScriptError(f"unknown identifier {name!r}", node.line, node.column)

    def evaluate(self, node: Any) -> Any:
        self._tick(node)
        if isinstance(node, s.Number):
            return node.value
        if isinstance(node, s.String):
            return node.value
        if isinstance(node, s.Name):
            return self.lookup(node)
        if isinstance(node, s.ListLiteral):
            self.budget.reserve(8 * len(node.items), node.line, node.column)
            return self._built(HeldList([self._operand(item) for item in node.items]), node)
        if isinstance(node, s.Call):
            return self._call(node)
        try:
            if isinstance(node, s.Unary):
                return self._built(values.unary(node.op, self._operand(node.operand)), node)
            if isinstance(node, s.Binary):
                if node.op == "&&":
                    return float(self._truth(node.left) and self._truth(node.right))
                if node.op == "||":
                    return float(self._truth(node.left) or self._truth(node.right))
                left, right = self._operand(node.left), self._operand(node.right)
                if node.op == "+":
                    self.budget.reserve(flat_size(left) + flat_size(right), node.line, node.column)
                return self._built(values.binary(node.op, left, right), node)
        except ScriptError:
            raise
        except (CGAError, ArithmeticError) as error:  # ArithmeticError: a number out of Python's range
            raise ScriptError(_message(error), node.line, node.column) from None
        raise ScriptError(f"cannot evaluate {type(node).__name__}", node.line, node.column)

    def _operand(self, node: Any) -> Any:
        value = self.evaluate(node)
        if value is None:
            raise ScriptError(f"{unparse(node)} has no value", node.line, node.column)
        return value

    def _call(self, node: s.Call) -> Any:
        name, arguments = node.name, node.arguments
        if name == "DefVarsN3":
            self._arity(node, (0,))
            return None
        if name == "SetMode":
            for argument in arguments:
                mode = self._operand(argument)
                if not isinstance(mode, values.Mode):
                    raise ScriptError(f"SetMode takes N3_IPNS, N3_OPNS, N3_SOLID, N3_WIRE, N3_SHOW_IMAG or "
                                      f"N3_HIDE_IMAG, got {values.describe(mode)}", argument.line, argument.column)
                self._set_mode(mode)
            return None
        if name == "_P":
            self._arity(node, (1,))
            if not self.frames:
                raise ScriptError("_P(k) is a macro's k-th argument: it is only defined inside a macro", node.line,
                                  node.column)
            given = self.frames[-1].arguments
            return self._nth(node, given, lambda k: f"_P({k}): the macro {self.frames[-1].name} was called with "
                                                    f"{len(given)} argument(s)")
        if name in self.macros:
            if len(self.frames) >= MAX_CALL_DEPTH:
                raise ScriptError(f"macro calls nest deeper than {MAX_CALL_DEPTH} (endless recursion?)", node.line,
                                  node.column)
            frame = _Frame(name, [self._operand(a) for a in arguments])
            self.frames.append(frame)
            try:
                return self.block(self.macros[name])
            finally:
                self.frames.pop()
        variable = self._scope().get(name, self.variables.get(name))
        if isinstance(variable, list):  # list(k): the k-th entry, from 1
            self._arity(node, (1,))
            return self._nth(node, variable, lambda k: f"{name}({k}): the list has {len(variable)} entries")
        builtin = builtins.FUNCTIONS.get(name)
        if builtin is None:
            raise ScriptError(f"unknown function {name!r}", node.line, node.column)
        self._arity(node, builtin.arities, builtin.describe_arity())
        evaluated = [self._operand(a) for a in arguments]
        try:
            result = builtin.function(*evaluated)
        except values.OperandError as error:  # names the function already
            raise ScriptError(str(error), node.line, node.column) from None
        except (CGAError, ArithmeticError) as error:  # from the library: say which function it came from
            raise ScriptError(f"{name}: {_message(error)}", node.line, node.column) from None
        return self._built(result, node)

    def _nth(self, node: s.Call, items: list[Any], problem: Any) -> Any:
        """The k-th of ``items`` (k from 1) for the call's one argument, or the error ``problem(k)`` describes."""
        index = self._operand(node.arguments[0])
        if not isinstance(index, float) or not index.is_integer() or not 1 <= index <= len(items):
            raise ScriptError(problem(values.as_text(index)), node.line, node.column)
        return items[int(index) - 1]

    def _arity(self, node: s.Call, arities: tuple[int, ...], text: str | None = None) -> None:
        if len(node.arguments) not in arities:
            wanted = text or " or ".join(map(str, arities)) + " arguments"
            raise ScriptError(f"{node.name} takes {wanted}, got {len(node.arguments)}", node.line, node.column)


def _message(error: Exception) -> str:
    """The text of a library or arithmetic error for a script's user (Python's own words where they are clear)."""
    if isinstance(error, CGAError):
        return str(error)
    if isinstance(error, ZeroDivisionError):
        return "division by zero"
    return f"the result is out of range ({error})"


def _choose(condition: Any, a: Any, b: Any) -> Any:
    """``a`` where ``condition`` holds, else ``b``: numbers or multivectors (on the union of their blades)."""
    from cgalab.algebra import MultiVector
    from cgalab.algebra.numeric import where

    if isinstance(a, MultiVector) or isinstance(b, MultiVector):
        a, b = values.multivector(a, "a variable of an if"), values.multivector(b, "a variable of an if")
        indices = sorted(set(a.type.indices) | set(b.type.indices))
        names = [a.algebra.blade_names[i] for i in indices]
        rows = [where(condition, _coefficient(a, n), _coefficient(b, n)) for n in names]
        return a.algebra.from_rows(rows, names)
    return where(condition, a, b)


def _coefficient(x: Any, name: str) -> Any:
    return x[name] if name in x.type.names else 0.0


def _input_value(name: str, value: Any) -> Any:
    """An input as the script sees it: a number, a multivector, or the text of an expression (``VecN3(1, 0, 0)``)."""
    if isinstance(value, str):
        from cgalab.clu.parser import parse

        try:
            program = parse(value.rstrip().rstrip(";") + ";")
            if len(program) != 1 or not isinstance(program[0], s.ExpressionStatement):
                raise ScriptError("it must be one expression")
            return Interpreter().execute(program[0])
        except ScriptError as error:
            raise ScriptError(f"input {name} = {value!r}: {error.message}") from None
    if isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool):
        try:
            return values.number(value, f"input {name!r}")
        except values.OperandError as error:
            raise ScriptError(str(error)) from None
    if isinstance(value, values.Colour) or hasattr(value, "algebra") or is_symbolic(value):
        return value
    raise ScriptError(f"input {name!r} must be a number, a multivector or an expression, got {type(value).__name__}")
