"""``report.html`` of a comparison: the league table and each controller's median-draw run.

The page is :func:`smc_mm.report_html.write_html_report`'s: one case per controller (its run
on the median draw, :func:`smc_mm.compare.run.median_draw`) in the case selector, with its
replay, time series and metrics, and above them the league table (every metric's mean over
the draws that did not fail with its confidence interval, and the failure rate with its
Wilson interval), sortable by any column.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["league_section", "write_compare_report"]


def league_section(league: list[dict], confidence: float, draws: int, median: dict) -> dict:
    """The league as a report section (``{"data": None, "html": ...}``).

    Args:
        league: The league rows (``compare.json``'s ``league``).
        confidence: The intervals' confidence level (0..1).
        draws: Number of draws per controller.
        median: ``compare.json``'s ``median_draw`` (``draw`` and ``params``).
    """
    import html

    from ..report_html.tables import html_cell, html_table
    from .stats import METRICS

    head = ["controller", "law", "failed"]
    for key, (label, unit) in METRICS.items():
        head += [f"{label} [{unit}]", "lo", "hi"]
    head += ["failure rate", "lo", "hi"]
    rows = []
    for r in league:
        cells = [r["controller"], r["law"], r["failed"]]
        for key in METRICS:
            cells += [r[f"{key}_mean"], r[f"{key}_lo"], r[f"{key}_hi"]]
        cells += [r["failure_rate"], r["failure_rate_lo"], r["failure_rate_hi"]]
        rows.append("<tr>" + "".join(html_cell(c) for c in cells) + "</tr>")
    params = ", ".join(f"{k} = {v:.4g}" for k, v in median["params"].items())
    text = (
        f"<section><h2>League: {len(league)} controllers, {draws} draws each</h2>"
        f"<p>Means over the draws that did not fail, with {confidence:.0%} intervals (lo, hi); "
        "click a header to sort. The cases below are each controller's run on the median "
        f"draw (draw {int(median['draw'])}: {html.escape(params)}).</p>"
        + html_table(head, rows, "league-table")
        + "</section>"
    )
    return {"data": None, "html": text}


def write_compare_report(path: Path, scenario, doc: dict, names: list[str], traces) -> Path:
    """Write the comparison's ``report.html``.

    Args:
        path: The file (inside the output transaction's folder).
        scenario: The compared scenario.
        doc: The ``compare.json`` document (league, median draw, controllers).
        names: The controllers' names, in ``traces`` order.
        traces: Each controller's median-draw result (or the exception that stopped it:
            such a controller has no case in the selector).
    """
    from ..metrics import compute_metrics
    from ..report import scenario_text
    from ..report_html import ReportCase, write_html_report

    cases = []
    for name, ctrl, result in zip(names, doc["controllers"], traces):
        if isinstance(result, Exception):
            continue
        label = f"{name} ({ctrl['law']}), median draw"
        record = compute_metrics(result, scenario.transient).to_dict() | {
            "label": label,
            "law": ctrl["law"],
        }
        cases.append(ReportCase(label, result, record))
    section = league_section(
        doc["league"], doc["confidence"], doc["draws"]["samples"], doc["median_draw"]
    )
    return write_html_report(
        path,
        cases,
        title=f"smc_mm compare report: {scenario.name}",
        scenario_text=scenario_text(scenario),
        sweep=section,
    )
