r"""Kinematic base-tracking law: Kanayama et al. (1990), from a base path to unicycle commands.

A differential-drive base can only move along its heading, so it cannot follow a base path by
tracking (x, y, yaw) independently as the omni base does.  The law below turns the reference
posture :math:`(x_r, y_r, \theta_r)` with its forward speed :math:`v_r` and yaw rate
:math:`\omega_r`, and the MEASURED posture :math:`(x, y, \theta)`, into the commanded forward
speed and yaw rate of the unicycle point (the axle midpoint).  With the posture error in the
robot frame

.. math::
    \begin{bmatrix} e_x\\ e_y \end{bmatrix} = R(\theta)^T
        \begin{bmatrix} x_r - x\\ y_r - y \end{bmatrix}, \qquad
    e_\theta = \mathrm{wrap}(\theta_r - \theta),

the commands are (Kanayama, Kimura, Miyazaki, Noguchi, "A stable tracking control method for an
autonomous mobile robot", ICRA 1990, Eq. 8)

.. math::
    v_d &= v_r \cos e_\theta + K_x e_x, \\
    \omega_d &= \omega_r + v_r (K_y e_y + K_\theta \sin e_\theta).

:math:`V = (e_x^2 + e_y^2)/2 + (1 - \cos e_\theta)/K_y` is a Lyapunov function for
:math:`v_r > 0`; linearised at a constant :math:`v_r`, the lateral error obeys
:math:`\ddot e_y + v_r K_\theta \dot e_y + v_r^2 K_y e_y = 0` (critically damped for
:math:`K_\theta = 2\sqrt{K_y}`, the default).  The sliding surfaces of the wheels need the
commands' time derivatives; along the measured motion (forward speed :math:`v`, yaw rate
:math:`\omega`, no lateral slip) the errors evolve as

.. math::
    \dot e_x = \omega e_y - v + v_r \cos e_\theta, \quad
    \dot e_y = -\omega e_x + v_r \sin e_\theta, \quad
    \dot e_\theta = \omega_r - \omega,

so :math:`\dot v_d = \dot v_r \cos e_\theta - v_r \sin e_\theta\, \dot e_\theta + K_x \dot e_x`
and :math:`\dot\omega_d = \dot\omega_r + \dot v_r (K_y e_y + K_\theta \sin e_\theta)
+ v_r (K_y \dot e_y + K_\theta \cos e_\theta\, \dot e_\theta)`, exact.

The formula is written once, in :func:`kanayama_commands` (plain floats): the engine's compiled
kernels over lanes call it compiled (:mod:`smc_mm.engine.rolling_kernels`), and
:meth:`KanayamaLaw.commands` runs the same function as plain Python.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .._jit import njit
from ..errors import ConfigError

__all__ = ["KanayamaLaw", "kanayama_commands"]


@njit
def kanayama_commands(kx, ky, kt, x, y, c, s, v, w, xr, yr, cr, sr, vr, wr, vr_dot, wr_dot):
    """Kanayama's commands (v_d, w_d) and their time derivatives (module docs).

    Args are those of :meth:`KanayamaLaw.commands`, after the gains ``kx`` [1/s], ``ky``
    [1/m^2], ``kt`` [1/m].
    """
    dx, dy = xr - x, yr - y
    ex = c * dx + s * dy
    ey = -s * dx + c * dy
    # cos and sin of e_theta = theta_r - theta (only they enter the law: no wrapping needed)
    cet, set_ = cr * c + sr * s, sr * c - cr * s
    lat = ky * ey + kt * set_
    v_d = vr * cet + kx * ex
    w_d = wr + vr * lat
    ex_dot = w * ey - v + vr * cet
    ey_dot = -w * ex + vr * set_
    et_dot = wr - w
    v_d_dot = vr_dot * cet - vr * set_ * et_dot + kx * ex_dot
    w_d_dot = wr_dot + vr_dot * lat + vr * (ky * ey_dot + kt * cet * et_dot)
    return v_d, w_d, v_d_dot, w_d_dot


_COMMANDS = kanayama_commands.py_func  # the plain-Python run of the same function


@dataclass(frozen=True)
class KanayamaLaw:
    """Gains of Kanayama's posture-tracking law (see the module docs).

    Attributes:
        kx: Along-track gain K_x [1/s], > 0.
        ky: Cross-track gain K_y [1/m^2], > 0.
        ktheta: Heading gain K_theta [1/m], > 0.
    """

    kx: float = 5.0
    ky: float = 100.0
    ktheta: float = 20.0

    def __post_init__(self) -> None:
        for name, unit in (("kx", "1/s"), ("ky", "1/m^2"), ("ktheta", "1/m")):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ConfigError(f"tracking gain {name} must be a number [{unit}], got {value!r}")
            if not (math.isfinite(value) and value > 0):
                raise ConfigError(f"tracking gain {name} must be > 0 {unit}, got {value!r}")
            object.__setattr__(self, name, float(value))

    def commands(self, x, y, c, s, v, w, xr, yr, cr, sr, vr, wr, vr_dot, wr_dot):
        """Commanded forward speed, yaw rate and their time derivatives.

        Args:
            x: Measured x of the unicycle point [m].
            y: Measured y [m].
            c: Cosine of the measured heading theta.
            s: Sine of the measured heading.
            v: Measured forward speed [m/s].
            w: Measured yaw rate [rad/s].
            xr: Reference x [m].
            yr: Reference y [m].
            cr: Cosine of the reference heading.
            sr: Sine of the reference heading.
            vr: Reference forward speed [m/s].
            wr: Reference yaw rate [rad/s].
            vr_dot: Its rate of change [m/s^2].
            wr_dot: Reference yaw acceleration [rad/s^2].

        Returns:
            ``(v_d, w_d, v_d_dot, w_d_dot)`` [m/s, rad/s, m/s^2, rad/s^2].
        """
        return _COMMANDS(self.kx, self.ky, self.ktheta, x, y, c, s, v, w, xr, yr, cr, sr, vr, wr,
                         vr_dot, wr_dot)  # fmt: skip

    def describe(self) -> dict:
        """Plain data of the law."""
        return {"law": "kanayama", "kx": self.kx, "ky": self.ky, "ktheta": self.ktheta}
