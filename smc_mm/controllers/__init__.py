"""Tracking controllers under one interface (:class:`Controller`).

- :class:`SlidingModeController`: the paper's sliding-mode law with a choice of switching function.
- :class:`ComputedTorqueController`: a computed-torque PD baseline.
- any other law of :data:`smc_mm.laws.LAWS` runs as a :class:`LawController`
  (:meth:`smc_mm.batch.BatchCase.controller` builds it).
"""

from __future__ import annotations

from .base import Controller, LawController
from .computed_torque import ComputedTorqueController, PDGains
from .smc import SlidingModeController, SmcGains

__all__ = [
    "ComputedTorqueController",
    "Controller",
    "LawController",
    "PDGains",
    "SlidingModeController",
    "SmcGains",
]
