"""CLUScript, the language of CLUCalc, on cgalab (thesis sec. 2.13.1, ch. 6).

``run(source)`` parses and runs a script and returns its printed values (``?``) and its scene (``:``); errors
are :class:`ScriptError` with the line and column of the problem. ``cgalab run FILE`` does the same from the
command line. The modules: :mod:`~cgalab.clu.lexer` (tokens), :mod:`~cgalab.clu.parser` (the grammar and its
precedence table), :mod:`~cgalab.clu.syntax` (the tree), :mod:`~cgalab.clu.values` (the operators),
:mod:`~cgalab.clu.builtins` (``VecN3``, ``DissectSecond``, the colours ...), :mod:`~cgalab.clu.interpreter`,
:mod:`~cgalab.clu.scene` (the JSON the viewer draws).

>>> result = run('''
... DefVarsN3();
... :Red;
... :s1 = VecN3(0, 0, 0) - 0.5*einf;
... ?s1;
... ''')
>>> result.prints
[('s1', '-0.5einf + e0')]
>>> result.scene[0]["kind"], result.scene[0]["color"], result.scene[0]["radius"]
('sphere', [1.0, 0.0, 0.0, 1.0], 1.0)
"""

from __future__ import annotations

from typing import Any

from cgalab.clu.dialects import resolve
from cgalab.clu.errors import ScriptError
from cgalab.clu.events import Event
from cgalab.clu.interpreter import Interpreter, Result
from cgalab.clu.limits import MAX_BYTES, MAX_STEPS, TIME_LIMIT, Budget
from cgalab.clu.parser import parse


def run(
    source: str,
    inputs: dict[str, Any] | None = None,
    time: float = 0.0,
    max_steps: int = MAX_STEPS,
    time_limit: float = TIME_LIMIT,
    max_bytes: int = MAX_BYTES,
    *,
    dialect: str = "auto",
    event: Event | None = None,
    state: dict[str, Any] | None = None,
    folder: str | None = None,
) -> Result:
    """Parse and run a CLUScript.

    Parameters
    ----------
    source : str
        The script.
    inputs : dict, optional
        Values of its free variables (numbers or multivectors), as ``cgalab run --set name=value`` gives them.
    time : float
        The value of ``Time`` (seconds), for animated scripts.
    max_steps, time_limit, max_bytes : int, float, int
        Bounds on the work of the whole run (reading, running, printing and classifying what it draws) and on
        the size of the values it builds (:mod:`cgalab.clu.limits`); beyond them a :class:`ScriptError`.
    dialect : str
        "clucalc" (CLUCalc 4.3's meanings), "gaalop" (:mod:`cgalab.clu.dialects`) or "auto" (GAALOP's where a
        line starts with ``#pragma`` or ``//#pragma``).
    event : Event, optional
        Why the script runs (:mod:`cgalab.clu.events`: ``ExecMode``, ``Time``, ``dTime``, ``ToolName``, the values
        of its tools); by default its first run, ``EM_NEW`` at ``time``.
    state : dict, optional
        The variables a previous run left (its ``Result.variables``): CLUCalc keeps them from run to run.
    folder : str, optional
        The script's folder: the only place its images (``ReadImg``) and its includes (``//# include "name"``)
        may be read from; None: no files at all.

    Every failure, of the script or of its limits, is a :class:`ScriptError` with a line and column.
    """
    budget = Budget(time_limit, max_steps, max_bytes)
    dialect = resolve(source, dialect)
    return execute(
        parse(source, budget, dialect, folder),
        source,
        inputs,
        time,
        budget=budget,
        dialect=dialect,
        event=event,
        state=state,
        folder=folder,
    )


def execute(
    program: tuple[Any, ...],
    source: str,
    inputs: dict[str, Any] | None = None,
    time: float = 0.0,
    max_steps: int = MAX_STEPS,
    time_limit: float = TIME_LIMIT,
    budget: Budget | None = None,
    *,
    dialect: str = "auto",
    event: Event | None = None,
    state: dict[str, Any] | None = None,
    folder: str | None = None,
) -> Result:
    """Run an already parsed script (``parse(source)``): a script re-run on every frame is parsed once.
    ``budget`` is the request's :class:`~cgalab.clu.limits.Budget` where parsing already spent part of it (else
    a new one of ``max_steps`` and ``time_limit``); ``dialect``, ``event``, ``state`` and ``folder`` as in
    :func:`run`."""
    interpreter = None
    try:
        interpreter = Interpreter(
            inputs,
            time,
            budget=budget or Budget(time_limit, max_steps),
            event=event,
            state=state,
            dialect=resolve(source, dialect),
        )
        interpreter.folder = folder  # where the image built-ins may read (cgalab.clu.builtins_session)
        return interpreter.run(program)
    except ScriptError as error:
        raise error.located(source) from None
    except RecursionError:  # macros calling macros, each deep in expressions: where it was when the stack ran out
        where = interpreter.last if interpreter is not None else None
        raise ScriptError(
            "the script nests too deeply (macros within macros within expressions)",
            getattr(where, "line", 0),
            getattr(where, "column", 0),
        ).located(source) from None


__all__ = ["Event", "Result", "ScriptError", "execute", "parse", "run"]
