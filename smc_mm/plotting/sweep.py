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


#: Grids of at most this many cells along each axis get their values written in the cells.
VALUES_UP_TO = 10

_SYMBOLS = {"lambda": "λ", "k": "k", "boundary": "Φ"}


def _edges(values, log: bool) -> np.ndarray:
    """Cell edges of a grid: halfway between neighbours (geometric midpoints on log axes)."""
    v = np.asarray(values, dtype=float)
    if len(v) == 1:
        return np.array([v[0] * 0.9, v[0] * 1.1]) if log else np.array([v[0] - 0.5, v[0] + 0.5])
    w = np.log(v) if log else v
    mid = (w[1:] + w[:-1]) / 2
    e = np.concatenate([[2 * w[0] - mid[0]], mid, [2 * w[-1] - mid[-1]]])
    return np.exp(e) if log else e


def _cell_text(value: float) -> str:
    return f"{value:.0f}" if 1e3 <= abs(value) < 1e5 else f"{value:.3g}"


def _paper_marks(x_axis, y_axis, ex, ey):
    """The paper's (λ, k) cases inside the drawn grid, as (x, y, on a grid point)."""
    if {x_axis.name, y_axis.name} != {"lambda", "k"}:
        return []
    swap = x_axis.name == "k"
    marks = []
    for lam, k in PAPER_CASES:
        px, py = (k, lam) if swap else (lam, k)
        if min(ex) <= px <= max(ex) and min(ey) <= py <= max(ey):
            marks.append((px, py, px in x_axis.values and py in y_axis.values))
    return marks


def _write_values(ax, mesh, z, xs, ys, ex, ey) -> list:
    """Write each finite cell's value at its centre, black or white against the cell colour."""
    texts = []
    for r, yv in enumerate(ys):
        for c, xv in enumerate(xs):
            if not np.isfinite(z[r, c]):
                continue
            rgb = np.asarray(mesh.cmap(mesh.norm(z[r, c])))[:3]
            dark = float(rgb @ [0.299, 0.587, 0.114]) < 0.5
            text = ax.text(
                xv, yv, _cell_text(z[r, c]), ha="center", va="center", fontsize=7,
                color="white" if dark else "black", gid="cell_value",
            )  # fmt: skip
            texts.append((text, (ex[c], ex[c + 1], ey[r], ey[r + 1])))
    return texts


def _drop_unfit(fig, texts) -> None:
    """Remove the cell values that do not fit inside their cell (an uneven ``list`` grid)."""
    if not texts:
        return
    fig.draw_without_rendering()  # the final layout: the cells' sizes on the canvas
    renderer = fig.canvas.get_renderer()
    for text, (x0, x1, y0, y1) in texts:
        box = text.get_window_extent(renderer)
        (a, b), (c, d) = text.axes.transData.transform([(x0, y0), (x1, y1)])
        inside = (
            min(a, c) + 1 <= box.x0 and box.x1 <= max(a, c) - 1
            and min(b, d) + 1 <= box.y0 and box.y1 <= max(b, d) - 1
        )  # fmt: skip
        if not inside:
            text.remove()


def plot_heatmaps(df, x_axis, y_axis, fig=None):
    """Heat maps of ee RMS, chattering index and min saturation margin over two grid axes.

    One cell per grid point, centred on its value: the edges lie halfway between neighbouring
    values (the geometric midpoints on the log axes of ``logspace`` grids).  A cell holds the
    median over the other swept axes and the draws (:func:`~smc_mm.sweep.analysis.grid_map`);
    up to :data:`VALUES_UP_TO` cells per axis, the value is written in the cell.  The paper's
    (λ, k) cases are outlined when they are grid points and marked ◇ when they lie between.

    Args:
        df: The sweep table.
        x_axis: The :class:`~smc_mm.scenario.sweep.GridAxis` on the horizontal axis.
        y_axis: The one on the vertical axis.
        fig: Figure to draw into (default: a new one).
    """
    from matplotlib.colors import LogNorm
    from matplotlib.lines import Line2D
    from matplotlib.patches import Rectangle
    from matplotlib.ticker import FormatStrFormatter, NullFormatter

    fig, axes = new_figure(fig, 1, 3, figsize=(15.0, 4.8))
    d = derived_metrics(df)
    params = {"x": df[x_axis.name].to_numpy(float), "y": df[y_axis.name].to_numpy(float)}
    xs, ys = np.array(x_axis.values, dtype=float), np.array(y_axis.values, dtype=float)
    xlog, ylog = x_axis.kind == "logspace", y_axis.kind == "logspace"
    ex, ey = _edges(xs, xlog), _edges(ys, ylog)
    marks = _paper_marks(x_axis, y_axis, ex, ey)
    small = len(xs) <= VALUES_UP_TO and len(ys) <= VALUES_UP_TO
    texts = []
    for ax, (key, title, scale, lognorm) in zip(axes[0], _PANELS):
        z = grid_map(params, d[key] * scale, xs, ys)
        finite = z[np.isfinite(z) & (z > 0)] if lognorm else z[np.isfinite(z)]
        norm = LogNorm(finite.min(), finite.max()) if lognorm and finite.size else None
        mesh = ax.pcolormesh(ex, ey, z, norm=norm, shading="flat")
        fig.colorbar(mesh, ax=ax)
        if small:
            texts += _write_values(ax, mesh, z, xs, ys, ex, ey)
        for px, py, on_grid in marks:
            if on_grid:
                c, r = int(np.flatnonzero(xs == px)[0]), int(np.flatnonzero(ys == py)[0])
                cell = (ex[c], ey[r]), ex[c + 1] - ex[c], ey[r + 1] - ey[r]
                ax.add_patch(Rectangle(*cell, fill=False, ec="red", lw=2.0, gid="paper_case"))
            else:
                ax.plot(px, py, "D", mfc="none", mec="red", ms=7, mew=1.5, gid="paper_case")
        for axis, log, values in ((ax.xaxis, xlog, xs), (ax.yaxis, ylog, ys)):
            if log:  # plain numbers at the grid values, no crowded minor labels
                (ax.set_xscale if axis is ax.xaxis else ax.set_yscale)("log")
                axis.set_minor_formatter(NullFormatter())
                shown = values if len(values) <= 8 else values[:: -(-len(values) // 8)]
                axis.set_ticks(shown)
                axis.set_major_formatter(FormatStrFormatter("%.3g"))
        ax.set_xlim(ex[0], ex[-1])
        ax.set_ylim(ey[0], ey[-1])
        ax.set_xlabel(x_axis.name)
        ax.set_ylabel(y_axis.name)
        ax.set_title(title)
    if marks:
        handles = []
        if any(m[2] for m in marks):
            handles.append(Rectangle((0, 0), 1, 1, fill=False, ec="red", lw=2.0))
        if not all(m[2] for m in marks):
            handles.append(Line2D([], [], ls="none", marker="D", mfc="none", mec="red", mew=1.5))
        names = ["the paper's (λ, k) cases", "the paper's cases, between grid points"]
        names = names[: len(handles)] if any(m[2] for m in marks) else names[1:]
        fig.legend(handles, names, loc="outside lower center", ncol=2, frameon=False)
    _drop_unfit(fig, texts)
    return fig


def _param_text(row, params) -> str:
    parts = []
    for name in params:
        value = row[name]
        shown = f"{float(value):.3g}" if isinstance(value, (int, float, np.number)) else str(value)
        parts.append(f"{_SYMBOLS.get(name, name)}={shown}")
    return ", ".join(parts)


_OFFSETS = (
    (6, 6, "left", "bottom"),
    (6, -6, "left", "top"),
    (-6, 6, "right", "bottom"),
    (-6, -6, "right", "top"),
    (0, 9, "center", "bottom"),
    (0, -9, "center", "top"),
    (10, 0, "left", "center"),
    (-10, 0, "right", "center"),
    (14, 14, "left", "bottom"),
    (14, -14, "left", "top"),
    (-14, 14, "right", "bottom"),
    (-14, -14, "right", "top"),
)


def _obstacles(ax, x, y, order, renderer) -> np.ndarray:
    """Canvas boxes (k, 4), as (x0, y0, x1, y1), a label must not cover.

    Every point's marker and the front's line.
    """
    pts = ax.transData.transform(np.column_stack([x, y])[np.isfinite(x) & np.isfinite(y)])
    line = ax.transData.transform(np.column_stack([x[order], y[order]]))
    for a, b in zip(line[:-1], line[1:]):  # the segments, sampled every 3 px
        n = max(2, int(np.hypot(*(b - a)) // 3))
        pts = np.vstack([pts, a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)])
    r = 3.5 * renderer.points_to_pixels(1.0)  # about a marker's radius
    return np.hstack([pts - r, pts + r])


def _overlaps(box, boxes: np.ndarray) -> bool:
    """Whether ``box`` overlaps any of ``boxes`` (k, 4), as ``Bbox.overlaps`` decides it."""
    if not len(boxes):
        return False
    x0, y0, x1, y1 = box.extents
    return bool(np.any(~((boxes[:, 2] < x0) | (boxes[:, 0] > x1)
                         | (boxes[:, 3] < y0) | (boxes[:, 1] > y1))))  # fmt: skip


def _place_labels(ax, points, labels, obstacles=()) -> int:
    """Label points where the text covers no other label, no point, no line, inside the axes.

    Each label tries twelve positions around its point, in turn; one that finds no free place
    is left out (the point keeps its marker).  Returns the number of labels placed.

    Args:
        ax: The axes.
        points: ``(x, y)`` in data coordinates per label.
        labels: The texts.
        obstacles: A function of the renderer returning the canvas boxes to keep clear,
            (k, 4) as (x0, y0, x1, y1) (checked at once: a 10^4-case front has 10^4 points).
    """
    fig = ax.figure
    fig.draw_without_rendering()  # the final layout, so the text sizes on the canvas are known
    renderer = fig.canvas.get_renderer()
    frame = ax.get_window_extent(renderer)
    blocked = np.asarray(obstacles(renderer) if callable(obstacles) else obstacles, float)
    blocked = blocked.reshape(-1, 4)
    taken = []
    placed = 0
    for (x, y), label in zip(points, labels):
        for dx, dy, ha, va in _OFFSETS:
            text = ax.annotate(
                label, (x, y), xytext=(dx, dy), textcoords="offset points", fontsize=7,
                ha=ha, va=va, gid="pareto_label",
            )  # fmt: skip
            box = text.get_window_extent(renderer).padded(1.0)
            inside = (
                box.x0 >= frame.x0 and box.x1 <= frame.x1
                and box.y0 >= frame.y0 and box.y1 <= frame.y1
            )  # fmt: skip
            if inside and not any(box.overlaps(o) for o in taken) and not _overlaps(box, blocked):
                taken.append(box)
                placed += 1
                break
            text.remove()
    return placed


def plot_pareto(df, fig=None, max_labels: int = 12, params=None):
    """Tracking error against chattering, the non-dominated cases highlighted and labelled.

    The front's points are labelled with their parameters (``λ=50, k=10``), at most
    ``max_labels`` of them evenly along the front, each placed where it covers no other label,
    no point and not the front's line (one that finds no free place is left out).

    Args:
        df: The sweep table.
        fig: Figure to draw into (default: a new one).
        max_labels: Most labels drawn.
        params: Columns named in the labels (default: ``lambda`` and ``k`` when in ``df``,
            else the case id).
    """
    fig, axes = new_figure(fig, 1, 1, figsize=(7.5, 5.5))
    ax = axes[0, 0]
    d = derived_metrics(df)
    x, y = d["ee_rms"] * 1e3, d["chattering"]
    front = pareto_front(x, y)
    ax.scatter(x, y, s=10, color="0.6", label="cases")
    order = np.flatnonzero(front)[np.argsort(x[front])]
    ax.plot(x[order], y[order], "o-", color="tab:red", ms=5, label="Pareto front")
    if np.any(np.isfinite(x) & (x > 0)):
        ax.set_xscale("log")
    if np.any(np.isfinite(y) & (y > 0)):
        ax.set_yscale("log")
    ax.set_xlabel("ee RMS error [mm]")
    ax.set_ylabel("chattering index (max over joints) [-]")
    ax.set_title(f"Pareto front: {int(front.sum())} non-dominated of {int(np.isfinite(x).sum())}")
    fig.legend(loc="outside lower center", ncol=2, frameon=False)
    params = [p for p in ("lambda", "k") if p in df] if params is None else list(params)
    step = max(1, -(-len(order) // max_labels))
    shown = order[::step]
    rows = df.iloc[shown]
    labels = (
        [_param_text(row, params) for _, row in rows.iterrows()]
        if params
        else [str(i) for i in rows["case_id"]]
    )
    points = [(x[i], y[i]) for i in shown]
    _place_labels(ax, points, labels, lambda r: _obstacles(ax, x, y, order, r))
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
        figs["pareto"] = plot_pareto(df, params=[a.name for a in spec.grid] or None)
    if spec.draws:
        figs["montecarlo"] = plot_montecarlo(df)
    return [p.name for p in save_figures(figs, folder)]
