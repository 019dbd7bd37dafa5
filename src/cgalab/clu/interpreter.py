"""Running a parsed CLUScript on cgalab's conformal model: variables, macros, control flow, prints and drawing.

A script runs in one pass over its statements. Variables are global, except that assignments inside a macro
are local to the call (``::name = ...`` assigns the script's variable); reading a name looks in the macro's
locals, then the script's variables, then the run's event (``ExecMode``, ``Time``, ``dTime``, ``ToolName`` and
the ``EM_`` flags, :mod:`cgalab.clu.events`), then the inputs (the free variables, given by ``--set`` or the
viewer), then the predefined names of :mod:`cgalab.clu.builtins`. A macro ``Name = { ... }`` is called as
``Name(a, b)`` (``::Name(a)`` the script's), sees its arguments as ``_P(1)``, ``_P(2)`` (by reference: ``a ->
_P(1); a = 2;`` assigns the caller's variable), and returns the value of its last statement; a macro is also a
value (``f = _P(1); f(x)``, ``L(2) = { ... }``). ``break`` outside a loop ends the macro.

Lists are values that scripts change in place (``L << x``, ``L(2) = v``, ``L("key") = v``); an assignment from
a variable copies the list, as CLUCalc's ``=`` copies. The tools (``Slider`` ...) are :mod:`cgalab.clu.widgets`.

Every step (statement or expression) counts against the run's :class:`~cgalab.clu.limits.Budget`: a step
limit, a deadline and a size budget for the lists, strings and batches it builds, so a script can neither hang
nor exhaust the host; it reaches nothing outside the interpreter (no files, no network, no Python). Whatever
goes wrong comes out as a :class:`ScriptError` with the position of the step that failed.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from cgalab.algebra.numeric import is_symbolic
from cgalab.clu import builtins, entries, syntax as s, values, widgets
from cgalab.clu.errors import ScriptError
from cgalab.clu.events import Event
from cgalab.clu.limits import MAX_STEPS, TIME_LIMIT, Budget, HeldList, flat_size
from cgalab.clu.scene import Draw, DrawMode, State, drawables
from cgalab.errors import CGAError

MAX_CALL_DEPTH = 30
DEFAULT_COLOUR = values.Colour(0.6, 0.6, 0.6)


#: the most warnings a run keeps
MAX_WARNINGS = 20


@dataclass
class Result:
    """What a script produced: ``prints`` (name, text) in order, the ``scene`` (drawables, see
    :mod:`cgalab.clu.scene`), the final ``variables`` and whether it asked to be animated (``_DoAnimate``)."""

    prints: list[tuple[str, str]] = field(default_factory=list)
    scene: list[dict[str, Any]] = field(default_factory=list)
    values: list[tuple[str, Any]] = field(default_factory=list)  # what was printed, as values
    variables: dict[str, Any] = field(default_factory=dict)
    animate: bool = False
    widgets: list[widgets.Widget] = field(default_factory=list)  # the tools it made (Slider ...), in order
    #: what ran but may not be what was meant: a name read before anything was assigned to it (CLUCalc reads 0,
    #: so does cgalab; a typo shows up here), at most :data:`MAX_WARNINGS`
    warnings: list[str] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        """``{"prints": [[name, text], ...], "scene": [...], "animate": bool, "widgets": [{...}, ...]}``: plain
        JSON types only (a widget's value as text where it is not a number or a string)."""
        return {
            "prints": [list(p) for p in self.prints],
            "scene": self.scene,
            "animate": self.animate,
            "widgets": [_plain(w.to_json()) for w in self.widgets],
            "warnings": list(self.warnings),
        }


def _plain(record: dict[str, Any]) -> dict[str, Any]:
    return {
        k: v if v is None or isinstance(v, (str, float, int, list)) else values.as_text(v) for k, v in record.items()
    }


class _Break(Exception):
    pass


class _Frame:
    def __init__(self, name: str, arguments: list[Any], places: list[Any]):
        self.name, self.arguments, self.places = name, arguments, places
        self.variables: dict[str, Any] = {}


_Ref = entries.Ref
_put = entries.put
_final_slot = entries.final_slot


def _deref(value: Any) -> Any:
    return value.get() if isinstance(value, _Ref) else value


def unparse(node: Any) -> str:
    """An expression's text, for the name of a drawn or printed expression that was not assigned."""
    match node:
        case s.Number():
            return f"{node.value:g}"
        case s.String():
            return f'"{node.value}"'
        case s.Name():
            return ("::" if node.is_global else "") + node.name
        case s.Unary():
            return node.op + unparse(node.operand)
        case s.Binary() if node.op in ("^", "."):
            return f"({unparse(node.left)}{node.op}{unparse(node.right)})"
        case s.Binary():
            return f"({unparse(node.left)} {node.op} {unparse(node.right)})"
        case s.Call():
            return f"{'::' if node.is_global else ''}{node.name}({_unparsed(node.arguments)})"
        case s.Index():
            return f"{unparse(node.target)}({_unparsed(node.arguments)})"
        case s.ListLiteral():
            return f"[{_unparsed(node.items)}]"
        case s.Store():
            return f"{unparse(node.target)} {node.op} {unparse(node.value)}"
        case s.MacroLiteral():
            return "{...}"
        case s.Juxtaposed():
            return " ".join(unparse(item) for item in node.items)
        case s.Stacked():
            return unparse(node.expression)
    return "?"


def _unparsed(nodes: tuple[Any, ...]) -> str:
    return ", ".join(unparse(n) for n in nodes)


class Interpreter:
    """Runs a parsed script (:meth:`run`): ``inputs`` (free variables), the ``event`` that runs it (else
    ``EM_NEW`` at ``time``), the ``state`` (variables) a previous run left, the ``dialect`` ("clucalc" or
    "gaalop", :mod:`cgalab.clu.dialects`); ``tracing`` is the compiler's symbolic run (no drawing)."""

    #: the script's folder, where the image and file built-ins may read (None: a script from a string); set by
    #: :func:`cgalab.clu.execute`
    folder: str | None = None

    def __init__(
        self,
        inputs: dict[str, Any] | None = None,
        time: float = 0.0,
        max_steps: int = MAX_STEPS,
        time_limit: float = TIME_LIMIT,
        tracing: bool = False,
        budget: Budget | None = None,
        event: Event | None = None,
        state: dict[str, Any] | None = None,
        dialect: str = "clucalc",
    ):
        self.tracing = tracing  # compiling (cgalab.clu.compile): no drawing
        self.budget = budget or Budget(time_limit, max_steps)
        self.last: Any = None  # the node being run: where a RecursionError is reported
        self.inputs = {name: _input_value(name, value) for name, value in (inputs or {}).items()}
        event = event or Event(time=time)
        self.time = event.time if is_symbolic(event.time) else values.number(event.time, "Time")  # symbolic: compiling
        self.event = event
        self.predefined = event.names()
        self.predefined.update(Time=self.time, true=1.0, false=0.0)
        self.gaalop = dialect == "gaalop"
        self.variables: dict[str, Any] = dict(state or {})
        self.macros: dict[str, values.Macro] = {}
        self.overloads: dict[str, dict[int, values.Macro]] = {}  # GAALOP: macros by their number of arguments
        self.frames: list[_Frame] = []
        self.result = Result()
        self.tools = widgets.Tools(dict(event.tools), event.mouse)
        self.colour = DEFAULT_COLOUR
        self.representation, self.style, self.imaginary = "IPNS", "SOLID", "SHOW"
        self.draws: list[Draw] = []
        self.loops = 0
        self.top_node: Any = None  # the node whose value a Stacked expression gave (for the name it prints)

    # ------------------------------------------------------------------------------------------------ running
    def run(self, program: tuple[Any, ...]) -> Result:
        with np.errstate(all="ignore"):
            for statement in program:
                self.execute(statement)
        self.result.variables = {k: _deref(v) for k, v in self.variables.items()}
        self.result.widgets = list(self.tools.widgets.values())
        if not self.tracing:
            with np.errstate(all="ignore"):
                self.result.scene = drawables(self.draws, self.budget)
        animate = _deref(self.variables.get("_DoAnimate", 0.0))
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
        """Run the statement ``node`` (by its type, :data:`_STATEMENTS`); its value."""
        self._tick(node)
        run = _STATEMENTS.get(type(node))
        if run is None:
            raise ScriptError(f"cannot run {type(node).__name__}", node.line, node.column)
        return run(self, node)

    def _assign_variable(self, node: s.Assign) -> Any:
        value = self._owned(self.evaluate(node.value), node.value)
        if value is None:
            raise ScriptError(f"the right-hand side of {node.name} = ... has no value", node.line, node.column)
        _put(self.variables if node.is_global else self._scope(), node.name, value)
        return value

    def _expression_statement(self, node: s.ExpressionStatement) -> Any:
        return self.evaluate(node.expression)

    def _sequence(self, node: s.Sequence) -> Any:
        values_ = [self.execute(part) for part in reversed(node.parts)]
        return values_[-1]

    def _if(self, node: s.If) -> Any:
        if self.tracing:
            condition = values.simplify(self._operand(node.condition))
            if is_symbolic(condition):
                return self._select(node, condition != 0)
            return self.block(node.then if values.truth(condition) else node.otherwise)
        if self._truth(node.condition):
            return self.block(node.then)
        return self.block(node.otherwise)

    def _loop(self, node: s.Loop) -> None:
        self.loops += 1
        try:
            while True:
                self._tick(node)
                self.block(node.body)
        except _Break:
            return None
        finally:
            self.loops -= 1

    def _break(self, node: s.Break) -> None:
        if not self.loops and not self.frames:
            raise ScriptError("break outside a loop", node.line, node.column)
        raise _Break

    def _define(self, node: s.MacroDefinition) -> None:
        macro = values.Macro(node.name, node.body, _highest_argument(node.body) if self.gaalop else -1)
        if self.frames:  # a macro defined in a macro is the macro's (CLUCalc): ::Name() calls the script's
            self.frames[-1].variables[node.name] = macro
            return
        self.macros[node.name] = macro
        if self.gaalop:
            self.overloads.setdefault(node.name, {})[macro.arity] = macro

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
                raise ScriptError(
                    "a break inside an if on the inputs cannot be compiled", node.line, node.column
                ) from None
            if len(self.result.values) != printed:
                raise ScriptError(
                    "a ? inside an if on the inputs cannot be compiled: print after the if", node.line, node.column
                )
            outcomes.append(dict(self._scope()))
        merged = dict(before)
        for name in set(outcomes[0]) | set(outcomes[1]):
            a, b = outcomes[0].get(name), outcomes[1].get(name)
            if a is None or b is None:
                raise ScriptError(
                    f"compiling: {name} is assigned in only one branch of an if on the inputs", node.line, node.column
                )
            merged[name] = a if a is b else _choose(condition, a, b)
        self._scope().clear()
        self._scope().update(merged)

    def _scope(self) -> dict[str, Any]:
        return self.frames[-1].variables if self.frames else self.variables

    def _truth(self, node: Any) -> bool:
        return self._truth_of(self.evaluate(node), node)

    def _truth_of(self, value: Any, node: Any) -> bool:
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
            if isinstance(expression, s.Stacked):  # the value on top of its stack: that of this node
                expression = self.top_node or expression
            if isinstance(expression, s.Store):
                expression = expression.target
            name = expression.name if isinstance(expression, s.Name) else unparse(expression)
        if node.mode == "?":
            text = values.as_text(value, self.budget) if value is not None else "(no value)"
            self.result.prints.append((name, text))
            if value is not None:
                self.result.values.append((name, value))
            return value
        self._draw(value, name, node)
        return value

    def _draw(self, value: Any, name: str, node: Any) -> None:
        """``:value``: a colour or a mode switches, a list draws its entries, anything else is drawn."""
        if isinstance(value, values.Colour):
            self.colour = value
        elif isinstance(value, values.Mode):
            self._set_mode(value)
        elif isinstance(value, list):
            for entry in value:
                self.budget.pace(node.line, node.column)
                self._draw(entry, name, node)
        elif value is not None and not isinstance(value, (str, values.Macro)):
            self.draws.append(
                Draw(value, name, node.line, self.colour.rgba(), self.representation, self.style, self.imaginary)
            )

    def _set_mode(self, mode: values.Mode) -> None:
        if mode.name in ("IPNS", "OPNS"):
            self.representation = mode.name
            if mode.scope == "all":  # C2 values are read as OPNS until a script says (cgalab.clu.conics)
                self.draws.append(
                    Draw(
                        State({"representation": mode.name}),
                        "",
                        max(int(self.budget.line or 1), 1),
                        self.colour.rgba(),
                        self.representation,
                        self.style,
                        self.imaginary,
                    )
                )
        elif mode.name in ("SOLID", "WIRE"):
            self.style = mode.name
        else:
            self.imaginary = mode.name.removesuffix("_IMAG")

    # ------------------------------------------------------------------------------------------------ names
    def _home(self, name: str, is_global: bool) -> dict[str, Any] | None:
        """The scope that holds the variable ``name`` (the macro's, else the script's), or None."""
        if self.frames and not is_global and name in self.frames[-1].variables:
            return self.frames[-1].variables
        if name in self.variables:
            return self.variables
        return None

    def lookup(self, node: s.Name) -> Any:
        name = node.name
        home = self._home(name, node.is_global)
        if home is not None:
            return _deref(home[name])
        if name == "_P" and self.frames:
            return HeldList(self.frames[-1].arguments)
        if name in self.predefined:
            return self.predefined[name]
        if name in self.inputs:
            return self.inputs[name]
        if name in builtins.CONSTANTS:
            return builtins.CONSTANTS[name]
        if name in self.macros:
            return self.macros[name]
        if name in builtins.FUNCTIONS or name in widgets.NAMES:
            raise ScriptError(f"{name} is a function: call it as {name}(...)", node.line, node.column)
        if self.gaalop:  # GAALOP: a free name is an input the run must give
            raise ScriptError(f"unknown identifier {name!r}", node.line, node.column)
        # CLUCalc (CCodeLabel::Apply): a name that is nothing yet becomes a variable of the current scope, 0
        (self.variables if node.is_global else self._scope())[name] = 0.0
        if len(self.result.warnings) < MAX_WARNINGS:
            self.result.warnings.append(
                f"line {node.line}: {name!r} is read before anything is assigned to it, so "
                "it is 0 (CLUCalc's rule; a misspelt name?)"
            )
        return 0.0

    def _owned(self, value: Any, node: Any) -> Any:
        """``value`` to store: a list read from a variable or an entry is copied (CLUCalc's ``=`` copies), so
        that changing one variable's list in place does not change another's."""
        if isinstance(value, list) and self._stored(node):
            self.budget.reserve(values.list_size("+", value, 0.0), node.line, node.column)
            return self._built(_copy(value), node)
        return value

    def _stored(self, node: Any) -> bool:
        """Whether ``node`` reads a value that lives in a variable (a name, an entry, an argument): not a new one."""
        if isinstance(node, (s.Name, s.Index)):
            return True
        if isinstance(node, s.Call):
            home = self._home(node.name, node.is_global)
            return node.name == "_P" or (home is not None and isinstance(_deref(home[node.name]), list))
        return isinstance(node, s.Store)

    # ------------------------------------------------------------------------------------------------ values
    def evaluate(self, node: Any) -> Any:
        """The value of the expression ``node`` (by its type, :data:`_EXPRESSIONS`; None where it has none)."""
        self._tick(node)
        evaluator, located = _EXPRESSIONS.get(type(node), (None, False))
        if evaluator is None:
            raise ScriptError(f"cannot evaluate {type(node).__name__}", node.line, node.column)
        if not located:
            return evaluator(self, node)
        try:
            return evaluator(self, node)
        except ScriptError:
            raise
        except (CGAError, ArithmeticError) as error:  # ArithmeticError: a number out of Python's range
            raise ScriptError(_message(error), node.line, node.column) from None

    def _literal(self, node: s.Number | s.String) -> Any:
        return node.value

    def _list(self, node: s.ListLiteral) -> Any:
        self.budget.reserve(8 * len(node.items), node.line, node.column)
        return self._built(HeldList([self._operand(item) for item in node.items]), node)

    def _macro_literal(self, node: s.MacroLiteral) -> Any:
        return values.Macro("", node.body)

    def _index_of(self, node: s.Index) -> Any:
        """``target(arguments)``: a call of the macro ``target`` is, else entries of its value."""
        target = self._operand(node.target)
        if isinstance(target, values.Macro):
            return self._call_macro(target, node, node.arguments)
        return self._entries(target, node.arguments, node)

    def _unary(self, node: s.Unary) -> Any:
        return self._built(values.unary(node.op, self._operand(node.operand)), node)

    def _binary(self, node: s.Binary) -> Any:
        if node.op in ("&&", "||"):
            left = self.evaluate(node.left)
            matrices = values._matrices()
            if matrices is not None and isinstance(left, matrices.Matrix):  # entry by entry: CLUCalc's OpAND
                return self._built(values.binary(node.op, left, self._operand(node.right)), node)
            try:
                first = values.truth(left)
            except CGAError as error:
                raise ScriptError(str(error), node.left.line, node.left.column) from None
            if node.op == "&&":
                return float(first and self._truth(node.right))
            return float(first or self._truth(node.right))
        return self._combine(node, self._operand(node.left), self._operand(node.right))

    def _combine(self, node: s.Binary, left: Any, right: Any) -> Any:
        """The binary operator of ``node`` on the values ``left`` and ``right``."""
        if node.op in ("&&", "||"):  # (both sides evaluated: values from CLUCalc's stack)
            a, b = (self._truth_of(v, node) for v in (left, right))
            return float(a and b) if node.op == "&&" else float(a or b)
        if node.op == "<<":
            return self._append(node, left, right)
        if node.op == ".<<":
            self.budget.reserve(flat_size(left) + flat_size(right), node.line, node.column)
            return self._built(values.append_pointwise(left, right), node)
        if node.op == "+":
            self.budget.reserve(flat_size(left) + flat_size(right), node.line, node.column)
        self.budget.reserve(values.list_size(node.op, left, right), node.line, node.column)
        return self._built(values.binary(node.op, left, right), node)

    def _append(self, node: s.Binary, left: Any, right: Any) -> Any:
        """``L << x``: appended to the list in place; to a string, the longer string stored where it came from."""
        if isinstance(left, list):
            self.budget.grow(left, flat_size(right) if isinstance(right, list) else 8, node.line, node.column)
            return values.append(left, right)  # in place
        self.budget.reserve(flat_size(left) + flat_size(right) + 8, node.line, node.column)
        result = values.append(left, right)
        place = node.left
        while isinstance(place, s.Binary) and place.op == "<<":  # s << a << b: the string of s grows
            place = place.left
        if isinstance(place, (s.Name, s.Call, s.Index)):
            self._assign(place, result)
        return self._built(result, node)

    def _operand(self, node: Any) -> Any:
        value = self.evaluate(node)
        if value is None:
            raise ScriptError(f"{unparse(node)} has no value", node.line, node.column)
        return value

    # ------------------------------------------------------------------------------------------------ the stack
    def _top(self, node: s.Stacked) -> Any:
        """The value on top of the stack that ``node`` leaves (None where it leaves none)."""
        stack = self._stack(node.expression)
        self.top_node = stack[-1][0] if stack else None
        return stack[-1][1] if stack else None

    def _stack(self, node: Any) -> list[tuple[Any, Any]]:
        """The (node, value) pairs that ``node`` leaves on CLUCalc's stack, bottom first: a juxtaposition each of
        its values (none for a call without a value, such as ``DefVarsE3()``); an operator over one takes its
        operands off the top and leaves its result (``x = a b``: a = b, leaving x and a); any other node its
        value."""
        if isinstance(node, s.Juxtaposed):
            found: list[tuple[Any, Any]] = []
            for item in node.items:
                found += self._stack(item)
            return found
        if isinstance(node, (s.Binary, s.Store)) and s.spreads(node):
            self._tick(node)
            left, right = (node.left, node.right) if isinstance(node, s.Binary) else (node.target, node.value)
            stack = self._stack(left) + self._stack(right)
            if len(stack) < 2:
                raise ScriptError(f"{node.op} needs a value on each side", node.line, node.column)
            (right_node, right_value), (left_node, left_value) = stack.pop(), stack.pop()
            if isinstance(node, s.Binary):
                stack.append((node, self._built(self._combine(node, left_value, right_value), node)))
            else:
                stack.append((left_node, self._stored_on_stack(node, left_node, right_node, right_value)))
            return stack
        if isinstance(node, s.Unary) and s.spreads(node):
            self._tick(node)
            stack = self._stack(node.operand)
            if not stack:
                raise ScriptError(f"{node.op} needs a value", node.line, node.column)
            _, value = stack.pop()
            stack.append((node, self._built(values.unary(node.op, value), node)))
            return stack
        value = self.evaluate(node)
        return [] if value is None else [(node, value)]

    def _stored_on_stack(self, node: s.Store, target: Any, source: Any, value: Any) -> Any:
        """``=`` or ``->`` of CLUCalc's stack: into the value just below the top (``target``), the top one."""
        if not isinstance(target, (s.Name, s.Call, s.Index)) or (node.op == "->" and not isinstance(target, s.Name)):
            raise ScriptError(
                f"{unparse(target)} cannot be assigned to: values written side by side without an "
                f"operator (here {unparse(node.value)}) are separate values in CLUCalc, and "
                f"{node.op!r} assigns the last one to the one before it (a ';' or ',' missing?)",
                node.line,
                node.column,
            )
        if node.op == "->":
            return self._reference(s.Store(node.line, node.column, "->", target, source))
        value = self._owned(value, source)
        self._assign(target, value)
        return value

    # ------------------------------------------------------------------------------------------------ places
    def _store(self, node: s.Store) -> Any:
        """``target = value`` or ``target -> value`` inside an expression; its value is the value stored."""
        if node.op == "->":
            return self._reference(node)
        value = self._owned(self._operand(node.value), node.value)
        self._assign(node.target, value)
        return value

    def _assign(self, target: Any, value: Any) -> None:
        if isinstance(target, s.ListLiteral):  # [A, B] = [1, 2]
            if not isinstance(value, list) or len(value) != len(target.items):
                raise ScriptError(
                    f"[...] = needs a list of {len(target.items)} entries, got "
                    f"{values.describe(value)}" + (f" of {len(value)}" if isinstance(value, list) else ""),
                    target.line,
                    target.column,
                )
            for item, entry in zip(target.items, value):
                self._assign(item, entry)
            return
        if self._assign_rebuilt(target, value):
            return
        container, key = self._place(target)
        _put(container, key, value)

    def _assign_rebuilt(self, target: Any, value: Any) -> bool:
        """``M(i, j) = v`` or ``X(k) = v``: the variable (or entry) gets the matrix or multivector with that entry
        changed (:func:`cgalab.clu.entries.replaced`); False where ``target`` is no entry of either."""
        if isinstance(target, s.Call) and not (target.name == "_P" and not target.is_global):
            base: Any = s.Name(target.line, target.column, target.name, target.is_global)
            if self._home(target.name, target.is_global) is None:
                return False
        elif isinstance(target, s.Index):
            base = target.target
        else:
            return False
        present = self.evaluate(base)
        if present is None or isinstance(present, (list, str)) or not _has_entries(present):
            return False
        keys = [self._operand(a) for a in target.arguments]
        self._assign(base, self._built(entries.replaced(present, keys, value, self._where(target)), target))
        return True

    def _place(self, node: Any) -> tuple[Any, Any]:
        """Where ``node`` (a variable, an entry ``L(2)``, ``L("key")``, ``L(2)(1)``, ``_P(1)``) is stored:
        (a scope or a list, the key)."""
        if isinstance(node, s.Name):
            home = self._home(node.name, node.is_global)
            if home is None:
                home = self.variables if node.is_global else self._scope()
            return home, node.name
        if isinstance(node, s.Call) and node.name == "_P" and not node.is_global and self.frames:
            frame = self.frames[-1]
            k = self._index(node.arguments, node, len(frame.arguments)) if len(node.arguments) == 1 else None
            if k is None:
                raise ScriptError("_P(k) takes one argument", node.line, node.column)
            return frame.places[k] if frame.places[k] is not None else (frame.arguments, k)
        if isinstance(node, s.Call):
            name_node = s.Name(node.line, node.column, node.name, node.is_global)
            container = self._entry_container(self._operand(name_node), node)
            return self._entry_place(container, node.arguments, node)
        if isinstance(node, s.Index):
            return self._entry_place(self._operand(node.target), node.arguments, node)
        raise ScriptError("this cannot be assigned to", node.line, node.column)

    def _entry_container(self, value: Any, node: Any) -> list[Any]:
        if not isinstance(value, list):
            raise ScriptError(
                f"{unparse(node)} = ...: only entries of a list can be assigned, not of {values.describe(value)}",
                node.line,
                node.column,
            )
        return value

    def _entry_place(self, container: Any, arguments: tuple[Any, ...], node: Any) -> tuple[Any, Any]:
        """The place of the entry ``container(a1)(a2)...``: the last argument picks the key."""
        keys = [self._operand(a) for a in arguments]
        if not keys:
            raise ScriptError(f"{unparse(node)}: an entry needs an index", node.line, node.column)
        for key in keys[:-1]:
            container = self._entry_container(entries.read(container, [key], self._where(node)), node)
        container = self._entry_container(container, node)
        key = keys[-1]
        if isinstance(key, str):  # L("key") = v: the named entry, made where it is missing
            for pair in container:
                if isinstance(pair, list) and len(pair) == 2 and pair[0] == key:
                    return pair, 1
            container.append(HeldList([key, 0.0]))
            return container[-1], 1
        return container, self._position(key, len(container), node)

    def _position(self, key: Any, size: int, node: Any) -> int:
        if not isinstance(key, float) or not key.is_integer() or not 1 <= key <= size:
            raise ScriptError(
                f"{_label(node, key)}: index {values.as_text(key)} is not a whole number 1 .. {size}",
                node.line,
                node.column,
            )
        return int(key) - 1

    def _index(self, arguments: tuple[Any, ...], node: Any, size: int) -> int:
        return self._position(self._operand(arguments[0]), size, node)

    def _reference(self, node: s.Store) -> Any:
        """``name -> x``: ``name`` refers to the variable or entry ``x`` (where x is one), else takes its value."""
        if not isinstance(node.target, s.Name):
            raise ScriptError("the left side of '->' must be a variable", node.line, node.column)
        source = node.value
        place = None
        if isinstance(source, s.Name) and self._home(source.name, source.is_global) is not None:
            place = self._place(source)
        elif isinstance(source, (s.Call, s.Index)) and not (
            isinstance(source, s.Call) and (source.name in self.macros or source.name in builtins.FUNCTIONS)
        ):
            try:
                place = self._place(source)
            except ScriptError:
                place = None
        home = self._home(node.target.name, node.target.is_global)
        if home is None:
            home = self.variables if node.target.is_global else self._scope()
        if place is None:
            value = self._operand(source)
            home[node.target.name] = value
            return value
        container, key = _final_slot(*place)
        if container is home and key == node.target.name:  # CLUCalc: "an element always references itself"
            return _deref(home.get(key, 0.0))
        reference = _Ref(container, key)  # to the slot that holds the value: references never form a cycle
        home[node.target.name] = reference
        return reference.get()

    # ------------------------------------------------------------------------------------------------ calls
    def _call(self, node: s.Call) -> Any:
        name, arguments = node.name, node.arguments
        if not node.is_global:
            special = self._special(node)
            if special is not _NOTHING:
                return special
        home = self._home(name, node.is_global)
        variable = _deref(home[name]) if home is not None else None
        if (
            home is None
            and name not in builtins.FUNCTIONS
            and (name in self.predefined or name in self.inputs or name in builtins.CONSTANTS)
        ):
            variable = self.lookup(s.Name(node.line, node.column, name, node.is_global))  # e1(2): a constant's
        if isinstance(variable, values.Macro):
            return self._call_macro(variable, node, arguments)
        if variable is not None and _has_entries(variable):  # L(2), s(3), M(1, 2), X(2): entries
            try:
                return self._entries(variable, arguments, node)
            except ScriptError:
                raise
            except (CGAError, ArithmeticError) as error:
                raise ScriptError(_message(error), node.line, node.column) from None
        macro = self._macro(name, len(arguments))
        if macro is not None:
            return self._call_macro(macro, node, arguments)
        if name in widgets.NAMES:
            evaluated = [self._operand(a) for a in arguments]
            try:
                return self._built(self.tools.call(name, evaluated, node.line), node)
            except values.OperandError as error:
                raise ScriptError(str(error), node.line, node.column) from None
        if self.gaalop:
            from cgalab.clu import dialects

            function = dialects.GAALOP_FUNCTIONS.get(name)
            if function is not None:
                return self._apply(node, function, dialects.GAALOP_ARITIES[name])
        builtin = builtins.FUNCTIONS.get(name)
        if builtin is None:
            explain = getattr(builtins, "unknown_function", None)  # names CLUCalc's unsupported ones
            raise ScriptError(explain(name) if explain else f"unknown function {name!r}", node.line, node.column)
        if getattr(builtin, "needs_interpreter", False):  # a built-in that reads or changes the run's state
            return self._apply(node, lambda *a: builtin.function(self, *a), builtin.arities, builtin.describe_arity())
        return self._apply(node, builtin.function, builtin.arities, builtin.describe_arity())

    def _apply(self, node: s.Call, function: Any, arities: tuple[int, ...], text: str | None = None) -> Any:
        self._arity(node, arities, text)
        evaluated = [self._operand(a) for a in node.arguments]
        try:
            result = function(*evaluated)
        except ScriptError:  # from a script macro the built-in called (sort's comparison): the macro's own
            raise
        except values.OperandError as error:  # names the function already
            raise ScriptError(str(error), node.line, node.column) from None
        except (CGAError, ArithmeticError) as error:  # from the library: say which function it came from
            raise ScriptError(f"{node.name}: {_message(error)}", node.line, node.column) from None
        return self._built(result, node)

    def _special(self, node: s.Call) -> Any:
        """The functions the interpreter runs itself (they read or change its state); else ``_NOTHING``."""
        name, arguments = node.name, node.arguments
        if name == "SetMode" and self._home(name, False) is None:
            for argument in arguments:
                mode = self._operand(argument)
                if isinstance(mode, DrawMode):  # E3_DRAW_VEC_AS_POINT ...: as ``:E3_DRAW_VEC_AS_POINT;``
                    self._draw(mode, mode.name, argument)
                    continue
                if not isinstance(mode, values.Mode):
                    raise ScriptError(
                        f"SetMode takes N3_IPNS, N3_OPNS, N3_SOLID, N3_WIRE, N3_SHOW_IMAG, "
                        f"N3_HIDE_IMAG or a draw mode (E3_DRAW_VEC_AS_POINT ...), got "
                        f"{values.describe(mode)}",
                        argument.line,
                        argument.column,
                    )
                self._set_mode(mode)
            return None
        if name == "Plot" and self._home(name, False) is None and name not in self.macros:
            try:
                return self._plot(node)
            except values.OperandError as error:  # a range or a sample that is no number: at the Plot
                raise ScriptError(str(error), node.line, node.column) from None
        if name == "ReadVar" and self._home(name, False) is None and name not in self.macros:
            return self._read_var(node)
        if name == "_P":
            if not self.frames:
                raise ScriptError(
                    "_P(k) is a macro's k-th argument: it is only defined inside a macro", node.line, node.column
                )
            self._arity(node, (1,))
            given = self.frames[-1].arguments
            index = self._operand(arguments[0])
            if not isinstance(index, float) or not index.is_integer() or not 1 <= index <= len(given):
                raise ScriptError(
                    f"_P({values.as_text(index)}): the macro {self.frames[-1].name} was called with "
                    f"{len(given)} argument(s)",
                    node.line,
                    node.column,
                )
            return _deref(given[int(index) - 1])
        return _NOTHING

    def _read_var(self, node: s.Call) -> Any:
        """CLUCalc's ``ReadVar(file, x)``: the file's value stored in the variable ``x`` (made if new) and "OK",
        or CLUCalc's message with ``x`` unchanged (:func:`cgalab.clu.builtins_files.read_var`)."""
        from cgalab.clu import builtins_files
        from cgalab.clu.builtins_session import session_of

        self._arity(node, (2,))
        place = node.arguments[1]
        if not isinstance(place, s.Name):
            raise ScriptError(
                "ReadVar(file, x): x, the variable it reads into, must be a variable's name", place.line, place.column
            )
        try:
            status, value = builtins_files.read_var(session_of(self), self._operand(node.arguments[0]))
        except values.OperandError as error:
            raise ScriptError(str(error), node.line, node.column) from None
        if value is not None:
            _put(self.variables if place.is_global else self._scope(), place.name, self._built(value, node))
        return status

    def _plot(self, node: s.Call) -> Any:
        """CLUCalc's ``Plot(expr, [x, from, to, steps])`` (a curve) or with a second range (a surface): ``expr``
        evaluated with ``x`` (and the second variable) set to each of the evenly spaced values, in the caller's
        scope; the list of the values (a list of lists for a surface), which ``:`` draws entry by entry.

        A surface whose ``expr`` is CLUCalc's function list ``[point, normal or colour, ...]``, or that is given
        a fourth argument (the length of the normal lines, CLUCalc's ``fNormScale``), is CLUCalc's point surface
        (CodeBase's PlotFunc hands it to DrawPointSurface, not drawn): the list of its vertex lists,
        :func:`cgalab.clu.builtins.plot_surface`."""
        if len(node.arguments) not in (2, 3, 4):
            raise ScriptError(
                "Plot takes an expression, one or two ranges [x, from, to, steps] and, after two "
                "ranges, the length of the normal lines",
                node.line,
                node.column,
            )
        scale = None
        if len(node.arguments) == 4:
            scale = values.scalar(self._operand(node.arguments[3]), "Plot's length of the normal lines")
        ranges = []
        for argument in node.arguments[1:3]:
            if not (
                isinstance(argument, s.ListLiteral)
                and len(argument.items) == 4
                and isinstance(argument.items[0], s.Name)
            ):
                raise ScriptError(
                    "a range of Plot is [x, from, to, steps] with x a variable's name", argument.line, argument.column
                )
            first, last = (values.scalar(self._operand(a), "Plot's range") for a in argument.items[1:3])
            steps = values.integer(self._operand(argument.items[3]), "Plot's steps", 1, 100_000)
            ranges.append((argument.items[0].name, [first + (last - first) * k / steps for k in range(steps + 1)]))
        if len(ranges) == 2:
            self.budget.reserve(8 * len(ranges[0][1]) * len(ranges[1][1]), node.line, node.column)
        scope = self._scope()
        saved = {name: scope[name] for name, _ in ranges if name in scope}

        def sweep(level: int) -> HeldList:
            name, samples = ranges[level]
            found = HeldList()
            for sample in samples:
                scope[name] = sample
                found.append(sweep(level + 1) if level + 1 < len(ranges) else self._operand(node.arguments[0]))
            return found

        try:
            samples = sweep(0)
            if len(ranges) == 2 and (scale is not None or any(isinstance(v, list) for row in samples for v in row)):
                return self._built(builtins.plot_surface(self, samples, scale or 0.0), node)
            return self._built(samples, node)
        finally:
            for name, _ in ranges:
                scope.pop(name, None)
            scope.update(saved)

    def _macro(self, name: str, count: int) -> values.Macro | None:
        """The macro ``name`` for a call with ``count`` arguments (GAALOP: the overload that reads ``count``)."""
        if self.gaalop and name in self.overloads:
            overloads = self.overloads[name]
            return overloads.get(count, self.macros[name])
        return self.macros.get(name)

    def _call_macro(self, macro: values.Macro, node: Any, arguments: tuple[Any, ...]) -> Any:
        if len(self.frames) >= MAX_CALL_DEPTH:
            raise ScriptError(
                f"macro calls nest deeper than {MAX_CALL_DEPTH} (endless recursion?)", node.line, node.column
            )
        evaluated = [self._operand(a) for a in arguments]
        places = [self._argument_place(a) for a in arguments]
        return self._run_macro(macro, node, evaluated, places)

    def call_macro(self, macro: values.Macro, arguments: list[Any], line: int, column: int) -> Any:
        """Run ``macro`` on the values ``arguments`` for a built-in that calls back into the script (sort's
        comparison macro, :func:`cgalab.clu.builtins_lists.sort_list`): its statements count against the run's
        step and time budget as any call's, and its errors are the script's."""
        where = s.Node(line, column)
        if len(self.frames) >= MAX_CALL_DEPTH:
            raise ScriptError(f"macro calls nest deeper than {MAX_CALL_DEPTH} (endless recursion?)", line, column)
        return self._run_macro(macro, where, list(arguments), [None] * len(arguments))

    def _run_macro(self, macro: values.Macro, node: Any, evaluated: list[Any], places: list[Any]) -> Any:
        frame = _Frame(macro.name or "(a macro literal)", evaluated, places)
        loops, self.loops = self.loops, 0
        self.frames.append(frame)
        try:
            return self.block(macro.body)
        except _Break:  # break outside a loop: the macro ends (without a value)
            return None
        finally:
            self.frames.pop()
            self.loops = loops

    def _argument_place(self, node: Any) -> tuple[Any, Any] | None:
        """Where a macro's argument lives, for ``a -> _P(k)``: a variable of the caller, else None."""
        if isinstance(node, s.Name):
            home = self._home(node.name, node.is_global)
            if home is not None:
                return home, node.name
        return None

    def _entries(self, value: Any, arguments: tuple[Any, ...], node: Any) -> Any:
        """``value(a1, a2, ...)``: entries of a list, a string, a matrix or a multivector
        (:func:`cgalab.clu.entries.read`)."""
        keys = [self._operand(argument) for argument in arguments]
        return self._built(entries.read(value, keys, self._where(node)), node)

    def _where(self, node: Any) -> entries.Place:
        base = node.name if isinstance(node, s.Call) else unparse(getattr(node, "target", node))
        return entries.Place(unparse(node), node.line, node.column, self.budget, base)

    def _arity(self, node: s.Call, arities: tuple[int, ...], text: str | None = None) -> None:
        if len(node.arguments) not in arities:
            wanted = text or " or ".join(map(str, arities)) + " arguments"
            raise ScriptError(f"{node.name} takes {wanted}, got {len(node.arguments)}", node.line, node.column)


_NOTHING = object()


def _has_entries(value: Any) -> bool:
    """Whether ``value(...)`` reads entries of ``value`` (a list, string, matrix or multivector)."""
    if isinstance(value, (list, str)) or hasattr(value, "algebra"):
        return True
    matrices = values._matrices()
    return matrices is not None and isinstance(value, matrices.Matrix)


def _label(node: Any, key: Any) -> str:
    """``L(k)`` for the entry ``key`` of the call or index ``node``, for its errors."""
    target = node.name if isinstance(node, s.Call) else unparse(getattr(node, "target", node))
    return f"{target}({values.as_text(key)})"


def _copy(value: Any) -> Any:
    """A copy of a list and the lists in it (other values are not changed in place: shared)."""
    if isinstance(value, list):
        if not any(issubclass(kind, (list, _Ref)) for kind in set(map(type, value))):
            return HeldList(value)  # flat: one copy in C
        return HeldList(_copy(_deref(x)) for x in value)
    return value


def _highest_argument(body: tuple[Any, ...]) -> int:
    """The highest k of the ``_P(k)`` a macro's body reads (its number of arguments, for GAALOP's overloading)."""
    highest = 0
    stack = list(body)
    while stack:
        node = stack.pop()
        if (
            isinstance(node, s.Call)
            and node.name == "_P"
            and len(node.arguments) == 1
            and isinstance(node.arguments[0], s.Number)
        ):
            highest = max(highest, int(node.arguments[0].value))
        if not isinstance(node, s.MacroDefinition):
            stack.extend(s.children(node))
    return highest


#: how each statement runs (:meth:`Interpreter.execute`), by its node type
_STATEMENTS: dict[type, Callable[[Interpreter, Any], Any]] = {
    s.Assign: Interpreter._assign_variable,
    s.ExpressionStatement: Interpreter._expression_statement,
    s.Show: Interpreter._show,
    s.Sequence: Interpreter._sequence,
    s.MacroDefinition: Interpreter._define,
    s.If: Interpreter._if,
    s.Loop: Interpreter._loop,
    s.Break: Interpreter._break,
}

#: how each expression is evaluated (:meth:`Interpreter.evaluate`), by its node type, and whether an error of
#: the library's (or an arithmetic one) it meets is reported at it (else it reports its own, at its arguments)
_EXPRESSIONS: dict[type, tuple[Callable[[Interpreter, Any], Any], bool]] = {
    s.Number: (Interpreter._literal, False),
    s.String: (Interpreter._literal, False),
    s.Name: (Interpreter.lookup, False),
    s.ListLiteral: (Interpreter._list, False),
    s.Call: (Interpreter._call, False),
    s.MacroLiteral: (Interpreter._macro_literal, False),
    s.Stacked: (Interpreter._top, True),
    s.Index: (Interpreter._index_of, True),
    s.Store: (Interpreter._store, True),
    s.Unary: (Interpreter._unary, True),
    s.Binary: (Interpreter._binary, True),
}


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
