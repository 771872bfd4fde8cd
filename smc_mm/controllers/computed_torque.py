r"""Computed-torque PD (:mod:`smc_mm.laws.computed_torque`) as a :class:`Controller`.

.. math:: u = \ddot z_d - K_d \dot e - K_p e, \qquad \tau = \hat M(q)\, \dot v(u) + \hat h(q, v)
"""

from __future__ import annotations

from ..laws.computed_torque import ComputedTorque, PDGains
from ..robot import RobotModel
from .base import LawController

__all__ = ["ComputedTorqueController", "PDGains"]


class ComputedTorqueController(LawController):
    """Computed torque with PD feedback.

    Attributes:
        kp, kd: The gains per coordinate (nv,).
    """

    name = "computed_torque"
    law = ComputedTorque

    def __init__(self, model: RobotModel, gains: PDGains) -> None:
        super().__init__(model, gains)
        self.kp = self.params[0].copy()
        self.kd = self.params[1].copy()
