"""Figures of a sweep: heat maps over two swept parameters, a Pareto front, Monte Carlo spreads.

The numbers come from :mod:`smc_mm.sweep.analysis`; these functions only draw them and
return the figure (never ``show()``).
"""

from __future__ import annotations

import numpy as np

from ..sweep.analysis import PAPER_CASES, derived_metrics, ecdf, grid_map, pareto_front
from .style import new_figure, save_figures

__all__ = ["plot_heatmaps", "plot_montecarlo", "plot_pareto", "save_sweep_figures"]

_PANELS = (
    ("ee_rms", "ee RMS error [mm]", 1e3, True),
    ("chattering", "chattering index (max over joints) [-]", 1.0, True),
    ("margin", "min saturation margin [-]", 1.0, False),
)


def _edges(values, log: bool) -> np.ndarray:
    v = np.asarray(values, dtype=float)
    if len(v) == 1:
        return np.array([v[0] * 0.9, v[0] * 1.1]) if log else np.array([v[0] - 0.5, v[0] + 0.5])
    w = np.log(v) if log else v
    mid = (w[1:] + w[:-1]) / 2
    e = np.concatenate([[2 * w[0] - mid[0]], mid, [2 * w[-1] - mid[-1]]])
    return np.exp(e) if log else e


def plot_heatmaps(df, x_axis, y_axis, fig=None):
    """Heat maps of ee RMS, chattering index and min saturation margin over two grid axes.

    Args:
        df: The sweep table.
        x_axis: The :class:`~smc_mm.scenario.sweep.GridAxis` on the horizontal axis.
        y_axis: The one on the vertical axis (log axes for ``logspace`` grids).
        fig: Figure to draw into (default: a new one).
    """
    from matplotlib.colors import LogNorm
    from matplotlib.ticker import FormatStrFormatter, NullFormatter

    fig, axes = new_figure(fig, 1, 3, figsize=(15.0, 4.5))
    d = derived_metrics(df)
    params = {"x": df[x_axis.name].to_numpy(float), "y": df[y_axis.name].to_numpy(float)}
    xs, ys = np.array(x_axis.values), np.array(y_axis.values)
    xlog, ylog = x_axis.kind == "logspace", y_axis.kind == "logspace"
    marks = [
        (lam, k)
        for lam, k in PAPER_CASES
        if {x_axis.name, y_axis.name} == {"lambda", "k"}
        and lam in (xs if x_axis.name == "lambda" else ys)
        and k in (xs if x_axis.name == "k" else ys)
    ]
    for ax, (key, title, scale, lognorm) in zip(axes[0], _PANELS):
        z = grid_map(params, d[key] * scale, xs, ys)
        finite = z[np.isfinite(z) & (z > 0)] if lognorm else z[np.isfinite(z)]
        norm = LogNorm(finite.min(), finite.max()) if lognorm and finite.size else None
        mesh = ax.pcolormesh(_edges(xs, xlog), _edges(ys, ylog), z, norm=norm, shading="flat")
        fig.colorbar(mesh, ax=ax)
        for lam, k in marks:
            px, py = (lam, k) if x_axis.name == "lambda" else (k, lam)
            ax.plot(px, py, marker="o", mfc="none", mec="white", ms=10, mew=1.8)
            ax.annotate(
                f"({lam:g}, {k:g})",
                (px, py),
                color="white",
                fontsize=7,
                xytext=(4, 4),
                textcoords="offset points",
            )
        for axis, log, values in ((ax.xaxis, xlog, xs), (ax.yaxis, ylog, ys)):
            if log:  # plain numbers at the grid values, no crowded minor labels
                (ax.set_xscale if axis is ax.xaxis else ax.set_yscale)("log")
                axis.set_minor_formatter(NullFormatter())
                shown = values if len(values) <= 8 else values[:: -(-len(values) // 8)]
                axis.set_ticks(shown)
                axis.set_major_formatter(FormatStrFormatter("%.3g"))
        ax.set_xlabel(x_axis.name)
        ax.set_ylabel(y_axis.name)
        ax.set_title(title)
    return fig


def plot_pareto(df, fig=None, max_labels: int = 12):
    """Tracking error against chattering, the non-dominated cases highlighted and labelled."""
    fig, axes = new_figure(fig, 1, 1, figsize=(7.0, 5.0))
    ax = axes[0, 0]
    d = derived_metrics(df)
    x, y = d["ee_rms"] * 1e3, d["chattering"]
    front = pareto_front(x, y)
    ax.scatter(x, y, s=10, color="0.6", label="cases")
    order = np.flatnonzero(front)[np.argsort(x[front])]
    ax.plot(x[order], y[order], "o-", color="tab:red", ms=5, label="Pareto front")
    ids = df["case_id"].to_numpy()
    step = max(1, len(order) // max_labels)
    for i in order[::step]:
        ax.annotate(
            str(ids[i]), (x[i], y[i]), fontsize=7, xytext=(3, 3), textcoords="offset points"
        )
    if np.any(np.isfinite(x) & (x > 0)):
        ax.set_xscale("log")
    if np.any(np.isfinite(y) & (y > 0)):
        ax.set_yscale("log")
    ax.set_xlabel("ee RMS error [mm]")
    ax.set_ylabel("chattering index (max over joints) [-]")
    ax.set_title(f"Pareto front: {int(front.sum())} non-dominated of {int(np.isfinite(x).sum())}")
    ax.legend()
    return fig


def plot_montecarlo(df, fig=None):
    """Histograms (top) and ECDFs (bottom) of the metrics, with the failure rate."""
    fig, axes = new_figure(fig, 2, 3, figsize=(14.0, 7.0))
    d = derived_metrics(df)
    failed = float(np.mean(df["status"].to_numpy() != "ok")) if len(df) else 0.0
    for j, (key, title, scale, _) in enumerate(_PANELS):
        v = d[key] * scale
        v = v[np.isfinite(v)]
        axes[0, j].hist(v, bins=max(5, min(40, len(v) // 3 or 1)), color="tab:blue")
        axes[0, j].set_title(title)
        xs, fs = ecdf(v)
        axes[1, j].step(xs, fs, where="post")
        axes[1, j].set_xlabel(title)
        axes[1, j].set_ylabel("fraction of cases <= x")
    fig.suptitle(f"Monte Carlo: {len(df)} cases, failure rate {100 * failed:.1f} %")
    return fig


def save_sweep_figures(df, spec, folder, failure_col: str = "status") -> list[str]:
    """Draw the figures a sweep supports and save them in ``folder``; returns file names."""
    figs = {}
    numeric = [a for a in spec.grid if len(a.values) > 1 and not isinstance(a.values[0], str)]
    if len(numeric) >= 2:
        figs["heatmaps"] = plot_heatmaps(df, numeric[0], numeric[1])
    if (df[failure_col] == "ok").sum() >= 1:
        figs["pareto"] = plot_pareto(df)
    if spec.draws:
        figs["montecarlo"] = plot_montecarlo(df)
    return [p.name for p in save_figures(figs, folder)]
