"""How the library runs its own batched algorithms: interpreted, or compiled by :func:`cgalab.compile`.

``arm7.solve``, the fitting accumulators and the batched constructors and classifiers of :mod:`cgalab.cga` are
written once, with the engine, and take ``backend="auto"|"c"|"numpy"|"interpreted"``:

* ``"interpreted"`` runs the algorithm through the engine (NumPy over the batch, one multivector at a time);
* ``"c"`` and ``"numpy"`` run it compiled: traced once per process and input type, the C build cached on disk;
* ``"auto"`` (the default) compiles to C where a C compiler exists and the batch has at least
  :data:`COMPILE_FROM` entries (below that, tracing on first use costs more than it saves), else interprets
  (``arm7.solve`` compiles any batch: :func:`check` only).

The environment variable ``CGALAB_BACKEND`` (one of :data:`BACKENDS`) replaces ``"auto"`` everywhere:
``CGALAB_BACKEND=interpreted`` is the one flag that forces the interpreted path.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Callable
from typing import Any

from cgalab.compiler import jit
from cgalab.compiler.runners import RUNNERS
from cgalab.errors import ParameterError

#: every backend: "auto", the compiled ones (a runner each: :data:`cgalab.compiler.runners.RUNNERS`), "interpreted"
BACKENDS = ("auto", *RUNNERS, "interpreted")
#: the batch size from which ``"auto"`` runs a compiled kernel
COMPILE_FROM = 4096


def requested() -> str | None:
    """The value of ``CGALAB_BACKEND``, or None where it is unset: read on every call (a test or a user may
    change it), through the environment's own dict where it has one (CPython's ``os.environ._data``, which its
    setters keep current), since ``os.environ.get`` costs microseconds and a one-target call is meant to cost
    about that in all."""
    if _ENVIRONMENT is None:
        return os.environ.get("CGALAB_BACKEND")
    value = _ENVIRONMENT.get(_ENVIRONMENT_KEY)
    return None if value is None else os.environ.decodevalue(value)


_ENVIRONMENT = getattr(os.environ, "_data", None) if hasattr(os.environ, "encodekey") else None
_ENVIRONMENT_KEY = os.environ.encodekey("CGALAB_BACKEND") if _ENVIRONMENT is not None else None


def asks_for_c(backend: str) -> bool:
    """Whether ``backend`` means the C kernel where one is built: ``"c"``, or ``"auto"`` unless
    ``CGALAB_BACKEND`` names another backend (the test of the library's one-entry fast paths)."""
    if backend == "c":
        return True
    if backend != "auto":
        return False
    if _ENVIRONMENT is not None and _ENVIRONMENT_KEY not in _ENVIRONMENT:  # unset: the common case, at once
        return True
    return requested() in (None, "auto", "c")


def check(backend: str) -> str:
    """``backend``, validated; ``"auto"`` replaced by ``CGALAB_BACKEND`` where that is set."""
    if backend not in BACKENDS:
        raise ParameterError(f"backend must be one of {BACKENDS}, got {backend!r}")
    if backend == "auto":
        backend = requested() or backend
        if backend not in BACKENDS:
            raise ParameterError(f"the environment variable CGALAB_BACKEND must be one of {BACKENDS}, got {backend!r}")
    return backend


def choose(backend: str, entries: int) -> str:
    """The backend that runs a batch of ``entries``: ``"c"``, ``"numpy"`` or ``"interpreted"``.

    ``"auto"`` gives ``"c"`` for batches of at least :data:`COMPILE_FROM` entries where a C compiler exists,
    else ``"interpreted"``.
    """
    backend = check(backend)
    if backend != "auto":
        return backend
    return "c" if entries >= COMPILE_FROM and jit.find_compiler() else "interpreted"


@functools.lru_cache(maxsize=None)
def kernel(
    fn: Callable[..., Any], inputs: tuple[tuple[str, Any], ...], backend: str, name: str, reduce: tuple[str, ...] = ()
) -> Any:
    """``fn`` compiled for ``inputs`` (pairs of name and spec) on ``backend``: a cache, one trace per process."""
    from cgalab.compiler.compiled import CompiledFunction

    return CompiledFunction(fn, dict(inputs), backend=backend, name=name, reduce=reduce)
