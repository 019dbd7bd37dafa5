"""``cgalab.show``: the viewer's 3D view inline in Jupyter, through an anywidget widget (offline: the widget's
JavaScript is the package's own bundle, ``static/widget.js``).

A scene is drawn as the page draws it (``web/src/draw.js``); a :class:`~cgalab.kinematics.Chain` as
``cgalab view --robot`` draws it (``web/src/robot.js``), from the description and pose of
:mod:`cgalab.viewer.robot`, computed here in Python; setting the widget's ``q`` poses it again.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from typing import Any

from cgalab.algebra import MultiVector
from cgalab.errors import MissingDependencyError, OperandTypeError, ParameterError
from cgalab.kinematics import Chain
from cgalab.viewer import robot
from cgalab.viewer.server import STATIC

#: colours given in turn to multivectors shown without a script (the script language's Red, Green, Blue ...)
PALETTE = (
    [1.0, 0.0, 0.0, 1.0],
    [0.0, 0.8, 0.0, 1.0],
    [0.2, 0.4, 1.0, 1.0],
    [1.0, 0.8, 0.0, 1.0],
    [0.0, 0.9, 0.9, 1.0],
    [1.0, 0.0, 1.0, 1.0],
)


def scene_of(what: Any, representation: str | None = None) -> list[dict[str, Any]]:
    """A scene (the script language's drawables) from a script's result, a scene, a multivector, a list of
    multivectors or a mapping of names to multivectors, each read in the form it carries (a direct form as OPNS,
    anything else as IPNS), or in ``representation`` ("IPNS" or "OPNS") where given."""
    from cgalab.clu.interpreter import Result
    from cgalab.clu.scene import Draw, drawables

    if representation not in ("IPNS", "OPNS", None):
        raise ParameterError(f"representation must be 'IPNS' or 'OPNS', got {representation!r}")
    if isinstance(what, Result):
        return what.scene
    if isinstance(what, MultiVector):
        what = [what]
    if isinstance(what, Mapping):
        items = list(what.items())
    elif isinstance(what, (list, tuple)) and all(isinstance(x, dict) for x in what):
        return list(what)
    elif isinstance(what, (list, tuple)) and all(isinstance(x, MultiVector) for x in what):
        items = [(f"x{k + 1}", x) for k, x in enumerate(what)]
    else:
        raise OperandTypeError(
            "show takes a clu.run result, a scene (a list of drawables), a multivector, a list of "
            f"multivectors or a dict of them, got {type(what).__name__}"
        )
    draws = [
        Draw(value, str(name), 0, PALETTE[k % len(PALETTE)], representation or _mode(value), "SOLID", "SHOW")
        for k, (name, value) in enumerate(items)
    ]
    return [dict(entry, line=max(entry["line"], 1)) for entry in drawables(draws)]


def _mode(value: MultiVector) -> str:
    """The script language's drawing mode for the form ``value`` carries (:mod:`cgalab.algebra.forms`)."""
    return "OPNS" if value.form == "direct" else "IPNS"


@functools.cache
def _widget_class() -> type:
    import anywidget
    import traitlets

    class SceneWidget(anywidget.AnyWidget):
        """The 3D view of a scene (``scene``: the drawables) or of a robot (``robot``: its description, ``pose``:
        its drawing at joint values ``q``, recomputed from ``chain`` whenever ``q`` is set), ``width`` x
        ``height`` pixels."""

        _esm = STATIC / "widget.js"
        scene: traitlets.List[Any] = traitlets.List().tag(sync=True)
        robot = traitlets.Dict().tag(sync=True)
        pose = traitlets.Dict().tag(sync=True)
        width = traitlets.Int(640).tag(sync=True)
        height = traitlets.Int(420).tag(sync=True)
        chain = traitlets.Instance(Chain, allow_none=True)
        q: traitlets.List[Any] = traitlets.List()

        @traitlets.validate("q")
        def _check_q(self, proposal: Any) -> list[float]:
            if self.chain is None:
                raise OperandTypeError("q poses a robot: this widget shows no Chain")
            return robot.joint_values(self.chain, proposal["value"]).tolist()

        @traitlets.observe("q")
        def _pose(self, change: Any) -> None:
            if self.chain is not None:  # (_check_q refused q without a chain)
                self.pose = robot.pose(self.chain, change["new"])

    return SceneWidget


def show(what: Any, q: Any = None, *, width: int = 640, height: int = 420, representation: str | None = None) -> Any:
    """Draw ``what`` inline in Jupyter; returns the widget.

    ``what``: a :class:`~cgalab.kinematics.Chain`, drawn at joint values ``q`` (default: the middle of its
    limits, :func:`cgalab.viewer.robot.home`; set ``widget.q`` to pose it again), or anything
    :func:`scene_of` takes (its ``scene`` can be reset).
    """
    if not (STATIC / "widget.js").is_file():
        raise MissingDependencyError("the viewer's bundle is not built: run `make demo` (npm ci and esbuild)")
    try:
        widget_class = _widget_class()
    except ImportError:
        raise MissingDependencyError("cgalab.show needs anywidget: pip install 'cgalab[jupyter]'") from None
    if isinstance(what, Chain):
        if representation is not None:
            raise ParameterError("representation is for multivectors, not for a Chain")
        widget = widget_class(robot=robot.description(what), chain=what, width=width, height=height)
        widget.q = robot.home(what).tolist() if q is None else q  # checked against the limits; computes the pose
        return widget
    if q is not None:
        raise OperandTypeError(f"q gives a Chain's joint values; show got {type(what).__name__}")
    return widget_class(scene=scene_of(what, representation), width=width, height=height)
