r"""Super-twisting (Levant 1993), gains from a disturbance-derivative bound (Moreno-Osorio).

A continuous control that enforces a second-order sliding mode :math:`s = \dot s = 0` on the
linear surface.  With :math:`e = z - z_d` and the plant :math:`\ddot z = u + \delta`
(:math:`\delta` the unknown acceleration-level mismatch), for every coordinate the law acts on:

.. math::

    s &= \dot e + \lambda e                                                       \\
    u &= \ddot z_d - \lambda \dot e - k_1 |s|^{1/2}\operatorname{sign}(s) + w,
        \qquad \dot w = -k_2 \operatorname{sign}(s)                              \\
    k_1 &= \alpha \sqrt{L}, \qquad k_2 = m\,(1 + 2/\alpha^2)\,L

so that, with :math:`x_2 = w + \delta`,

.. math:: \dot s = -k_1|s|^{1/2}\operatorname{sign}(s) + x_2, \qquad
          \dot x_2 = -k_2\operatorname{sign}(s) + \dot\delta, \qquad |\dot\delta| \le L.

Moreno and Osorio's quadratic form in :math:`\zeta = (|s|^{1/2}\operatorname{sign}(s), x_2)`,

.. math:: V = 2k_2|s| + \tfrac12 x_2^2 + \tfrac12(k_1|s|^{1/2}\operatorname{sign}(s) - x_2)^2
          = \zeta^T P \zeta, \qquad P = \tfrac12\begin{pmatrix}4k_2 + k_1^2 & -k_1\\
          -k_1 & 2\end{pmatrix},

has :math:`\dot V = -|\zeta_1|^{-1}\zeta^T Q(\varrho)\zeta` with
:math:`\varrho = \dot\delta\operatorname{sign}(s) \in [-L, L]` and

.. math:: Q(\varrho) = \begin{pmatrix} k_1k_2 + k_1^3/2 + \varrho k_1 & -k_1^2/2 - \varrho\\
          -k_1^2/2 - \varrho & k_1/2\end{pmatrix},
          \quad \det Q = \tfrac{k_1^2}{2}(k_2 - \varrho) - \varrho^2,

positive definite for every :math:`|\varrho| \le L` iff :math:`k_2 > L + 2L^2/k_1^2`, i.e.
:math:`m > 1` above.  Then :math:`\dot V \le -c\,V^{1/2}` with

.. math:: c = \min_{\varrho = \pm L}\ \min_{\zeta \ne 0}
          \frac{\zeta^T Q(\varrho)\zeta}{|\zeta_1|\,(\zeta^T P \zeta)^{1/2}}
          \ \ge\ \frac{\lambda_{\min}(Q)}{\lambda_{\max}(P)^{1/2}} > 0

(:math:`\zeta^T Q \zeta` is affine in :math:`\varrho`, so the vertices suffice; the ratio is
homogeneous of degree 0, so the inner minimum is over directions), and
:math:`V(t)^{1/2} \le V(0)^{1/2} - c t/2`: :math:`s = \dot s = 0` is reached before
:math:`T = 2 V(0)^{1/2} / c`.  Below :math:`k_2 = L` no gain :math:`k_1` helps: a
disturbance with :math:`\dot\delta = L` drives :math:`x_2` away for ever.  The
defaults :math:`\alpha = 1.5`, :math:`m = 1.1` follow Levant's :math:`k_1 = 1.5\sqrt{C}`
and a 10 % margin.

Sampled with step :math:`h` (zero-order hold), super-twisting keeps :math:`|s| = O(h^2)` and
:math:`|\dot s| = O(h)` (Levant 1993), against :math:`|s| = O(h)` for first-order SMC.
The integral term :math:`w` is the controller state (``"w"``, per coordinate, zero at
:math:`t_0`), advanced by explicit Euler: :math:`w_{k+1} = w_k - h k_2 \operatorname{sign}(s_k)`.

Units: :math:`\lambda` [1/s]; :math:`L` [rad/s^3] (or [m/s^3] on base x, y); :math:`\alpha`,
:math:`m` [-]; :math:`k_1` [rad^(1/2)/s^(3/2)]; :math:`k_2` [rad/s^3]; :math:`w` [rad/s^2].

References: A. Levant, "Sliding order and sliding accuracy in sliding mode control", Int. J.
Control 58(6), 1993, pp. 1247-1263.  J. A. Moreno and M. Osorio, "Strict Lyapunov functions
for the super-twisting algorithm", IEEE Trans. Automatic Control 57(4), 2012, pp. 1035-1040.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .._jit import njit
from .base import Law, clear_outputs
from .gains import LAMBDA, LawGains

__all__ = ["SuperTwisting", "SuperTwistingGains", "super_twisting_gains"]


@dataclass(frozen=True)
class SuperTwistingGains(LawGains):
    """Gains of super-twisting (a number for every coordinate, or one per coordinate).

    Attributes:
        lam: Surface slope lambda [1/s], > 0.
        L: Bound on the mismatch's rate ``|d delta/dt|`` [rad/s^3 or m/s^3], > 0.
        alpha: k1 = alpha sqrt(L) [-], > 0.
        margin: k2 = margin (1 + 2/alpha^2) L [-], > 0; > 1 meets the Lyapunov condition.
    """

    lam: float | tuple[float, ...] = 50.0
    L: float | tuple[float, ...] = 100.0
    alpha: float | tuple[float, ...] = 1.5
    margin: float | tuple[float, ...] = 1.1

    LIMITS: ClassVar = {
        "lam": LAMBDA,
        "L": ("L", False),
        "alpha": ("alpha", False),
        "margin": ("margin", False),
    }


def super_twisting_gains(L: float, alpha: float = 1.5, margin: float = 1.1) -> tuple[float, float]:
    """``(k1, k2)`` = (alpha sqrt(L), margin (1 + 2/alpha^2) L) (see module docs)."""
    return alpha * math.sqrt(L), margin * (1.0 + 2.0 / alpha**2) * L


@njit
def _step(e, ed, zdd, P, X, h, cols, u, s):
    for n in range(e.shape[0]):
        clear_outputs(u, s, n)
        for c in cols:
            lam = P[n, 0, c]
            si = ed[n, c] + lam * e[n, c]
            s[n, c] = si
            sg = 1.0 if si > 0.0 else (-1.0 if si < 0.0 else 0.0)
            w = X[n, 0, c]
            u[n, c] = zdd[n, c] - lam * ed[n, c] - P[n, 1, c] * math.sqrt(abs(si)) * sg + w
            X[n, 0, c] = w - h * P[n, 2, c] * sg


class SuperTwisting(Law):
    """Super-twisting sliding mode (see module docs).

    Parameter rows: ``lambda, k1, k2``.  State: ``w``.
    """

    name = "super_twisting"
    gains_type = SuperTwistingGains
    gain_keys = {"lambda": "lam", "L": "L", "alpha": "alpha", "margin": "margin"}
    state_names = ("w",)

    @classmethod
    def params(cls, gains: SuperTwistingGains, nv: int) -> np.ndarray:
        """Rows ``lambda, k1, k2`` (3, nv)."""
        L, alpha, margin, lam = gains.rows(nv, "L", "alpha", "margin", "lam")
        return np.stack([lam, alpha * np.sqrt(L), margin * (1.0 + 2.0 / alpha**2) * L])

    step = staticmethod(_step)
