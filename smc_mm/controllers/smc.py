r"""Sliding-mode control: the paper's law in standard form.

For every tracked coordinate :math:`i` (base x, y, yaw and each arm joint), with
:math:`e = z - z_d`:

.. math::

    s &= \dot e + \lambda e                                       \\
    u &= \ddot z_d - \lambda \dot e - k\, \varphi(s / \Phi)        \\
    \tau &= \hat M(q)\, \dot v(u) + \hat h(q, v)                   \quad\text{(Eq. 12)}

With a perfect model the closed loop is :math:`\dot s = -k \varphi(s/\Phi)`: :math:`s` reaches
the surface, then :math:`e \propto e^{-\lambda t}`.

Units: :math:`\lambda` [1/s]; :math:`k` [rad/s^2] (or [m/s^2] on base x, y); the boundary
:math:`\Phi` (the paper's "saturate") [rad/s] (or [m/s]).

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

import numpy as np

from ..errors import ArgumentTypeError
from ..laws.gains import per_coordinate
from ..laws.smc import SmcGains
from ..robot import RobotModel
from ..switching import scalar_form, switching_function
from .base import Controller

__all__ = ["SlidingModeController", "SmcGains"]


class SlidingModeController(Controller):
    """Sliding-mode tracking with a nominal-model feedback linearisation (see module docs).

    Args:
        model: The controller's nominal model.
        gains: :class:`SmcGains`.
    """

    name = "smc"

    def __init__(self, model: RobotModel, gains: SmcGains) -> None:
        super().__init__(model)
        if not isinstance(gains, SmcGains):
            raise ArgumentTypeError(f"gains must be SmcGains, got {type(gains).__name__}")
        n = model.nv
        self.gains = gains
        self.lam = per_coordinate(gains.lam, n, "lambda", positive=True)
        self.k = per_coordinate(gains.k, n, "k", positive=True, allow_zero=True)
        self.boundary = per_coordinate(gains.boundary, n, "boundary (Phi)", positive=True)
        self._inv_boundary = 1.0 / self.boundary
        self.phi = switching_function(gains.switching)
        # phi(x) = b f(a x): fold a into 1/Phi and b into k for the per-step loop.
        self._phi_scalar, a, b = scalar_form(gains.switching)
        self._lam = self.lam.tolist()
        self._k = (b * self.k).tolist()
        self._inv_boundary_l = (a * self._inv_boundary).tolist()

    def compute(self, q, v, z_ref, zd_ref, zdd_ref) -> np.ndarray:
        """Torque of the sliding-mode law at one state (see module docs)."""
        e, ed, zdd_ref = self.reference_errors(q, v, z_ref, zd_ref, zdd_ref)
        phi = self._phi_scalar
        lam, k, ib = self._lam, self._k, self._inv_boundary_l
        n = len(e)
        u = [0.0] * n
        s = [0.0] * n
        for i in self._active:
            li = lam[i]
            edi = ed[i]
            si = edi + li * e[i]
            s[i] = si
            u[i] = zdd_ref[i] - li * edi - k[i] * phi(si * ib[i])
        self.sliding = s
        return self.inverse_dynamics(q, v, u)

    def sliding_variables(self, e: np.ndarray, ed: np.ndarray) -> np.ndarray:
        """S = edot + lambda e for error histories (N, nv) (NaN where not defined by them)."""
        return self._mask_unsurfaced(ed + self.lam * e)

    def describe(self) -> dict:
        """Law name, gains (per coordinate) and switching function."""
        return {
            "law": self.name,
            "lambda": self.lam.tolist(),
            "k": self.k.tolist(),
            "boundary": self.boundary.tolist(),
            "switching": self.gains.switching,
            "nominal_model": self.model.describe(),
        }
