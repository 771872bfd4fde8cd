"""Robot-model layer: Pinocchio dynamics and kinematics of a URDF mobile manipulator."""

from __future__ import annotations

from .coordinates import CoordinateMap, wrap_angle
from .limits import JointLimits
from .model import RobotModel
from .variant import ModelVariant

__all__ = ["CoordinateMap", "JointLimits", "ModelVariant", "RobotModel", "wrap_angle"]
