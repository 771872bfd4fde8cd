"""The sweep part of ``report.html``: heat maps, Pareto front and the sortable results table.

The numbers come from :mod:`smc_mm.sweep.analysis` (the same as the PNG figures); this module
only lays them out for plotly.  Heat maps have one cell per grid point on category axes, so a
``logspace`` grid is evenly spaced (as on a log axis) and every cell is centred on its value;
the paper's (lambda, k) cases are circled and, up to :data:`VALUES_UP_TO` cells, each cell
shows its value.  Hovering shows the parameters and metrics; clicking a kept case (a heat-map
cell holding one, a Pareto point, a table row) opens its replay above.
"""

from __future__ import annotations

import html
import math

import numpy as np

from .tables import html_cell, html_table

__all__ = ["MAX_ROWS", "VALUES_UP_TO", "sweep_section"]

VALUES_UP_TO = 100
"""Heat maps of at most this many cells write their values in the cells."""

MAX_ROWS = 5000
"""At most this many cases are drawn in the Pareto plot and listed in the table."""

_PANELS = (
    ("ee_rms", "ee RMS error [mm]", "mm", 1e3),
    ("chattering", "chattering index (max over joints) [-]", "-", 1.0),
    ("margin", "min saturation margin [-]", "-", 1.0),
)


def _num(v) -> float | None:
    try:
        v = float(v)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def _plain(v):
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def _short(v) -> str:
    v = _plain(v)
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def _heatmaps(df, spec, d, kept_ids) -> list[dict]:
    from ..sweep.analysis import PAPER_CASES, grid_map

    numeric = [a for a in spec.grid if len(a.values) > 1 and not isinstance(a.values[0], str)]
    if len(numeric) < 2:
        return []
    xa, ya = numeric[0], numeric[1]
    xs, ys = np.array(xa.values, float), np.array(ya.values, float)
    px, py = df[xa.name].to_numpy(float), df[ya.name].to_numpy(float)
    xl, yl = [f"{v:.4g}" for v in xs], [f"{v:.4g}" for v in ys]
    ids = df["case_id"].astype(str).to_numpy()
    kept = {}
    for r, yv in enumerate(ys):
        for c, xv in enumerate(xs):
            here = [i for i in ids[(px == xv) & (py == yv)] if i in kept_ids]
            if here:
                kept[f"{yl[r]}|{xl[c]}"] = here[0]
    marks = {"x": [], "y": [], "text": []}
    if {xa.name, ya.name} == {"lambda", "k"}:
        for lam, k in PAPER_CASES:
            x, y = (lam, k) if xa.name == "lambda" else (k, lam)
            if x in xs and y in ys:
                marks["x"].append(f"{x:.4g}")
                marks["y"].append(f"{y:.4g}")
                marks["text"].append(f"paper ({lam:g}, {k:g})")
    out = []
    for key, title, unit, scale in _PANELS:
        z = grid_map({"x": px, "y": py}, d[key] * scale, xs, ys)
        text = [
            [
                f"{xa.name} = {xl[c]}<br>{ya.name} = {yl[r]}<br>{title}: "
                + ("n/a" if not np.isfinite(z[r, c]) else f"{z[r, c]:.4g}")
                + (" (median over the other axes)" if len(spec.grid) > 2 else "")
                + ("<br>click: open the kept case" if f"{yl[r]}|{xl[c]}" in kept else "")
                for c in range(len(xs))
            ]
            for r in range(len(ys))
        ]
        out.append(
            {
                "id": key,
                "title": title,
                "unit": unit,
                "x": xl,
                "y": yl,
                "xname": xa.name + (" (log grid)" if xa.kind == "logspace" else ""),
                "yname": ya.name + (" (log grid)" if ya.kind == "logspace" else ""),
                "z": [[_num(v) for v in row] for row in z],
                "text": text,
                "show_values": z.size <= VALUES_UP_TO,
                "marks": marks,
                "kept": kept,
            }
        )
    return out


def sweep_section(df, spec, kept: list[dict]) -> dict:
    """The sweep section of the report: ``{"data": ..., "html": ...}``.

    Args:
        df: The sweep table (:func:`smc_mm.sweep.summary.build_table`).
        spec: The scenario's sweep spec (its grid axes).
        kept: ``summary.json``'s kept entries (``case_id``, ``result_file`` when kept).
    """
    from ..sweep.analysis import derived_metrics, pareto_front

    d = derived_metrics(df)
    params = list(spec.names)
    kept_ids = {str(k["case_id"]) for k in kept if "result_file" in k}
    x, y = d["ee_rms"] * 1e3, d["chattering"]
    front = pareto_front(x, y)
    rows = []
    for i in range(min(len(df), MAX_ROWS)):
        row = df.iloc[i]
        entry = {p: _plain(row[p]) for p in params}
        entry.update(
            {
                "case_id": str(row["case_id"]),
                "status": str(row["status"]),
                "ee RMS [mm]": _num(x[i]),
                "chattering": _num(y[i]),
                "margin": _num(d["margin"][i]),
                "_x": _num(x[i]) if _num(x[i]) and x[i] > 0 else None,
                "_y": _num(y[i]) if _num(y[i]) and y[i] > 0 else None,
                "_front": bool(front[i]),
                "_kept": str(row["case_id"]) in kept_ids,
                "_label": ", ".join(f"{p}={_short(row[p])}" for p in params),
            }
        )
        for k in ("ee RMS [mm]", "chattering", "margin"):
            if entry[k] is not None:
                entry[k] = float(f"{entry[k]:.4g}")
        rows.append(entry)
    hover = ["case_id", *params, "status", "ee RMS [mm]", "chattering", "margin"]
    heat = _heatmaps(df, spec, d, kept_ids)
    data = {
        "rows": rows,
        "hover": hover,
        "heatmaps": heat,
        "pareto": {
            "title": f"Pareto front: {int(front.sum())} non-dominated of "
            f"{int(np.isfinite(x).sum())} (red: kept cases, click to open)",
            "xname": "ee RMS error [mm]",
            "yname": "chattering index (max over joints) [-]",
        }
        if any(r["_x"] and r["_y"] for r in rows)
        else None,
    }
    body = []
    for r in rows:
        attr = f' data-kept="{html.escape(r["case_id"])}"' if r["_kept"] else ""
        body.append(f"<tr{attr}>" + "".join(html_cell(r[k]) for k in hover) + "</tr>")
    figures = "".join(f'<div class="sweep-plot" id="heat-{h["id"]}"></div>' for h in heat)
    if data["pareto"]:
        figures += '<div id="pareto"></div>'
    note = f" (first {MAX_ROWS} of {len(df)})" if len(df) > MAX_ROWS else ""
    section = (
        f"<section><h2>Sweep: {len(df)} cases</h2>{figures}"
        f"<h2>Results{note}</h2><p>Click a header to sort; kept cases (rows in bold) open "
        'their replay.</p><div id="results-wrap">'
        + html_table(hover, body, "results-table")
        + "</div></section>"
    )
    return {"data": data, "html": section}
