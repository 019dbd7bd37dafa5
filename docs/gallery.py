"""The gallery of the reference site: pictures taken by the headless browser, never drawn by hand.

Each CLUScript of ``examples/`` is served by ``cgalab view``'s server and opened in Debian's Chromium (software
WebGL, as the browser tests run it); once the page has run the script and drawn it, the view is fitted to the
scene and screenshotted. The KUKA iiwa's page of ``make demo`` is the last picture. The pictures and the page
that shows them (``docs/_gallery/``, not committed) are made when Sphinx starts (:func:`setup` connects
:func:`build`), so ``make docs`` always shows the examples as the current code draws them. An example's caption is
its first comment lines.

Run alone: ``.venv/bin/python docs/gallery.py [--readme]``; ``--readme`` also copies the iiwa's picture to
``docs/images/iiwa.png``, the README's (committed, so that the README shows it where nothing is built).
Without Chromium or the page's bundle (``make demo``/``make docs`` build it) the page says so instead.
"""

from __future__ import annotations

import pathlib
import shutil
import sys
import threading

ROOT = pathlib.Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "_gallery"
EXAMPLES = ROOT / "examples"
IIWA = EXAMPLES / "robots" / "iiwa14.urdf"
IIWA_HOME = [0.0, 0.6, 0.0, -1.5, 0.0, 1.05, 0.0]  # make demo's: the hand pointing down in front of the robot
CHROMIUM_ARGS = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist",
                 "--disable-dev-shm-usage"]
SIZE = {"width": 960, "height": 600}


def caption(script: pathlib.Path) -> str:
    """The script's first comment lines, joined (its own description of what it shows)."""
    lines = []
    for line in script.read_text(encoding="utf-8").splitlines():
        text = line.strip()
        if not text.startswith("//"):
            break
        lines.append(text.lstrip("/").strip())
    return " ".join(line for line in lines if line) or script.stem


def _serving(server) -> None:
    threading.Thread(target=server.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True).start()


def _shoot(browser, url: str, shot: pathlib.Path, ready: str, before: str = "") -> None:
    page = browser.new_page(viewport=SIZE)
    errors: list[str] = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    try:
        page.goto(url)
        page.wait_for_function(ready, timeout=60000)
        if before:
            page.evaluate(before)
        page.wait_for_timeout(300)
        if errors:
            raise RuntimeError(f"{url}: the page raised {errors[0]}")
        page.screenshot(path=str(shot))
    finally:
        page.close()


def take(out: pathlib.Path = OUT) -> list[tuple[str, str]]:
    """Screenshot every example and the iiwa's page into ``out``: (picture's file name, caption) in order."""
    from playwright.sync_api import sync_playwright

    from cgalab.viewer.robot import Robot
    from cgalab.viewer.server import ViewerServer

    out.mkdir(parents=True, exist_ok=True)
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    pictures = []
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=chromium, args=CHROMIUM_ARGS)
        try:
            for script in sorted(EXAMPLES.glob("*.clu")):
                server = ViewerServer(script)
                _serving(server)
                try:
                    _shoot(browser, server.url, out / f"{script.stem}.png",
                           "window.cgalab && window.cgalab.ready && window.cgalab.frames > 0 && window.cgalab.runs > 0",
                           "window.cgalab.fitAll && window.cgalab.fitAll()")
                finally:
                    server.shutdown()
                    server.server_close()
                pictures.append((f"{script.stem}.png", f"``examples/{script.name}``: {caption(script)}"))
            server = ViewerServer(robot=Robot.load(IIWA, home=IIWA_HOME))
            _serving(server)
            try:
                _shoot(browser, server.url, out / "iiwa.png",
                       "window.cgalab && window.cgalab.ready && window.cgalab.frames > 0 && window.cgalab.idle()")
            finally:
                server.shutdown()
                server.server_close()
            pictures.append(("iiwa.png", "``make demo``: the KUKA iiwa's hand follows a dragged target through the "
                                         "closed-form IK (ch. 7 on a real robot), the elbow circle with the swivel "
                                         "angles its joint limits allow"))
        finally:
            browser.close()
    return pictures


def page(pictures: list[tuple[str, str]], missing: str | None = None) -> str:
    """The gallery's Markdown page."""
    lines = ["# Gallery", "",
             "Every picture is a screenshot that the headless browser takes of the viewer when the site is built "
             "(`docs/gallery.py`): the examples as the current code draws them.", ""]
    if missing:
        lines += [f"*No pictures in this build: {missing}.*", ""]
    for name, text in pictures:
        lines += [f"![{pathlib.Path(name).stem}]({name})", "", text.replace("``", "`"), ""]
    return "\n".join(lines)


def build(app=None) -> None:
    """Take the pictures and write the page (``docs/_gallery/gallery.md``); Sphinx's ``builder-inited``."""
    from cgalab.viewer.server import STATIC

    OUT.mkdir(parents=True, exist_ok=True)
    if not (shutil.which("chromium") or shutil.which("chromium-browser")):
        text = page([], "Debian's Chromium is not installed (`make chromium` installs it)")
    elif not (STATIC / "app.js").is_file():
        text = page([], "the viewer's page is not bundled (`make docs` bundles it)")
    else:
        text = page(take())
    (OUT / "gallery.md").write_text(text, encoding="utf-8")


def setup(app) -> dict:
    app.connect("builder-inited", build)
    return {"parallel_read_safe": True}


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT / "src"))
    build()
    if "--readme" in sys.argv:
        (ROOT / "docs" / "images").mkdir(exist_ok=True)
        shutil.copyfile(OUT / "iiwa.png", ROOT / "docs" / "images" / "iiwa.png")
    print(f"wrote {OUT / 'gallery.md'}")
