"""The viewer: CLUCalc's editor, 3D view and output pane in the browser (thesis sec. 2.13.1, Fig. 2.5).

``cgalab view FILE`` starts :class:`~cgalab.viewer.server.ViewerServer` on 127.0.0.1 and serves the page built
from ``web/`` (CodeMirror 6, three.js, lil-gui; bundled by esbuild into ``static/`` by the Makefile's set-up).
The page runs the script on the server on every edit, animation frame, slider move and point drag, and saves it
back to FILE atomically (:meth:`~cgalab.viewer.server.ViewerServer.save`: the old file stays whole until the new
one is written).

``cgalab view --robot FILE.urdf`` serves a robot instead (:mod:`cgalab.viewer.robot`): its links, joint axes and
tip frame (or its meshes), a slider per joint and an IK target to drag, which the server answers with
``Chain.solve``.
"""

from __future__ import annotations

import sys
import webbrowser
from typing import Any

from cgalab.viewer.robot import Robot
from cgalab.viewer.server import STATIC, ViewerServer


def serve(
    script: str | None = None,
    port: int = 0,
    open_browser: bool = True,
    inputs: dict[str, Any] | None = None,
    robot: Robot | None = None,
) -> None:
    """Serve ``script`` (or ``robot``) until interrupted; print the URL (with its session token) as the first
    line."""
    server = ViewerServer(script, port=port, inputs=inputs, robot=robot)
    print(server.url, flush=True)
    if not (STATIC / ("robot.js" if robot else "app.js")).is_file():
        print("cgalab view: the page's bundle is missing; `make demo` builds it (npm ci, esbuild)", file=sys.stderr)
    if open_browser:
        webbrowser.open(server.url)
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.server_close()


__all__ = ["Robot", "ViewerServer", "serve"]
