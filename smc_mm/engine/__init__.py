"""The law engine: one compiled per-step path for single runs and batches.

- :mod:`.kernels`: the numba kernels (errors, tangent acceleration, clip, integration);
- :mod:`.layout`: the index table they read;
- :mod:`.dynamics`: Pinocchio's RNEA/ABA per model-variant group;
- :mod:`.loop`: the lockstep loop (:func:`run`) that :func:`smc_mm.simulate` (N = 1) and
  :func:`smc_mm.simulate_batch` both call.
"""

from __future__ import annotations

from .loop import EngineRun, Lane, run

__all__ = ["EngineRun", "Lane", "run"]
