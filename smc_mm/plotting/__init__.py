"""Figures of simulation results (matplotlib): compute elsewhere, draw here, never ``show()``.

Every function takes data (a :class:`~smc_mm.result.SimulationResult` or metrics dicts) and
optionally the axes or figure to draw into, and returns the figure.  :func:`save_figures`
writes them atomically and closes them.  The backend is left to the caller (``MPLBACKEND``).
"""

from .case import plot_angles, plot_case, plot_errors, plot_paths, plot_torques
from .style import case_label, save_figures
from .summary import plot_summary

__all__ = [
    "case_label",
    "plot_angles",
    "plot_case",
    "plot_errors",
    "plot_paths",
    "plot_summary",
    "plot_torques",
    "save_figures",
]
