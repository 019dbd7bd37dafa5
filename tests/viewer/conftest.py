"""Viewer fixtures: a server for raw HTTP tests; Debian's Chromium, headless, driven by Playwright, on a fresh
viewer server per test; robots: the Panda, a small robot with mesh files written on the fly, servers and pages
on them."""

from __future__ import annotations

import itertools
import pathlib
import shutil
import threading

import pytest

from cgalab.viewer.robot import Robot
from cgalab.viewer.server import STATIC, ViewerServer

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
# software WebGL (SwiftShader): the same pixels on every machine, no GPU needed
CHROMIUM_ARGS = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist",
                 "--disable-dev-shm-usage"]  # small /dev/shm in containers


SCRIPT = ":Red;\n:s = VecN3(x, 0, 0) - 0.5*einf;\n?s;\n"


@pytest.fixture
def serve():
    """``serve(*args, **options)`` -> a ``ViewerServer(*args, **options)`` serving in a thread; every server the
    test started is shut down after it."""
    servers = []

    def start(*args, **options):
        server = ViewerServer(*args, **options)
        threading.Thread(target=server.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True).start()
        servers.append(server)
        return server

    yield start
    for server in servers:
        server.shutdown()
        server.server_close()


@pytest.fixture
def raw_server(serve, tmp_path):
    """A server on ``s.clu`` (a sphere at x) with short limits (0.5 s a run, 0.5 s to send a request), for tests
    that speak HTTP to it over raw sockets."""
    script = tmp_path / "s.clu"
    script.write_text(SCRIPT)
    return serve(script, inputs={"x": 2.0}, time_limit=0.5, request_timeout=0.5)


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
def page_at(browser):
    """``page_at(url, width, height)`` -> a page of the test browser at that URL, ready (``window.cgalab.ready``, a
    frame drawn); its uncaught errors are collected in ``page.errors``, and after the test none may be there."""
    pages = []

    def open_page(url, width=1000, height=700):
        page = browser.new_page(viewport={"width": width, "height": height})
        errors = []
        page.on("pageerror", lambda error: errors.append(str(error)))
        page.goto(url)
        page.wait_for_function("window.cgalab && window.cgalab.ready && window.cgalab.frames > 0", timeout=20000)
        page.errors = errors
        pages.append(page)
        return page

    yield open_page
    for page in pages:
        assert not page.errors, page.errors
        page.close()


@pytest.fixture
def viewer(serve, page_at, tmp_path):
    """``viewer(source, **inputs)`` -> a page showing the script (``tmp_path/scriptN.clu``, N from 0), ready (its
    first render done)."""
    numbers = itertools.count()

    def open_viewer(source, inputs=None, width=1000, height=700):
        script = tmp_path / f"script{next(numbers)}.clu"
        script.write_text(source)
        return page_at(serve(script, inputs=inputs).url, width, height)

    return open_viewer


ROBOTS = pathlib.Path(__file__).resolve().parents[2] / "examples" / "robots"

# A continuous joint about z, a prismatic one along x and a fixed tool, each link with a visual: the base's mesh
# named by package://, link1's by a path relative to the URDF; link2's file does not exist and the tool's is of a
# format the page does not load. The ROS layout: PKG/urdf/slider.urdf beside PKG/meshes/.
MESH_URDF = """<?xml version="1.0"?>
<robot name="slider">
  <link name="base_link"><visual><geometry><mesh filename="package://slider_robot/meshes/base.stl"/></geometry>
    </visual></link>
  <link name="link1"><visual><origin xyz="0 0 0.05"/><geometry><mesh filename="../meshes/link1.stl"/></geometry>
    <material name="red"><color rgba="0.8 0.1 0.1 1"/></material></visual></link>
  <link name="link2"><visual><geometry><mesh filename="package://slider_robot/meshes/missing.stl"/></geometry>
    </visual></link>
  <link name="tool"><visual><geometry><mesh filename="package://slider_robot/meshes/tool.png"/></geometry>
    </visual></link>
  <joint name="turn" type="continuous">
    <parent link="base_link"/><child link="link1"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="reach" type="prismatic">
    <parent link="link1"/><child link="link2"/><origin xyz="0.1 0 0.2" rpy="0 0 0.3"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.25" effort="10" velocity="1"/>
  </joint>
  <joint name="flange" type="fixed">
    <parent link="link2"/><child link="tool"/><origin xyz="0.05 0 0"/>
  </joint>
</robot>
"""


def box_stl(size: float) -> str:
    """An ASCII STL of a cube of side ``size`` centred at the origin (12 triangles)."""
    h = size / 2
    corners = [(x, y, z) for x in (-h, h) for y in (-h, h) for z in (-h, h)]
    lines = ["solid box"]
    for a, b, c, d in [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]:
        for triangle in ((a, b, c), (a, c, d)):
            lines += ["facet normal 0 0 0", "outer loop"]
            lines += [f"vertex {x} {y} {z}" for x, y, z in (corners[k] for k in triangle)]
            lines += ["endloop", "endfacet"]
    return "\n".join(lines + ["endsolid box", ""])


#: the iiwa's configuration shown first by `make demo`: the hand pointing down in front of the robot, swivel 0
from robot_models import IIWA_HOME  # noqa: E402  (one definition, for the tests that import it too)


@pytest.fixture(scope="session")
def iiwa():
    """The KUKA LBR iiwa 14 (examples/robots/iiwa14.urdf), an SRS arm with the closed-form IK, shown first at
    :data:`IIWA_HOME`."""
    return Robot.load(ROBOTS / "iiwa14.urdf", home=IIWA_HOME)


@pytest.fixture(scope="session")
def panda():
    """The Panda (examples/robots/panda.urdf) as the viewer holds it."""
    return Robot.load(ROBOTS / "panda.urdf")


@pytest.fixture
def mesh_urdf(tmp_path):
    """The path of the slider robot's URDF (MESH_URDF), its two STL meshes and a PNG beside it."""
    package = tmp_path / "slider_robot"
    (package / "urdf").mkdir(parents=True)
    (package / "meshes").mkdir()
    (package / "meshes" / "base.stl").write_text(box_stl(0.1))
    (package / "meshes" / "link1.stl").write_text(box_stl(0.06))
    (package / "meshes" / "tool.png").write_bytes(b"\x89PNG")
    urdf = package / "urdf" / "slider.urdf"
    urdf.write_text(MESH_URDF)
    return urdf


@pytest.fixture
def robot_server(serve):
    """``robot_server(robot, **options)`` -> a running server on the robot (shut down after the test)."""
    return lambda robot, **options: serve(robot=robot, **options)


@pytest.fixture
def robot_page(robot_server, page_at):
    """``robot_page(robot)`` -> the robot's page, ready (description read, first pose drawn); ``page.server`` is
    its server."""

    def open_page(robot, width=1000, height=700):
        server = robot_server(robot)
        page = page_at(server.url, width, height)
        page.server = server
        return page

    return open_page
