"""The metrics tables of ``report.html`` as HTML: one row per case, one row per case and joint.

A cell is *violated* (red) when its joint left its URDF position range or exceeded its URDF
speed limit (:func:`smc_mm.metrics.limit_violations`), *saturated* (orange) when the commanded
torque exceeded its envelope at some step.  Every header sorts its table; a case row opens
that case in the replay.
"""

from __future__ import annotations

import html
import math
from collections.abc import Sequence

from ..metrics import limit_violations

__all__ = ["case_tables", "html_cell", "html_table"]


def _fmt(value, digits: int = 4) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return "nan" if math.isnan(value) else f"{value:.{digits}g}"
    if isinstance(value, (list, tuple)):
        return ", ".join(_fmt(v, digits) for v in value)
    return str(value)


def html_cell(value, cls: str = "", digits: int = 4) -> str:
    """A ``<td>`` of a sortable table: numbers carry their exact value for sorting (``data-v``).

    Args:
        value: A number, text, list (joined by commas) or None (empty cell).
        cls: Extra CSS classes (``violated``, ``saturated``).
        digits: Significant digits shown.
    """
    num = isinstance(value, (int, float)) and not isinstance(value, bool)
    sort = f' data-v="{value!r}"' if num and math.isfinite(value) else ""
    classes = " ".join(c for c in (cls, "" if num else "text") if c)
    attr = f' class="{classes}"' if classes else ""
    return f"<td{attr}{sort}>{html.escape(_fmt(value, digits))}</td>"


def html_table(head: Sequence[str], rows: Sequence[str], table_id: str) -> str:
    """A sortable table from header texts and ready ``<tr>`` rows."""
    th = "".join(f"<th>{html.escape(h)}</th>" for h in head)
    return (
        f'<table class="data sortable" id="{table_id}"><thead><tr>{th}</tr></thead>'
        f"<tbody>{''.join(rows)}</tbody></table>"
    )


def _gains(r: dict) -> str:
    keys = ("lambda", "k", "boundary") if "lambda" in r else ("kp", "kd")
    return ", ".join(f"{k} = {_fmt(r[k])}" for k in keys if k in r)


def case_tables(records: Sequence[dict]) -> str:
    """The metrics section: cases, then joints, violated limits highlighted."""
    rows, joints = [], []
    for i, r in enumerate(records):
        violations = limit_violations(r)
        rows.append(
            f'<tr data-case="{i}">'
            + html_cell(r.get("label", f"case {i + 1}"))
            + html_cell(r.get("law", ""))
            + html_cell(_gains(r))
            + html_cell(1e3 * r["ee_rms_error_m"])
            + html_cell(1e3 * r["ee_max_error_m"])
            + html_cell(min(r["saturation_margin"], default=float("nan")))
            + html_cell(len(violations), "violated" if violations else "")
            + html_cell("; ".join(violations), "violated" if violations else "")
            + "</tr>"
        )
        names = r.get("joint_names", [])
        n = len(names)

        def col(key, j, default=0.0):
            values = r.get(key) or [default] * n
            return values[j] if j < len(values) else default

        for j, name in enumerate(names):
            above = col("time_above_velocity_limit_s", j) > 0
            outside = col("time_outside_position_limits_s", j) > 0
            sat = col("saturated_fraction", j) > 0
            joints.append(
                f'<tr data-case="{i}">'
                + html_cell(r.get("label", f"case {i + 1}"))
                + html_cell(name)
                + html_cell(col("chattering_index", j))
                + html_cell(col("saturation_margin", j), "saturated" if sat else "")
                + html_cell(100 * col("saturated_fraction", j), "saturated" if sat else "")
                + html_cell(col("peak_speed_ratio", j), "violated" if above else "")
                + html_cell(col("time_above_velocity_limit_s", j), "violated" if above else "")
                + html_cell(col("position_limit_excursion", j), "violated" if outside else "")
                + html_cell(col("time_outside_position_limits_s", j), "violated" if outside else "")
                + "</tr>"
            )
    cases = html_table(
        [
            "case",
            "law",
            "gains",
            "ee RMS [mm]",
            "ee max [mm]",
            "min margin [-]",
            "limits violated",
            "which",
        ],
        rows,
        "cases-table",
    )
    per_joint = html_table(
        [
            "case",
            "joint",
            "chattering [-]",
            "margin [-]",
            "saturated [%]",
            "peak speed / limit",
            "above speed limit [s]",
            "position excursion",
            "outside position limits [s]",
        ],
        joints,
        "joints-table",
    )
    return (
        "<section><h2>Metrics</h2><p>Errors after the transient window; red: a URDF "
        "position or speed limit violated, orange: the torque command exceeded its envelope "
        "(click a header to sort, a row to open its case).</p>"
        + cases
        + "<h2>Per joint</h2>"
        + per_joint
        + "</section>"
    )
