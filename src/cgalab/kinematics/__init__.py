"""Robotics and animation algorithms of the thesis, written in CGA with :mod:`cgalab.cga` (ch. 6, 7)."""

from cgalab.kinematics import arm7, grasp, limits, robot5

__all__ = ["arm7", "grasp", "limits", "robot5"]
