"""How many of a collection of real CLUScripts draw something in the viewer (issue 18): the pictures, not the runs.

Give it what ``benchmarks/clu_corpus.py`` takes (CLUCalc 4.3's example scripts: a folder of ``.clu`` files, or the
git directory ``/work/.mirror/foobarz+CLUCalcSource-4.3.3/repo`` that the ``fetch`` tool brings). Each script is
served by ``cgalab view``'s server from its own folder (its images beside it) and opened in Debian's Chromium
(headless, software WebGL, as tests/viewer does); after its first run (and, for an animated one, a few frames)
the page's test hooks say how many scene entries drew an object and what share of the view is not background.
A script *drew* when both are non-zero. It prints the shares that drew, that ran without drawing (a script that
only prints), that failed in the server (the run's error) and that raised in the page (a JavaScript error or an
entry the page could not draw: a bug of the viewer), then, with ``--list``, each script that did not draw with why.
``--shots DIR`` saves a screenshot of each.

Run: ``.venv/bin/python benchmarks/clu_gallery.py /work/.mirror/foobarz+CLUCalcSource-4.3.3/repo [--list]
[--shots DIR] [--limit N]``. A path that does not exist is skipped with a note (the corpus is not part of this
repository); without Chromium or the page's bundle (``make demo`` builds it) the benchmark says so and stops.
"""

from __future__ import annotations

import argparse
import collections
import pathlib
import shutil
import sys
import tempfile
import threading
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from clu_corpus import scripts  # noqa: E402  (the corpus as clu_corpus.py reads it)

CHROMIUM_ARGS = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist",
                 "--disable-dev-shm-usage"]


def look(browser, path: pathlib.Path, source: str, shot: pathlib.Path | None, wait: float) -> dict:
    """Serve the script ``source`` of ``path``, open it, and read what the page drew: ``drawn`` (entries),
    ``coverage`` (share of the view), ``error`` (the run's), ``page_errors`` (JavaScript errors and entries not
    drawn). The text is given, not read: CLUCalc's scripts are Latin-1, which ``cgalab view`` refuses (it reads
    and saves UTF-8); the server still runs it from its folder, where its images are."""
    from cgalab.viewer.server import ViewerServer

    server = ViewerServer(None, time_limit=2.0)
    server.script, server.target, server.source = path, path.resolve(), source
    threading.Thread(target=server.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True).start()
    page = browser.new_page(viewport={"width": 900, "height": 600})
    problems: list[str] = []
    page.on("pageerror", lambda error: problems.append(str(error).split("\n")[0]))
    page.on("console", lambda message: problems.append(message.text[:200])
            if message.type in ("warning", "error") and "cannot draw" in message.text else None)
    try:
        page.goto(server.url)
        page.wait_for_function("window.cgalab && window.cgalab.runs > 0 && window.cgalab.frames > 0", timeout=20000)
        page.wait_for_timeout(int(1000 * wait))  # a texture loading, an animation's first frames
        page.evaluate("window.cgalab.fitAll()")
        found = page.evaluate("({drawn: window.cgalab.drawn, error: window.cgalab.error, entries: "
                              "window.cgalab.scene.length, coverage: window.cgalab.coverage()})")
        if shot is not None:
            page.screenshot(path=str(shot))
    except Exception as error:  # a page that never became ready: report it, go on with the next script
        found = {"drawn": 0, "entries": 0, "coverage": 0.0, "error": {"text": f"page: {error}".split("\n")[0]}}
    finally:
        page.close()
        server.shutdown()
        server.server_close()
    found["page_errors"] = problems
    return found


def main() -> int:
    """Print the shares of the corpus that drew, that ran without drawing and that failed, and why."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("paths", nargs="+", type=pathlib.Path)
    ap.add_argument("--list", action="store_true", help="list every script that did not draw, with why")
    ap.add_argument("--shots", type=pathlib.Path, help="save a screenshot of each script in this folder")
    ap.add_argument("--limit", type=int, default=0, help="only the first N scripts")
    ap.add_argument("--wait", type=float, default=0.5, help="seconds to wait after the first run")
    args = ap.parse_args()
    from cgalab.viewer.server import STATIC

    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None or not (STATIC / "app.js").is_file():
        print("needs Debian's chromium and the page's bundle (make demo builds it); nothing measured")
        return 0
    work = tempfile.TemporaryDirectory()
    corpus = []
    for path in args.paths:
        if not path.exists():
            print(f"skipped {path}: not there (the corpus is not part of this repository)")
            continue
        corpus += scripts(path, pathlib.Path(work.name))
    if args.limit:
        corpus = corpus[:args.limit]
    if not corpus:
        print("no scripts")
        return 0
    if args.shots:
        args.shots.mkdir(parents=True, exist_ok=True)
    from playwright.sync_api import sync_playwright

    outcomes: dict[str, list[tuple[str, str]]] = collections.defaultdict(list)
    started = time.perf_counter()
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=chromium, args=CHROMIUM_ARGS)
        for k, (name, source, folder) in enumerate(corpus):
            path = folder / pathlib.PurePath(name).name
            shot = args.shots / (name.replace("/", "__") + ".png") if args.shots else None
            begun = time.perf_counter()
            found = look(browser, path, source, shot, args.wait)
            print(f"[{k + 1}/{len(corpus)}] {name}: {found['drawn']} drawn, {time.perf_counter() - begun:.1f} s",
                  file=sys.stderr, flush=True)
            if found["page_errors"]:
                outcomes["raised in the page"].append((name, found["page_errors"][0]))
            if found["error"]:
                outcomes["failed in the server"].append((name, found["error"].get("text", "").split("\n")[0]))
            elif found["drawn"] and found["coverage"] > 0:
                outcomes["drew"].append((name, f"{found['drawn']} of {found['entries']} entries, "
                                               f"{100 * found['coverage']:.1f} % of the view"))
            else:
                outcomes["ran, drew nothing"].append((name, f"{found['entries']} entries"))
        browser.close()
    total = len(corpus)
    print(f"{total} scripts in {time.perf_counter() - started:.0f} s (900 x 600, software WebGL)")
    for outcome in ("drew", "ran, drew nothing", "failed in the server", "raised in the page"):
        print(f"  {outcome}: {len(outcomes[outcome])} ({100 * len(outcomes[outcome]) / total:.0f} %)")
    if args.list:
        for outcome in ("ran, drew nothing", "failed in the server", "raised in the page"):
            for name, why in outcomes[outcome]:
                print(f"{outcome}: {name}: {why}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
