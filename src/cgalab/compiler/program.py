"""A compiled function's program: the traced and optimised graph and the sources emitted from it.

A :class:`Program` is what an algorithm compiles to, before anything runs it: pure data (the graph, the inputs
summed over, the carried outputs) and the texts the emitters make of it. How it runs is a runner's concern
(:mod:`~cgalab.compiler.runners`): the NumPy runner executes :meth:`Program.source` ``("numpy")``, the C runner
builds ``("c")`` and owns the C calling conventions.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from cgalab.compiler import emit_c, emit_js, emit_numpy
from cgalab.compiler.graph import Graph, check_kernel_name
from cgalab.compiler.passes import count_operations, optimize
from cgalab.compiler.trace import trace
from cgalab.errors import ParameterError


@dataclass(frozen=True)
class Program:
    """``graph`` (optimised) and ``traced`` (as recorded); ``reduce``: the inputs summed over (their last batch
    axis is the items axis); ``carry``: output name -> input name fed back by ``iterate``."""

    traced: Graph
    graph: Graph
    reduce: tuple[str, ...] = ()
    carry: dict[str, str] = field(default_factory=dict)

    @property
    def name(self) -> str:
        return self.graph.name

    @property
    def rows(self) -> bool:
        """Whether multivectors enter or leave it (so its C has the blade-first loop ``NAME_rows``)."""
        return emit_c.has_rows(self.graph)

    def source(self, target: str = "c", uniform: tuple[str, ...] = (), only: str | None = None) -> str:
        """The emitted source for ``target`` in ``"c"``, ``"numpy"``, ``"js"`` (C: every loop, or ``only``
        one of :func:`cgalab.compiler.emit_c.emit`; ``uniform``: inputs shared by the whole batch)."""
        emitter = _EMITTERS.get(target)
        if emitter is None:
            raise ParameterError(f"target must be one of {sorted(_EMITTERS)}, got {target!r}")
        return emitter(self, uniform, only)

    def operations(self) -> dict[str, int]:
        """Operation counts of one evaluation (after optimisation)."""
        return count_operations(self.graph)


_EMITTERS: dict[str, Callable[[Program, tuple[str, ...], str | None], str]] = {
    "c": lambda p, uniform, only: emit_c.emit(
        p.graph, uniform=uniform, reduce=p.reduce, carry=p.carry or None, only=only
    ),
    "numpy": lambda p, uniform, only: emit_numpy.emit(p.graph),
    "js": lambda p, uniform, only: emit_js.emit(p.graph),
}


def build(
    fn: Callable[..., Any],
    inputs: Mapping[str, Any],
    name: str | None = None,
    optimise: bool = True,
    reduce: tuple[str, ...] | str = (),
    check: Callable[[], None] | None = None,
    carry: Mapping[str, str] | None = None,
) -> Program:
    """Trace ``fn`` on ``inputs``, optimise it (``check``, where given, is called after tracing and after each
    pass: a caller's deadline, which raises to stop) and validate ``reduce`` and ``carry`` against its leaves."""
    traced = trace(fn, inputs, name)
    if check is not None:
        check()
    graph = optimize(traced, check) if optimise else traced
    check_kernel_name(graph.name)  # now, not at the first call: "class" fails at def time
    reduce = (reduce,) if isinstance(reduce, str) else tuple(reduce)
    unknown = set(reduce) - {leaf.name for leaf in graph.inputs}
    if unknown:
        raise ParameterError(f"reduce names {sorted(unknown)} that are not inputs of {graph.name}")
    carry = dict(carry or {})
    if carry:
        emit_c.check_carry(graph, carry)
    return Program(traced, graph, reduce, carry)
