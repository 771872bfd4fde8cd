r"""End-effector straight segment with a septic (C3) time scaling, closed form."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import check_bool
from ..errors import ConfigError
from .ee_path import EndEffectorPath
from .sample import PathSample, as_times, finite_number, finite_vector

__all__ = ["LineSegmentPath", "quintic_scaling", "septic_scaling"]


def quintic_scaling(t, start_time: float, duration: float):
    r"""Quintic time scaling :math:`S(u) = 10u^3 - 15u^4 + 6u^5`, :math:`u = (t - t_0)/T`.

    Returns ``(S, dS/dt, d^2S/dt^2)`` at times t [s]: 0 before :math:`t_0`, 1 after
    :math:`t_0 + T`, with rate and acceleration zero at both ends (C2 everywhere):

    .. math:: \dot S = \frac{30 u^2 (1-u)^2}{T}, \qquad \ddot S = \frac{60 u (1-u)(1-2u)}{T^2}.
    """
    t = as_times(t)
    u = np.clip((t - start_time) / duration, 0.0, 1.0)
    s = u**3 * (10.0 - 15.0 * u + 6.0 * u * u)
    sd = 30.0 * u * u * (1.0 - u) ** 2 / duration
    sdd = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / duration**2
    return s, sd, sdd


def septic_scaling(t, start_time: float, duration: float):
    r"""Septic time scaling :math:`S(u) = 35u^4 - 84u^5 + 70u^6 - 20u^7`, :math:`u = (t - t_0)/T`.

    Returns ``(S, dS/dt, d^2S/dt^2)`` at times t [s]: 0 before :math:`t_0`, 1 after
    :math:`t_0 + T`, with rate, acceleration AND jerk zero at both ends (C3 everywhere), so
    the acceleration is differentiable at the ends too: central differences of the rate
    agree with it at second order there as everywhere (the quintic's jerk jumps by
    :math:`60/T^3` at the ends, a first-order mismatch of :math:`15 h/T^3`):

    .. math:: \dot S = \frac{140 u^3 (1-u)^3}{T}, \qquad
        \ddot S = \frac{420 u^2 (1-u)^2 (1-2u)}{T^2}.
    """
    t = as_times(t)
    u = np.clip((t - start_time) / duration, 0.0, 1.0)
    s = u**4 * (35.0 - 84.0 * u + 70.0 * u * u - 20.0 * u**3)
    sd = 140.0 * u**3 * (1.0 - u) ** 3 / duration
    sdd = 420.0 * u * u * (1.0 - u) ** 2 * (1.0 - 2.0 * u) / duration**2
    return s, sd, sdd


@dataclass(frozen=True)
class LineSegmentPath(EndEffectorPath):
    r"""End effector from ``start`` to ``end`` along a straight segment, at rest at both ends.

    .. math::
        c(t) = c_s + S(t)\,(c_e - c_s), \quad \dot c = \dot S\,(c_e - c_s), \quad
        \ddot c = \ddot S\,(c_e - c_s),

    with the septic scaling :math:`S` of :func:`septic_scaling` (rest at ``start`` before
    ``start_time``, at ``end`` after ``start_time + duration``; C3 in time, so the
    acceleration reference is differentiable at the two ends as well).

    Attributes:
        start: First point [m] (BASE frame if ``moves_with_base`` else world).
        end: Last point [m], same frame.
        duration: Time from start to end [s] (> 0).
        start_time: Time the motion begins [s].
        moves_with_base: The segment rides on the base.

    Raises:
        ConfigError: a non-finite value or ``duration <= 0``.

    """

    start: tuple[float, float, float]
    end: tuple[float, float, float]
    duration: float
    start_time: float = 0.0
    moves_with_base: bool = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", finite_vector("start", self.start, 3, "m", "(x, y, z)"))
        object.__setattr__(self, "end", finite_vector("end", self.end, 3, "m", "(x, y, z)"))
        duration = finite_number("duration", self.duration, "s")
        if duration <= 0:
            raise ConfigError(f"duration must be > 0 s, got {self.duration!r}")
        object.__setattr__(self, "duration", duration)
        object.__setattr__(self, "start_time", finite_number("start_time", self.start_time, "s"))
        object.__setattr__(
            self, "moves_with_base", check_bool("moves_with_base", self.moves_with_base)
        )

    def local(self, t) -> PathSample:
        """Evaluate the segment in its own frame (base or world), (N, 3) [m], at times t [s]."""
        s, sd, sdd = septic_scaling(t, self.start_time, self.duration)
        c0 = np.asarray(self.start)
        d = np.asarray(self.end) - c0
        return PathSample(c0 + np.outer(s, d), np.outer(sd, d), np.outer(sdd, d))

    def describe(self) -> dict:
        """Plain data of this path (``kind`` = ``"line"``)."""
        return {
            "kind": "line",
            "start": list(self.start),
            "end": list(self.end),
            "duration": self.duration,
            "start_time": self.start_time,
            "moves_with_base": self.moves_with_base,
        }
