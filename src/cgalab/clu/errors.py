"""The error a script raises: where it went wrong, with the offending line and a caret under the token."""

from __future__ import annotations

from cgalab.errors import CGAError


class ScriptError(CGAError):
    """A CLUScript could not be parsed or run. ``line`` and ``column`` are 1-based; ``str()`` shows the line.

    >>> from cgalab.clu import ScriptError, run
    >>> try:
    ...     run("a = 1;\\n?b = a + c(2);")
    ... except ScriptError as error:
    ...     print(error)
    line 2, column 10: unknown function 'c' (did you mean cp?)
        ?b = a + c(2);
                 ^
    """

    def __init__(self, message: str, line: int = 0, column: int = 0, source: str = ""):
        super().__init__(message)
        self.message, self.line, self.column, self.source_line = message, line, column, source

    def located(self, source: str) -> ScriptError:
        """This error with the text of its line taken from the script ``source`` (lines end at a newline, as the
        lexer counts them; found without splitting the whole script, which may be megabytes)."""
        start = 0
        for _ in range(self.line - 1):
            start = source.find("\n", start) + 1
            if start == 0:
                return self
        end = source.find("\n", start)
        if self.line >= 1:
            self.source_line = source[start : end if end >= 0 else len(source)]
        return self

    def __str__(self) -> str:
        if not self.line:
            return self.message
        text = f"line {self.line}, column {self.column}: {self.message}"
        if self.source_line:
            shown, caret = _window(self.source_line, self.column)
            text += f"\n    {shown}\n    {' ' * (caret - 1)}^"
        return text


#: characters of the offending line shown on either side of the column
WINDOW = 60


def _window(line: str, column: int) -> tuple[str, int]:
    """The part of a long ``line`` around ``column`` (with ``...`` where it is cut) and the caret's column in it."""
    if len(line) <= 2 * WINDOW + 20:
        return line, column
    first = max(0, column - 1 - WINDOW)
    shown = line[first : column - 1 + WINDOW]
    prefix = "..." if first else ""
    suffix = "..." if column - 1 + WINDOW < len(line) else ""
    return prefix + shown + suffix, column - first + len(prefix)
