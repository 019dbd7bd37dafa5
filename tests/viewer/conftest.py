"""Viewer fixtures: a server for raw HTTP tests; Debian's Chromium, headless, driven by Playwright, on a fresh
viewer server per test."""

from __future__ import annotations

import shutil
import threading

import pytest

from cgalab.viewer.server import STATIC, ViewerServer

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
# software WebGL (SwiftShader): the same pixels on every machine, no GPU needed
CHROMIUM_ARGS = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist",
                 "--disable-dev-shm-usage"]  # small /dev/shm in containers


SCRIPT = ":Red;\n:s = VecN3(x, 0, 0) - 0.5*einf;\n?s;\n"


@pytest.fixture
def raw_server(tmp_path):
    """A server on ``s.clu`` (a sphere at x) with short limits (0.5 s a run, 0.5 s to send a request), for tests
    that speak HTTP to it over raw sockets."""
    script = tmp_path / "s.clu"
    script.write_text(SCRIPT)
    server = ViewerServer(script, inputs={"x": 2.0}, time_limit=0.5, request_timeout=0.5)
    threading.Thread(target=server.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True).start()
    yield server
    server.shutdown()
    server.server_close()


@pytest.fixture(scope="session")
def browser():
    if CHROMIUM is None:
        pytest.skip("Debian's chromium is not installed (make test installs it with apt-get)")
    if not (STATIC / "app.js").is_file():
        pytest.skip("the viewer's bundle is not built (make test builds it with npm and esbuild)")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        yield browser
        browser.close()


@pytest.fixture
def viewer(browser, tmp_path):
    """``viewer(source, **inputs)`` -> a page showing the script, ready (its first render done)."""
    servers, pages = [], []

    def open_viewer(source, inputs=None, width=1000, height=700):
        script = tmp_path / f"script{len(servers)}.clu"
        script.write_text(source)
        server = ViewerServer(script, inputs=inputs)
        threading.Thread(target=server.serve_forever, daemon=True).start()
        servers.append(server)
        page = browser.new_page(viewport={"width": width, "height": height})
        errors = []
        page.on("pageerror", lambda error: errors.append(str(error)))
        page.goto(server.url)
        page.wait_for_function("window.cgalab && window.cgalab.ready && window.cgalab.frames > 0", timeout=20000)
        page.errors = errors
        pages.append(page)
        return page

    yield open_viewer
    for page in pages:
        assert not page.errors, page.errors
        page.close()
    for server in servers:
        server.shutdown()
        server.server_close()
