"""Shared helpers of the benchmarks: timing, formatting, and the machine line every report starts with."""

from __future__ import annotations

import platform
import statistics
import time
import timeit
from importlib.metadata import version


def median_time(fn, runs: int) -> float:
    """Median wall time of ``runs`` calls of ``fn`` after one warm-up call (kernels, JIT compilation)."""
    fn()
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def median_seconds(fn, repeats: int = 7, budget: float = 0.05) -> float:
    """Median time of one call of a fast ``fn``, over ``repeats`` runs of a loop sized to about ``budget``
    seconds (for calls too short to time one by one)."""
    fn()
    number = 1
    while True:
        elapsed = timeit.timeit(fn, number=number)
        if elapsed >= budget or number >= 1 << 20:
            break
        number *= 2
    return statistics.median(timeit.repeat(fn, number=number, repeat=repeats)) / number


def call_times(fn, args: list) -> float:
    """Median wall time of ``fn(*a)`` over the argument tuples ``args``, each call timed alone."""
    times = []
    for a in args:
        start = time.perf_counter()
        fn(*a)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def interleaved_medians(fns, runs: int) -> list[float]:
    """Median wall times of several functions timed in turn (a, b, a, b ...) after a warm-up call each, so
    that a ratio between them sees the same machine state (caches, clock, other load)."""
    for fn in fns:
        fn()
    times = [[] for _ in fns]
    for _ in range(runs):
        for fn, samples in zip(fns, times):
            start = time.perf_counter()
            fn()
            samples.append(time.perf_counter() - start)
    return [statistics.median(samples) for samples in times]


def print_header(header: str) -> None:
    """A Markdown table's header row and the separator under it, one dash per character of each cell."""
    print(header)
    print("|" + "|".join("-" * len(cell) for cell in header.split("|")[1:-1]) + "|")


def fmt(seconds: float) -> str:
    if seconds >= 1:
        return f"{seconds:.2f} s"
    if seconds >= 1e-3:
        return f"{seconds * 1e3:.2f} ms"
    return f"{seconds * 1e6:.2f} us"


def cpu_name() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def print_machine(*packages: str) -> None:
    """The machine and the versions of Python and of ``packages``."""
    print(f"machine: {platform.machine()} {cpu_name()}, {platform.system()} {platform.release()}")
    print(f"python {platform.python_version()}, " + ", ".join(f"{p} {version(p)}" for p in packages))
