r"""Curved base paths whose yaw follows the direction of travel (what a differential drive can do).

It has closed-form first and second derivatives and a yaw equal to the heading of the
velocity, so the base never moves sideways: :class:`SCurvePath`, a smooth lane change (an S)
between two parallel lines.  The circle arc a differential drive can follow is
:class:`~smc_mm.trajectories.arc.ArcPath` (its yaw faces along the arc too).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from .sample import PathSample, as_times, finite_number

__all__ = ["SCurvePath"]


def _start(value) -> tuple[float, float]:
    try:
        pair = tuple(value)
    except TypeError:
        pair = (value,)
    if len(pair) != 2:
        raise ConfigError(f"point must be (x, y) [m], got {value!r}")
    return tuple(finite_number("point", s, "m") for s in pair)


@dataclass(frozen=True)
class SCurvePath:
    r"""Base drives an S: a lane change of A across a length lambda, yaw along the tangent.

    In the line's frame (origin ``start``, x along ``heading``), with :math:`X = V t` and
    :math:`k = 2\pi/\lambda`, the lateral offset is
    :math:`Y(X) = \tfrac{A}{2\pi}(kX - \sin kX)` for :math:`0 \le X \le \lambda`
    (0 before, A after), so :math:`Y' = \tfrac{A}{\lambda}(1 - \cos kX)` and
    :math:`Y'' = \tfrac{Ak}{\lambda}\sin kX` vanish at both ends:

    .. math::
        \psi = h + \arctan Y', \quad
        \dot\psi = \frac{Y'' V}{1 + Y'^2}, \quad
        \ddot\psi = V^2\,\frac{Y'''(1 + Y'^2) - 2 Y' Y''^2}{(1 + Y'^2)^2},

    and the world position and its derivatives are :math:`s_0 + R(h)(X, Y)`,
    :math:`R(h)(V, Y'V)`, :math:`R(h)(0, Y''V^2)`.  Position, yaw and yaw rate are continuous
    where the S meets the lines; the yaw acceleration jumps by :math:`A k^2 V^2 / \lambda`.

    Attributes:
        start: World (x, y) [m] at t = 0.
        heading: h [rad], direction of the line.
        speed: V [m/s] along the line, >= 0.
        amplitude: A [m], the lateral offset (positive: to the left of the heading).
        wavelength: lambda [m], > 0.

    Raises:
        ConfigError: a non-finite value, speed < 0 or wavelength <= 0.
    """

    start: tuple[float, float] = (0.0, 0.0)
    heading: float = 0.0
    speed: float = 0.1
    amplitude: float = 0.2
    wavelength: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", _start(self.start))
        object.__setattr__(self, "heading", finite_number("heading", self.heading, "rad"))
        speed = finite_number("speed", self.speed, "m/s")
        wavelength = finite_number("wavelength", self.wavelength, "m")
        if speed < 0:
            raise ConfigError(f"speed must be >= 0 m/s, got {self.speed!r}")
        if wavelength <= 0:
            raise ConfigError(f"wavelength must be > 0 m, got {self.wavelength!r}")
        object.__setattr__(self, "speed", speed)
        object.__setattr__(self, "wavelength", wavelength)
        object.__setattr__(self, "amplitude", finite_number("amplitude", self.amplitude, "m"))

    def evaluate(self, t) -> PathSample:
        """Base pose (x, y, yaw) [m, m, rad], (N, 3), with derivatives at times t [s]."""
        t = as_times(t)
        V, A, lam = self.speed, self.amplitude, self.wavelength
        k = 2.0 * math.pi / lam
        X = V * t
        inside = (X >= 0.0) & (X <= lam)
        kx = k * X
        Y = np.where(inside, A / (2.0 * math.pi) * (kx - np.sin(kx)), np.where(X > lam, A, 0.0))
        Y1 = np.where(inside, A / lam * (1.0 - np.cos(kx)), 0.0)
        Y2 = np.where(inside, A * k / lam * np.sin(kx), 0.0)
        Y3 = np.where(inside, A * k * k / lam * np.cos(kx), 0.0)
        g = 1.0 + Y1 * Y1
        psi = self.heading + np.arctan(Y1)
        psid = Y2 * V / g
        psidd = V * V * (Y3 * g - 2.0 * Y1 * Y2 * Y2) / (g * g)
        ch, sh = math.cos(self.heading), math.sin(self.heading)

        def world(a, b):
            return ch * a - sh * b, sh * a + ch * b

        px, py = world(X, Y)
        vx, vy = world(np.full_like(t, V), Y1 * V)
        ax, ay = world(np.zeros_like(t), Y2 * V * V)
        p = np.column_stack([self.start[0] + px, self.start[1] + py, psi])
        return PathSample(p, np.column_stack([vx, vy, psid]), np.column_stack([ax, ay, psidd]))

    def describe(self) -> dict:
        """Plain data of this path (``kind`` = ``"s_curve"``)."""
        return {
            "kind": "s_curve",
            "start": list(self.start),
            "heading": self.heading,
            "speed": self.speed,
            "amplitude": self.amplitude,
            "wavelength": self.wavelength,
        }
