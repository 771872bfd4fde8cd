r"""Sliding-mode control: the paper's law (:mod:`smc_mm.laws.smc`) as a :class:`Controller`.

.. math::

    s = \dot e + \lambda e, \qquad u = \ddot z_d - \lambda \dot e - k\, \varphi(s / \Phi),
    \qquad \tau = \hat M(q)\, \dot v(u) + \hat h(q, v) \quad\text{(Eq. 12)}

The formulas, units and the paper's slips are documented once, in :mod:`smc_mm.laws.smc`.
"""

from __future__ import annotations

import numpy as np

from ..laws.smc import SlidingMode, SmcGains
from ..robot import RobotModel
from ..switching import switching_function
from .base import LawController

__all__ = ["SlidingModeController", "SmcGains"]


class SlidingModeController(LawController):
    """Sliding-mode tracking with a nominal-model feedback linearisation.

    Args:
        model: The controller's nominal model.
        gains: :class:`~smc_mm.laws.smc.SmcGains`.

    Attributes:
        lam, k, boundary: The gains per coordinate (nv,).
        phi: The switching function (numpy).
    """

    name = "smc"
    law = SlidingMode

    def __init__(self, model: RobotModel, gains: SmcGains) -> None:
        super().__init__(model, gains)
        self.lam = self.params[0].copy()
        self.k = self.params[1].copy()
        self.boundary = 1.0 / self.params[2]
        self.phi = switching_function(gains.switching)

    def sliding_variables(self, e: np.ndarray, ed: np.ndarray) -> np.ndarray:
        """S = edot + lambda e for error histories (N, nv) (NaN where not defined by them)."""
        return self._mask_unsurfaced(ed + self.lam * e)
