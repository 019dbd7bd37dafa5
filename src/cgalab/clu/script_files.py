"""The files next to a script: the one sandbox through which its built-ins read (``ReadImg``, ``ReadData``,
``ReadVar``) and write (``WriteImg``, ``WriteVar``).

CLUCalc 4.3 reads and writes any path relative to the script's folder (CLUCodeBase_File.cpp and _BMP.cpp
``_chdir(m_sScriptPath)`` first, then open the name as given). cgalab keeps the folder and bounds the rest.

**Names.** A name is a relative path inside the script's folder: no ``..``, no absolute path, no drive, no
empty part, at most 255 characters, nothing that resolves (through symbolic links) outside the folder. A run
without a folder (``clu.run(source)`` of a string, the viewer's editor) can neither read nor write.

**Reading** (:func:`readable`): a regular file of at most :data:`MAX_FILE_BYTES`; a run reads at most
:data:`MAX_RUN_READ_BYTES` in all (:func:`count_read`).

**Writing** (:func:`write`): the project's rule is that nothing the user wrote is lost, so a script writes only

- a *new* file, in a folder that exists (no folders are made), of a name with no hidden part (``.x``);
- or a file that cgalab wrote there before and that nobody changed since: the folder's ledger
  :data:`LEDGER` (``.cgalab-written.json``) keeps the SHA-256 of each file cgalab wrote, and a file is replaced
  only while its bytes still have that hash. A file that is the user's own (no entry), or that the user
  changed after cgalab wrote it, is never replaced: the script gets an error that says so;
- at most :data:`MAX_WRITE_BYTES` per file, and :data:`MAX_RUN_WRITE_BYTES` and :data:`MAX_RUN_WRITES` files
  per run; never through a symbolic link.

The file is written with :func:`cgalab.files.write_atomic` (a temporary file, fsync, rename over the old one),
then the ledger the same way. Two runs writing the same folder at once may lose a ledger entry: the file is then
the user's and stays unreplaced (the safe side).
"""

from __future__ import annotations

import hashlib
import json
import pathlib
from typing import Any

from cgalab.clu.values import OperandError, describe
from cgalab.files import write_atomic

MAX_FILE_BYTES = 8 << 20  # one file read
MAX_RUN_READ_BYTES = 32 << 20  # all files a run reads
MAX_WRITE_BYTES = 16 << 20  # one file written
MAX_RUN_WRITE_BYTES = 64 << 20  # all files a run writes
MAX_RUN_WRITES = 64  # files a run writes
#: the file, in the script's folder, that lists what cgalab wrote there (relative name -> SHA-256)
LEDGER = ".cgalab-written.json"


def _relative(folder: pathlib.Path | None, name: Any, what: str) -> tuple[pathlib.Path, pathlib.Path]:
    """(the folder resolved, the path of ``name`` in it), or an OperandError naming ``what``."""
    if not isinstance(name, str):
        raise OperandError(f"{what} needs a file name (a string), got {describe(name)}")
    if folder is None:
        raise OperandError(
            f"{what} reads and writes files next to the script: this run has no script folder (run a file)"
        )
    if not name or "\x00" in name or len(name) > 255:
        raise OperandError(f"{what} needs a file name of 1 to 255 characters")
    relative = pathlib.PurePosixPath(name.replace("\\", "/"))
    if relative.is_absolute() or ":" in name or any(part in ("..", "") for part in relative.parts):
        raise OperandError(
            f"{what} reads and writes only files in the script's folder: {name!r} is not a plain relative name"
        )
    root = folder.resolve()
    return root, root / pathlib.Path(*relative.parts)


def _inside(root: pathlib.Path, path: pathlib.Path, name: str, what: str) -> pathlib.Path:
    resolved = path.resolve()
    if root != resolved and root not in resolved.parents:
        raise OperandError(f"{what}: {name!r} leads outside the script's folder")
    return resolved


def readable(folder: pathlib.Path | None, name: Any, what: str) -> pathlib.Path:
    """The file ``name`` next to the script, checked for reading (see the module), or an OperandError."""
    root, path = _relative(folder, name, what)
    path = _inside(root, path, name, what)
    if not path.is_file():
        raise OperandError(f"{what}: there is no file {name!r} next to the script")
    size = path.stat().st_size
    if size > MAX_FILE_BYTES:
        raise OperandError(f"{what}: {name!r} has {size} bytes, more than the {MAX_FILE_BYTES} allowed")
    return path


def exists(folder: pathlib.Path | None, name: Any, what: str) -> bool:
    """Whether ``name`` is a file next to the script (False for a name that could not be read anyway)."""
    root, path = _relative(folder, name, what)
    try:
        _inside(root, path, name, what)
    except OperandError:
        return False
    return path.is_file()


def count_read(session: Any, nbytes: int, what: str) -> None:
    """Count ``nbytes`` read against the run's :data:`MAX_RUN_READ_BYTES` (on ``session.read_bytes``)."""
    if session.read_bytes + nbytes > MAX_RUN_READ_BYTES:
        raise OperandError(f"{what}: the script's files exceed the {MAX_RUN_READ_BYTES >> 20} MB a run may read")
    session.read_bytes += nbytes


def _digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _ledger(root: pathlib.Path) -> dict[str, str]:
    try:
        found = json.loads((root / LEDGER).read_text("utf-8"))
    except (OSError, ValueError):
        return {}
    return {str(k): str(v) for k, v in found.items()} if isinstance(found, dict) else {}


def write(session: Any, name: Any, data: bytes, what: str) -> pathlib.Path:
    """Write ``data`` as the file ``name`` next to the script, under the rules of the module; the path written.
    ``session`` counts the run's writes (``written_bytes``, ``written_files``)."""
    root, path = _relative(session.folder, name, what)
    relative = path.relative_to(root).as_posix()
    if any(part.startswith(".") for part in pathlib.PurePosixPath(relative).parts):
        raise OperandError(f"{what}: {name!r} is a hidden name; a script writes only visible files")
    if not path.parent.is_dir():
        raise OperandError(
            f"{what}: the folder of {name!r} does not exist next to the script (a script makes no folders)"
        )
    _inside(root, path.parent, name, what)
    if path.is_symlink():
        raise OperandError(f"{what}: {name!r} is a symbolic link; a script does not write through links")
    if len(data) > MAX_WRITE_BYTES:
        raise OperandError(f"{what}: {len(data)} bytes for {name!r}, more than the {MAX_WRITE_BYTES} a file may have")
    if session.written_files >= MAX_RUN_WRITES:
        raise OperandError(f"{what}: a run writes at most {MAX_RUN_WRITES} files")
    if session.written_bytes + len(data) > MAX_RUN_WRITE_BYTES:
        raise OperandError(f"{what}: a run writes at most {MAX_RUN_WRITE_BYTES >> 20} MB")
    ledger = _ledger(root)
    if path.exists():
        if not path.is_file():
            raise OperandError(f"{what}: {name!r} is a folder next to the script")
        known = ledger.get(relative)
        if known is None:
            raise OperandError(
                f"{what}: {name!r} exists next to the script and cgalab did not write it; a script "
                "does not replace the user's files (write a new name, or remove the file)"
            )
        try:
            present = path.read_bytes() if path.stat().st_size <= MAX_WRITE_BYTES else b""
        except OSError as error:
            raise OperandError(f"{what}: {name!r} cannot be read to check it ({error.strerror})") from None
        if _digest(present) != known:
            raise OperandError(
                f"{what}: {name!r} changed since cgalab wrote it; a script does not replace the "
                "user's changes (write a new name, or remove the file)"
            )
    try:
        write_atomic(path, data)
        ledger[relative] = _digest(data)
        write_atomic(root / LEDGER, json.dumps(ledger, indent=1, sort_keys=True).encode("utf-8"))
    except OSError as error:
        raise OperandError(f"{what}: {name!r} could not be written ({error.strerror or error})") from None
    session.written_files += 1
    session.written_bytes += len(data)
    return path
