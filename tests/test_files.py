"""cgalab.files: a file is replaced whole or not at all, and what a killed writer leaves is cleared later."""

from __future__ import annotations

import os
import time

import pytest

from cgalab.files import remove_stale_partials, write_atomic


def test_write_atomic_replaces_the_file_and_keeps_its_mode(tmp_path):
    target = tmp_path / "a.txt"
    target.write_text("old")
    os.chmod(target, 0o640)
    write_atomic(target, b"new")
    assert target.read_bytes() == b"new" and target.stat().st_mode & 0o777 == 0o640
    assert [p.name for p in tmp_path.iterdir()] == ["a.txt"]  # no temporary file left


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path, monkeypatch):
    target = tmp_path / "a.txt"
    target.write_text("old")

    def full_disk(descriptor):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", full_disk)
    with pytest.raises(OSError, match="No space"):
        write_atomic(target, b"new")
    assert target.read_text() == "old" and [p.name for p in tmp_path.iterdir()] == ["a.txt"]


def test_a_directory_is_not_replaced(tmp_path):
    (tmp_path / "d").mkdir()
    with pytest.raises(IsADirectoryError):
        write_atomic(tmp_path / "d", b"x")
    assert (tmp_path / "d").is_dir()


def test_stale_partials_are_removed_young_ones_kept(tmp_path):
    target = tmp_path / "s[1].clu"
    target.write_text("x")
    old, young, other = (tmp_path / ".s[1].clu.abc.partial", tmp_path / ".s[1].clu.def.partial",
                         tmp_path / ".t.clu.abc.partial")
    for path in (old, young, other):
        path.write_text("half")
    hour_ago = time.time() - 3600
    os.utime(old, (hour_ago, hour_ago))
    os.utime(other, (hour_ago, hour_ago))
    assert remove_stale_partials(target) == 1
    assert not old.exists() and young.exists() and other.exists() and target.read_text() == "x"
