r"""End-effector circle in any plane, closed form."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validate import check_bool
from ..errors import ConfigError
from .ee_path import EndEffectorPath
from .plane import in_plane, resolve_plane
from .sample import PathSample, as_times, finite_number, finite_vector

__all__ = ["CirclePath"]


@dataclass(frozen=True)
class CirclePath(EndEffectorPath):
    r"""End-effector circle, closed form, in a named plane or the plane of any normal.

    With the plane's axes :math:`e_a, e_b` (:mod:`smc_mm.trajectories.plane`), angular rate
    :math:`\omega = 2\pi / \text{period}` and :math:`\theta(t) = \varphi_0 + \sigma\omega t`
    (:math:`\sigma` = ``direction``):

    .. math::
        c(t) = c_0 + r(\cos\theta\, e_a + \sin\theta\, e_b),\quad
        \dot c = \sigma\omega r(-\sin\theta\, e_a + \cos\theta\, e_b),\quad
        \ddot c = -\omega^2 (c - c_0).

    ``direction = +1`` turns from :math:`e_a` toward :math:`e_b`, i.e. counter-clockwise about
    the normal :math:`n = e_a \times e_b` (+z for ``"xy"``, -y for ``"xz"``, +x for ``"yz"``).

    Attributes:
        center: Centre :math:`c_0` [m]; in the BASE frame if ``moves_with_base`` else world.
        radius: Radius r [m] (> 0).
        period: Time of one turn [s] (> 0).
        plane: ``"xy"``, ``"xz"`` or ``"yz"``: the plane of the circle (axes of its frame).
        phase: Angle :math:`\varphi_0` [rad] at t = 0, measured from :math:`e_a`.
        direction: +1 counter-clockwise about the normal, -1 clockwise.
        moves_with_base: The circle rides on the base (``center`` in the base frame).
        normal: Normal of the plane (any length), replacing ``plane`` (leave that at "xy").

    Raises:
        ConfigError: a non-finite value, ``radius <= 0``, ``period <= 0``, unknown plane,
            direction other than +1 / -1, a zero normal, both a plane and a normal.

    """

    center: tuple[float, float, float]
    radius: float
    period: float
    plane: str = "xy"
    phase: float = 0.0
    direction: int = 1
    moves_with_base: bool = True
    normal: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        center = finite_vector("center", self.center, 3, "m", "(x, y, z)")
        radius = finite_number("radius", self.radius, "m")
        period = finite_number("period", self.period, "s")
        phase = finite_number("phase", self.phase, "rad")
        if radius <= 0:
            raise ConfigError(f"radius must be > 0 m, got {self.radius!r}")
        if period <= 0:
            raise ConfigError(f"period must be > 0 s, got {self.period!r}")
        axes = resolve_plane(self.plane, self.normal)
        if self.direction not in (1, -1) or isinstance(self.direction, bool):
            raise ConfigError(f"direction must be +1 or -1, got {self.direction!r}")
        object.__setattr__(self, "center", center)
        object.__setattr__(self, "radius", radius)
        object.__setattr__(self, "period", period)
        object.__setattr__(self, "phase", phase)
        object.__setattr__(self, "direction", int(self.direction))
        object.__setattr__(
            self, "moves_with_base", check_bool("moves_with_base", self.moves_with_base)
        )
        if self.normal is not None:
            object.__setattr__(self, "normal", tuple(float(x) for x in self.normal))
        object.__setattr__(self, "_axes", axes)

    @property
    def angular_rate(self) -> float:
        r"""Signed angular rate :math:`\sigma\omega` [rad/s]."""
        return self.direction * 2.0 * math.pi / self.period

    @property
    def axes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The plane's unit axes ``(e_a, e_b, n)``."""
        ea, eb, n = self._axes
        return ea.copy(), eb.copy(), n.copy()

    def local(self, t) -> PathSample:
        """Evaluate the circle in its own frame (base or world), (N, 3) [m], at times t [s]."""
        t = as_times(t)
        w = self.angular_rate
        th = self.phase + w * t
        ca, sa = self.radius * np.cos(th), self.radius * np.sin(th)
        ea, eb, _ = self._axes
        return in_plane(self.center, ea, eb, (ca, -w * sa, -w * w * ca), (sa, w * ca, -w * w * sa))

    def describe(self) -> dict:
        """Plain data of this path (``kind`` = ``"circle"``)."""
        out = {
            "kind": "circle",
            "center": list(self.center),
            "radius": self.radius,
            "period": self.period,
            "plane": self.plane,
            "phase": self.phase,
            "direction": self.direction,
            "moves_with_base": self.moves_with_base,
        }
        if self.normal is not None:
            out["normal"] = list(self.normal)
        return out
