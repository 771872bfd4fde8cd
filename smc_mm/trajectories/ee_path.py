r"""End-effector paths: where the end effector should be, in the world or riding on the base.

An end-effector path has ``evaluate(t, base) -> PathSample`` with world positions (N, 3) and
closed-form derivatives.  A path that moves with the base is written in the BASE frame and
composed with the base pose :math:`(x, y, \psi)` from a base path (see
:meth:`CirclePath.evaluate`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validate import check_bool, check_str
from ..errors import ConfigError
from .sample import PathSample, as_times, finite_number

__all__ = ["CirclePath", "compose_with_base"]

_PLANES = {"xy": (0, 1), "xz": (0, 2), "yz": (1, 2)}


def _rot_z(c: np.ndarray, s: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Rz(yaw) w for rows w (N, 3), given cos and sin of yaw (N,)."""
    out = np.empty_like(w)
    out[:, 0] = c * w[:, 0] - s * w[:, 1]
    out[:, 1] = s * w[:, 0] + c * w[:, 1]
    out[:, 2] = w[:, 2]
    return out


def _jz(w: np.ndarray) -> np.ndarray:
    """Jz w = e_z x w for rows w (N, 3)."""
    out = np.zeros_like(w)
    out[:, 0] = -w[:, 1]
    out[:, 1] = w[:, 0]
    return out


def compose_with_base(local: PathSample, base: PathSample) -> PathSample:
    r"""World path of a point given in the base frame of a base moving as (x, y, yaw).

    With :math:`b = (x, y, 0)`, :math:`R = R_z(\psi)` (the z of c untouched),
    :math:`J_z = [e_z]_\times` and :math:`\dot R = \dot\psi R J_z`:

    .. math::
        p &= b + R c,\\
        \dot p &= \dot b + R \dot c + \dot\psi R J_z c,\\
        \ddot p &= \ddot b + R \ddot c + 2\dot\psi R J_z \dot c + \ddot\psi R J_z c
                  - \dot\psi^2 R c_{xy},

    where :math:`c_{xy} = (c_x, c_y, 0) = -J_z^2 c`.

    Args:
        local: The point c in the base frame [m], (N, 3), with derivatives.
        base: Base pose (x, y, yaw) [m, m, rad], (N, 3), with derivatives.

    Raises:
        ConfigError: the base sample does not have shape (N, 3).

    """
    n = local.p.shape[0]
    bp, bv, ba = (np.asarray(x, dtype=float) for x in base)
    for name, arr in (("p", bp), ("v", bv), ("a", ba)):
        if arr.shape != (n, 3):
            raise ConfigError(
                f"base sample {name} must have shape ({n}, 3) (x, y, yaw per time), got {arr.shape}"
            )
    c, cd, cdd = local
    yaw, wz, az = bp[:, 2], bv[:, 2], ba[:, 2]
    cos, sin = np.cos(yaw), np.sin(yaw)
    b, bd, bdd = (np.column_stack([x[:, 0], x[:, 1], np.zeros(n)]) for x in (bp, bv, ba))
    c_xy = c.copy()
    c_xy[:, 2] = 0.0
    jc, jcd = _jz(c), _jz(cd)
    p = b + _rot_z(cos, sin, c)
    v = bd + _rot_z(cos, sin, cd + wz[:, None] * jc)
    a = bdd + _rot_z(
        cos,
        sin,
        cdd + 2.0 * wz[:, None] * jcd + az[:, None] * jc - (wz * wz)[:, None] * c_xy,
    )
    return PathSample(p, v, a)


@dataclass(frozen=True)
class CirclePath:
    r"""End-effector circle, closed form.

    For the plane ``"ab"`` with unit axes :math:`e_a, e_b` of its frame, angular rate
    :math:`\omega = 2\pi / \text{period}` and :math:`\theta(t) = \varphi_0 + \sigma\omega t`
    (:math:`\sigma` = ``direction``):

    .. math::
        c(t) = c_0 + r(\cos\theta\, e_a + \sin\theta\, e_b),\quad
        \dot c = \sigma\omega r(-\sin\theta\, e_a + \cos\theta\, e_b),\quad
        \ddot c = -\omega^2 (c - c_0).

    ``direction = +1`` turns from the first axis toward the second, i.e. counter-clockwise
    about :math:`e_a \times e_b` (+z for ``"xy"``, -y for ``"xz"``, +x for ``"yz"``).

    Attributes:
        center: Centre :math:`c_0` [m]; in the BASE frame if ``moves_with_base`` else world.
        radius: Radius r [m] (> 0).
        period: Time of one turn [s] (> 0).
        plane: ``"xy"``, ``"xz"`` or ``"yz"``: the plane of the circle (axes of its frame).
        phase: Angle :math:`\varphi_0` [rad] at t = 0, measured from the first axis.
        direction: +1 counter-clockwise, -1 clockwise (see above).
        moves_with_base: The circle rides on the base (``center`` in the base frame).

    Raises:
        ConfigError: a non-finite value, ``radius <= 0``, ``period <= 0``, unknown plane,
            direction other than +1 / -1.

    """

    center: tuple[float, float, float]
    radius: float
    period: float
    plane: str = "xy"
    phase: float = 0.0
    direction: int = 1
    moves_with_base: bool = True

    def __post_init__(self) -> None:
        try:
            center = tuple(self.center)
        except TypeError:
            center = (self.center,)
        if len(center) != 3:
            raise ConfigError(f"center must be (x, y, z) [m], got {self.center!r}")
        center = tuple(finite_number("center", c, "m") for c in center)
        radius = finite_number("radius", self.radius, "m")
        period = finite_number("period", self.period, "s")
        phase = finite_number("phase", self.phase, "rad")
        if radius <= 0:
            raise ConfigError(f"radius must be > 0 m, got {self.radius!r}")
        if period <= 0:
            raise ConfigError(f"period must be > 0 s, got {self.period!r}")
        check_str("plane", self.plane)
        check_bool("moves_with_base", self.moves_with_base)
        if self.plane not in _PLANES:
            raise ConfigError(f"unknown plane {self.plane!r}; valid planes: xy, xz, yz")
        if self.direction not in (1, -1) or isinstance(self.direction, bool):
            raise ConfigError(f"direction must be +1 or -1, got {self.direction!r}")
        object.__setattr__(self, "center", center)
        object.__setattr__(self, "radius", radius)
        object.__setattr__(self, "period", period)
        object.__setattr__(self, "phase", phase)
        object.__setattr__(self, "direction", int(self.direction))
        object.__setattr__(self, "moves_with_base", bool(self.moves_with_base))

    @property
    def angular_rate(self) -> float:
        r"""Signed angular rate :math:`\sigma\omega` [rad/s]."""
        return self.direction * 2.0 * math.pi / self.period

    def local(self, t) -> PathSample:
        """Evaluate the circle in its own frame (base or world), (N, 3) [m], at times t [s]."""
        t = as_times(t)
        w = self.angular_rate
        th = self.phase + w * t
        ia, ib = _PLANES[self.plane]
        ca, sa = self.radius * np.cos(th), self.radius * np.sin(th)
        p = np.tile(np.asarray(self.center), (t.size, 1))
        v = np.zeros_like(p)
        a = np.zeros_like(p)
        p[:, ia] += ca
        p[:, ib] += sa
        v[:, ia] = -w * sa
        v[:, ib] = w * ca
        a[:, ia] = -w * w * ca
        a[:, ib] = -w * w * sa
        return PathSample(p, v, a)

    def evaluate(self, t, base: PathSample | None = None) -> PathSample:
        """World target (N, 3) [m, m/s, m/s^2] at times t [s].

        Args:
            t: Times [s], (N,).
            base: Base pose (x, y, yaw) with derivatives, (N, 3); required when
                ``moves_with_base`` (see :func:`compose_with_base`), ignored otherwise.

        Raises:
            ConfigError: ``moves_with_base`` and no base sample, or a base of the wrong shape.

        """
        local = self.local(t)
        if not self.moves_with_base:
            return local
        if base is None:
            raise ConfigError(
                "this circle moves with the base (moves_with_base=True) but no base sample "
                "was given; pass the base path's evaluate(t) or set moves_with_base=False"
            )
        return compose_with_base(local, base)

    def describe(self) -> dict:
        """Plain data of this path (``kind`` = ``"circle"``)."""
        return {
            "kind": "circle",
            "center": list(self.center),
            "radius": self.radius,
            "period": self.period,
            "plane": self.plane,
            "phase": self.phase,
            "direction": self.direction,
            "moves_with_base": self.moves_with_base,
        }
