"""Build emitted C with the system compiler into a shared library, cached on disk, verified before it is loaded.

Cache. The folder is ``$CGALAB_CACHE``, else ``$XDG_CACHE_HOME/cgalab``, else ``~/.cache/cgalab``. A library's
file name is the hash of its source, the compiler command, the flags and the machine, so a cached build is
reused only where it is valid, and a second process finds it without compiling.

Verification. Beside each library ``cgalab_KEY.so`` lies ``cgalab_KEY.so.sha256``, the SHA-256 of its bytes,
and both are written with :func:`cgalab.files.write_atomic`: a reader sees the old file or the new one, never
half of one, and a library that a running process has mapped is replaced, never truncated under it. Before
``dlopen`` the library is read and hashed: a truncated file (dlopen maps it, and the first call would kill the
process with SIGBUS), an empty or garbled one (an OSError from dlopen), one from another build (no such
symbol), or a missing hash are all a mismatch, and the library is built again, so a damaged cache heals
itself. The check costs one read and hash per library and process, not per call: :func:`load` keeps what it
loaded. A library that passes its hash but lacks a kernel's function is a :class:`CompilerError`.

Fallback. Where the cache folder cannot be created or written (it lies under a regular file, in /proc, on a
read-only disk), the process warns once, naming that folder, the reason and the folder used instead: a private
temporary folder, for the rest of the process (removed at exit). Verified libraries already in an unwritable
folder are still used.

Extension modules. A source that includes ``Python.h`` is built with the interpreter's and NumPy's headers
(:func:`python_includes`), and :func:`load_module` imports it from its cached file: there is one such module,
:mod:`~cgalab.compiler.emit_cpython`'s, which calls every kernel's loops (the kernels stay plain C: they build
fast). Where the headers are missing (no python3-dev), the kernels run through ctypes alone.

Compiler. ``$CC`` is a compiler command, as make treats it: ``CC="gcc -O0"`` or ``CC="ccache gcc"`` is split
with :func:`shlex.split`, its first word looked up on the PATH and the build's flags put after its own words;
it is never run through a shell. Without ``$CC``: the first of gcc, cc, clang on the PATH.
"""

from __future__ import annotations

import atexit
import functools
import hashlib
import os
import platform
import shlex
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import threading
import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Any

from cgalab.errors import CGAError
from cgalab.files import write_atomic

if TYPE_CHECKING:
    from types import FrameType


class CompilerError(CGAError, RuntimeError):
    """The system C compiler is missing or rejected the emitted source, or a built library cannot be used (a
    ``RuntimeError``: the environment, not the arguments, is at fault)."""


#: -fno-trapping-math: the kernels never read floating-point exception flags, and without it gcc 12 keeps a
#: division or product that an earlier pass sank into one arm of a ``select`` as a branch ("could trap"), and a
#: loop with a branch is not vectorised; results are the same IEEE values either way
FLAGS = (
    "-std=c99",
    "-O3",
    "-march=native",
    "-fopenmp-simd",
    "-fno-math-errno",
    "-fno-trapping-math",
    "-fPIC",
    "-shared",
)

_LOCK = threading.Lock()
_LOADED: dict[str, Any] = {}  # cache: build key -> ctypes.CDLL, verified and loaded once per process
_MODULES: dict[str, Any] = {}  # cache: build key -> the extension module of a library with an entry point
_REPLACED: dict[Path, Path] = {}  # cache folders that could not be written -> the private folder used instead


# ------------------------------------------------------------------ the compiler
def compiler_command(requested: str | None = None) -> tuple[str, ...] | None:
    """The C compiler command (``requested``, else ``$CC``, else gcc, cc or clang), or None where there is none.

    A command's first word is resolved on the PATH; a command naming no program (``CC="gcc; touch x"``: the
    program ``gcc;``), or with an unclosed quote, is no compiler rather than something to hand to a shell.
    """
    return _locate(requested or os.environ.get("CC"), os.environ.get("PATH"))


def find_compiler() -> str | None:
    """The C compiler's program (the first word of :func:`compiler_command`), or None where there is none."""
    command = compiler_command()
    return command[0] if command else None


@functools.lru_cache(maxsize=64)
def _locate(requested: str | None, path: str | None) -> tuple[str, ...] | None:
    """A cache (the library asks on every batched call): which() reads the file system."""
    if requested:
        try:
            words = shlex.split(requested)
        except ValueError:
            return None
        program = shutil.which(words[0], path=path) if words else None
        return (program, *words[1:]) if program else None
    for candidate in ("gcc", "cc", "clang"):
        found = shutil.which(candidate, path=path)
        if found:
            return (found,)
    return None


def _command(compiler: str | None) -> tuple[str, ...]:
    command = compiler_command(compiler)
    if command is None:
        requested = compiler or os.environ.get("CC")
        raise CompilerError(
            f"the C compiler command {requested!r} names no program on the PATH"
            if requested
            else "no C compiler found (set CC, or install gcc or clang)"
        )
    return command


@functools.lru_cache(maxsize=None)
def libmvec() -> bool:
    """Whether glibc's vector math library can back the simd loop's sin, cos, acos ... (x86_64 glibc)."""
    return platform.machine() in ("x86_64", "AMD64") and platform.libc_ver()[0] == "glibc"


@functools.lru_cache(maxsize=None)
def _cpu() -> tuple[str, frozenset[str]]:
    """This machine's CPU model line and feature flags, read once (the cache key and the vector width)."""
    model, flags = "", ""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name") and not model:
                    model = line.strip()
                elif line.startswith("flags") and not flags:
                    flags = line.split(":", 1)[-1]
    except OSError:
        pass
    return f"{platform.machine()} {model}", frozenset(flags.split())


@functools.lru_cache(maxsize=None)
def build_flags() -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(compile flags, link libraries) for this machine."""
    flags: tuple[str, ...] = FLAGS
    if "avx512f" in _cpu()[1]:  # gcc uses 256-bit vectors unless told: 512 is ~1.25x faster on the arm IK
        flags = flags + ("-mprefer-vector-width=512",)
    elif "avx2" in _cpu()[1]:  # gcc's tuning for AMD Zen 1 picks 128: 256 is 1.3-1.6x faster (arm IK, chain FK)
        flags = flags + ("-mprefer-vector-width=256", "-DCGALAB_PAD=4")  # (4 doubles a vector: emit_c.PAD)
    if libmvec():
        # (without the two -fno-builtin flags gcc fuses sin and cos into sincos, which has no vector form)
        return flags + ("-DCGALAB_LIBMVEC", "-fno-builtin-sin", "-fno-builtin-cos"), ("-lmvec", "-lm")
    return flags, ("-lm",)


@functools.lru_cache(maxsize=None)
def python_includes() -> tuple[str, ...] | None:
    """The ``-I`` flags for ``Python.h`` and NumPy's C headers, or None where either is missing."""
    import numpy

    folders = (sysconfig.get_paths()["include"], numpy.get_include())
    if not all(
        os.path.isfile(os.path.join(folder, header))
        for folder, header in zip(folders, ("Python.h", "numpy/arrayobject.h"))
    ):
        return None
    return tuple(f"-I{folder}" for folder in folders)


def _flags(source: str) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """:func:`build_flags`, with the header folders of :func:`python_includes` for a source that includes
    ``Python.h`` (a :class:`CompilerError` where they are missing)."""
    flags, libs = build_flags()
    if "#include <Python.h>" not in source:
        return flags, libs
    includes = python_includes()
    if includes is None:
        raise CompilerError("this kernel's entry point needs Python.h and NumPy's headers, which are missing")
    return flags + includes, libs


def _key(source: str, command: tuple[str, ...]) -> str:
    """What a library's name promises: the same source, compiler command, flags and machine."""
    flags, libs = _flags(source)
    text = "\0".join((source, *command, *flags, *libs, _cpu()[0], *sorted(_cpu()[1])))
    return hashlib.sha256(text.encode()).hexdigest()[:24]


def _compile(source: str, command: tuple[str, ...]) -> bytes:
    """The shared library's bytes, built in a private temporary folder.

    The compiler runs there on relative names, so its output does not depend on that folder's (random) name:
    two processes that build the same kernel at once write the same bytes.
    """
    flags, libs = _flags(source)
    with tempfile.TemporaryDirectory(prefix="cgalab-build-") as work:
        Path(work, "kernel.c").write_text(source, encoding="utf-8")
        try:
            done = subprocess.run(
                [*command, *flags, "kernel.c", "-o", "kernel.so", *libs],
                cwd=work,
                capture_output=True,
                text=True,
                errors="replace",
            )
        except OSError as error:
            raise CompilerError(f"could not run the C compiler {shlex.join(command)}: {error}") from None
        if done.returncode != 0:
            raise CompilerError(
                f"{shlex.join(command)} could not build the emitted C (exit {done.returncode}):\n{done.stderr[-4000:]}"
            )
        return Path(work, "kernel.so").read_bytes()


# ------------------------------------------------------------------ the cache
def configured_cache_dir() -> Path:
    """The cache folder the environment asks for (``$CGALAB_CACHE``, ``$XDG_CACHE_HOME/cgalab``, ~/.cache)."""
    root = os.environ.get("CGALAB_CACHE")
    if root:
        return Path(root)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "cgalab"


def cache_dir() -> Path:
    """The folder builds go to: the configured one, or the private folder that replaced it in this process."""
    folder = configured_cache_dir()
    return _REPLACED.get(folder, folder)


def _digest(data: bytes) -> bytes:
    return hashlib.sha256(data).hexdigest().encode()


def _hash_file(library: Path) -> Path:
    return library.with_name(library.name + ".sha256")


def _verified(library: Path) -> bool:
    """Whether ``library`` holds exactly the bytes its hash file names (so that dlopen neither fails nor crashes)."""
    try:
        expected = _hash_file(library).read_bytes().strip()
        data = library.read_bytes()
    except OSError:  # missing, or the folder is unreadable or not a folder
        return False
    return _digest(data) == expected


def _store(library: Path, data: bytes) -> Path:
    """Write a library and then its hash, each atomically (a crash between them leaves a mismatch: a rebuild)."""
    library.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(library, data)
    write_atomic(_hash_file(library), _digest(data) + b"\n")
    return library


@functools.lru_cache(maxsize=1)
def _private_folder() -> Path:
    """A temporary cache folder of this process alone, removed at exit (made on first need)."""
    folder = Path(tempfile.mkdtemp(prefix="cgalab-cache-"))
    atexit.register(shutil.rmtree, folder, ignore_errors=True)
    return folder


def _replace_folder(folder: Path, error: OSError) -> Path:
    """The private folder that replaces the unwritable ``folder`` from now on, with one warning."""
    configured = configured_cache_dir()
    if folder != configured:  # the private folder that replaced it failed too
        raise CompilerError(f"cannot write compiled kernels to {folder} ({error}), which replaced {configured}")
    try:
        private = _private_folder()
    except OSError as second:
        raise CompilerError(
            f"no folder can hold compiled kernels: {configured} ({error}), and a temporary folder ({second})"
        ) from None
    _REPLACED[configured] = private
    warnings.warn(
        f"cgalab: the kernel cache {configured} cannot be written ({error.strerror or error}); compiled "
        f"kernels go to the temporary folder {private} for this process (set CGALAB_CACHE to a writable "
        "folder)",
        stacklevel=_first_caller_outside_cgalab(),
    )
    return private


def _first_caller_outside_cgalab() -> int:
    """The ``stacklevel`` that points a warning at the user's line (``arm7.solve(...)``), not at this module."""
    package = os.path.dirname(os.path.dirname(__file__)) + os.sep
    frame: FrameType | None = sys._getframe(1)
    level = 1
    while frame is not None and frame.f_code.co_filename.startswith(package):
        frame, level = frame.f_back, level + 1
    return level


def _library(source: str, command: tuple[str, ...], key: str) -> Path:
    """The path of a verified library for ``key``: the cached one, else built now (in a private folder where
    the cache cannot be written)."""
    folder = cache_dir()
    name = f"cgalab_{key}.so"
    if _verified(folder / name):
        return folder / name
    data = _compile(source, command)
    try:
        return _store(folder / name, data)
    except OSError as error:
        private = _replace_folder(folder, error)
    try:
        return _store(private / name, data)
    except OSError as error:
        raise CompilerError(f"cannot write the compiled kernel to {private}: {error}") from None


def build(source: str, compiler: str | None = None) -> Path:
    """The path of the verified shared library built from ``source`` (built now unless already cached)."""
    command = _command(compiler)
    return _library(source, command, _key(source, command))


def load(source: str, compiler: str | None = None) -> Any:
    """The ``ctypes.CDLL`` of ``source``, built, verified and loaded once per process (thread-safe)."""
    command = _command(compiler)
    key = _key(source, command)
    with _LOCK:
        library = _LOADED.get(key)
        if library is None:
            library = _LOADED[key] = _open(_library(source, command, key))
        return library


def load_module(source: str, module: str, compiler: str | None = None) -> Any:
    """The extension module ``module`` (its ``PyInit_<module>`` is in ``source``) from the library built from
    ``source``: the file :func:`load` opens, imported once per process (thread-safe)."""
    import importlib.machinery
    import importlib.util

    command = _command(compiler)
    key = _key(source, command)
    with _LOCK:
        found = _MODULES.get(key)
        if found is None:
            path = _library(source, command, key)
            loader = importlib.machinery.ExtensionFileLoader(module, str(path))
            spec = importlib.util.spec_from_file_location(module, str(path), loader=loader)
            assert spec is not None  # (given a loader, it always makes a spec)
            try:
                found = importlib.util.module_from_spec(spec)
                loader.exec_module(found)
            except ImportError as error:  # it passed its hash: both files were replaced together, not by cgalab
                raise CompilerError(
                    f"the cached library {path} has no function PyInit_{module} ({error}); delete "
                    "it and its .sha256 file to rebuild it"
                ) from None
            _MODULES[key] = found
        return found


def _open(path: Path) -> Any:
    import ctypes

    try:
        return ctypes.CDLL(str(path))
    except OSError as error:  # whole and as built, yet refused: a library it links is missing, say
        raise CompilerError(f"the compiled kernel {path} cannot be loaded: {error}") from None


def function(source: str, symbol: str, compiler: str | None = None) -> Any:
    """The C function ``symbol`` of the library built from ``source`` (a CompilerError where it lacks it)."""
    library = load(source, compiler)
    try:
        return getattr(library, symbol)
    except AttributeError:  # it passed its hash, so both files were replaced together: not by cgalab
        raise CompilerError(
            f"the cached library {library._name} has no function {symbol}; delete it and its .sha256 file to rebuild it"
        ) from None
