"""Figures of ``smc-mm compare``: metric box plots per controller, median-draw traces."""

from __future__ import annotations

import inspect

import numpy as np

from ..compare.stats import METRICS
from .style import new_figure, save_figures, series_colors

__all__ = ["plot_metric_boxes", "plot_median_traces", "save_compare_figures"]


def _horizontal() -> dict:
    """Keyword of a horizontal box plot: ``orientation`` (matplotlib >= 3.10) or ``vert``."""
    from matplotlib.axes import Axes

    if "orientation" in inspect.signature(Axes.boxplot).parameters:
        return {"orientation": "horizontal"}
    return {"vert": False}


def plot_metric_boxes(draws, names, fig=None):
    """One panel per metric: a horizontal box plot per controller over its non-failed draws.

    End-effector errors are drawn in mm (the league table's unit).  The controllers are rows
    named once, on the left panel: horizontal names never collide, however many there are.
    """
    height = max(3.5, 1.6 + 0.4 * len(names))
    fig, axes = new_figure(fig, 1, len(METRICS), figsize=(3.2 * len(METRICS), height), sharey=True)
    for ax, (col, (label, unit)) in zip(axes[0], METRICS.items()):
        scale, unit = (1e3, "mm") if unit == "m" else (1.0, unit)
        data = []
        for n in names:
            v = draws.loc[draws["controller"] == n, col].to_numpy(dtype=float)
            data.append(scale * v[np.isfinite(v)])
        ax.boxplot(data, showmeans=True, **_horizontal())
        ax.set_title(f"{label} [{unit}]")
    axes[0, 0].set_yticks(range(1, len(names) + 1), names)
    axes[0, 0].invert_yaxis()  # the first controller on top, as in the league table
    failed = {n: int((draws.loc[draws["controller"] == n, "status"] != "ok").sum()) for n in names}
    fig.suptitle(
        "per-draw metrics; failed draws: " + ", ".join(f"{k} {v}" for k, v in failed.items())
    )
    return fig


def plot_median_traces(results, names, draw: int, fig=None):
    """Rows: controllers; columns: applied arm torque and sliding variable of the median draw."""
    fig, axes = new_figure(fig, len(names), 2, figsize=(11.0, 2.4 * len(names)), sharex=True)
    for row, (name, res) in enumerate(zip(names, results)):
        a, b = axes[row]
        if isinstance(res, Exception):
            a.set_title(f"{name}: {str(res)[:60]}")
            continue
        for j, color in zip(res.arm_index, series_colors(len(res.arm_index))):
            label = res.coordinate_names[j]
            a.plot(res.t, res.tau_applied[:, j], lw=0.8, color=color, label=label)
            b.plot(res.t, res.s[:, j], lw=0.8, color=color, label=label)
        if not np.isfinite(res.s[:, list(res.arm_index)]).any():
            b.text(0.5, 0.5, "no sliding variable", ha="center", va="center", transform=b.transAxes)
        a.set_ylabel(f"{name}\ntorque [N m]")
        b.set_ylabel("s")
        a.legend(fontsize=7, loc="upper right")
    axes[-1, 0].set_xlabel("t [s]")
    axes[-1, 1].set_xlabel("t [s]")
    fig.suptitle(f"median draw {draw}: applied torque and sliding variable per law")
    return fig


def save_compare_figures(draws, names, results, draw: int, folder) -> list[str]:
    """Draw both figures and save them in ``folder``; returns the file names."""
    figs = {
        "compare_metrics": plot_metric_boxes(draws, names),
        "compare_traces": plot_median_traces(results, names, draw),
    }
    return [p.name for p in save_figures(figs, folder)]
