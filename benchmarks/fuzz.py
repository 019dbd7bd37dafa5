"""The long fuzz run of issue 13: many random scripts through ``clu.run`` and random requests through a live server.

The scripts and requests come from tests/fuzzing.py, the generator of the fuzz tests (which run a few hundred of
each in ``make test``). A script must end in a result or a ``ScriptError``; a request must be answered with JSON
(or the page), the server must keep answering, and the script file must stay whole (the old text or the text of
a save answered 200). The report counts the scripts and requests tried, the exceptions that escaped (target 0),
groups them by type and place with one seed each to reproduce (``--seed``), and the slowest runs against their
time limit.

Run: ``.venv/bin/python benchmarks/fuzz.py [--scripts N] [--requests N] [--seed S] [--workers W]``.
"""

from __future__ import annotations

import argparse
import collections
import json
import multiprocessing
import os
import pathlib
import random
import sys
import tempfile
import threading
import time
import traceback

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, os.path.dirname(__file__))
sys.path.insert(0, str(ROOT / "tests"))
from common import print_header, print_machine  # noqa: E402

TIME_LIMIT = 0.5
MAX_STEPS = 20_000


def run_scripts(first: int, count: int) -> dict:
    """Scripts seeded first .. first + count - 1: how many, the escapes by (type, file, line), the slowest."""
    import fuzzing

    from cgalab import clu

    escaped: collections.Counter = collections.Counter()
    seeds: dict = {}
    slowest = 0.0
    for seed in range(first, first + count):
        source = fuzzing.any_script(random.Random(seed))
        started = time.perf_counter()
        try:
            clu.run(source, max_steps=MAX_STEPS, time_limit=TIME_LIMIT, max_bytes=64 << 20, inputs={"pwx": 1.0})
        except clu.ScriptError:
            pass
        except Exception as error:  # noqa: BLE001 - what the run counts
            frame = traceback.extract_tb(error.__traceback__)[-1]
            key = (type(error).__name__, pathlib.Path(frame.filename).name, frame.lineno)
            escaped[key] += 1
            seeds.setdefault(key, seed)
        slowest = max(slowest, time.perf_counter() - started)
    return {"count": count, "escaped": dict(escaped), "seeds": seeds, "slowest": slowest}


def run_requests(count: int, seed: int) -> dict:
    """``count`` random requests to one live server: the requests that broke a rule, and the answers' statuses."""
    import fuzzing

    from cgalab.viewer.server import ViewerServer

    folder = tempfile.mkdtemp()
    script = pathlib.Path(folder) / "s.clu"
    script.write_text(":Red;\n:s = VecN3(x, 0, 0) - 0.5*einf;\n?s;\n")
    server = ViewerServer(script, inputs={"x": 2.0}, time_limit=TIME_LIMIT, request_timeout=0.5)
    threading.Thread(target=server.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True).start()
    rng = random.Random(seed)
    expected, broken, statuses = script.read_text(), [], collections.Counter()
    try:
        for k in range(count):
            request = fuzzing.raw_request(rng, server.port, server.token)
            try:
                answers = fuzzing.exchange(server.port, request, timeout=10.0)
            except OSError as error:
                broken.append(f"request {k}: {type(error).__name__} {error}")
                continue
            for status, content_type, body in answers:
                statuses[status] += 1
                if content_type.startswith("application/json"):
                    value = json.loads(body)
                    if status >= 400 and not value.get("error", {}).get("message"):
                        broken.append(f"request {k}: {status} without a message")
                elif status not in (200, 204):
                    broken.append(f"request {k}: {status} {content_type}")
            head, _, body = request.partition(b"\r\n\r\n")
            if any(s == 200 for s, _, _ in answers) and b" /api/save " in head.split(b"\r\n")[0]:
                expected = json.loads(body.decode("utf-8", "surrogatepass"))["source"]
            if script.read_text(encoding="utf-8") != expected:
                broken.append(f"request {k}: the file is not the last saved text")
                expected = script.read_text(encoding="utf-8")
    finally:
        server.shutdown()
        server.server_close()
    return {"count": count, "broken": broken, "statuses": dict(statuses)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scripts", type=int, default=20_000)
    parser.add_argument("--requests", type=int, default=3_000)
    parser.add_argument("--seed", type=int, default=0, help="the first script's seed (and the requests' seed)")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    args = parser.parse_args()
    print_machine()
    started = time.perf_counter()
    share = -(-args.scripts // args.workers)
    chunks = [(args.seed + k * share, min(share, args.scripts - k * share)) for k in range(args.workers)
              if args.scripts - k * share > 0]
    with multiprocessing.get_context("spawn").Pool(len(chunks)) as pool:
        parts = pool.starmap(run_scripts, chunks)
    script_seconds = time.perf_counter() - started
    escaped: collections.Counter = collections.Counter()
    seeds: dict = {}
    for part in parts:
        escaped.update(part["escaped"])
        for key, seed in part["seeds"].items():
            seeds.setdefault(key, seed)
    print()
    print_header("| run | tried | escaped / broken | seconds | slowest run (limit) |")
    print(f"| scripts through clu.run | {args.scripts} | {sum(escaped.values())} | {script_seconds:.0f} | "
          f"{max(p['slowest'] for p in parts):.2f} s ({TIME_LIMIT} s) |", flush=True)
    started = time.perf_counter()
    requests = run_requests(args.requests, args.seed)
    request_seconds = time.perf_counter() - started
    print(f"| requests to a live server | {requests['count']} | {len(requests['broken'])} | {request_seconds:.0f} | "
          f"statuses {dict(sorted(requests['statuses'].items()))} |")
    for (kind, file, line), n in escaped.most_common():
        print(f"escaped {n}x {kind} at {file}:{line} (seed {seeds[(kind, file, line)]})")
    for problem in requests["broken"][:20]:
        print(problem)


if __name__ == "__main__":
    main()
