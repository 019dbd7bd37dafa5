"""Robotics and animation algorithms of the thesis, written in CGA with :mod:`cgalab.cga` (ch. 6, 7), and serial
robot chains from URDF or DH tables (:class:`Chain`)."""

from cgalab.kinematics import arm7, chain, grasp, ik, limits, robot5
from cgalab.kinematics.chain import Chain, Pose
from cgalab.kinematics.ik import IKResult

__all__ = ["Chain", "IKResult", "Pose", "arm7", "chain", "grasp", "ik", "limits", "robot5"]
