"""The law engine: one compiled per-step path for single runs and batches.

- :mod:`.kernels`: the numba kernels (errors, tangent acceleration, clip, integration);
- :mod:`.layout`: the index table they read;
- :mod:`.rigid_body`: Featherstone's RNEA, ABA and CRBA as compiled kernels, one lane each;
- :mod:`.lane_block`, :mod:`.block_rnea`, :mod:`.block_inertia`, :mod:`.block_aba`: RNEA and
  ABA over a block of lanes (structure of arrays, vectorised over lanes; a lane's bits are
  the per-lane kernels');
- :mod:`.compiled_dynamics`: the nominal RNEA and plant ABA of every lane in one compiled call;
- :mod:`.dynamics`: which of the two runs a model, and Pinocchio's RNEA/ABA per model-variant
  group where the compiled kernels do not apply (another joint kind, the diff-drive plant);
- :mod:`.loop`: the lockstep loop (:func:`run`) that :func:`smc_mm.simulate` (N = 1) and
  :func:`smc_mm.simulate_batch` both call.
"""

from __future__ import annotations

from .loop import EngineRun, Lane, run

__all__ = ["EngineRun", "Lane", "run"]
