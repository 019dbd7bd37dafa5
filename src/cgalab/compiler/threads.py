"""Every core for the compiled loops: a batch split into parts that a pool of threads runs at once.

A compiled kernel's C loop is called through ctypes, which releases the GIL for the call, so parts of one batch
run in parallel on Python threads; no OpenMP runtime is linked (it would bring its own pool, which composes badly
with Dask's and with the BLAS's). The parts are contiguous ranges of entries, aligned to the kernels' blocks, and
a part of a reduction is a fixed range of items whatever the number of threads, its partial sums added in order:
every result is bit for bit the same for any number of threads.

How many threads (:func:`count`): the innermost ``with threads(n):``, else the environment variable
``CGALAB_THREADS``, else the cores this process may use (``os.sched_getaffinity``) when called from the main
thread and 1 from any other thread: inside a Dask worker, a user's thread pool or one of these parts, the caller
already runs in parallel, and a second level of threads would only oversubscribe the cores.
"""

from __future__ import annotations

import functools
import os
import threading
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from contextvars import ContextVar

from cgalab.errors import ParameterError

#: the fewest entries a part gets: a part costs a pool hand-off (tens of microseconds), so a batch is split only
#: where each part has this much work at least
GRAIN = 8192
#: parts start at multiples of this many entries (the C loops' blocks: emit_c.ENTRIES)
ALIGN = 64
_REQUESTED: ContextVar[int | None] = ContextVar("cgalab_threads", default=None)


def available() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # (not on every platform)
        return os.cpu_count() or 1


def count() -> int:
    """The number of threads a compiled call uses now (module docstring)."""
    requested = _REQUESTED.get()
    if requested is not None:
        return requested
    text = os.environ.get("CGALAB_THREADS", "").strip()
    if text:
        return _checked(text, "CGALAB_THREADS")
    return available() if threading.current_thread() is threading.main_thread() else 1


def _checked(value: object, name: str) -> int:
    try:
        n = int(str(value)) if not isinstance(value, int) else value
    except ValueError:
        n = 0
    if isinstance(value, bool) or n < 1:
        raise ParameterError(f"{name} must be a whole number of threads >= 1, got {value!r}")
    return n


@contextmanager
def threads(n: int) -> Iterator[None]:
    """Run the compiled calls of the ``with`` block on ``n`` threads (1: on the calling thread alone).

    >>> import cgalab
    >>> with cgalab.threads(1):
    ...     pass
    """
    token = _REQUESTED.set(_checked(n, "threads"))
    try:
        yield
    finally:
        _REQUESTED.reset(token)


@functools.lru_cache(maxsize=1)
def _pool() -> ThreadPoolExecutor:
    """The threads that run the parts (a cache: made on first use, kept for the process)."""
    return ThreadPoolExecutor(max_workers=max(64, available()), thread_name_prefix="cgalab")


def parts(n: int, k: int) -> list[tuple[int, int]]:
    """[0, n) as ``k`` ranges of nearly equal size, each starting at a multiple of :data:`ALIGN`."""
    bounds = [min(n, (n * j // k + ALIGN - 1) // ALIGN * ALIGN) for j in range(k)] + [n]
    return [(a, b) for a, b in zip(bounds, bounds[1:]) if b > a]


def run(call: Callable[[int, int], None], n: int, grain: int = GRAIN) -> None:
    """``call(start, stop)`` over [0, n): one call on this thread, or the ranges of :func:`parts` on the pool
    (the first on this thread), as :func:`count` and ``grain`` allow; an exception of a part is raised here."""
    k = 1 if n < 2 * grain else min(count(), n // max(grain, 1))  # (a small batch: no thread count to read)
    if k <= 1:
        call(0, n)
        return
    ranges = parts(n, k)
    futures = [_pool().submit(call, a, b) for a, b in ranges[1:]]
    try:
        call(*ranges[0])
    finally:
        for future in futures:
            future.result()
