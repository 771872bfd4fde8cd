"""``report.html`` of a sweep: its heat maps, Pareto front and table, and the kept cases."""

from __future__ import annotations

from pathlib import Path

__all__ = ["write_sweep_report"]


def write_sweep_report(path: Path, scenario, df, kept: list[dict], shown) -> Path:
    """Write the sweep's ``report.html`` (see :mod:`smc_mm.report_html.sweep`).

    Args:
        path: The file (inside the output transaction's folder).
        scenario: The swept scenario.
        df: The results table.
        kept: ``summary.json``'s kept entries.
        shown: (case, result, flat metrics) of every kept case that ran, in keep order.
    """
    from ..metrics import compute_metrics
    from ..report import scenario_text
    from ..report_html import ReportCase, sweep_section, write_html_report

    cases = []
    for case, result, _ in shown:
        params = ", ".join(
            f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in case.params.items()
        )
        label = f"{case.id} ({params})" if params else str(case.id)
        record = compute_metrics(result, scenario.transient).to_dict() | {"label": label}
        cases.append(ReportCase(label, result, record, case_id=str(case.id)))
    return write_html_report(
        path,
        cases,
        title=f"smc_mm sweep report: {scenario.name}",
        scenario_text=scenario_text(scenario),
        sweep=sweep_section(df, scenario.sweep, kept),
    )
