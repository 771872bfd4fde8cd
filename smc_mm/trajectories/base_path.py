r"""Base paths: where the mobile base should be, as (x, y, yaw) in the world.

A base path has ``evaluate(t) -> PathSample`` with ``p = (x, y, yaw)`` of shape (N, 3), in
the WORLD frame, and closed-form first and second derivatives.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from .sample import PathSample, as_times, finite_number

__all__ = ["StraightLinePath", "ramped_distance"]


def ramped_distance(t, speed: float, ramp_time: float):
    """Distance s [m], speed [m/s] and its rate [m/s^2] at times t [s] of a ramped start.

    See :class:`StraightLinePath` for the formulas (quintic smoothstep speed ramp of duration
    ``ramp_time``, then the cruise ``speed``; no ramp when ``ramp_time`` is 0).
    """
    t = as_times(t)
    V, T = speed, ramp_time
    if T == 0.0:
        return V * t, np.full_like(t, V), np.zeros_like(t)
    u = np.clip(t / T, 0.0, 1.0)
    s = np.where(t >= T, V * (t - 0.5 * T), V * T * u**4 * (2.5 - 3.0 * u + u * u))
    sd = V * u**3 * (10.0 - 15.0 * u + 6.0 * u * u)
    sdd = (V / T) * 30.0 * u * u * (1.0 - u) ** 2
    return s, sd, sdd


@dataclass(frozen=True)
class StraightLinePath:
    r"""Base moves along a straight line at constant heading; closed form.

    With direction :math:`d = (\cos h, \sin h)` and travelled distance :math:`s(t)`,

    .. math:: (x, y) = s_0 + s(t)\, d, \qquad \psi = h, \qquad \dot\psi = \ddot\psi = 0.

    Without a ramp, :math:`s = V t` for every t (also t < 0).  With a ramp of duration
    :math:`T > 0` the speed rises from 0 to V by the quintic smoothstep
    :math:`S(u) = 10u^3 - 15u^4 + 6u^5`, :math:`u = t/T`:

    .. math::
        \dot s = V S(u),\quad \ddot s = \frac{V}{T} 30u^2(1-u)^2,\quad
        s = V T\,(2.5u^4 - 3u^5 + u^6) \quad (0 \le t \le T),

    and :math:`s = V (t - T/2)` after the ramp.  The acceleration is continuous and zero at both
    ends of the ramp (C2 position, even C3).  Before t = 0 the base rests at ``start``.

    Attributes:
        start: World (x, y) [m] at t = 0.
        heading: Direction of travel and the held base yaw [rad].
        speed: Cruise speed V [m/s] (>= 0).
        ramp_time: Duration T [s] of the smooth start (0: start at cruise speed).

    Raises:
        ConfigError: a non-finite value, ``speed < 0`` or ``ramp_time < 0``.

    """

    start: tuple[float, float] = (0.0, 0.0)
    heading: float = 0.0
    speed: float = 0.1
    ramp_time: float = 0.0

    def __post_init__(self) -> None:
        try:
            start = tuple(self.start)
        except TypeError:
            start = (self.start,)
        if len(start) != 2:
            raise ConfigError(f"start must be (x, y) [m], got {self.start!r}")
        start = tuple(finite_number("start", s, "m") for s in start)
        heading = finite_number("heading", self.heading, "rad")
        speed = finite_number("speed", self.speed, "m/s")
        ramp = finite_number("ramp_time", self.ramp_time, "s")
        if speed < 0:
            raise ConfigError(f"speed must be >= 0 m/s, got {self.speed!r}")
        if ramp < 0:
            raise ConfigError(f"ramp_time must be >= 0 s, got {self.ramp_time!r}")
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "heading", heading)
        object.__setattr__(self, "speed", speed)
        object.__setattr__(self, "ramp_time", ramp)

    def distance(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Travelled distance s [m], speed [m/s] and its rate [m/s^2] at times t [s]."""
        return ramped_distance(t, self.speed, self.ramp_time)

    def evaluate(self, t) -> PathSample:
        """Evaluate the base pose (x, y, yaw) [m, m, rad], (N, 3), with derivatives at t [s]."""
        s, sd, sdd = self.distance(t)
        d = np.array([math.cos(self.heading), math.sin(self.heading), 0.0])
        p = np.outer(s, d)
        p[:, 0] += self.start[0]
        p[:, 1] += self.start[1]
        p[:, 2] = self.heading
        return PathSample(p, np.outer(sd, d), np.outer(sdd, d))

    def describe(self) -> dict:
        """Plain data of this path (``kind`` = ``"line"``)."""
        return {
            "kind": "line",
            "start": list(self.start),
            "heading": self.heading,
            "speed": self.speed,
            "ramp_time": self.ramp_time,
        }
