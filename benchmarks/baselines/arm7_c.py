"""Build and load the C baseline arm7.c with the system compiler (gcc or cc), as a NumPy-facing function."""

from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import subprocess
import tempfile

import numpy as np

SOURCE = os.path.join(os.path.dirname(__file__), "arm7.c")


def compiler() -> str | None:
    return shutil.which("gcc") or shutil.which("cc")


def load():
    """The compiled arm7_solve, cached by the source's hash in the temporary directory."""
    cc = compiler()
    if cc is None:
        raise RuntimeError("no C compiler (gcc or cc) on this machine")
    with open(SOURCE, "rb") as f:
        digest = hashlib.sha256(f.read()).hexdigest()[:16]
    library = os.path.join(tempfile.gettempdir(), f"cgalab_arm7_baseline_{digest}.so")
    if not os.path.exists(library):
        partial = library + f".{os.getpid()}"
        subprocess.run([cc, "-O3", "-march=native", "-shared", "-fPIC", SOURCE, "-o", partial, "-lm"], check=True)
        os.replace(partial, library)
    lib = ctypes.CDLL(library)
    pointer = ctypes.POINTER(ctypes.c_double)
    lib.arm7_solve.argtypes = [ctypes.c_size_t, pointer, pointer, ctypes.c_double, ctypes.c_double,
                               pointer, pointer, pointer]
    lib.arm7_solve.restype = None

    def solve(wrist, swivel, d1, d2):
        w = np.ascontiguousarray(wrist, dtype=float).reshape(-1, 3)
        phi = np.ascontiguousarray(np.broadcast_to(swivel, w.shape[:1]), dtype=float)
        n = len(w)
        shoulder, elbow, elbow_point = np.empty((n, 4)), np.empty((n, 4)), np.empty((n, 3))
        lib.arm7_solve(n, w.ctypes.data_as(pointer), phi.ctypes.data_as(pointer), float(d1), float(d2),
                       shoulder.ctypes.data_as(pointer), elbow.ctypes.data_as(pointer),
                       elbow_point.ctypes.data_as(pointer))
        return shoulder, elbow, elbow_point

    return solve
