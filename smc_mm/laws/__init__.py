"""The control laws of the law engine, written once for single runs and batches.

See :mod:`smc_mm.laws.base` for the interface.  :data:`LAWS` maps each scenario name
(``[controller] law = ...``) to its :class:`~smc_mm.laws.base.Law`; a new law adds its line here.
"""

from __future__ import annotations

from .base import Law
from .computed_torque import ComputedTorque, PDGains
from .smc import SlidingMode, SmcGains

__all__ = ["LAWS", "ComputedTorque", "Law", "PDGains", "SlidingMode", "SmcGains", "law_of"]

LAWS: dict[str, type[Law]] = {
    "computed_torque": ComputedTorque,
    "smc": SlidingMode,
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
