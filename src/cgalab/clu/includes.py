"""CLUCalc's include directive: ``//# include "file.clu"`` reads another script in its place.

CLUCalc 4.3 (``CCLUParse::PreParse``, CLUParse.cpp) looks at every ``//`` comment that starts with ``#``: where
it holds the word ``include`` and a name in double quotes, the file of that name (opened after ``_chdir`` to the
script's folder) is read in place of the comment, as if its text were there; a file that is being included
already (the script itself, or one that includes itself through others) is an error ("included recursively").

cgalab reads only files in the script's folder, with the rules of its other file access: a relative name,
no ``..``, no absolute path or drive, nothing that resolves (through symbolic links) outside the folder, a
regular file of at most :data:`MAX_FILE_BYTES`; at most :data:`MAX_TOTAL_BYTES` included in all and
:data:`MAX_DEPTH` files within files. A run without a folder (a script given as text) includes nothing: the
directive is then an error that says so. An included file's text is read as Latin-1 where it is no UTF-8 (as
CLUCalc's scripts are). Errors inside an included file are reported at the line of the include directive, with
the file's name.
"""

from __future__ import annotations

import pathlib
import re

from cgalab.clu.errors import ScriptError

MAX_FILE_BYTES = 1 << 20
MAX_TOTAL_BYTES = 8 << 20
MAX_DEPTH = 8
#: the directive, in the text of a ``//`` comment (after the slashes): CLUCalc's test is "starts with #, holds
#: 'include', a name between the first two double quotes"
DIRECTIVE = re.compile(r'#.*?include[^"]*"([^"]*)"')


def directive(comment: str) -> str | None:
    """The file name that the text of a ``//`` comment includes, or None where it is no include directive."""
    found = DIRECTIVE.match(comment)
    return found.group(1) if found else None


class Includes:
    """The files one parse includes: from ``folder`` (None: none), each checked, with the chain of files being
    included now (``chain``: for the cycle check) and the bytes read so far."""

    def __init__(self, folder: str | pathlib.Path | None, script: str | None = None):
        self.folder = pathlib.Path(folder) if folder is not None else None
        self.chain: list[str] = [script] if script else []
        self.total = 0

    def text(self, name: str, line: int, column: int) -> str:
        """The text of the file ``name`` next to the script, or a ScriptError at the directive."""

        def refuse(why: str) -> ScriptError:
            return ScriptError(f'//# include "{name}": {why}', line, column)

        if self.folder is None:
            raise refuse("this script has no folder to include files from (run a file)")
        if len(self.chain) >= MAX_DEPTH:
            raise refuse(f"files include files more than {MAX_DEPTH} deep")
        relative = pathlib.PurePosixPath(name.replace("\\", "/"))
        if (
            not name
            or "\x00" in name
            or len(name) > 255
            or relative.is_absolute()
            or ":" in name
            or any(part in ("..", "") for part in relative.parts)
        ):
            raise refuse("only a plain relative name of a file in the script's folder can be included")
        root = self.folder.resolve()
        path = (root / pathlib.Path(*relative.parts)).resolve()
        if root not in path.parents:
            raise refuse("it leads outside the script's folder")
        key = str(path)
        if key in self.chain:
            raise refuse("the file is included recursively (it includes itself)")
        if not path.is_file():
            raise refuse("there is no such file next to the script")
        size = path.stat().st_size
        if size > MAX_FILE_BYTES or self.total + size > MAX_TOTAL_BYTES:
            raise refuse(f"more than {MAX_FILE_BYTES >> 20} MB in one file or {MAX_TOTAL_BYTES >> 20} MB in all")
        self.total += size
        data = path.read_bytes()
        try:
            return data.decode("utf-8")
        except UnicodeDecodeError:
            return data.decode("latin-1")

    def enter(self, name: str) -> None:
        self.chain.append(str((self.folder.resolve() / name).resolve()) if self.folder else name)

    def leave(self) -> None:
        self.chain.pop()
