"""The robots of the kinematics tests and benchmarks/robots.py: URDF files in examples/robots, with the link each
chain ends in, loaded as a cgalab Chain beside its pinocchio model (the oracle)."""

from __future__ import annotations

import pathlib
from typing import Any

ROBOTS = pathlib.Path(__file__).resolve().parents[1] / "examples" / "robots"
#: the iiwa as the demo and the viewer tests show it first: bent, hand down in front (the middle of its ranges is
#: the stretched, singular pose)
IIWA_HOME = [0.0, 0.6, 0.0, -1.5, 0.0, 1.05, 0.0]
#: robot name -> its tip link
TIPS = {"panda": "panda_hand", "ur5": "tool0", "iiwa14": "iiwa_link_ee", "puma560": "puma_link_6"}


def load(name: str) -> tuple[Any, Any, Any, int]:
    """(the Chain, pinocchio's model, its data, the frame id of the tip) of the robot ``name``."""
    import pinocchio as pin

    from cgalab.kinematics import Chain

    path = str(ROBOTS / f"{name}.urdf")
    model = pin.buildModelFromUrdf(path)
    return Chain.from_urdf(path), model, model.createData(), model.getFrameId(TIPS[name])
