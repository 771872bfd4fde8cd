"""One figure comparing the gain cases (the paper's four (λ, k) pairs, or any sweep).

Each case is a plain metrics dict, e.g.::

    {"lambda": 50, "k": 10, "switching": "arctan", "boundary": 0.1,
     "ee_rms_error_m": 1.2e-3, "ee_max_error_m": 4.0e-3,
     "chattering_index": [j1, j2], "saturation_margin": [j1, j2],
     "saturated_fraction": [j1, j2], "label": "(λ=50, k=10)"}

Panels: end-effector RMS (bars) and maximum (markers) error; chattering index, saturation
margin and saturated fraction per arm joint (grouped bars); and, given the runs, the applied
joint-1 torque of every case overlaid on a short window, where chattering shows.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ..errors import ConfigError
from .case import _linear
from .style import blank_figure, case_label, joint_label, series_colors

__all__ = ["plot_summary"]

_REQUIRED = ("ee_rms_error_m", "chattering_index", "saturation_margin")


def _per_joint(cases: Sequence[Mapping], key: str) -> np.ndarray:
    """Stack ``case[key]`` (one value per arm joint) into a (cases, joints) array."""
    try:
        rows = [np.atleast_1d(np.asarray(c[key], dtype=float)).ravel() for c in cases]
    except (TypeError, ValueError):
        raise ConfigError(f"{key!r} must be a list of numbers, one per arm joint") from None
    sizes = {r.size for r in rows}
    if len(sizes) != 1:
        raise ConfigError(
            f"{key!r} has {sorted(sizes)} entries across cases; every case needs one per arm joint"
        )
    return np.vstack(rows)


def _check_cases(cases) -> None:
    if isinstance(cases, Mapping) or not isinstance(cases, Sequence) or len(cases) == 0:
        raise ConfigError("cases must be a non-empty list of metrics dicts, one per gain case")
    for n, case in enumerate(cases):
        if not isinstance(case, Mapping):
            raise ConfigError(f"case {n} is a {type(case).__name__}, expected a metrics dict")
        missing = [key for key in _REQUIRED if key not in case]
        if missing:
            raise ConfigError(f"case {n} lacks {missing}; required metrics: {list(_REQUIRED)}")


def _labels(cases: Sequence[Mapping]) -> list[str]:
    vary = tuple(
        key for key in ("switching", "boundary") if len({str(c.get(key)) for c in cases}) > 1
    )
    return [case_label(c, vary) for c in cases]


def _short(value: float) -> str:
    """Bar value text: three significant digits, no exponent below 10^5."""
    return f"{value:.0f}" if 1e3 <= abs(value) < 1e5 else f"{value:.3g}"


def _tick(label: str) -> str:
    """Tick text of a case label: one line per comma-separated part, so neighbours do not clash."""
    return label.replace(", ", ",\n")


def _maybe_log(ax, values: np.ndarray) -> None:
    """Log y scale when the positive values span more than two decades."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size and np.all(v > 0) and v.max() / v.min() > 100.0:
        ax.set_yscale("log")


def _grouped_bars(ax, values: np.ndarray, joint_names: Sequence[str], scale: float = 1.0):
    """Bars per case and joint; returns the value labels (see :func:`_fit_values`)."""
    ncase, njoint = values.shape
    width = 0.8 / njoint
    x = np.arange(ncase)
    colors = series_colors(njoint)
    texts = []
    for j in range(njoint):
        bars = ax.bar(
            x + (j - (njoint - 1) / 2) * width,
            scale * values[:, j],
            width,
            color=colors[j],
            label=joint_names[j],
        )
        if ncase * njoint <= 16:  # value labels while they fit; zero bars stay readable
            labels = [_short(v) for v in scale * values[:, j]]
            texts += ax.bar_label(bars, labels=labels, fontsize=7)
    if texts:
        ax.margins(y=0.15)  # head room for the labels above the tallest bar
    return texts


def _clash(a, b, tol: float = -2.0) -> bool:
    """Boxes closer than a 2 px gap (a negative ``tol`` [px]): a margin for other dpis."""
    return min(a.x1, b.x1) - max(a.x0, b.x0) > tol and min(a.y1, b.y1) - max(a.y0, b.y0) > tol


def _fit_values(fig, groups: dict) -> None:
    """Keep the bar value labels of each axes readable, or drop them.

    Labels that collide (with each other or the title) or rise out of the axes are turned
    upright with more head room; if they still do, that axes shows no values (all or none, so
    no bar is left unlabelled beside labelled ones).
    """
    groups = {ax: texts for ax, texts in groups.items() if texts}
    for attempt in ("upright", "drop"):
        if not groups:
            return
        fig.draw_without_rendering()  # the final layout: the labels' sizes on the canvas
        renderer = fig.canvas.get_renderer()
        for ax, texts in list(groups.items()):
            boxes = [t.get_window_extent(renderer) for t in texts]
            frame = ax.get_window_extent(renderer)
            title = ax.title.get_window_extent(renderer)
            bad = any(
                b.y1 > frame.y1 + 1 or _clash(b, title) or any(_clash(b, c) for c in boxes[i + 1 :])
                for i, b in enumerate(boxes)
            )
            if not bad:
                del groups[ax]
            elif attempt == "upright":
                for t in texts:
                    t.set_rotation(90)
                ax.margins(y=0.35)
            else:
                for t in texts:
                    t.remove()


def _default_window(results) -> tuple[float, float]:
    t0 = max(float(r.t[0]) for r in results)
    t1 = min(float(r.t[-1]) for r in results)
    mid = t0 + 0.5 * (t1 - t0)
    return mid, mid + min(0.1, 0.25 * (t1 - t0))


def plot_summary(
    cases: Sequence[Mapping],
    results: Sequence | None = None,
    *,
    window: tuple[float, float] | None = None,
    fig=None,
):
    """Summary figure over gain cases.

    Args:
        cases: One metrics dict per case (see the module docstring).  Required keys:
            ``ee_rms_error_m`` [m], ``chattering_index`` and ``saturation_margin`` (one entry
            per arm joint, dimensionless as in :mod:`smc_mm.metrics`).  Optional:
            ``ee_max_error_m`` [m], ``saturated_fraction`` (per joint, 0..1, shown in %),
            ``joint_names``, and ``label`` or ``lambda`` and ``k`` (label ``"(λ=50, k=10)"``).
        results: The matching :class:`~smc_mm.result.SimulationResult` runs, in the same order;
            adds a panel with the applied torque of the first arm joint of each run.
        window: Time window ``(t_start, t_end)`` [s] of that panel; default: 0.1 s (at most a
            quarter of the run) from the middle of the shortest run.
        fig: Figure (or SubFigure) to draw into, cleared first; ``None`` makes a new one.

    Returns:
        The figure.

    Raises:
        ConfigError: no cases, a missing metric, per-joint lists of unequal length, a
            ``results`` list of another length, or a window outside the runs.

    """
    _check_cases(cases)
    labels = _labels(cases)
    chatter = _per_joint(cases, "chattering_index")
    margin = _per_joint(cases, "saturation_margin")
    has_frac = all("saturated_fraction" in c for c in cases)
    frac = _per_joint(cases, "saturated_fraction") if has_frac else None
    if (frac is not None and frac.shape != chatter.shape) or margin.shape != chatter.shape:
        raise ConfigError("per-joint metrics of a case have different numbers of joints")
    if results is not None and len(results) != len(cases):
        raise ConfigError(f"got {len(results)} results for {len(cases)} cases; give one per case")
    joint_names = [f"joint {j + 1}" for j in range(chatter.shape[1])]
    given = cases[0].get("joint_names")
    if isinstance(given, Sequence) and len(given) == len(joint_names):
        joint_names = [joint_label(str(n)) for n in given]
    elif results:
        r0 = results[0]
        names = [r0.coordinate_names[i] for i in r0.arm_index if i < len(r0.coordinate_names)]
        if len(names) == len(joint_names):
            joint_names = [joint_label(n) for n in names]

    mosaic = [["error", "chatter"], ["margin", "fraction" if has_frac else "."]]
    if results:
        mosaic.append(["torque", "torque"])
    fig = blank_figure(fig, figsize=(11.0, 4.0 + 3.2 * (len(mosaic) - 1)))
    axes = fig.subplot_mosaic(mosaic)
    x = np.arange(len(cases))

    ax = axes["error"]
    rms = np.array([float(c["ee_rms_error_m"]) for c in cases])
    ax.bar(x, 1e3 * rms, 0.6, color="0.6", label="RMS")
    shown = rms
    if all("ee_max_error_m" in c for c in cases):
        emax = np.array([float(c["ee_max_error_m"]) for c in cases])
        ax.plot(x, 1e3 * emax, "D", color="k", ms=6, label="max", gid="ee_max")
        shown = np.concatenate([rms, emax])
    _maybe_log(ax, shown)
    ax.set_ylabel("end-effector error [mm]")
    ax.set_title("End-effector tracking error (bars RMS, ◆ max)")

    ax = axes["chatter"]
    values = {ax: _grouped_bars(ax, chatter, joint_names)}
    _maybe_log(ax, chatter)
    ax.set_ylabel("chattering index [-]")
    ax.set_title("Torque chattering per joint")

    ax = axes["margin"]
    values[ax] = _grouped_bars(ax, margin, joint_names)
    ax.axhline(0.0, color="k", linewidth=0.8)
    ax.set_ylabel("saturation margin [-]")
    ax.set_title("Saturation margin per joint (0 = at the limit)")

    bar_axes = [axes["error"], axes["chatter"], axes["margin"]]
    if frac is not None:
        ax = axes["fraction"]
        values[ax] = _grouped_bars(ax, frac, joint_names, scale=100.0)
        ax.set_ylabel("time saturated [%]")
        ax.set_title("Share of time at the torque limit")
        bar_axes.append(ax)
    for ax in bar_axes:
        ax.set_xticks(x, [_tick(lab) for lab in labels])
        ax.grid(axis="y", alpha=0.3)
    handles, names = axes["chatter"].get_legend_handles_labels()
    ncol = _legend_columns(fig, names)  # many or long names: the legend wraps, never runs off
    # below the panels: a wide legend at the top ran into the figure's title
    fig.legend(handles, names, loc="outside lower center", ncol=ncol, frameon=False)

    if results:
        _torque_panel(axes["torque"], results, labels, window)
    fig.suptitle("Gain cases compared")
    _fit_values(fig, values)
    return fig


def _legend_columns(fig, names: Sequence[str], fontsize: float = 10.0) -> int:
    """Columns of a figure-wide legend so that its widest row fits the figure's width."""
    from matplotlib.font_manager import FontProperties

    renderer = fig.canvas.get_renderer()
    prop = FontProperties(size=fontsize)
    px = fig.dpi / 72.0 * fontsize  # one font size [px]
    widest = max(renderer.get_text_width_height_descent(n, prop, ismath=False)[0] for n in names)
    entry = widest + (2.0 + 0.8 + 2.0) * px  # handle, handle-text pad, column spacing
    return max(1, min(len(names), 8, int(0.95 * fig.bbox.width // entry)))


def _torque_panel(ax, results, labels, window) -> None:
    a, b = _default_window(results) if window is None else (float(window[0]), float(window[1]))
    if not b > a:
        raise ConfigError(f"window must be (t_start, t_end) with t_end > t_start, got {window!r}")
    name, linear = None, False
    colors = series_colors(len(results))
    for n, (result, label) in enumerate(zip(results, labels)):
        t = np.asarray(result.t)
        keep = (t >= a) & (t <= b)
        if not keep.any():
            raise ConfigError(
                f"window [{a:g}, {b:g}] s holds no sample of the run {label} "
                f"(t = {t[0]:g}..{t[-1]:g} s)"
            )
        j = int(np.asarray(result.arm_index)[0])
        if name is None and j < len(result.coordinate_names):
            name = joint_label(result.coordinate_names[j])
            linear = _linear(result, j)
        tau = np.asarray(result.tau_applied)[keep, j]
        ax.plot(
            t[keep], tau, linewidth=1.0, color=colors[n], label=label, zorder=3 + len(results) - n
        )  # the first case on top
    ax.set_xlim(a, b)
    ax.set_xlabel("time [s]")
    what = "force" if linear else "torque"  # a prismatic first arm joint (TIAGo's torso) pushes
    ax.set_ylabel(f"applied {what} [{'N' if linear else 'N m'}]")
    ax.set_title(f"{name or 'joint 1'} applied {what}, t = {a:g}..{b:g} s")
    ax.grid(alpha=0.3)
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), frameon=False)
