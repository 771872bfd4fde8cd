"""The control laws of the law engine, written once for single runs and batches.

See :mod:`smc_mm.laws.base` for the interface.  :data:`LAWS` maps each scenario name
(``[controller] law = ...``) to its :class:`~smc_mm.laws.base.Law`; a new law adds its line here.
"""

from __future__ import annotations

from .adaptive_smc import AdaptiveSmc, AdaptiveSmcGains
from .base import Law
from .computed_torque import ComputedTorque, PDGains
from .fuzzy_smc import FuzzySmc, FuzzySmcGains
from .integral_smc import IntegralSmc, IntegralSmcGains
from .smc import SlidingMode, SmcGains
from .super_twisting import SuperTwisting, SuperTwistingGains
from .terminal_smc import TerminalSmc, TerminalSmcGains

__all__ = [
    "LAWS",
    "AdaptiveSmc",
    "AdaptiveSmcGains",
    "ComputedTorque",
    "FuzzySmc",
    "FuzzySmcGains",
    "IntegralSmc",
    "IntegralSmcGains",
    "Law",
    "PDGains",
    "SlidingMode",
    "SmcGains",
    "SuperTwisting",
    "SuperTwistingGains",
    "TerminalSmc",
    "TerminalSmcGains",
    "law_of",
]

#: Every registered control law by scenario name (``[controller] law = ...``).
LAWS: dict[str, type[Law]] = {
    "adaptive_smc": AdaptiveSmc,
    "computed_torque": ComputedTorque,
    "fuzzy_smc": FuzzySmc,
    "integral_smc": IntegralSmc,
    "smc": SlidingMode,
    "super_twisting": SuperTwisting,
    "terminal_smc": TerminalSmc,
}


def law_of(name: str) -> type[Law]:
    """The registered law called ``name``.

    Raises:
        ConfigError: an unknown name (the message lists the registered ones).
    """
    from ..errors import ConfigError

    try:
        return LAWS[name]
    except (KeyError, TypeError):
        raise ConfigError(
            f"unknown control law {name!r}; valid: {', '.join(sorted(LAWS))}"
        ) from None
