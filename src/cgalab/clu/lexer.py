"""Tokens of CLUScript: numbers, names, strings, operators; ``//`` and ``/* */`` comments are skipped, but for
CLUCalc's ``//# include "file.clu"``, whose file's tokens come in its place (:mod:`cgalab.clu.includes`)."""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

from cgalab.clu.errors import ScriptError
from cgalab.clu.includes import Includes, directive
from cgalab.clu.limits import Budget

#: characters read between two looks at the request's deadline
PACE = 4096

#: operators, longest first so that ``^^`` is not read as two ``^`` (those of :mod:`cgalab.clu.operators` and the
#: punctuation)
OPERATORS = (
    ".&&",
    ".||",
    ".==",
    ".!=",
    ".<=",
    ".>=",
    ".<<",
    "::",
    "->",
    "^^",
    "==",
    "!=",
    "<=",
    ">=",
    "&&",
    "||",
    "!!",
    "<<",
    "..",
    ".*",
    "./",
    ".^",
    ".-",
    ".+",
    ".<",
    ".>",
    "+",
    "-",
    "*",
    "/",
    "^",
    ".",
    "~",
    "!",
    "%",
    "<",
    ">",
    "=",
    "&",
    "|",
    "'",
    "(",
    ")",
    "{",
    "}",
    "[",
    "]",
    ",",
    ";",
    ":",
    "?",
)
#: the escapes of a string (CLUCalc 2.3 on); any other backslash stays as it is (LaTeX in old scripts)
ESCAPES = {'"': '"', "\\": "\\", "n": "\n", "t": "\t"}
KEYWORDS = frozenset({"if", "else", "loop", "break"})


class Kind(StrEnum):
    """What a token is (a string too: ``Kind.NAME == "name"``)."""

    NUMBER = "number"
    NAME = "name"
    KEYWORD = "keyword"  # if, else, loop, break
    STRING = "string"
    OP = "op"  # an operator or punctuation, one of OPERATORS
    END = "end"  # after the last token


@dataclass(frozen=True)
class Token:
    kind: Kind
    text: str
    line: int
    column: int
    length: int = 0  # a string's: its characters in the source, quotes and escapes included
    origin: str = ""  # the included file it comes from (its position is then the include directive's)

    def __repr__(self) -> str:
        return f"{self.kind}:{self.text!r}@{self.line}:{self.column}"


def _value_end(token: Token | None) -> bool:
    """Whether a token ends an operand (so that a following ``.`` is the inner product, not a number)."""
    return token is not None and (token.kind in (Kind.NUMBER, Kind.NAME, Kind.STRING) or token.text in (")", "]"))


def tokenize(source: str, budget: Budget | None = None, includes: Includes | None = None) -> list[Token]:
    """The tokens of ``source``, ending with an ``end`` token; a character that starts no token is an error.
    ``budget`` (:class:`~cgalab.clu.limits.Budget`) bounds the time that reading a long script may take;
    ``includes`` (:class:`~cgalab.clu.includes.Includes`) reads the files of ``//# include "name"`` comments in
    their place (None: such comments are comments)."""
    tokens: list[Token] = []
    i, line, start_of_line, n = 0, 1, 0, len(source)
    look = PACE if budget is not None else n + 1  # where to look at the clock next
    while i < n:
        c = source[i]
        column = i - start_of_line + 1
        if i >= look and budget is not None:
            budget.check(line, column)
            look = i + PACE
        if c == "\n":
            i, line, start_of_line = i + 1, line + 1, i + 1
        elif c in " \t\r\f":
            i += 1
        elif source.startswith("//", i):
            end = source.find("\n", i)
            end = n if end < 0 else end
            name = directive(source[i + 2 : end]) if includes is not None else None
            if name is not None and includes is not None:
                tokens.extend(_included(includes, name, line, column, budget))
            i = end
        elif source.startswith("/*", i):
            end = source.find("*/", i + 2)
            if end < 0:
                raise ScriptError("unterminated comment /* ... */", line, column)
            line += source.count("\n", i, end)
            if "\n" in source[i:end]:
                start_of_line = source.rfind("\n", i, end) + 1
            i = end + 2
        elif c.isdigit() or (
            c == "." and i + 1 < n and source[i + 1].isdigit() and not _value_end(tokens[-1] if tokens else None)
        ):
            j = i
            while j < n and source[j].isdigit():
                j += 1
            if j < n and source[j] == "." and j + 1 < n and source[j + 1].isdigit():
                j += 1
                while j < n and source[j].isdigit():
                    j += 1
            elif j < n and source[j] == "." and not (j + 1 < n and (source[j + 1].isalpha() or source[j + 1] == "_")):
                j += 1  # "2." is a number; "2.e1" is 2 . e1 (the inner product)
            if (
                j < n
                and source[j] in "eE"
                and (
                    source[j + 1 : j + 2].isdigit()
                    or (source[j + 1 : j + 2] in ("+", "-") and source[j + 2 : j + 3].isdigit())
                )
            ):
                j += 2
                while j < n and source[j].isdigit():
                    j += 1
            tokens.append(Token(Kind.NUMBER, source[i:j], line, column))
            i = j
        elif c.isalpha() or c == "_":
            j = i
            while j < n and (source[j].isalnum() or source[j] == "_"):
                j += 1
            word = source[i:j]
            tokens.append(Token(Kind.KEYWORD if word in KEYWORDS else Kind.NAME, word, line, column))
            i = j
        elif c == '"':
            text, j = _string(source, i, line, column)
            tokens.append(Token(Kind.STRING, text, line, column, j - i))
            if "\n" in source[i:j]:  # a string over several lines (CLUCalc allows them)
                line += source.count("\n", i, j)
                start_of_line = source.rfind("\n", i, j) + 1
            i = j
        else:
            for op in OPERATORS:
                if source.startswith(op, i):
                    tokens.append(Token(Kind.OP, op, line, column))
                    i += len(op)
                    break
            else:
                raise ScriptError(f"unexpected character {c!r}", line, column)
    tokens.append(Token(Kind.END, "", line, i - start_of_line + 1))
    return tokens


def _included(includes: Includes, name: str, line: int, column: int, budget: Budget | None) -> list[Token]:
    """The tokens of the file ``name``, placed at the directive (``line``, ``column``): each a column of its own
    after it, in the order of the file's characters, so that what is adjacent in the file stays adjacent."""
    text = includes.text(name, line, column)
    includes.enter(name)
    try:
        inner = tokenize(text, budget, includes)
    except ScriptError as error:
        raise ScriptError(
            f'in the included "{name}", line {error.line}, column {error.column}: {error.message}', line, column
        ) from None
    finally:
        includes.leave()
    starts = [0]
    for k, c in enumerate(text):
        if c == "\n":
            starts.append(k + 1)
    return [
        Token(t.kind, t.text, line, column + 1 + starts[t.line - 1] + t.column, t.length, t.origin or name)
        for t in inner[:-1]
    ]


def _string(source: str, start: int, line: int, column: int) -> tuple[str, int]:
    """The text of the string that opens at ``start`` (its escapes read) and the index after its closing quote."""
    parts = []
    i, n = start + 1, len(source)
    while True:
        j = i
        while j < n and source[j] not in '"\\':
            j += 1
        parts.append(source[i:j])
        if j >= n:
            raise ScriptError("unterminated string", line, column)
        if source[j] == '"':
            return "".join(parts), j + 1
        escaped = source[j + 1 : j + 2]
        parts.append(ESCAPES.get(escaped, "\\" + escaped))
        i = j + 2
