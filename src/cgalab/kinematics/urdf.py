"""Reading a serial chain out of a URDF robot description, with yourdfpy (the optional extra ``cgalab[robots]``).

yourdfpy parses the XML into plain dataclasses (joints with their type, parent and child links, origin as a 4x4
matrix, axis, limits and mimic), loads no meshes when asked not to, and is maintained; its only cost is lxml and
trimesh, which it imports. It is imported here, on the first call, never by ``import cgalab``.

:func:`read` walks from the tip up to the base and returns the joints of that path as plain numbers; fixed joints
are folded into the origin of the next moving joint (or into the tip's offset). What a serial chain cannot be is
refused with a :class:`~cgalab.errors.NotSupportedError` naming it: mimic joints, floating and planar joints; a
:class:`~cgalab.errors.ParameterError` for a tip that is not below the base, an unknown link, or a tree whose tip
is ambiguous (several leaves below the base: name one with ``tip=``).
"""

from __future__ import annotations

import io
import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from cgalab.errors import MissingDependencyError, NotSupportedError, ParameterError

MOVING = ("revolute", "continuous", "prismatic")


@dataclass(frozen=True)
class Joint:
    """One moving joint of the path: its origin in the parent joint's frame (fixed joints folded in), unit axis in
    its own frame, position limits (lower, upper), velocity and effort limits."""

    name: str
    kind: str
    child: str
    origin: np.ndarray  # (4, 4)
    axis: np.ndarray  # (3,)
    lower: float
    upper: float
    velocity: float
    effort: float


def _load(source: Any) -> Any:
    try:
        import yourdfpy
    except ImportError:
        raise MissingDependencyError("Chain.from_urdf needs yourdfpy: pip install 'cgalab[robots]'") from None
    if isinstance(source, bytes):
        source = source.decode()
    if isinstance(source, str) and source.lstrip().startswith("<"):
        stream = io.BytesIO(source.encode())
    else:
        path = os.fspath(source)
        if not os.path.isfile(path):
            raise ParameterError(f"no URDF file at {path!r} (pass a path or the XML text)")
        stream = path
    options = dict(build_scene_graph=False, load_meshes=False, load_collision_meshes=False)
    try:
        return yourdfpy.URDF.load(stream, **options).robot
    except Exception as error:  # yourdfpy raises its own error types and lxml's
        raise ParameterError(f"the URDF could not be read: {error}") from error


def read(source: Any, base: str | None = None, tip: str | None = None) -> tuple[str, str, str, list[Joint], np.ndarray]:
    """(robot name, base, tip, the moving joints from base to tip, the tip's offset (4, 4) after the last one)."""
    robot = _load(source)
    by_child = {joint.child: joint for joint in robot.joints}
    links = [link.name for link in robot.links]
    for name, what in ((base, "base"), (tip, "tip")):
        if name is not None and name not in links:
            raise ParameterError(f"{what} {name!r} is not a link of the robot {robot.name!r}; its links: {links}")
    if base is None:
        roots = [name for name in links if name not in by_child]
        if len(roots) != 1:
            raise ParameterError(f"the robot {robot.name!r} has {len(roots)} root links {roots}: name the base")
        base = roots[0]
    if tip is None:
        tip = _only_leaf(robot, base)
    path = []
    link = tip
    while link != base:
        if link not in by_child:
            raise ParameterError(f"the tip {tip!r} is not below the base {base!r}")
        path.append(by_child[link])
        link = by_child[link].parent
    path.reverse()
    joints, offset = [], np.eye(4)
    for joint in path:
        origin = offset @ (np.eye(4) if joint.origin is None else np.asarray(joint.origin, dtype=float))
        if joint.type == "fixed":
            offset = origin
            continue
        if joint.type not in MOVING:
            raise NotSupportedError(
                f"joint {joint.name!r} is {joint.type}: a chain has revolute, continuous, "
                "prismatic and fixed joints only"
            )
        if joint.mimic is not None:
            raise NotSupportedError(
                f"joint {joint.name!r} mimics {joint.mimic.joint!r}: mimic joints are not supported"
            )
        joints.append(_joint(joint, origin))
        offset = np.eye(4)
    return robot.name, base, tip, joints, offset


def _joint(joint: Any, origin: np.ndarray) -> Joint:
    axis = np.array([1.0, 0, 0]) if joint.axis is None else np.asarray(joint.axis, dtype=float)
    size = np.linalg.norm(axis)
    if not size > 0:
        raise ParameterError(f"joint {joint.name!r} has a zero axis")
    limit = joint.limit

    def value(name: str, default: float) -> float:
        found = None if limit is None else getattr(limit, name)
        return default if found is None else float(found)

    if joint.type == "continuous":
        lower, upper = -np.inf, np.inf
    else:
        lower, upper = value("lower", 0.0), value("upper", 0.0)  # the URDF defaults
        if lower > upper:
            raise ParameterError(f"joint {joint.name!r} has lower limit {lower} above its upper limit {upper}")
    return Joint(
        joint.name,
        joint.type,
        joint.child,
        origin,
        axis / size,
        lower,
        upper,
        value("velocity", np.inf),
        value("effort", np.inf),
    )


def _only_leaf(robot: Any, base: str) -> str:
    children: dict[str, list[str]] = {}
    for joint in robot.joints:
        children.setdefault(joint.parent, []).append(joint.child)
    leaves, stack = [], [base]
    while stack:
        link = stack.pop()
        below = children.get(link, [])
        if not below:
            leaves.append(link)
        stack.extend(below)
    if len(leaves) != 1:
        raise ParameterError(
            f"the robot branches below {base!r} into the leaves {sorted(leaves)}: a chain needs "
            "one path, name its tip= link"
        )
    return leaves[0]
