"""Build and load the C baselines (arm7.c: matrices then quaternion; arm7_direct.c: quaternions directly).

They are built with the same compiler and flags as cgalab's compiled kernels (``cgalab.compiler.jit``), or with
``flags="plain"`` as ``cc -O3 -march=native``, cached by the source's hash in the temporary directory.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import subprocess
import tempfile

import numpy as np

HERE = os.path.dirname(__file__)
SOURCES = {"matrix": ("arm7.c", "arm7_solve"), "direct": ("arm7_direct.c", "arm7_solve_direct")}


def compiler() -> tuple[str, ...] | None:
    """The C compiler command the library builds with ($CC with its flags, else gcc, cc or clang)."""
    from cgalab.compiler import jit

    return jit.compiler_command()


def build_command(flags: str) -> tuple[list[str], list[str]]:
    from cgalab.compiler import jit

    if flags == "plain":
        return ["-O3", "-march=native", "-shared", "-fPIC"], ["-lm"]
    compile_flags, libs = jit.build_flags()
    return list(compile_flags), list(libs)


def load(variant: str = "matrix", flags: str = "cgalab"):
    """The compiled baseline as ``solve(wrist, swivel, d1, d2) -> (shoulder, elbow, elbow_point)``."""
    cc = compiler()
    if cc is None:
        raise RuntimeError("no C compiler (gcc or cc) on this machine")
    name, symbol = SOURCES[variant]
    source = os.path.join(HERE, name)
    options, libs = build_command(flags)
    with open(source, "rb") as f:
        digest = hashlib.sha256(f.read() + " ".join([*cc, *options, *libs]).encode()).hexdigest()[:16]
    library = os.path.join(tempfile.gettempdir(), f"cgalab_baseline_{variant}_{digest}.so")
    if not os.path.exists(library):
        partial = library + f".{os.getpid()}"
        subprocess.run([*cc, *options, source, "-o", partial, *libs], check=True)
        os.replace(partial, library)
    function = getattr(ctypes.CDLL(library), symbol)
    pointer = ctypes.POINTER(ctypes.c_double)
    function.argtypes = [ctypes.c_size_t, pointer, pointer, ctypes.c_double, ctypes.c_double,
                         pointer, pointer, pointer]
    function.restype = None

    def solve(wrist, swivel, d1, d2, out=None):
        w = np.ascontiguousarray(wrist, dtype=float).reshape(-1, 3)
        phi = np.ascontiguousarray(np.broadcast_to(swivel, w.shape[:1]), dtype=float)
        n = len(w)
        shoulder, elbow, elbow_point = out if out is not None else (np.empty((n, 4)), np.empty((n, 4)),
                                                                    np.empty((n, 3)))
        function(n, w.ctypes.data_as(pointer), phi.ctypes.data_as(pointer), float(d1), float(d2),
                 shoulder.ctypes.data_as(pointer), elbow.ctypes.data_as(pointer), elbow_point.ctypes.data_as(pointer))
        return shoulder, elbow, elbow_point

    return solve
