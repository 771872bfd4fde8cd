"""``report.html``: one self-contained page per ``smc-mm run``, ``paper`` or ``sweep`` folder.

- :func:`write_html_report` writes it from a list of :class:`ReportCase` (:mod:`.page`);
- :func:`case_panels` gives the decimated time series it draws (:mod:`.series`);
- :func:`case_tables` its metrics tables (:mod:`.tables`);
- :func:`sweep_section` the interactive heat maps, Pareto front and results table of a
  sweep (:mod:`.sweep`).
"""

from __future__ import annotations

from .page import REPORT_FPS, ReportCase, render_html_report, write_html_report
from .series import case_panels, decimate_minmax
from .sweep import sweep_section
from .tables import case_tables

__all__ = [
    "REPORT_FPS",
    "ReportCase",
    "case_panels",
    "case_tables",
    "decimate_minmax",
    "render_html_report",
    "sweep_section",
    "write_html_report",
]
