"""A :class:`~smc_mm.controllers.Controller` for any law of :data:`smc_mm.laws.LAWS`.

``smc`` and ``computed_torque`` have their own classes (with the sliding variables and gains
by coordinate as attributes); every other law runs as a plain :class:`LawController` whose
state (integral terms, adaptive gains, fuzzy weights) lives in the engine.
"""

from __future__ import annotations

from functools import cache

from ..laws import law_of
from ..robot import RobotModel
from .base import LawController
from .computed_torque import ComputedTorqueController
from .smc import SlidingModeController

__all__ = ["controller_class", "law_controller"]

_OWN = {"smc": SlidingModeController, "computed_torque": ComputedTorqueController}


@cache
def controller_class(name: str) -> type[LawController]:
    """The controller class of the law called ``name``.

    Raises:
        ConfigError: an unknown law (the message lists the registered ones).
    """
    if name in _OWN:
        return _OWN[name]
    law = law_of(name)
    return type(f"{law.__name__}Controller", (LawController,), {"law": law, "name": law.name})


def law_controller(name: str, model: RobotModel, gains) -> LawController:
    """The controller running law ``name`` with ``gains`` on the nominal ``model``."""
    return controller_class(name)(model, gains)
