r"""Computed-torque PD baseline.

.. math::

    u &= \ddot z_d - K_d \dot e - K_p e, \qquad e = z - z_d      \\
    \tau &= \hat M(q)\, \dot v(u) + \hat h(q, v)

With a perfect model each coordinate obeys :math:`\ddot e + K_d \dot e + K_p e = 0`;
:meth:`PDGains.critically_damped` picks :math:`K_p = \omega^2, K_d = 2\omega`.
Units: :math:`K_p` [1/s^2], :math:`K_d` [1/s].
"""

from __future__ import annotations

import numpy as np

from ..errors import ArgumentTypeError
from ..laws.computed_torque import PDGains
from ..laws.gains import per_coordinate
from ..robot import RobotModel
from .base import Controller

__all__ = ["ComputedTorqueController", "PDGains"]


class ComputedTorqueController(Controller):
    """Computed torque with PD feedback (see module docs)."""

    name = "computed_torque"

    def __init__(self, model: RobotModel, gains: PDGains) -> None:
        super().__init__(model)
        if not isinstance(gains, PDGains):
            raise ArgumentTypeError(f"gains must be PDGains, got {type(gains).__name__}")
        n = model.nv
        self.gains = gains
        self.kp = per_coordinate(gains.kp, n, "kp", positive=True)
        self.kd = per_coordinate(gains.kd, n, "kd", positive=True, allow_zero=True)
        self._kp = self.kp.tolist()
        self._kd = self.kd.tolist()

    def compute(self, q, v, z_ref, zd_ref, zdd_ref) -> np.ndarray:
        """Computed-torque PD law at one state."""
        e, ed, zdd_ref = self.reference_errors(q, v, z_ref, zd_ref, zdd_ref)
        u = [dd - kd * b - kp * a for dd, a, b, kp, kd in zip(zdd_ref, e, ed, self._kp, self._kd)]
        return self.inverse_dynamics(q, v, u)

    def describe(self) -> dict:
        """Law name and gains."""
        return {
            "law": self.name,
            "kp": self.kp.tolist(),
            "kd": self.kd.tolist(),
            "nominal_model": self.model.describe(),
        }
