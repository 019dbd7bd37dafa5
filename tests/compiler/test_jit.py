"""The compiled-kernel cache cannot crash or poison the process: what it loads is verified, a damaged cache
heals itself, an unusable one is replaced by a private folder, and CC is a command, never a shell line.

A damaged library can kill the process that loads it (SIGBUS), so those checks run in a fresh interpreter.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cgalab.compiler import CompilerError, compile, jit

GCC = shutil.which("gcc")
needs_gcc = pytest.mark.skipif(GCC is None, reason="no gcc")

# the same kernel, emitted to the same C, in this process and in the fresh ones
KERNEL = "compile(lambda x: x * 2.0 + 1.0, inputs={'x': 'scalar'}, name='heal_me', backend='c')"
CALL = f"""
import numpy as np
from cgalab.compiler import compile
print(({KERNEL})(np.arange(4.0)).tolist())
"""


def _python(code: str, cache: Path | str, **env: str) -> subprocess.CompletedProcess:
    """Run ``code`` in a fresh interpreter with ``CGALAB_CACHE=cache``."""
    environment = {**os.environ, "CGALAB_CACHE": str(cache), "CGALAB_BACKEND": "auto", **env}
    return subprocess.run([sys.executable, "-c", code], env=environment, capture_output=True, text=True, timeout=120)


def _libraries(cache: Path) -> list[Path]:
    return sorted(cache.glob("cgalab_*.so"))


def _healthy(library: Path) -> bool:
    hash_file = library.with_name(library.name + ".sha256")
    return hash_file.read_bytes().strip() == hashlib.sha256(library.read_bytes()).hexdigest().encode()


def _foreign_library(tmp_path: Path) -> bytes:
    """A valid shared library without the kernel's function."""
    source = tmp_path / "other.c"
    source.write_text("double other(double x) { return x; }\n")
    subprocess.run([GCC, "-shared", "-fPIC", str(source), "-o", str(tmp_path / "other.so")], check=True)
    return (tmp_path / "other.so").read_bytes()


DAMAGE = {
    "truncated": lambda data, foreign: data[:len(data) // 2],  # was SIGBUS at the first call
    "empty": lambda data, foreign: b"",  # was OSError from dlopen
    "garbage": lambda data, foreign: bytes(range(256)) * 8,
    "another_library": lambda data, foreign: foreign,  # was AttributeError: no symbol heal_me_batch
}


@needs_gcc
@pytest.mark.parametrize("damage", sorted(DAMAGE))
@pytest.mark.parametrize("hash_file", ["kept", "deleted", "garbled"])
def test_a_damaged_library_is_rebuilt_not_loaded(tmp_path, damage, hash_file):
    cache = tmp_path / "cache"
    first = _python(CALL, cache)
    assert first.returncode == 0, first.stderr
    libraries = _libraries(cache)  # the kernel's, and the module that calls the loops where Python.h exists
    assert len(libraries) == (1 if jit.python_includes() is None else 2)
    foreign = _foreign_library(tmp_path)
    for library in libraries:
        library.write_bytes(DAMAGE[damage](library.read_bytes(), foreign))
        digest = library.with_name(library.name + ".sha256")
        if hash_file == "deleted":
            digest.unlink(missing_ok=True)
        elif hash_file == "garbled":
            digest.write_bytes(b"\xff\xfe not a hash")
    again = _python(CALL, cache)
    assert again.returncode == 0, f"exit {again.returncode}: {again.stderr}"
    assert again.stdout.strip() == "[1.0, 3.0, 5.0, 7.0]"
    assert _libraries(cache) == libraries and all(map(_healthy, libraries))  # healed in place


@needs_gcc
def test_a_truncated_arm7_library_no_longer_kills_the_process(tmp_path):
    """The issue's report: a truncated .so in the cache crashed Python with SIGBUS on the next arm7.solve."""
    code = ("import numpy as np\nfrom cgalab.kinematics import arm7\n"
            "w = np.array([[0.5, 0.3, 0.2], [0.1, -0.6, 0.4]])\n"
            "c, i = arm7.solve(w, 0.3, 1.0, 0.8, backend='c'), arm7.solve(w, 0.3, 1.0, 0.8, backend='interpreted')\n"
            "assert np.allclose(c.shoulder, i.shoulder, atol=1e-12) and c.valid.all()\nprint('ok')\n")
    cache = tmp_path / "cache"
    assert _python(code, cache).returncode == 0
    for library in _libraries(cache):
        library.write_bytes(library.read_bytes()[:len(library.read_bytes()) // 3])
    again = _python(code, cache)
    assert again.returncode == 0 and again.stdout.strip() == "ok", f"exit {again.returncode}: {again.stderr}"
    assert all(_healthy(library) for library in _libraries(cache))


@needs_gcc
def test_a_library_that_passes_its_hash_but_lacks_the_function_is_a_compiler_error(tmp_path, monkeypatch):
    monkeypatch.setenv("CGALAB_CACHE", str(tmp_path / "cache"))
    f = compile(lambda x: x - 4.0, inputs={"x": "scalar"}, name="forged_kernel", backend="c")
    library = jit.build(f.runner.library_source())  # the library the call builds
    forged = _foreign_library(tmp_path)
    library.write_bytes(forged)  # both files replaced together: not something cgalab does
    library.with_name(library.name + ".sha256").write_bytes(hashlib.sha256(forged).hexdigest().encode())
    with pytest.raises(CompilerError, match="has no function forged_kernel_batch"):
        f(np.arange(3.0))  # (forged_kernel_batch_packed where the loops module calls it)
    with pytest.raises(CompilerError, match="has no function forged_kernel_batch"):
        f.c_function()


FALLBACK = """
import warnings
import numpy as np
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    from cgalab import cga
    from cgalab.kinematics import arm7
    w = np.array([[0.5, 0.3, 0.2]])
    assert arm7.solve(w, 0.3, 1.0, 0.8, backend="c").valid.all()
    assert np.allclose(cga.down(cga.point(np.ones((5, 3))), backend="c"), 1.0)
    assert np.allclose(arm7.solve(w, 0.3, 1.0, 0.9, backend="c").elbow_angle,
                       arm7.solve(w, 0.3, 1.0, 0.9, backend="interpreted").elbow_angle)
print(len(caught))
for warning in caught:
    print(warning.message)
"""


@needs_gcc
@pytest.mark.parametrize("where", ["under_a_file", "in_proc"])
def test_an_unusable_cache_folder_falls_back_to_a_private_one_with_one_warning(tmp_path, where):
    if where == "under_a_file":
        (tmp_path / "a_file").write_text("not a folder")
        cache = tmp_path / "a_file" / "cgalab"
    else:
        cache = Path("/proc/cgalab_cache")
    done = _python(FALLBACK, cache)
    assert done.returncode == 0, done.stderr  # was NotADirectoryError / FileNotFoundError
    count, message = done.stdout.splitlines()[:2]
    assert count == "1", done.stdout
    assert str(cache) in message and "cgalab-cache-" in message
    private = Path(message.split("the temporary folder ")[1].split()[0])
    assert not private.exists()  # removed at exit


def test_a_read_only_cache_with_verified_libraries_is_used_as_it_is(tmp_path, monkeypatch):
    if os.geteuid() == 0:
        pytest.skip("root writes read-only folders")
    cache = tmp_path / "cache"
    monkeypatch.setenv("CGALAB_CACHE", str(cache))
    source = compile(lambda x: x + 0.25, inputs={"x": "scalar"}, name="read_only_cache").source("c")
    library = jit.build(source)
    cache.chmod(0o555)
    try:
        assert jit.build(source) == library
    finally:
        cache.chmod(0o755)


@needs_gcc
def test_cc_is_a_command_with_flags_as_make_treats_it(tmp_path, monkeypatch):
    monkeypatch.setenv("CGALAB_CACHE", str(tmp_path / "cache"))
    folder = tmp_path / "a folder"  # a space in the program's path: quoted in CC
    folder.mkdir()
    (folder / "gcc").symlink_to(GCC)
    monkeypatch.setenv("CC", f"'{folder / 'gcc'}' -O0 -Wl,-soname,cgalab_cc_marker")
    assert jit.compiler_command() == (str(folder / "gcc"), "-O0", "-Wl,-soname,cgalab_cc_marker")
    assert jit.find_compiler() == str(folder / "gcc")
    f = compile(lambda x: x * x, inputs={"x": "scalar"}, name="cc_with_flags", backend="c")
    np.testing.assert_array_equal(f(np.arange(4.0)), [0.0, 1.0, 4.0, 9.0])  # was: no C compiler found
    library = jit.build(f.source("c"))
    assert b"cgalab_cc_marker" in library.read_bytes()  # its flags reached the compiler
    monkeypatch.setenv("CC", GCC)
    assert jit.build(f.source("c")) != library  # the flags are part of the cache key


def test_cc_that_names_no_program_is_a_clear_error(monkeypatch):
    monkeypatch.setenv("CC", "no-such-compiler -O2")
    assert jit.find_compiler() is None
    with pytest.raises(CompilerError, match="'no-such-compiler -O2' names no program"):
        jit.build("int x;")
    monkeypatch.setenv("CC", "gcc 'unclosed")
    assert jit.compiler_command() is None


@needs_gcc
def test_loading_a_cached_kernel_stays_cheap(tmp_path, monkeypatch):
    """The hash is checked once per library and process: later loads are a dictionary look-up after the key,
    they touch no file (here: the cache folder is gone, and the loaded library is still the one returned)."""
    monkeypatch.setenv("CGALAB_CACHE", str(tmp_path / "cache"))
    source = compile(lambda x: x + 1.0, inputs={"x": "scalar"}, name="cheap_load").source("c")
    library = jit.load(source)
    shutil.rmtree(tmp_path / "cache")
    assert jit.load(source) is library and not (tmp_path / "cache").exists()
