r"""Base path through timed (x, y, yaw) waypoints, by a quintic spline (yaw unwrapped)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from .quintic_spline import QuinticSpline
from .sample import PathSample

__all__ = ["WaypointPath"]


@dataclass(frozen=True)
class WaypointPath:
    r"""Holonomic base through timed poses :math:`(x_k, y_k, \psi_k)` at :math:`t_k`.

    Each of x, y and yaw follows the quintic spline of
    :class:`~smc_mm.trajectories.quintic_spline.QuinticSpline`: through every waypoint at its
    time, C4 between the first and last time, at rest at both (zero velocity and
    acceleration), held outside them.  The yaws are unwrapped first (each differs from the
    previous by less than :math:`\pi`, adding multiples of :math:`2\pi`), so the base turns
    the short way; the yaw of the path is continuous, not wrapped.

    Attributes:
        times: Waypoint times [s], strictly increasing (at least 2).
        poses: One (x, y, yaw) [m, m, rad] per time, in the world.

    Raises:
        ConfigError: fewer than two waypoints, times not increasing, bad pose shapes.

    """

    times: tuple[float, ...]
    poses: tuple[tuple[float, float, float], ...]

    def __post_init__(self) -> None:
        try:
            poses = np.asarray(self.poses, dtype=float)
        except (TypeError, ValueError):
            poses = None
        if poses is None or poses.ndim != 2 or poses.shape[1] != 3:
            raise ConfigError(
                f"poses must be a list of (x, y, yaw) [m, m, rad], got {self.poses!r}"
            )
        if not np.all(np.isfinite(poses)):
            raise ConfigError("poses must be finite")
        unwrapped = poses.copy()
        unwrapped[:, 2] = np.unwrap(poses[:, 2])
        spline = QuinticSpline(self.times, unwrapped)
        object.__setattr__(self, "times", tuple(float(x) for x in spline.times))
        object.__setattr__(self, "poses", tuple(tuple(float(x) for x in p) for p in poses))
        object.__setattr__(self, "_spline", spline)

    def evaluate(self, t) -> PathSample:
        """Evaluate the base pose (x, y, yaw) [m, m, rad], (N, 3), with derivatives at t [s]."""
        return PathSample(*self._spline.evaluate(t))

    def describe(self) -> dict:
        """Plain data of this path (``kind`` = ``"waypoints"``)."""
        return {
            "kind": "waypoints",
            "times": list(self.times),
            "poses": [list(p) for p in self.poses],
        }
