r"""Computed-torque PD baseline.

.. math::

    u &= \ddot z_d - K_d \dot e - K_p e, \qquad e = z - z_d      \\
    \tau &= \hat M(q)\, \dot v(u) + \hat h(q, v)

With a perfect model each coordinate obeys :math:`\ddot e + K_d \dot e + K_p e = 0`;
:meth:`PDGains.critically_damped` picks :math:`K_p = \omega^2, K_d = 2\omega`.
Units: :math:`K_p` [1/s^2], :math:`K_d` [1/s].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import check_number
from ..errors import ArgumentTypeError, ConfigError
from ..robot import RobotModel
from ._gains import check_gain, per_coordinate
from .base import Controller

__all__ = ["ComputedTorqueController", "PDGains"]


@dataclass(frozen=True)
class PDGains:
    """Proportional and derivative gains (a number, or one per coordinate).

    Attributes:
        kp: K_p [1/s^2], > 0.
        kd: K_d [1/s], >= 0.
    """

    kp: float | tuple[float, ...] = 400.0
    kd: float | tuple[float, ...] = 40.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "kp", check_gain("kp", self.kp, allow_zero=False))
        object.__setattr__(self, "kd", check_gain("kd", self.kd, allow_zero=True))

    @classmethod
    def critically_damped(cls, omega: float) -> PDGains:
        """K_p = omega^2, K_d = 2 omega for a natural frequency omega [rad/s] > 0."""
        omega = check_number("omega", omega, unit="rad/s")
        if not omega > 0:
            raise ConfigError(f"omega must be > 0 rad/s, got {omega!r}")
        return cls(omega * omega, 2.0 * omega)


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
