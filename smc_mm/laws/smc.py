r"""Classic sliding-mode control: the paper's law in standard form, every switching function.

For every coordinate :math:`i` the law acts on (base x, y, yaw and each arm joint; a
differential drive's wheels and arm joints), with :math:`e = z - z_d`:

.. math::

    s &= \dot e + \lambda e                                       \\
    u &= \ddot z_d - \lambda \dot e - k\, \varphi(s / \Phi)        \\
    \tau &= \hat M(q)\, \dot v(u) + \hat h(q, v)                   \quad\text{(Eq. 12)}

With a perfect model the closed loop is :math:`\dot s = -k \varphi(s/\Phi)`: :math:`s` reaches
the surface, then :math:`e \propto e^{-\lambda t}`.  The law has no state.

Units: :math:`\lambda` [1/s]; :math:`k` [rad/s^2] (or [m/s^2] on base x, y); the boundary
:math:`\Phi` (the paper's "saturate") [rad/s] (or [m/s]).

Switching functions :math:`\varphi` (:mod:`smc_mm.laws.switching`, compiled; the numpy
reference is :mod:`smc_mm.switching`): ``sign``, ``sat``, ``tanh``, ``sigmoid``
(:math:`\tanh(x/2)`) and ``arctan`` (:math:`(2/\pi)\arctan x`, the paper's).

Deviations from the paper's printed equations (its slips, see robot_spec.md):

- Eq. 21 prints :math:`s = \dot e - \lambda e`; on that surface the error *grows* like
  :math:`e^{\lambda t}` and every case diverges.  Eq. 16 (:math:`\dot e + k e`) and Eq. 22's
  :math:`-\lambda \dot e` term agree with :math:`s = \dot e + \lambda e`, used here.
- Eq. 22 omits the desired-acceleration feed-forward :math:`\ddot z_d` and the :math:`2/\pi`
  that normalises arctan to :math:`[-1, 1]`; both are included here.
- For Figs. 11-13 the text says (k = 50, lambda = 100), the captions (lambda = 50, k = 100);
  smc_mm follows the captions.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .._jit import njit
from ..engine.kernels import ED, ZDD, E, S, U, tangent
from .base import Law, clear_outputs
from .gains import BOUNDARY, LAMBDA, SWITCHING_GAIN, LawGains
from .switching import phi

__all__ = ["SlidingMode", "SmcGains"]


@dataclass(frozen=True)
class SmcGains(LawGains):
    """Gains of the sliding-mode law (a number applies to every coordinate, or one per coordinate).

    Attributes:
        lam: Surface slope lambda [1/s], > 0.
        k: Switching gain k [rad/s^2 or m/s^2], >= 0.
        boundary: Boundary Phi [rad/s or m/s], > 0 (scales s inside the switching function).
        switching: One of ``sign``, ``sat``, ``tanh``, ``sigmoid``, ``arctan``.
    """

    lam: float | tuple[float, ...] = 50.0
    k: float | tuple[float, ...] = 10.0
    boundary: float | tuple[float, ...] = 0.05
    switching: str = "arctan"

    LIMITS: ClassVar = {"lam": LAMBDA, "k": SWITCHING_GAIN, "boundary": BOUNDARY}


@njit
def _step(e, ed, zdd, P, X, h, cols, u, s):  # noqa: ARG001 (X, h: the law has no state)
    """Kernel: u = zdd - lam ed - k phi(s / Phi), s = ed + lam e on the coordinates ``cols``."""
    for n in range(e.shape[0]):
        clear_outputs(u, s, n)
        for c in range(cols.shape[0]):
            i = cols[c]
            lam = P[n, 0, i]
            edi = ed[n, i]
            si = edi + lam * e[n, i]
            s[n, i] = si
            u[n, i] = zdd[n, i] - lam * edi - P[n, 1, i] * phi(P[n, 3, i], si * P[n, 2, i])


@njit
def _control(W, P, X, h, cols, Qm, lay):
    """The law and the tangent acceleration in one call (see :attr:`smc_mm.laws.Law.control`)."""
    _step(W[E], W[ED], W[ZDD], P, X, h, cols, W[U], W[S])
    tangent(Qm, W, lay)


class SlidingMode(Law):
    """Classic first-order sliding mode (see module docs).

    Parameter rows (by coordinate): 0 lambda, 1 k, 2 1 / Phi, 3 the switching code
    (:func:`smc_mm.laws.switching.switching_code`).
    """

    name = "smc"
    gains_type = SmcGains
    gain_keys = {"lambda": "lam", "k": "k", "boundary": "boundary"}
    state_names = ()

    @classmethod
    def params(cls, gains: SmcGains, nv: int) -> np.ndarray:
        """Rows lambda, k, 1 / Phi, code (see class docs), each (nv,)."""
        return np.stack([*gains.rows(nv, "lam", "k"), *gains.switching_rows(nv)])

    step = staticmethod(_step)
    control = staticmethod(_control)
