"""``smc-mm compare``: a league of controllers on one robot under the same uncertainty draws.

- :mod:`.stats`: per-draw scalar metrics, bootstrap and Wilson intervals, league rows;
- :mod:`.run`: each controller as a sweep of the scenario (the sweep engine runs them),
  the optional tuning at equal tracking, the output folder;
- :mod:`.cli`: the subcommand.  The ``[compare]`` keys: :mod:`smc_mm.scenario.compare`.
"""

from __future__ import annotations

from .run import run_compare

__all__ = ["run_compare"]
