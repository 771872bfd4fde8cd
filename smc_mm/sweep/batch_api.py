"""The batched engine a sweep calls: :func:`smc_mm.batch.simulate_batch` and its ``BatchCase``.

One seam, so the sweep package names the engine in one place.  A case re-run alone through
it reproduces its batched result bit for bit (no operation mixes cases, see
:mod:`smc_mm.batch`), which ``smc-mm sweep --case`` relies on.
"""

from __future__ import annotations

from ..batch import BatchCase, simulate_batch

__all__ = ["BatchCase", "simulate_batch"]
