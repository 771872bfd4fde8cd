"""Reference paths: the base's (x, y, yaw) and the end effector's world position, closed form.

End-effector paths (:class:`~.ee_path.EndEffectorPath`, optionally riding on the base):
:class:`CirclePath`, :class:`LineSegmentPath`, :class:`FigureEightPath`, :class:`SplinePath`.
Base paths (x, y, yaw): :class:`StraightLinePath`, :class:`ArcPath`, :class:`WaypointPath`.
"""

from __future__ import annotations

from .arc import ArcPath
from .base_path import StraightLinePath
from .circle import CirclePath
from .curved_base_path import SCurvePath
from .ee_path import EndEffectorPath
from .figure_eight import FigureEightPath
from .line_segment import LineSegmentPath
from .sample import PathSample
from .spline import SplinePath
from .waypoints import WaypointPath

__all__ = [
    "ArcPath",
    "CirclePath",
    "EndEffectorPath",
    "FigureEightPath",
    "LineSegmentPath",
    "PathSample",
    "SCurvePath",
    "SplinePath",
    "StraightLinePath",
    "WaypointPath",
]
