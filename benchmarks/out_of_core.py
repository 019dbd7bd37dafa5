"""Out of core (issue 17): a sphere fitted to 2 x 10^8 points (4.8 GB) in a Zarr store on a LocalCluster whose
two workers may use 1 GB each, against reading the store once on the same cluster.

The points (N, 3) float64, a noisy sphere of known centre and radius, are written chunk by chunk by the workers
(each task draws its own chunk from its own seed, so neither the client nor a worker ever holds more than a few
chunks). Then, interleaved, a median of ``--repeats`` runs each:

- read: ``da.from_zarr(store).sum().compute()``, the store read once;
- fit: ``cgalab.fit.sphere(da.from_zarr(store))``, the public call (one pass: each chunk's 5x5 accumulator about
  its own centroid, moved to the common centroid up the tree of their sum; one solve on the client);
- the fit's two parts alone where the fit still has them (an older ``fit.accumulate._DaskPoints`` with a strided
  sample for the local frame, then one pass): the sample, and the pass.

Each with its wall time and the workers' CPU seconds (``time.process_time``: steadier than wall time on a shared
machine).

Target: fit <= 1.3 x read. Also printed: the fit's error against the known sphere, which of the store's chunks
each part of the fit reads (from the cluster's task stream), the peak memory of each worker process
(``ru_maxrss`` of the read and fit phase: the workers are restarted after the write), the client's peak memory,
and whatever the workers logged about memory (spilling, pausing).

Run: ``.venv/bin/python benchmarks/out_of_core.py [--points N] [--chunk N] [--repeats N] [--dir PATH] [--keep]
[--uncompressed]`` (``--uncompressed``: a store without codecs, instead of zarr's default zstd)
(``benchmarks/scaling.py --out-of-core`` runs it too). The store goes to a new folder under ``--dir`` (default:
the system's temporary folder), removed at the end unless ``--keep``. It is a separate script because it needs
its own cluster, minutes and 4.8 GB of disk, where scaling.py's thread table takes seconds in one process.
"""

from __future__ import annotations

import argparse
import datetime
import os
import resource
import shutil
import statistics
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from common import cpu_name, print_machine  # noqa: E402

CENTRE = np.array([12.5, -3.0, 40.0])
RADIUS = 7.25
NOISE = 0.01  # standard deviation of the Gaussian noise on each coordinate
TARGET = 1.3


def noisy_sphere_block(block_info=None) -> np.ndarray:
    """One chunk of the points: its rows of the noisy sphere, drawn from a seed of its own (the chunk's index)."""
    info = block_info[None]
    (start, stop), _ = info["array-location"]
    rng = np.random.default_rng([17, info["chunk-location"][0]])
    x = rng.normal(size=(stop - start, 3))
    x *= RADIUS / np.linalg.norm(x, axis=1, keepdims=True)
    x += CENTRE
    x += rng.normal(scale=NOISE, size=x.shape)
    return x


def write_store(path: str, points: int, chunk: int, compressed: bool) -> float:
    """Write the points to a Zarr store at ``path`` on the cluster (zarr's default codecs, or none); the seconds it
    took."""
    import dask.array as da

    sizes = (chunk,) * (points // chunk) + ((points % chunk,) if points % chunk else ())
    lazy = da.map_blocks(noisy_sphere_block, dtype=float, chunks=(sizes, (3,)), meta=np.empty((0, 3)))
    start = time.perf_counter()
    da.to_zarr(lazy, path, mode="w", **({} if compressed else {"compressors": None}))
    return time.perf_counter() - start


def peak_rss(client) -> dict[str, float]:
    """The peak resident memory (GB) of each worker process since it started."""
    def peak() -> float:
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 / 1e9

    return client.run(peak)


def memory_warnings(client) -> list[str]:
    """The workers' and nannies' warnings about memory (spilling, pausing, unmanaged memory, restarts), less the
    nannies' "Restarting worker" of the restart after the write, which this script asks for."""
    words = ("memory", "spill", "paus", "restart", "terminat")
    lines = []
    for logs in (client.get_worker_logs(), client.get_worker_logs(nanny=True)):
        for worker, entries in logs.items():
            lines += [f"{worker}: {text}" for level, text in entries
                      if level in ("WARNING", "ERROR", "CRITICAL") and any(w in text.lower() for w in words)
                      and "Restarting worker (status=Status.running)" not in text]
    return lines


def spilled(client) -> dict[str, int]:
    """How many keys each worker's memory manager has moved to disk (0: none was spilled)."""
    def count(dask_worker) -> int:
        slow = getattr(dask_worker.data, "slow", None)
        return len(slow) if slow is not None else 0

    return client.run(count)


def chunk_reads(client, compute) -> tuple[object, dict[str, int]]:
    """``compute()``'s result and the number of tasks it ran per kind (the key's name before its hash)."""
    from distributed import get_task_stream

    with get_task_stream(client) as stream:
        result = compute()
    kinds: dict[str, int] = {}
    for task in stream.data:
        name = task["key"][0] if isinstance(task["key"], tuple) else task["key"]
        name = name.rsplit("-", 1)[0] if "-" in name else name
        kinds[name] = kinds.get(name, 0) + 1
    return result, kinds


def run(points: int, chunk: int, repeats: int, directory: str | None, keep: bool, compressed: bool = True
        ) -> dict[str, float]:
    import dask
    import dask.array as da
    import distributed
    import zarr

    from cgalab import fit
    from cgalab.fit import accumulate

    folder = tempfile.mkdtemp(prefix="cgalab-out-of-core-", dir=directory)
    path = os.path.join(folder, "points.zarr")
    cores = os.cpu_count()
    mem = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 1e9
    print_machine("numpy", "cgalab", "dask", "distributed", "zarr")
    print(f"cpu: {cpu_name()}, {cores} cores, {mem:.1f} GB memory; date: "
          f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC")
    print(f"{points:.3g} points ({points * 24 / 1e9:.2f} GB float64) in chunks of {chunk:.3g} "
          f"({chunk * 24 / 1e6:.0f} MB), store {path}")
    try:
        with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, memory_limit="1GB",
                                      host="127.0.0.1", dashboard_address=None) as cluster, \
                distributed.Client(cluster) as client:
            print(f"cluster: 2 worker processes x 1 thread, memory_limit 1 GB each "
                  f"({dask.config.get('distributed.worker.memory.target'):.0%} target, "
                  f"{dask.config.get('distributed.worker.memory.spill'):.0%} spill, "
                  f"{dask.config.get('distributed.worker.memory.pause'):.0%} pause)\n")
            written = write_store(path, points, chunk, compressed)
            stored = sum(os.path.getsize(os.path.join(d, f)) for d, _, fs in os.walk(path) for f in fs)
            codecs = [c["name"] for c in zarr.open_array(path, mode="r").metadata.to_dict()["codecs"]]
            print(f"write: {written:.1f} s ({points / written:.3g} points/s), {stored / 1e9:.2f} GB on disk, "
                  f"codecs {codecs}")
            print(f"peak worker memory while writing: "
                  f"{', '.join(f'{v:.2f} GB' for v in peak_rss(client).values())}")
            client.restart()  # a fresh peak for the read and fit phase (the kernels come from the disk cache)

            def read() -> float:
                return float(da.from_zarr(path).sum().compute())

            def fitted():
                return fit.sphere(da.from_zarr(path))

            # the fit's parts, as fit.sphere runs them (accumulate.local_accumulator): the strided sample of
            # the local frame, and one pass of the chunks' accumulators about the sample's mean
            runs = {"read": read, "fit": fitted}
            n_chunks = da.from_zarr(path).numblocks[0]
            points_class = getattr(accumulate, "_DaskPoints", None)
            if all(hasattr(points_class, a) for a in ("sample", "accumulate")) and hasattr(accumulate, "FRAME_SAMPLE"):
                step = max(1, points // accumulate.FRAME_SAMPLE)
                source = points_class(da.from_zarr(path), "auto")
                origin = np.mean(source.sample(step), axis=0)
                runs.update(sample=lambda: source.sample(step), accumulation=lambda: source.accumulate(origin, 1.0))
            results, tasks = {}, {}
            for name, fn in runs.items():  # (also the warm-up: page cache, imports, kernels)
                results[name], tasks[name] = chunk_reads(client, fn)
            total, found = results["read"], results["fit"]

            def worker_cpu() -> float:
                return sum(client.run(time.process_time).values())

            times: dict[str, list[float]] = {name: [] for name in runs}
            cpu: dict[str, list[float]] = {name: [] for name in runs}
            for _ in range(repeats):  # interleaved: read, fit, sample, pass, read, ...
                for name, fn in runs.items():
                    start, used = time.perf_counter(), worker_cpu()
                    fn()
                    times[name].append(time.perf_counter() - start)
                    cpu[name].append(worker_cpu() - used)
            wall = {name: statistics.median(v) for name, v in times.items()}
            work = {name: statistics.median(v) for name, v in cpu.items()}
            pairs = statistics.median(f / r for f, r in zip(times["fit"], times["read"]))

            peaks = peak_rss(client)
            warnings = memory_warnings(client)
            spills = spilled(client)
    finally:
        if keep:
            print(f"kept {path}")
        else:
            shutil.rmtree(folder, ignore_errors=True)

    ratio = wall["fit"] / wall["read"]
    centre_error = float(np.linalg.norm(found.center - CENTRE))
    radius_error = float(found.radius - RADIUS)
    # the algebraic fits' radius bias under isotropic noise, about: E|x - c|^2 = R^2 + 3 sigma^2
    bias = np.sqrt(RADIUS**2 + 3 * NOISE**2) - RADIUS
    labels = {"read": "read: da.from_zarr(store).sum().compute()", "fit": "fit: fit.sphere(da.from_zarr(store))",
              "sample": "  the fit's strided sample (64 points)", "accumulation": "  the fit's accumulation pass"}
    print(f"\nmedians of {repeats} interleaved runs; CPU: the workers' CPU seconds (time.process_time)\n")
    print(f"| {'what':<42} | {'wall s':>6} | {'points/s':>8} | {'CPU s':>6} | {'chunks read':>11} |")
    print(f"|{'-' * 44}|{'-' * 8}|{'-' * 10}|{'-' * 8}|{'-' * 13}|")
    for name, label in ((k, v) for k, v in labels.items() if k in wall):
        # the tasks that load a chunk: the chunk-level task into which dask fuses the zarr read ("sum" for the
        # read, "centred_chunk" for the fit's one pass, "map_blocks" tasks of older fits), and a sample's
        # "from-zarr-getitem"
        reads = sum(tasks[name].get(kind, 0) for kind in ("sum", "centred_chunk", "from-zarr-getitem"))
        rate = "" if name == "sample" else f"{points / wall[name]:.3g}"
        print(f"| {label:<42} | {wall[name]:>6.2f} | {rate:>8} | "
              f"{work[name]:>6.1f} | {reads:>11} |")
    print(f"\nfit / read = {ratio:.2f} (target <= {TARGET}): {'met' if ratio <= TARGET else 'NOT met'}; "
          f"median of each run's own fit / read {pairs:.2f}; CPU seconds fit / read {work['fit'] / work['read']:.2f}")
    if "sample" in wall:
        print(f"sample + pass = {wall['sample'] + wall['accumulation']:.2f} s (the fit: {wall['fit']:.2f} s); "
              f"one pass / read = {wall['accumulation'] / wall['read']:.2f} "
              f"(CPU {work['accumulation'] / work['read']:.2f})")
    for name in runs:
        print(f"  {name} runs: " + ", ".join(f"{t:.2f}" for t in times[name]) + " s; CPU "
              + ", ".join(f"{t:.1f}" for t in cpu[name]) + " s")
    print(f"read {total:.6g} (check); the fit: {points / wall['fit'] / 2:.3g} points/s per worker (1 core each)")
    print(f"chunks in the store: {n_chunks}; tasks run by kind:")
    for name, kinds in tasks.items():
        print(f"  {name:<12} " + ", ".join(f"{k} {v}" for k, v in sorted(kinds.items())))
    print(f"fit: centre {np.array2string(found.center, precision=7)}, radius {found.radius:.7f}; "
          f"|centre error| {centre_error:.2e}, radius error {radius_error:+.2e} "
          f"(the expected algebraic bias sqrt(R^2 + 3 sigma^2) - R = {bias:+.2e})")
    peak_client = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 / 1e9
    print(f"peak memory, read and fit phase: workers {', '.join(f'{v:.2f} GB' for v in peaks.values())} "
          f"(limit 1 GB); client {peak_client:.2f} GB (the store: {points * 24 / 1e9:.2f} GB)")
    print(f"keys spilled to disk: {sum(spills.values())}; memory warnings in the workers' logs: "
          f"{len(warnings)}")
    for line in warnings[:10]:
        print("  " + line)
    ok = centre_error < 1e-3 and abs(radius_error - bias) < 1e-3
    if not ok:
        raise SystemExit("the fit is off the known sphere")
    return {"ratio": ratio, **wall}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--points", type=float, default=2e8, help="points in the store (default 2e8: 4.8 GB)")
    parser.add_argument("--chunk", type=float, default=2e6, help="points per chunk (default 2e6: 48 MB)")
    parser.add_argument("--repeats", type=int, default=3, help="timed runs of each (default 3; medians)")
    parser.add_argument("--dir", default=None, help="where the store's temporary folder goes")
    parser.add_argument("--keep", action="store_true", help="keep the store")
    parser.add_argument("--uncompressed", action="store_true", help="store without codecs (default: zarr's, zstd)")
    args = parser.parse_args(argv)
    run(int(args.points), int(args.chunk), args.repeats, args.dir, args.keep, not args.uncompressed)


if __name__ == "__main__":
    main()
