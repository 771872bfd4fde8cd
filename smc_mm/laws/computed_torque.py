r"""Computed-torque PD: the baseline.

.. math::

    u &= \ddot z_d - K_d \dot e - K_p e, \qquad e = z - z_d      \\
    \tau &= \hat M(q)\, \dot v(u) + \hat h(q, v)

With a perfect model each coordinate obeys :math:`\ddot e + K_d \dot e + K_p e = 0`;
:meth:`PDGains.critically_damped` picks :math:`K_p = \omega^2, K_d = 2\omega`.  The law has no
state and no sliding variable (``s`` is NaN).  Units: :math:`K_p` [1/s^2], :math:`K_d` [1/s].
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .._jit import njit
from .._validate import check_number
from ..engine.kernels import ED, ZDD, E, S, U, tangent
from ..errors import ConfigError
from .base import Law, clear_outputs
from .gains import LawGains

__all__ = ["ComputedTorque", "PDGains"]


@dataclass(frozen=True)
class PDGains(LawGains):
    """Proportional and derivative gains (a number, or one per coordinate).

    Attributes:
        kp: K_p [1/s^2], > 0.
        kd: K_d [1/s], >= 0.
    """

    kp: float | tuple[float, ...] = 400.0
    kd: float | tuple[float, ...] = 40.0

    LIMITS: ClassVar = {"kp": ("kp", False), "kd": ("kd", True)}

    @classmethod
    def critically_damped(cls, omega: float) -> PDGains:
        """K_p = omega^2, K_d = 2 omega for a natural frequency omega [rad/s] > 0."""
        omega = check_number("omega", omega, unit="rad/s")
        if not omega > 0:
            raise ConfigError(f"omega must be > 0 rad/s, got {omega!r}")
        return cls(omega * omega, 2.0 * omega)


@njit
def _step(e, ed, zdd, P, X, h, cols, u, s):  # noqa: ARG001 (X, h: the law has no state)
    """Kernel: u = zdd - kd ed - kp e on the coordinates ``cols``; s = NaN."""
    for n in range(e.shape[0]):
        clear_outputs(u, s, n)
        for c in range(cols.shape[0]):
            i = cols[c]
            u[n, i] = zdd[n, i] - P[n, 1, i] * ed[n, i] - P[n, 0, i] * e[n, i]


@njit
def _control(W, P, X, h, cols, Qm, lay):
    """The law and the tangent acceleration in one call (see :attr:`smc_mm.laws.Law.control`)."""
    _step(W[E], W[ED], W[ZDD], P, X, h, cols, W[U], W[S])
    tangent(Qm, W, lay)


class ComputedTorque(Law):
    """Computed torque with PD feedback (see module docs). Parameter rows: 0 K_p, 1 K_d."""

    name = "computed_torque"
    gains_type = PDGains
    gain_keys = {"kp": "kp", "kd": "kd"}
    state_names = ()

    @classmethod
    def params(cls, gains: PDGains, nv: int) -> np.ndarray:
        """Rows K_p, K_d, each (nv,)."""
        return np.stack(gains.rows(nv, "kp", "kd"))

    step = staticmethod(_step)
    control = staticmethod(_control)
