"""Shared figure conventions: colours, labels, figure creation and atomic saving.

Nothing here touches global matplotlib state: no ``matplotlib.use()``, no rcParams edits, and
:mod:`matplotlib.pyplot` is imported only when a figure is created, so the backend is whatever
the caller (or ``MPLBACKEND``) chose.  Plot functions draw into a figure or axes they are given,
or into a new pyplot figure, and return it; they never call ``show()``.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..atomic import atomic_path
from ..errors import ConfigError, ResultFileError

__all__ = [
    "ACTUAL",
    "COMMANDED",
    "LIMIT",
    "REFERENCE",
    "SERIES_COLORS",
    "blank_figure",
    "case_label",
    "joint_label",
    "new_figure",
    "save_figures",
    "series_colors",
]

#: Line styles (matplotlib keyword dicts), shared by every figure.
ACTUAL: dict[str, Any] = {"linestyle": "-", "linewidth": 1.4}
REFERENCE: dict[str, Any] = {"linestyle": "--", "linewidth": 1.2, "color": "0.25"}
COMMANDED: dict[str, Any] = {"linestyle": "-", "linewidth": 0.8, "alpha": 0.35, "color": "tab:gray"}
LIMIT: dict[str, Any] = {"linestyle": ":", "linewidth": 1.4, "color": "tab:red"}

SERIES_COLORS = (
    "#1f77b4", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#bcbd22",
    "#17becf", "#ff7f0e", "#7f7f7f", "#393b79", "#d62728", "#637939",
)  # fmt: skip
"""Twelve distinct colours of per-joint (or per-case) series: up to 12 never share one."""

_NAME_RE = re.compile(r"^[A-Za-z0-9_.-]+$")


def new_figure(fig=None, nrows: int = 1, ncols: int = 1, figsize=(7.0, 4.5), **subplot_kw):
    """Return ``(figure, axes)`` with an ``nrows x ncols`` grid of axes (a 2-D array).

    Args:
        fig: A :class:`~matplotlib.figure.Figure` or ``SubFigure`` to draw into (cleared first),
            or ``None`` for a new pyplot figure with constrained layout.
        nrows: Number of rows of axes.
        ncols: Number of columns of axes.
        figsize: Size of a new figure [in].
        **subplot_kw: Passed to ``Figure.subplots`` (e.g. ``sharex=True``).

    """
    fig = blank_figure(fig, figsize)
    axes = fig.subplots(nrows, ncols, squeeze=False, **subplot_kw)
    return fig, axes


def blank_figure(fig=None, figsize=(7.0, 4.5)):
    """Clear ``fig`` (a Figure or SubFigure), or make a new pyplot figure [in] if ``None``."""
    if fig is None:
        import matplotlib.pyplot as plt

        return plt.figure(figsize=figsize, layout="constrained")
    fig.clear()
    return fig


def series_colors(n: int) -> list:
    """``n`` distinct colours: :data:`SERIES_COLORS` up to 12, evenly spaced hues beyond."""
    if n <= len(SERIES_COLORS):
        return list(SERIES_COLORS[:n])
    from matplotlib import colormaps

    return [colormaps["turbo"](x) for x in np.linspace(0.05, 0.95, n)]


def joint_label(name: str) -> str:
    """Readable label of a coordinate name: ``"joint_1"`` -> ``"joint 1"``."""
    return name.replace("_", " ")


def case_label(case: Mapping[str, Any], vary: tuple[str, ...] = ()) -> str:
    """Label of one gain case, e.g. ``"(λ=50, k=10)"``.

    Uses ``case["label"]`` when present.  Otherwise builds it from ``lambda`` and ``k`` and, for
    each key named in ``vary`` (``"switching"``, ``"boundary"``), appends that entry too (use it
    when those entries differ between the cases shown side by side).

    Raises:
        ConfigError: the case has no ``label`` and lacks ``lambda`` or ``k``.

    """
    if case.get("label"):
        return str(case["label"])
    missing = [key for key in ("lambda", "k") if key not in case]
    if missing:
        raise ConfigError(
            f"gain case {dict(case)!r} has no 'label' and lacks {missing}; "
            "give 'label' or both 'lambda' and 'k'"
        )
    parts = [f"λ={_num(case['lambda'])}", f"k={_num(case['k'])}"]
    if "switching" in vary and "switching" in case:
        parts.append(str(case["switching"]))
    if "boundary" in vary and "boundary" in case:
        parts.append(f"Φ={_num(case['boundary'])}")
    return "(" + ", ".join(parts) + ")"


def _num(x) -> str:
    return f"{float(x):g}" if isinstance(x, (int, float, np.number)) else str(x)


def _check_format(fig, fmt: str) -> str:
    supported = fig.canvas.get_supported_filetypes()
    fmt = str(fmt).lower().lstrip(".")
    if fmt not in supported:
        raise ConfigError(f"unknown figure format {fmt!r}; valid: {', '.join(sorted(supported))}")
    return fmt


def save_figures(
    figs: Mapping[str, Any], out_dir: str | Path, fmt: str = "png", dpi: float = 120
) -> list[Path]:
    """Write each figure to ``out_dir/<name>.<fmt>`` atomically, then close all of them.

    Every file is written under a temporary name in ``out_dir`` and moved into place only when
    complete, so a failure leaves no partial file.  The arguments are checked before anything
    is written.  All figures are closed (released from pyplot) even when a write fails.

    Args:
        figs: Figures by file stem (letters, digits, ``_ . -``), e.g. from ``plot_case``.
        out_dir: Output directory (created if missing).
        fmt: File format understood by matplotlib (``png``, ``pdf``, ``svg``, ...).
        dpi: Resolution [dots per inch] (> 0).

    Returns:
        The written paths, in the order of ``figs``.

    Raises:
        ConfigError: a bad name, format or dpi, or matplotlib rejects a value while saving.
        ResultFileError: the file system refused a write.

    """
    import matplotlib.pyplot as plt

    try:
        if not figs:
            raise ConfigError("no figures to save; pass a non-empty {name: Figure} mapping")
        for name, fig in figs.items():
            if not isinstance(name, str) or not _NAME_RE.match(name):
                raise ConfigError(
                    f"bad figure name {name!r}; use letters, digits, '_', '.' or '-' only"
                )
            if not hasattr(fig, "savefig"):
                raise ConfigError(f"figure {name!r} is a {type(fig).__name__}, not a Figure")
        if not np.isfinite(dpi) or dpi <= 0:
            raise ConfigError(f"dpi must be a positive number, got {dpi!r}")
        fmt = _check_format(next(iter(figs.values())), fmt)
        out_dir = Path(out_dir)
        written: list[Path] = []
        for name, fig in figs.items():
            path = out_dir / f"{name}.{fmt}"
            try:
                with atomic_path(path) as tmp:
                    fig.savefig(tmp, format=fmt, dpi=dpi)
            except (ValueError, TypeError) as exc:
                raise ConfigError(f"cannot save figure {name!r} as {fmt}: {exc}") from None
            except OSError as exc:
                raise ResultFileError(f"cannot write figure file {path}: {exc}") from None
            written.append(path)
        return written
    finally:
        for fig in figs.values():
            if hasattr(fig, "savefig"):
                plt.close(fig)
