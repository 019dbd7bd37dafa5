"""The languages the compiler writes: one :class:`Target` per language, how it spells every operation.

An emitter (:mod:`~cgalab.compiler.emit_c`, :mod:`~cgalab.compiler.emit_numpy`, :mod:`~cgalab.compiler.emit_js`)
lays out a function in its language; what each node of the graph is in that language comes from here: the form of
every :class:`~cgalab.compiler.graph.Op` over its argument names, how a constant is written, and how an input's
entry is read. :data:`TARGETS` is the registry; ``tests/compiler/test_targets.py`` checks that every operation
has a form in every target and that each form computes what :func:`~cgalab.compiler.graph.evaluate_op` does.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping
from dataclasses import dataclass

from cgalab.compiler.graph import Graph, Leaf, Op
from cgalab.errors import NotSupportedError

Load = Callable[[Leaf, tuple[int, ...], int], str]


@dataclass(frozen=True)
class Target:
    """A language: ``forms`` (op -> a format string over the argument names ``{0}``, ``{1}``, ``{2}``),
    ``literal`` (a float as a constant of the language) and ``load`` (an input's entry ``index``, at row-major
    position ``flat``, in the default layout: the emitter passes its own where its loops lay arrays out)."""

    name: str
    forms: Mapping[str, str]
    literal: Callable[[float], str]
    load: Load

    def expression(self, op: str, arguments: list[str]) -> str:
        """The expression of one node over its argument names."""
        form = self.forms.get(op)
        if form is None:
            raise NotSupportedError(f"the {self.name} emitter has no form for operation {op!r}")
        return form.format(*arguments)

    def sides(self, graph: Graph, load: Load | None = None) -> list[str]:
        """The right-hand side computing each node of ``graph``, in order (node ``k`` is ``t<k>``)."""
        return graph.straight_line(load or self.load, self.literal, self.expression)


def _c_literal(value: float) -> str:
    if value != value:
        return "(0.0/0.0)"
    if value in (float("inf"), float("-inf")):
        return "(1.0/0.0)" if value > 0 else "(-1.0/0.0)"
    text = repr(float(value))
    return f"({text})" if text.startswith("-") else text


def _numpy_literal(value: float) -> str:
    if value != value:
        return "np.float64(np.nan)"
    if value in (float("inf"), float("-inf")):
        return "np.float64(np.inf)" if value > 0 else "np.float64(-np.inf)"
    return f"np.float64({float(value)!r})"


def _js_literal(value: float) -> str:
    return json.dumps(value) if value == value else "NaN"


#: C99. Booleans are doubles 0.0/1.0 and every choice is a conditional expression between doubles: mixing in C's
#: int-valued comparisons (a & b of two tests) keeps gcc from vectorising the loop.
C = Target(
    "C",
    {
        "add": "{0} + {1}",
        "sub": "{0} - {1}",
        "mul": "{0} * {1}",
        "div": "{0} / {1}",
        "lt": "({0} < {1}) ? 1.0 : 0.0",
        "le": "({0} <= {1}) ? 1.0 : 0.0",
        "gt": "({0} > {1}) ? 1.0 : 0.0",
        "ge": "({0} >= {1}) ? 1.0 : 0.0",
        "eq": "({0} == {1}) ? 1.0 : 0.0",
        "ne": "({0} != {1}) ? 1.0 : 0.0",
        "neg": "-{0}",
        "recip": "1.0 / {0}",
        "square": "{0} * {0}",
        "rsqrt": "1.0 / sqrt({0})",
        "abs": "fabs({0})",
        "floor": "floor({0})",
        "sqrt": "sqrt({0})",
        "sin": "sin({0})",
        "cos": "cos({0})",
        "tan": "tan({0})",
        "asin": "asin({0})",
        "acos": "acos({0})",
        "atan": "atan({0})",
        "atan2": "atan2({0}, {1})",
        "exp": "exp({0})",
        "log": "log({0})",
        "pow": "pow({0}, {1})",
        "sign": "({0} > 0.0) ? 1.0 : (({0} < 0.0) ? -1.0 : (({0} == 0.0) ? 0.0 : {0}))",  # NaN's is NaN (np.sign)
        "isfinite": "(fabs({0}) <= DBL_MAX) ? 1.0 : 0.0",
        "not": "1.0 - {0}",
        "and": "({0} != 0.0) ? {1} : 0.0",
        "or": "({0} != 0.0) ? 1.0 : {1}",
        "min": "({0} != {0}) ? {0} : (({0} < {1}) ? {0} : {1})",  # NaN propagates, as np.minimum
        "max": "({0} != {0}) ? {0} : (({0} > {1}) ? {0} : {1})",
        "select": "({0} != 0.0) ? {1} : {2}",
    },
    _c_literal,
    lambda leaf, index, flat: f"in_{leaf.name}[{flat}]",
)

#: NumPy: every node an array over the batch (errors of IEEE arithmetic silenced by the function's errstate)
NUMPY = Target(
    "NumPy",
    {
        "add": "{0} + {1}",
        "sub": "{0} - {1}",
        "mul": "{0} * {1}",
        "div": "{0} / {1}",
        "neg": "-{0}",
        "recip": "1.0 / {0}",
        "square": "{0} * {0}",
        "rsqrt": "1.0 / np.sqrt({0})",
        "sqrt": "np.sqrt({0})",
        "sin": "np.sin({0})",
        "cos": "np.cos({0})",
        "tan": "np.tan({0})",
        "asin": "np.arcsin({0})",
        "acos": "np.arccos({0})",
        "atan": "np.arctan({0})",
        "atan2": "np.arctan2({0}, {1})",
        "exp": "np.exp({0})",
        "log": "np.log({0})",
        "pow": "np.power({0}, {1})",
        "abs": "np.abs({0})",
        "floor": "np.floor({0})",
        "sign": "np.sign({0})",
        "min": "np.minimum({0}, {1})",
        "max": "np.maximum({0}, {1})",
        "lt": "np.less({0}, {1})",
        "le": "np.less_equal({0}, {1})",
        "gt": "np.greater({0}, {1})",
        "ge": "np.greater_equal({0}, {1})",
        "eq": "np.equal({0}, {1})",
        "ne": "np.not_equal({0}, {1})",
        "and": "np.logical_and({0}, {1})",
        "or": "np.logical_or({0}, {1})",
        "not": "np.logical_not({0})",
        "isfinite": "np.isfinite({0})",
        "select": "np.where({0}, {1}, {2})",
    },
    _numpy_literal,
    lambda leaf, index, flat: f"in_{leaf.name}[..., {', '.join(map(str, index))}]" if index else f"in_{leaf.name}",
)

#: JavaScript, one entry per call: booleans are true / false
JS = Target(
    "JavaScript",
    {
        "add": "({0} + {1})",
        "sub": "({0} - {1})",
        "mul": "({0} * {1})",
        "div": "({0} / {1})",
        "lt": "({0} < {1})",
        "le": "({0} <= {1})",
        "gt": "({0} > {1})",
        "ge": "({0} >= {1})",
        "eq": "({0} === {1})",
        "ne": "({0} !== {1})",
        "and": "({0} && {1})",
        "or": "({0} || {1})",
        "neg": "-{0}",
        "recip": "1 / {0}",
        "square": "{0} * {0}",
        "rsqrt": "1 / Math.sqrt({0})",
        "sqrt": "Math.sqrt({0})",
        "sin": "Math.sin({0})",
        "cos": "Math.cos({0})",
        "tan": "Math.tan({0})",
        "asin": "Math.asin({0})",
        "acos": "Math.acos({0})",
        "atan": "Math.atan({0})",
        "atan2": "Math.atan2({0}, {1})",
        "exp": "Math.exp({0})",
        "log": "Math.log({0})",
        "abs": "Math.abs({0})",
        # (C's and NumPy's pow(1, y) and pow(-1, +-inf) are 1; JavaScript's are NaN for y NaN or infinite)
        "pow": "(({0} === 1 || ({0} === -1 && Math.abs({1}) === Infinity)) ? 1 : Math.pow({0}, {1}))",
        "floor": "Math.floor({0})",
        "sign": "({0} > 0 ? 1 : {0} < 0 ? -1 : {0} === 0 ? 0 : NaN)",  # (Math.sign(-0) is -0, np.sign(-0) 0)
        "min": "(Number.isNaN({0}) || {0} < {1} ? {0} : {1})",
        "max": "(Number.isNaN({0}) || {0} > {1} ? {0} : {1})",
        "not": "!{0}",
        "isfinite": "Number.isFinite({0})",
        "select": "({0} ? {1} : {2})",
    },
    _js_literal,
    lambda leaf, index, flat: f"in_{leaf.name}" + (f"[{flat}]" if leaf.shape else ""),
)

#: the registry: target name (as :meth:`cgalab.compiler.compiled.CompiledFunction.source` takes it) -> Target
TARGETS: dict[str, Target] = {"c": C, "numpy": NUMPY, "js": JS}

#: the operations every target must spell (inputs and constants are loads and literals)
COMPUTED = tuple(op for op in Op if op not in (Op.INPUT, Op.CONST))
