r"""Base path along a circle arc, heading tangent to it, closed form."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from .base_path import ramped_distance
from .sample import PathSample, finite_number, finite_vector

__all__ = ["ArcPath"]


@dataclass(frozen=True)
class ArcPath:
    r"""Base drives around a circle of centre :math:`c` and radius R, facing along it.

    With the travelled distance :math:`s(t)` of :func:`~smc_mm.trajectories.base_path.
    ramped_distance` (optional smooth start), :math:`\sigma` = ``direction`` and
    :math:`\theta = \theta_0 + \sigma s / R`:

    .. math::
        (x, y) &= c + R(\cos\theta, \sin\theta), \qquad \psi = \theta + \sigma\pi/2,\\
        (\dot x, \dot y) &= R\dot\theta(-\sin\theta, \cos\theta), \qquad
        \dot\psi = \dot\theta = \sigma\dot s / R,\\
        (\ddot x, \ddot y) &= R\ddot\theta(-\sin\theta, \cos\theta)
            - R\dot\theta^2(\cos\theta, \sin\theta), \qquad \ddot\psi = \sigma\ddot s / R.

    The yaw is continuous (not wrapped) and the base faces its direction of travel.

    Attributes:
        center: Centre (x, y) [m] in the world (default: the base starts at the origin
            facing +x).
        radius: R [m] (> 0).
        start_angle: :math:`\theta_0` [rad], the polar angle of the base about the centre at t = 0.
        speed: Cruise speed along the arc [m/s] (>= 0).
        direction: +1 counter-clockwise (seen from +z), -1 clockwise.
        ramp_time: Duration of the smooth start [s] (0: start at cruise speed).

    Raises:
        ConfigError: a non-finite value, ``radius <= 0``, ``speed < 0``, ``ramp_time < 0``,
            a direction other than +1 / -1.

    """

    center: tuple[float, float] = (0.0, 1.0)
    radius: float = 1.0
    start_angle: float = -math.pi / 2
    speed: float = 0.1
    direction: int = 1
    ramp_time: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", finite_vector("center", self.center, 2, "m", "(x, y)"))
        radius = finite_number("radius", self.radius, "m")
        speed = finite_number("speed", self.speed, "m/s")
        ramp = finite_number("ramp_time", self.ramp_time, "s")
        if radius <= 0:
            raise ConfigError(f"radius must be > 0 m, got {self.radius!r}")
        if speed < 0:
            raise ConfigError(f"speed must be >= 0 m/s, got {self.speed!r}")
        if ramp < 0:
            raise ConfigError(f"ramp_time must be >= 0 s, got {self.ramp_time!r}")
        if self.direction not in (1, -1) or isinstance(self.direction, bool):
            raise ConfigError(f"direction must be +1 or -1, got {self.direction!r}")
        object.__setattr__(self, "radius", radius)
        object.__setattr__(self, "speed", speed)
        object.__setattr__(self, "ramp_time", ramp)
        object.__setattr__(self, "direction", int(self.direction))
        object.__setattr__(
            self, "start_angle", finite_number("start_angle", self.start_angle, "rad")
        )

    def evaluate(self, t) -> PathSample:
        """Evaluate the base pose (x, y, yaw) [m, m, rad], (N, 3), with derivatives at t [s]."""
        s, sd, sdd = ramped_distance(t, self.speed, self.ramp_time)
        sig, R = self.direction, self.radius
        th = self.start_angle + sig * s / R
        thd, thdd = sig * sd / R, sig * sdd / R
        c, sn = np.cos(th), np.sin(th)
        p = np.column_stack([self.center[0] + R * c, self.center[1] + R * sn, th + sig * np.pi / 2])
        v = np.column_stack([-R * thd * sn, R * thd * c, thd])
        a = np.column_stack(
            [-R * thdd * sn - R * thd * thd * c, R * thdd * c - R * thd * thd * sn, thdd]
        )
        return PathSample(p, v, a)

    def describe(self) -> dict:
        """Plain data of this path (``kind`` = ``"arc"``)."""
        return {
            "kind": "arc",
            "center": list(self.center),
            "radius": self.radius,
            "start_angle": self.start_angle,
            "speed": self.speed,
            "direction": self.direction,
            "ramp_time": self.ramp_time,
        }
