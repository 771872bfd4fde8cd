"""Robot-model layer: Pinocchio dynamics and kinematics of a URDF mobile manipulator.

``reduction`` locks the joints a task does not control, ``mount`` puts a fixed-base arm on a
planar base body, ``presets`` names the example-robot-data robots, ``model`` ties them together
in :class:`RobotModel`; ``passive`` turns the URDF's joint damping and friction into a torque.
"""

from __future__ import annotations

from .coordinates import CoordinateMap, wrap_angle
from .limits import JointLimits
from .model import RobotModel
from .mount import Mount
from .passive import PassiveDynamics
from .presets import PRESETS, RobotPreset
from .variant import ModelVariant

__all__ = [
    "PRESETS",
    "CoordinateMap",
    "JointLimits",
    "ModelVariant",
    "Mount",
    "PassiveDynamics",
    "RobotModel",
    "RobotPreset",
    "wrap_angle",
]
