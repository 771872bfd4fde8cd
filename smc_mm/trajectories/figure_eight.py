r"""End-effector figure-eight (Gerono lemniscate) in any plane, closed form."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validate import check_bool
from ..errors import ConfigError
from .ee_path import EndEffectorPath
from .plane import in_plane, resolve_plane
from .sample import PathSample, as_times, finite_number, finite_vector

__all__ = ["FigureEightPath"]


@dataclass(frozen=True)
class FigureEightPath(EndEffectorPath):
    r"""Figure-eight (lemniscate of Gerono) through its centre, closed form.

    With the plane's axes :math:`e_a, e_b` (:mod:`smc_mm.trajectories.plane`),
    :math:`\omega = 2\pi/\text{period}` and :math:`\theta = \varphi_0 + \sigma\omega t`:

    .. math::
        c(t) &= c_0 + a \sin\theta\, e_a + b \sin 2\theta\, e_b,\\
        \dot c &= \sigma\omega (a\cos\theta\, e_a + 2b\cos 2\theta\, e_b),\qquad
        \ddot c = -\omega^2 (a\sin\theta\, e_a + 4b\sin 2\theta\, e_b).

    The curve spans :math:`\pm a` along :math:`e_a` and :math:`\pm b` along :math:`e_b`, crosses
    itself at the centre (:math:`\theta = 0, \pi`) and closes once per period.

    Attributes:
        center: Centre :math:`c_0` [m] (BASE frame if ``moves_with_base`` else world).
        half_width: a [m] (> 0), half the extent along :math:`e_a`.
        half_height: b [m] (> 0), half the extent along :math:`e_b`.
        period: Time of one figure-eight [s] (> 0).
        plane: ``"xy"``, ``"xz"`` or ``"yz"`` (see :class:`~smc_mm.trajectories.CirclePath`).
        phase: :math:`\varphi_0` [rad] at t = 0 (0: at the centre, moving along +e_a).
        direction: +1 or -1 (the sign :math:`\sigma` of the parameter rate).
        moves_with_base: The figure rides on the base.
        normal: Normal of the plane (any length), replacing ``plane`` (leave that at "xy").

    Raises:
        ConfigError: a non-finite value, a size or period <= 0, a bad plane or direction.

    """

    center: tuple[float, float, float]
    half_width: float
    half_height: float
    period: float
    plane: str = "xy"
    phase: float = 0.0
    direction: int = 1
    moves_with_base: bool = True
    normal: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "center", finite_vector("center", self.center, 3, "m", "(x, y, z)")
        )
        for name, unit in (("half_width", "m"), ("half_height", "m"), ("period", "s")):
            value = finite_number(name, getattr(self, name), unit)
            if value <= 0:
                raise ConfigError(f"{name} must be > 0 {unit}, got {getattr(self, name)!r}")
            object.__setattr__(self, name, value)
        object.__setattr__(self, "phase", finite_number("phase", self.phase, "rad"))
        axes = resolve_plane(self.plane, self.normal)
        if self.direction not in (1, -1) or isinstance(self.direction, bool):
            raise ConfigError(f"direction must be +1 or -1, got {self.direction!r}")
        object.__setattr__(self, "direction", int(self.direction))
        object.__setattr__(
            self, "moves_with_base", check_bool("moves_with_base", self.moves_with_base)
        )
        if self.normal is not None:
            object.__setattr__(self, "normal", tuple(float(x) for x in self.normal))
        object.__setattr__(self, "_axes", axes)

    @property
    def axes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The plane's unit axes ``(e_a, e_b, n)``."""
        ea, eb, n = self._axes
        return ea.copy(), eb.copy(), n.copy()

    def local(self, t) -> PathSample:
        """Evaluate the figure in its own frame (base or world), (N, 3) [m], at times t [s]."""
        t = as_times(t)
        w = self.direction * 2.0 * math.pi / self.period
        th = self.phase + w * t
        a, b = self.half_width, self.half_height
        s1, c1, s2, c2 = np.sin(th), np.cos(th), np.sin(2 * th), np.cos(2 * th)
        ea, eb, _ = self._axes
        u = (a * s1, w * a * c1, -w * w * a * s1)
        v = (b * s2, 2.0 * w * b * c2, -4.0 * w * w * b * s2)
        return in_plane(self.center, ea, eb, u, v)

    def describe(self) -> dict:
        """Plain data of this path (``kind`` = ``"figure_eight"``)."""
        out = {
            "kind": "figure_eight",
            "center": list(self.center),
            "half_width": self.half_width,
            "half_height": self.half_height,
            "period": self.period,
            "plane": self.plane,
            "phase": self.phase,
            "direction": self.direction,
            "moves_with_base": self.moves_with_base,
        }
        if self.normal is not None:
            out["normal"] = list(self.normal)
        return out
