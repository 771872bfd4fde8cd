r"""Integral sliding mode (Utkin and Shi 1996): no reaching phase from the initial offset.

A nominal controller fixes the closed loop the error should follow; the integral sliding
variable measures how far the error has left it, and is zero at :math:`t_0` by construction.
For every coordinate :math:`i` the law acts on, with :math:`e = z - z_d` and the plant
:math:`\ddot z = u + \delta` (:math:`\delta` the unknown acceleration-level mismatch:
model errors, payload, disturbances):

.. math::

    u_0 &= \ddot z_d - k_p e - k_d \dot e
        \quad\text{(nominal: } \ddot e + k_d \dot e + k_p e = 0\text{)}          \\
    s &= \dot e + w, \qquad \dot w = k_p e + k_d \dot e, \qquad w(t_0) = -\dot e(t_0) \\
    u &= u_0 - k\,\varphi(s / \Phi)

so that :math:`s(t_0) = 0` and :math:`\dot s = \ddot e + k_p e + k_d \dot e = \delta -
k\varphi(s/\Phi)`.  With :math:`|\delta| < k` (and :math:`\varphi = \operatorname{sign}`) the
state stays on :math:`s = 0` from :math:`t_0` on: the equivalent control cancels
:math:`\delta` and the error obeys the nominal :math:`\ddot e + k_d \dot e + k_p e = 0` from
the first instant (Utkin and Shi's "no reaching phase").  This is Utkin and Shi's
:math:`s = G x - G x(t_0) - \int G(f + B u_0)\,dt` with :math:`x = (e, \dot e)`,
:math:`G = (0, 1)`, :math:`GB = 1`.

The integral term :math:`w` is the controller state (``"w"``, per coordinate), advanced by
explicit Euler on the control grid: :math:`w_{k+1} = w_k + h (k_p e_k + k_d \dot e_k)`.

Units: :math:`k_p` [1/s^2], :math:`k_d` [1/s], :math:`k` [rad/s^2] (or [m/s^2] on base x, y),
:math:`\Phi` [rad/s] (or [m/s]), :math:`w` [rad/s] (or [m/s]).

Reference: V. I. Utkin and J. Shi, "Integral sliding mode in systems operating under
uncertainty conditions", Proc. 35th IEEE CDC, 1996, pp. 4591-4596.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .._jit import njit
from .base import Law, clear_outputs
from .gains import BOUNDARY, SWITCHING_GAIN, LawGains
from .switching import phi

__all__ = ["IntegralSmc", "IntegralSmcGains"]


@dataclass(frozen=True)
class IntegralSmcGains(LawGains):
    """Gains of integral SMC (a number applies to every coordinate, or one per coordinate).

    Attributes:
        kp: Nominal stiffness k_p [1/s^2], > 0.
        kd: Nominal damping k_d [1/s], > 0.
        k: Switching gain k [rad/s^2 or m/s^2], >= 0 (must exceed the mismatch ``|delta|``).
        boundary: Boundary Phi [rad/s or m/s], > 0.
        switching: One of ``sign``, ``sat``, ``tanh``, ``sigmoid``, ``arctan``.
    """

    kp: float | tuple[float, ...] = 400.0
    kd: float | tuple[float, ...] = 40.0
    k: float | tuple[float, ...] = 10.0
    boundary: float | tuple[float, ...] = 0.05
    switching: str = "arctan"

    LIMITS: ClassVar = {
        "kp": ("kp", False),
        "kd": ("kd", False),
        "k": SWITCHING_GAIN,
        "boundary": BOUNDARY,
    }


@njit
def _step(e, ed, zdd, P, X, h, cols, u, s):
    for n in range(e.shape[0]):
        clear_outputs(u, s, n)
        for c in cols:
            kp = P[n, 0, c]
            kd = P[n, 1, c]
            w = X[n, 0, c]
            si = ed[n, c] + w
            s[n, c] = si
            u[n, c] = (
                zdd[n, c]
                - kp * e[n, c]
                - kd * ed[n, c]
                - P[n, 2, c] * phi(P[n, 4, c], si * P[n, 3, c])
            )
            X[n, 0, c] = w + h * (kp * e[n, c] + kd * ed[n, c])


class IntegralSmc(Law):
    """Integral sliding mode (see module docs).

    Parameter rows: ``kp, kd, k, 1/Phi, switching code``.  State: ``w``.
    """

    name = "integral_smc"
    gains_type = IntegralSmcGains
    gain_keys = {"kp": "kp", "kd": "kd", "k": "k", "boundary": "boundary"}
    state_names = ("w",)

    @classmethod
    def params(cls, gains: IntegralSmcGains, nv: int) -> np.ndarray:
        """Rows ``kp, kd, k, 1/Phi, switching code`` (5, nv)."""
        return np.stack([*gains.rows(nv, "kp", "kd", "k"), *gains.switching_rows(nv)])

    @classmethod
    def initial_state(cls, P: np.ndarray, e0: np.ndarray, ed0: np.ndarray) -> np.ndarray:
        r""":math:`w(t_0) = -\dot e(t_0)`, so that :math:`s(t_0) = 0` (N, 1, nv)."""
        return np.ascontiguousarray(-np.asarray(ed0, dtype=float)[:, None, :])

    step = staticmethod(_step)
