r"""Adaptive-gain sliding mode (Huang, Kuo and Chang 2008; bounded form of Plestan et al. 2010).

The switching gain is not fixed in advance: it grows while the state is off the surface and
shrinks back while it is on it, so it settles near the size of the mismatch it must reject.
With :math:`e = z - z_d` and the plant :math:`\ddot z = u + \delta` (:math:`\delta` the
unknown acceleration-level mismatch), for every coordinate the law acts on:

.. math::

    s &= \dot e + \lambda e, \qquad
    u = \ddot z_d - \lambda \dot e - \hat k\,\varphi(s / \Phi)                     \\
    \dot{\hat k} &= \begin{cases}
        \gamma |s| & |s| > \varepsilon \quad\text{(off the surface: grow)} \\
        -\gamma |s| - \sigma(\hat k - k_{\min}) & |s| \le \varepsilon
            \quad\text{(on it: shrink, with leakage } \sigma\text{)}
    \end{cases}                                                                     \\
    \hat k &\in [k_{\min}, k_{\max}] \quad\text{(clipped after each step)},
    \qquad \hat k(t_0) = k_0

- :math:`\varepsilon = 0`, :math:`\sigma = 0` is Huang, Kuo and Chang's law
  :math:`\dot{\hat k} = \gamma|s|` (the gain only grows; with sampling, :math:`|s|` never
  vanishes and the gain drifts upwards).
- :math:`\varepsilon > 0`, :math:`\sigma = 0` is Plestan et al.'s
  :math:`\dot{\hat k} = \gamma|s|\operatorname{sign}(|s| - \varepsilon)`, with their lower
  bound :math:`\mu` as the clip at :math:`k_{\min}`.
- :math:`\sigma > 0` adds a leakage that also shrinks the gain in ideal sliding
  (:math:`s \equiv 0`, where Plestan's term vanishes).

Bounds: :math:`k_{\min} \le \hat k \le k_{\max}` always (the clip).  Under a constant matched
:math:`\delta = d` with :math:`k_{\min} < |d| < k_{\max}` and :math:`\varphi = \operatorname{sign}`,
the gain settles into a cycle around :math:`|d|`: inside the band it falls below :math:`|d|`
by at most :math:`m`, outside it :math:`(\hat k - |d|)^2 + \gamma s^2` is conserved, so
(continuous time)

.. math:: |\hat k - |d|| \le m = (\gamma\varepsilon + r)\sqrt{2\varepsilon / r},
          \qquad r = \sigma(|d| - k_{\min}), \qquad
          |s| \le \sqrt{\varepsilon^2 + m^2/\gamma}.

Sampling with step :math:`h` adds :math:`O(h)` to both.  The gain :math:`\hat k` is the
controller state (``"k"``, per coordinate), advanced by explicit Euler then clipped.

Units: :math:`\lambda` [1/s]; :math:`\hat k, k_0, k_{\min}, k_{\max}` [rad/s^2] (or [m/s^2]
on base x, y); :math:`\gamma` [1/s^2]; :math:`\varepsilon`, :math:`\Phi` [rad/s] (or [m/s]);
:math:`\sigma` [1/s].

References: Y.-J. Huang, T.-C. Kuo and S.-H. Chang, "Adaptive sliding-mode control for
nonlinear systems with uncertain parameters", IEEE Trans. Systems, Man, and Cybernetics B
38(2), 2008, pp. 534-539.  F. Plestan, Y. Shtessel, V. Bregeault and A. Poznyak, "New
methodologies for adaptive sliding mode control", Int. J. Control 83(9), 2010, pp. 1907-1919.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .._jit import njit
from ..errors import ConfigError
from .base import Law, clear_outputs
from .gains import BOUNDARY, LAMBDA, LawGains
from .switching import phi

__all__ = ["AdaptiveSmc", "AdaptiveSmcGains"]


@dataclass(frozen=True)
class AdaptiveSmcGains(LawGains):
    """Gains of adaptive-gain SMC (a number for every coordinate, or one per coordinate).

    Attributes:
        lam: Surface slope lambda [1/s], > 0.
        gamma: Adaptation rate gamma [1/s^2], > 0.
        eps: Band epsilon [rad/s or m/s] inside which the gain shrinks, >= 0.
        leak: Leakage sigma [1/s], >= 0.
        k0: Initial gain [rad/s^2 or m/s^2], in [k_min, k_max].
        k_min: Lower bound of the gain [rad/s^2 or m/s^2], >= 0.
        k_max: Upper bound of the gain [rad/s^2 or m/s^2], > 0.
        boundary: Boundary Phi [rad/s or m/s], > 0.
        switching: One of ``sign``, ``sat``, ``tanh``, ``sigmoid``, ``arctan``.
    """

    lam: float | tuple[float, ...] = 50.0
    gamma: float | tuple[float, ...] = 2000.0
    eps: float | tuple[float, ...] = 0.05
    leak: float | tuple[float, ...] = 5.0
    k0: float | tuple[float, ...] = 1.0
    k_min: float | tuple[float, ...] = 0.1
    k_max: float | tuple[float, ...] = 200.0
    boundary: float | tuple[float, ...] = 0.01
    switching: str = "arctan"

    LIMITS: ClassVar = {
        "lam": LAMBDA,
        "gamma": ("gamma", False),
        "eps": ("eps", True),
        "leak": ("leak", True),
        "k0": ("k0", True),
        "k_min": ("k_min", True),
        "k_max": ("k_max", False),
        "boundary": BOUNDARY,
    }

    def check(self, lo=None, k0=None, hi=None) -> None:
        """Refuse ``k0`` outside ``[k_min, k_max]`` (the gains, or these per-coordinate arrays).

        Raises:
            ConfigError: ``k_min > k0`` or ``k0 > k_max`` on some coordinate.
        """
        if lo is None:
            try:
                lo, k0, hi = np.broadcast_arrays(self.k_min, self.k0, self.k_max)
            except ValueError:
                return  # lengths differ: Law.params refuses them against the robot's nv
        if np.any(lo > k0) or np.any(k0 > hi):
            raise ConfigError(
                f"adaptive gains need k_min <= k0 <= k_max, got k_min={self.k_min!r}, "
                f"k0={self.k0!r}, k_max={self.k_max!r}"
            )


@njit
def _step(e, ed, zdd, P, X, h, cols, u, s):
    for n in range(e.shape[0]):
        clear_outputs(u, s, n)
        for c in cols:
            lam = P[n, 0, c]
            si = ed[n, c] + lam * e[n, c]
            s[n, c] = si
            k = X[n, 0, c]
            u[n, c] = zdd[n, c] - lam * ed[n, c] - k * phi(P[n, 8, c], si * P[n, 7, c])
            a = abs(si)
            if a > P[n, 2, c]:
                kdot = P[n, 1, c] * a
            else:
                kdot = -P[n, 1, c] * a - P[n, 3, c] * (k - P[n, 5, c])
            k = k + h * kdot
            X[n, 0, c] = P[n, 5, c] if k < P[n, 5, c] else (P[n, 6, c] if k > P[n, 6, c] else k)


class AdaptiveSmc(Law):
    """Adaptive-gain sliding mode (see module docs).

    Parameter rows: ``lambda, gamma, eps, leak, k0, k_min, k_max, 1/Phi, switching code``.
    State: ``k``.
    """

    name = "adaptive_smc"
    gains_type = AdaptiveSmcGains
    gain_keys = {
        "lambda": "lam",
        "gamma": "gamma",
        "eps": "eps",
        "leak": "leak",
        "k0": "k0",
        "k_min": "k_min",
        "k_max": "k_max",
        "boundary": "boundary",
    }
    state_names = ("k",)

    @classmethod
    def params(cls, gains: AdaptiveSmcGains, nv: int) -> np.ndarray:
        """Rows ``lambda, gamma, eps, leak, k0, k_min, k_max, 1/Phi, switching code`` (9, nv).

        Raises:
            ConfigError: a gain of the wrong length, or k0 outside [k_min, k_max].
        """
        k0, lo, hi = gains.rows(nv, "k0", "k_min", "k_max")
        gains.check(lo, k0, hi)
        rows = gains.rows(nv, "lam", "gamma", "eps", "leak")
        return np.stack([*rows, k0, lo, hi, *gains.switching_rows(nv)])

    @classmethod
    def initial_state(cls, P: np.ndarray, e0: np.ndarray, ed0: np.ndarray) -> np.ndarray:
        r""":math:`\hat k(t_0) = k_0` (N, 1, nv)."""
        return np.ascontiguousarray(P[:, 4:5, :].copy())

    step = staticmethod(_step)
