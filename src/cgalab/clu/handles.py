"""Which points a script draws that its viewer may drag: an analysis of the script's syntax tree (no run).

A handle is a drawn point ``:P = VecN3(a, b, c);`` whose coordinates are each a number or a free variable
(:func:`cgalab.clu.compile.free_variables`): dragging it rewrites the numbers in the source or moves the inputs.
The viewer's server (:mod:`cgalab.viewer.server`) sends them with every run.
"""

from __future__ import annotations

from typing import Any

from cgalab.clu import syntax
from cgalab.clu.compile import free_variables
from cgalab.clu.errors import ScriptError
from cgalab.clu.limits import Budget
from cgalab.clu.parser import parse


def handles(source: str, program: tuple[Any, ...] | None = None, budget: Budget | None = None) -> list[dict[str, Any]]:
    """The drawn points a user can drag: ``:P = VecN3(a, b, c);`` with each of a, b, c a number or a free variable.

    Each handle gives the point's ``name``, ``line`` and, per coordinate, either the free variable that sets it
    (``{"input": "px"}``, the page moves the input) or the position of the number in the source
    (``{"line", "column", "length"}``, the page rewrites the number). ``program`` is the parsed ``source`` where
    the caller has it (else it is parsed here; a script that does not parse has none). One pass over the
    statements (linear in the script), paced by the request's ``budget``.
    """
    if program is None:
        try:
            program = parse(source, budget)
        except ScriptError:
            return []
    free = set(free_variables(program))
    found = []
    for node in program:
        if budget is not None:
            budget.pace(node.line, node.column)
        if not (isinstance(node, syntax.Show) and node.mode == ":" and isinstance(node.statement, syntax.Assign)):
            continue
        value = node.statement.value
        if not (isinstance(value, syntax.Call) and value.name == "VecN3" and len(value.arguments) == 3):
            continue
        coordinates: list[dict[str, Any]] = []
        for argument in value.arguments:
            if isinstance(argument, syntax.Name) and argument.name in free:
                coordinates.append({"input": argument.name})
            elif isinstance(argument, syntax.Number) or (
                isinstance(argument, syntax.Unary)
                and argument.op == "-"
                and isinstance(argument.operand, syntax.Number)
            ):
                number = argument if isinstance(argument, syntax.Number) else argument.operand
                end = number.column + number.length
                coordinates.append({"line": argument.line, "column": argument.column, "length": end - argument.column})
            else:
                break
        else:
            found.append({"name": node.statement.name, "line": node.line, "coordinates": coordinates})
    return found
