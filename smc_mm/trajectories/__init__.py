"""Reference paths: the base's (x, y, yaw) and the end effector's world position, closed form."""

from __future__ import annotations

from .base_path import StraightLinePath
from .curved_base_path import BaseArcPath, SCurvePath
from .ee_path import CirclePath
from .sample import PathSample

__all__ = ["BaseArcPath", "CirclePath", "PathSample", "SCurvePath", "StraightLinePath"]
