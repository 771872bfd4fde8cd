r"""Nonsingular terminal sliding mode (Feng, Yu and Man 2002): finite time on the surface.

With :math:`e = z - z_d`, the plant :math:`\ddot z = u + \delta` (:math:`\delta` the unknown
acceleration-level mismatch) and :math:`\operatorname{sig}^a(x) = |x|^a \operatorname{sign}(x)`,
for every coordinate the law acts on:

.. math::

    s &= e + \frac{1}{\beta}\operatorname{sig}^{\gamma}(\dot e), \qquad 1 < \gamma < 2 \\
    u &= \ddot z_d - \frac{\beta}{\gamma}\operatorname{sig}^{2-\gamma}(\dot e)
         - k\,\varphi(s / \Phi)

Feng, Yu and Man write :math:`\gamma = p/q` with odd integers :math:`1 < p/q < 2` so that
:math:`\dot e^{p/q}` is real; :math:`\operatorname{sig}` makes any real ratio valid.  Then

.. math:: \dot s = \frac{\gamma}{\beta}|\dot e|^{\gamma-1}\,(\delta - k\varphi(s/\Phi)),

no negative power of :math:`\dot e` appears (nonsingular, unlike the terminal surface
:math:`\dot e + \beta \operatorname{sig}^{q/p}(e)`), and :math:`s\dot s < 0` off
:math:`\dot e = 0` when :math:`k > |\delta|`.  The switching acts on :math:`\dot s` through
:math:`|\dot e|^{\gamma-1}`: off the surface at small rates, the reaching is fast only if
:math:`k` is comparable to :math:`(\beta/\gamma)|\dot e|^{2-\gamma}` (else :math:`\dot e`
creeps at :math:`(\gamma(k - |\delta|)/\beta)^{1/(2-\gamma)}`).  On :math:`s = 0`,
:math:`\dot e = -\operatorname{sig}^{1/\gamma}(\beta e)` and the error reaches zero in the
finite time

.. math:: t_s = \frac{|e(t_r)|^{1 - 1/\gamma}}{(1 - 1/\gamma)\,\beta^{1/\gamma}}
          = \frac{p}{(p - q)\,\beta^{q/p}}\,|e(t_r)|^{1 - q/p}.

The law has no state.

Units: :math:`\gamma` [-]; :math:`\beta` [(rad/s)^gamma / rad] (or with [m] on base x, y);
:math:`k` [rad/s^2] (or [m/s^2]); :math:`\Phi` [rad] (or [m]): here :math:`s` has the unit of
the error, not of its rate.

Reference: Y. Feng, X. Yu and Z. Man, "Non-singular terminal sliding mode control of rigid
manipulators", Automatica 38(12), 2002, pp. 2159-2167.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .._jit import njit
from ..errors import ConfigError
from .base import Law, clear_outputs
from .gains import BOUNDARY, SWITCHING_GAIN, LawGains
from .switching import phi

__all__ = ["TerminalSmc", "TerminalSmcGains"]


@dataclass(frozen=True)
class TerminalSmcGains(LawGains):
    """Gains of nonsingular terminal SMC (a number for every coordinate, or one per coordinate).

    Attributes:
        beta: Surface gain beta [(rad/s)^gamma / rad], > 0.
        gamma: Exponent p/q, 1 < gamma < 2 (Feng et al.'s p/q; 5/3 by default).
        k: Switching gain k [rad/s^2 or m/s^2], >= 0 (must exceed the mismatch ``|delta|``).
        boundary: Boundary Phi [rad or m], > 0.
        switching: One of ``sign``, ``sat``, ``tanh``, ``sigmoid``, ``arctan``.
    """

    beta: float | tuple[float, ...] = 50.0
    gamma: float | tuple[float, ...] = 5.0 / 3.0
    k: float | tuple[float, ...] = 10.0
    boundary: float | tuple[float, ...] = 0.001
    switching: str = "arctan"

    LIMITS: ClassVar = {
        "beta": ("beta", False),
        "gamma": ("gamma", False),
        "k": SWITCHING_GAIN,
        "boundary": BOUNDARY,
    }

    def check(self) -> None:
        """Refuse an exponent outside (1, 2).

        Raises:
            ConfigError: gamma <= 1 or gamma >= 2 (on any coordinate).
        """
        if not all(1.0 < g < 2.0 for g in np.atleast_1d(self.gamma)):
            raise ConfigError(f"gamma must be in (1, 2) (Feng et al.'s p/q), got {self.gamma!r}")


@njit
def _step(e, ed, zdd, P, X, h, cols, u, s):
    for n in range(e.shape[0]):
        clear_outputs(u, s, n)
        for c in cols:
            beta = P[n, 0, c]
            gamma = P[n, 1, c]
            edi = ed[n, c]
            a = abs(edi)
            sg = 1.0 if edi > 0.0 else (-1.0 if edi < 0.0 else 0.0)
            si = e[n, c] + sg * a**gamma / beta
            s[n, c] = si
            u[n, c] = (
                zdd[n, c]
                - (beta / gamma) * sg * a ** (2.0 - gamma)
                - P[n, 2, c] * phi(P[n, 4, c], si * P[n, 3, c])
            )


class TerminalSmc(Law):
    """Nonsingular terminal sliding mode (see module docs).

    Parameter rows: ``beta, gamma, k, 1/Phi, switching code``.  No state.
    """

    name = "terminal_smc"
    gains_type = TerminalSmcGains
    gain_keys = {
        "beta": "beta",
        "gamma": "gamma",
        "k": "k",
        "boundary": "boundary",
    }
    state_names = ()

    @classmethod
    def params(cls, gains: TerminalSmcGains, nv: int) -> np.ndarray:
        """Rows ``beta, gamma, k, 1/Phi, switching code`` (5, nv)."""
        return np.stack([*gains.rows(nv, "beta", "gamma", "k"), *gains.switching_rows(nv)])

    step = staticmethod(_step)
