"""Writing files so that nothing is lost: a reader, or a crash at any instant, sees the old file or the new one.

:func:`write_atomic` writes the new content to a temporary file in the target's own folder, flushes and fsyncs
it, then renames it over the target with :func:`os.replace` (atomic on POSIX and Windows within one file system)
and fsyncs the folder, so that the rename itself survives a power cut. The viewer's save and the compiler's
kernel cache share it. A process killed mid-write leaves its temporary file (``.NAME.*.partial``) beside the
target, never in its place; :func:`remove_stale_partials` clears old ones.
"""

from __future__ import annotations

import glob
import os
import tempfile
import time
from pathlib import Path


def write_atomic(path: str | os.PathLike[str], data: bytes, mode: int | None = None) -> Path:
    """Replace ``path`` by a file holding ``data``, atomically; return the path written.

    The old file, if any, stays whole until the new one is complete and synced; an error (a full disk, a
    target that is a directory, a folder that is not writable) leaves it untouched and removes the temporary
    file. ``mode`` sets the permission bits of the new file (default: those of the old file, else 0o644 less
    the umask). A symlink is not followed: resolve the path first to write through one.
    """
    path = Path(path)
    if path.is_dir():
        raise IsADirectoryError(f"{path} is a directory")
    if mode is None:
        mode = _mode_of(path)
    descriptor, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".partial")
    try:
        with os.fdopen(descriptor, "wb") as file:
            file.write(data)
            file.flush()
            os.fsync(file.fileno())
        os.chmod(temporary, mode)
        os.replace(temporary, path)
    except BaseException:
        try:
            os.unlink(temporary)
        except OSError:
            pass
        raise
    _sync_folder(path.parent)
    return path


def _mode_of(path: Path) -> int:
    try:
        return path.stat().st_mode & 0o7777
    except OSError:
        return 0o666 & ~_umask()


def _umask() -> int:
    """The process's umask, read without changing it (os.umask can only swap it, which races with threads)."""
    try:
        with open("/proc/self/status") as status:
            for line in status:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    return 0o022


def _sync_folder(folder: Path) -> None:
    """fsync a folder so that a rename into it is durable (a no-op where folders cannot be opened)."""
    try:
        descriptor = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(descriptor)
    except OSError:
        pass
    finally:
        os.close(descriptor)


def remove_stale_partials(path: str | os.PathLike[str], older_than: float = 600.0) -> int:
    """Remove the temporary files that :func:`write_atomic` left beside ``path`` when its process was killed
    mid-write (``.NAME.*.partial``); only those older than ``older_than`` seconds, since a younger one may be a
    write in progress in another process. Returns how many were removed."""
    path = Path(path)
    removed = 0
    for partial in path.parent.glob(f".{glob.escape(path.name)}.*.partial"):
        try:
            if time.time() - partial.stat().st_mtime > older_than:
                partial.unlink()
                removed += 1
        except OSError:  # gone already, or not ours to remove
            pass
    return removed
