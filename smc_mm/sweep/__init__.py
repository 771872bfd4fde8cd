"""Sweeps: many cases of one scenario, run in chunks that survive interruption.

- :mod:`.cases`: a ``[sweep]`` spec -> the deterministic case list, case ids, batch cases;
- :mod:`.engine`: a chunk of cases -> one flat record per case (parameters and metrics);
- :mod:`.store`: the chunked, resumable store and the spec hash, with :mod:`.verify` (what a
  chunk must hold) and :mod:`.lock` (the work folder's owner lock);
- :mod:`.executors`: embedded, local worker processes, Dask distributed; :mod:`.lifeline`
  ends a worker when its sweep ends;
- :mod:`.progress`: a tqdm bar on a terminal, plain lines otherwise;
- :mod:`.summary`: the results table and ``summary.json``;
- :mod:`.results`: :func:`load` reads a finished sweep's table back as a DataFrame;
- :mod:`.run`: ``smc-mm sweep`` end to end;  :mod:`.payload`: ``smc-mm payload``.
"""

from __future__ import annotations

from .cases import SweepCase, case_id, case_index, sweep_cases
from .engine import SweepContext, run_chunk
from .results import load
from .run import run_sweep

__all__ = [
    "SweepCase",
    "SweepContext",
    "case_id",
    "case_index",
    "load",
    "run_chunk",
    "run_sweep",
    "sweep_cases",
]
