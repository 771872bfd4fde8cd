"""The control laws of the law engine, written once for single runs and batches.

See :mod:`smc_mm.laws.base` for the interface.  :data:`LAWS` maps each scenario name
(``[controller] law = ...``) to its :class:`~smc_mm.laws.base.Law`; a new law adds its line here.
"""

from __future__ import annotations

from .base import Law

__all__ = ["LAWS", "Law"]

LAWS: dict[str, type[Law]] = {}
