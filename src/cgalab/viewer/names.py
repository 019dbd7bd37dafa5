"""The names the page's editor highlights, from :mod:`cgalab.clu.builtins`'s tables (one source, no copy by hand).

``python -m cgalab.viewer.names FILE`` writes them as JSON, which ``web/src/language.js`` imports; the Makefile
runs it before esbuild bundles the page (the file is build output, not committed). Without FILE it prints them.
"""

from __future__ import annotations

import json
import sys

from cgalab.clu import builtins
from cgalab.clu.events import Event

#: the script's variables that the interpreter reads (besides the event's): ``_DoAnimate`` asks for animation
INTERPRETER_VARIABLES = ("Time", "true", "false", "_DoAnimate")


def names() -> dict[str, list[str]]:
    """The built-in functions (implemented: by the table, the interpreter or its tools), the constants (every
    colour with its M and D shades, the numbers, the algebra's blades), the modes (``:``'s and SetMode's) and the
    variables the interpreter predefines, each sorted."""
    implemented = {n for n, b in builtins.FUNCTIONS.items() if not getattr(b.function, "unsupported", False)}
    modes = set(builtins.MODES) | set(builtins.DRAW_MODES)
    return {
        "functions": sorted(implemented | set(builtins.SPECIAL) | builtins.ELSEWHERE),
        "constants": sorted(set(builtins.CONSTANTS) - modes),
        "colours": sorted(builtins.COLOURS),
        "modes": sorted(modes),
        "variables": sorted(set(Event().names()) | set(INTERPRETER_VARIABLES)),
    }


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    text = json.dumps(names(), indent=1) + "\n"
    if args:
        with open(args[0], "w", encoding="utf-8") as out:
            out.write(text)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
