"""Tracking controllers under one interface (:class:`Controller`).

- :class:`SlidingModeController`: the paper's sliding-mode law with a choice of switching function.
- :class:`ComputedTorqueController`: a computed-torque PD baseline.
- :func:`law_controller`: any law of :data:`smc_mm.laws.LAWS` (the sliding-mode family).
"""

from __future__ import annotations

from .base import Controller, LawController
from .computed_torque import ComputedTorqueController, PDGains
from .family import controller_class, law_controller
from .smc import SlidingModeController, SmcGains

__all__ = [
    "ComputedTorqueController",
    "Controller",
    "LawController",
    "PDGains",
    "SlidingModeController",
    "SmcGains",
    "controller_class",
    "law_controller",
]
