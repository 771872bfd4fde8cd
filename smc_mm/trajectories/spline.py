r"""End-effector spline through timed waypoints (C4 quintic, at rest at the ends)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import check_bool
from ..errors import ConfigError
from .ee_path import EndEffectorPath
from .quintic_spline import QuinticSpline
from .sample import PathSample

__all__ = ["SplinePath"]


@dataclass(frozen=True)
class SplinePath(EndEffectorPath):
    r"""End effector through ``points`` at ``times``, by a quintic spline.

    The spline is :class:`~smc_mm.trajectories.quintic_spline.QuinticSpline`.
    The path passes through every waypoint at its time, has continuous derivatives up to the
    fourth between the first and the last waypoint, and rests (zero velocity and
    acceleration) at the first and the last; before the first time and after the last it holds
    the end points, so it is C2 for all t.

    Attributes:
        times: Waypoint times [s], strictly increasing (at least 2).
        points: Waypoints [m], one (x, y, z) per time (BASE frame if ``moves_with_base``).
        moves_with_base: The path rides on the base.

    Raises:
        ConfigError: fewer than two waypoints, times not increasing, bad point shapes.

    """

    times: tuple[float, ...]
    points: tuple[tuple[float, float, float], ...]
    moves_with_base: bool = True

    def __post_init__(self) -> None:
        pts = np.asarray(self.points, dtype=float) if _numeric(self.points) else None
        if pts is None or pts.ndim != 2 or pts.shape[1] != 3:
            raise ConfigError(f"points must be a list of (x, y, z) [m], got {self.points!r}")
        spline = QuinticSpline(self.times, pts)
        object.__setattr__(self, "times", tuple(float(x) for x in spline.times))
        object.__setattr__(self, "points", tuple(tuple(float(x) for x in p) for p in pts))
        object.__setattr__(
            self, "moves_with_base", check_bool("moves_with_base", self.moves_with_base)
        )
        object.__setattr__(self, "_spline", spline)

    def local(self, t) -> PathSample:
        """Evaluate the spline in its own frame (base or world), (N, 3) [m], at times t [s]."""
        return PathSample(*self._spline.evaluate(t))

    def describe(self) -> dict:
        """Plain data of this path (``kind`` = ``"spline"``)."""
        return {
            "kind": "spline",
            "times": list(self.times),
            "points": [list(p) for p in self.points],
            "moves_with_base": self.moves_with_base,
        }


def _numeric(x) -> bool:
    """Whether ``x`` converts to a float array."""
    try:
        np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        return False
    return True
