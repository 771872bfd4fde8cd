r"""Figures of one simulation run, after the paper's Figs. 5-16.

- :func:`plot_paths` (Figs. 5/8/11/14): end-effector and base paths in the world x-y plane.
- :func:`plot_torques` (Figs. 6/9/12/15): arm joint torques against the torque-speed envelope
  :math:`|\tau_i| \le \max(0, K_{i1} - K_{i2}|\dot q_i|)` (dotted, as in the paper).
- :func:`plot_angles` (Figs. 7/10/13/16): joint angles and base heading against their references.
- :func:`plot_errors`: end-effector error norm and sliding variables
  :math:`|s_i| = |\dot e_i + \lambda e_i|` on log scales.

Each takes a :class:`~smc_mm.result.SimulationResult` (and optionally the axes or figure to draw
into) and returns the figure; none calls ``show()``.  A joint is drawn in rad and N m unless
``metadata["joint_limits"]`` gives its unit as ``"m"`` (a prismatic joint: m and N).

Many joints stay readable: up to 4 panels stack in one column as for the paper's arm; more fill
a grid of up to 3 columns and 4 rows, so no figure exceeds about 15 x 9 in; beyond
:data:`PANELS_PER_PAGE` panels, :func:`plot_case` makes pages (``torques``, ``torques_2``, ...).
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError
from .style import (
    ACTUAL,
    COMMANDED,
    LIMIT,
    REFERENCE,
    case_label,
    joint_label,
    new_figure,
    series_colors,
)

__all__ = [
    "PANELS_PER_PAGE",
    "panel_pages",
    "plot_angles",
    "plot_case",
    "plot_errors",
    "plot_paths",
    "plot_torques",
]

PANELS_PER_PAGE = 12
"""Panels (joints) per torque or angle figure; more go to further pages."""

_EE_COLOR = "tab:blue"
_BASE_COLOR = "tab:orange"


def _arm_index(result) -> np.ndarray:
    arm = np.asarray(result.arm_index, dtype=np.intp).ravel()
    if arm.size == 0:
        raise ConfigError("result has no arm joints (arm_index is empty); nothing to plot")
    return arm


def _name(result, i: int) -> str:
    names = tuple(result.coordinate_names)
    return joint_label(names[i]) if i < len(names) else f"coordinate {i}"


def _grid(n: int) -> tuple[int, int]:
    """(rows, columns) for n panels: one column up to 4, then up to 3 columns of <= 4 rows."""
    if n <= 4:
        return max(n, 1), 1
    ncols = min(3, -(-n // 4))
    return -(-n // ncols), ncols


def _grid_figure(fig, n: int, row_height: float):
    """A figure of n panels in :func:`_grid`'s layout; returns (fig, flat list of used axes)."""
    nrows, ncols = _grid(n)
    if ncols == 1:
        figsize = (7.5, 1.0 + row_height * nrows)
    else:
        figsize = (5.0 * ncols, 1.0 + 2.0 * nrows)
    fig, axes = new_figure(fig, nrows, ncols, figsize=figsize, sharex=True)
    flat = [axes[r, c] for c in range(ncols) for r in range(nrows)]  # down each column
    for ax in flat[n:]:
        ax.set_visible(False)
    used = flat[:n]
    for c in range(ncols):  # time label under the lowest used panel of each column
        column = [ax for i, ax in enumerate(used) if i // nrows == c]
        if column:
            column[-1].set_xlabel("time [s]")
            column[-1].xaxis.set_tick_params(labelbottom=True)
    return fig, used


def panel_pages(n: int, per_page: int = PANELS_PER_PAGE) -> list[range]:
    """Split n panels into pages of at most ``per_page``, as even as possible."""
    pages = max(1, -(-n // per_page))
    size, extra = divmod(n, pages)  # the first ``extra`` pages take one panel more
    starts = [p * size + min(p, extra) for p in range(pages + 1)]
    return [range(a, b) for a, b in zip(starts, starts[1:])]


def _linear(result, i: int) -> bool:
    """True when coordinate i is in metres (a prismatic joint, per the limits' metadata)."""
    names = tuple(result.coordinate_names)
    limits = result.metadata.get("joint_limits") if isinstance(result.metadata, dict) else None
    if i >= len(names) or not isinstance(limits, dict):
        return False
    entry = limits.get(names[i])
    return isinstance(entry, dict) and entry.get("unit") == "m"


def _wheel_index(result) -> list[int]:
    """Coordinate indices of a diff-drive base's wheels (from the robot's base options)."""
    robot = result.metadata.get("robot") if isinstance(result.metadata, dict) else None
    options = robot.get("base_options") if isinstance(robot, dict) else None
    if not isinstance(options, dict):
        return []
    names = list(result.coordinate_names)
    wheels = [v for k, v in options.items() if k.endswith("_wheel_joint")]
    return [names.index(w) for w in wheels if w in names]


def _has_moving_base(result) -> bool:
    robot = result.metadata.get("robot") if isinstance(result.metadata, dict) else None
    if isinstance(robot, dict) and robot.get("base") == "fixed":
        return False
    return bool(np.any(result.base_pose) or np.any(result.base_ref))


def _angular_mask(result) -> np.ndarray:
    nv = np.shape(result.z)[1]
    ang = np.asarray(result.metadata.get("angular", []), dtype=bool)
    return ang if ang.size == nv else np.zeros(nv, dtype=bool)


def _continuous(actual: np.ndarray, ref: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unwrap a wrapped angle [rad] and its reference, the actual one shifted onto the reference."""
    a, r = np.unwrap(actual), np.unwrap(ref)
    if a.size:
        a = a + 2.0 * np.pi * np.round((r[0] - a[0]) / (2.0 * np.pi))
    return a, r


def default_title(result) -> str | None:
    """Return the run's case label, e.g. ``"(λ=50, k=10)"``, or ``None`` if it has none.

    Taken from ``metadata["label"]`` if set, else from the gains ``lambda`` and ``k`` in
    ``metadata["controller"]`` (a scalar, or one value per coordinate: shown once if all equal).
    """
    meta = result.metadata if isinstance(result.metadata, dict) else {}
    if isinstance(meta.get("label"), str) and meta["label"]:
        return meta["label"]
    ctrl = meta.get("controller")
    if not isinstance(ctrl, dict) or ctrl.get("lambda") is None or ctrl.get("k") is None:
        return None
    return case_label({"lambda": _gain(ctrl["lambda"]), "k": _gain(ctrl["k"])})


def _gain(value):
    """Format a gain for a label: a scalar, the common value of a list, or the list as text."""
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    if arr.size and np.all(arr == arr[0]):
        return float(arr[0])
    return "[" + ", ".join(f"{x:g}" for x in arr) + "]"


def _titled(what: str, title: str | None, result) -> str:
    """Join ``what`` and ``title`` (``None``: gains from the metadata; ``""``: no suffix)."""
    title = default_title(result) if title is None else title
    return f"{what} {title}" if title else what


def plot_paths(result, ax=None, *, title: str | None = None):
    """End-effector and base paths in the world x-y plane against their references (dashed).

    A path that leaves the horizontal plane (its height varies by more than 5 mm: a vertical or
    tilted circle) gets a second panel in a new figure, the end effector seen from the side
    (world x-z plane); the top view stays the first axes.

    Args:
        result: The run.
        ax: Axes to draw into (the top view only); ``None`` makes a new figure.
        title: Appended to the axes title (e.g. ``"(λ=50, k=10)"``); ``None``: the gains in
            ``metadata["controller"]``, if any; ``""``: nothing.

    Returns:
        The figure holding the axes.

    """
    ee, ee_ref = np.asarray(result.ee_pos), np.asarray(result.ee_ref)
    side = None
    if ax is None:
        spatial = ee_ref.size and float(np.ptp(ee_ref[:, 2])) > 5e-3
        if spatial:
            fig, axes = new_figure(nrows=1, ncols=2, figsize=(12.0, 5.8))
            ax, side = axes[0, 0], axes[0, 1]
        else:
            fig, axes = new_figure(figsize=(6.5, 5.8))
            ax = axes[0, 0]
    else:
        fig = ax.figure
    ax.plot(ee[:, 0], ee[:, 1], color=_EE_COLOR, label="end effector", **ACTUAL)
    if _has_moving_base(result):
        base, base_ref = np.asarray(result.base_pose), np.asarray(result.base_ref)
        ax.plot(base[:, 0], base[:, 1], color=_BASE_COLOR, label="base", **ACTUAL)
        ax.plot(base_ref[:, 0], base_ref[:, 1], label="_nolegend_", gid="base_ref", **REFERENCE)
        ax.plot(base[:1, 0], base[:1, 1], "o", color=_BASE_COLOR, ms=5, label="_nolegend_")
    ax.plot(ee_ref[:, 0], ee_ref[:, 1], label="reference", gid="ee_ref", **REFERENCE)
    ax.plot(ee[:1, 0], ee[:1, 1], "o", color=_EE_COLOR, ms=5, label="start")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("world x [m]")
    ax.set_ylabel("world y [m]")
    ax.set_title(_titled("End-effector and base paths", title, result))
    ax.grid(alpha=0.3)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=4, frameon=False)
    if side is not None:
        side.plot(ee[:, 0], ee[:, 2], color=_EE_COLOR, label="end effector", **ACTUAL)
        side.plot(ee_ref[:, 0], ee_ref[:, 2], label="reference", gid="ee_ref_side", **REFERENCE)
        side.plot(ee[:1, 0], ee[:1, 2], "o", color=_EE_COLOR, ms=5, label="start")
        side.set_aspect("equal", adjustable="datalim")
        side.set_xlabel("world x [m]")
        side.set_ylabel("world z [m]")
        side.set_title("End effector, side view")
        side.grid(alpha=0.3)
    return fig


def plot_torques(result, fig=None, *, title: str | None = None, joints=None):
    r"""Arm joint torques [N m] vs time, with the limit envelope :math:`\pm\tau_{max}` dotted.

    One subplot per arm joint.  The applied torque is solid; the commanded torque is drawn
    faintly behind it when the two differ (the actuator saturated).  Then the y range covers
    the applied torque and the limits, and commanded spikes beyond it are cut off.  Limits that
    are infinite (unlimited actuators) are not drawn; a partly infinite envelope has gaps.

    Args:
        result: The run.
        fig: Figure (or SubFigure) to draw into, cleared first; ``None`` makes a new one.
        title: Appended to the figure title (``None``: the gains in the metadata, if any).
        joints: Positions in the arm's joint list to draw (default: all; see
            :func:`panel_pages`).

    Raises:
        ConfigError: the result has no arm joints.

    """
    arm = _arm_index(result)
    if joints is not None:
        arm = arm[list(joints)]
    fig, panels = _grid_figure(fig, len(arm), 2.3)
    t = np.asarray(result.t)
    clipped = False
    for ax, j in zip(panels, arm):
        cmd, app = np.asarray(result.tau_cmd)[:, j], np.asarray(result.tau_applied)[:, j]
        lim = np.asarray(result.tau_limit, dtype=float)[:, j]
        differs = not np.allclose(cmd, app, rtol=1e-9, atol=1e-9, equal_nan=True)
        if differs:
            ax.plot(t, cmd, label="commanded", gid="commanded", **COMMANDED)
        ax.plot(t, app, color=_EE_COLOR, linewidth=1.0, label="applied", gid="applied")
        finite = np.isfinite(lim)
        span = np.nanmax(np.abs(app)) if app.size else 0.0
        if finite.any():
            upper = np.where(finite, lim, np.nan)
            ax.plot(t, upper, label="limit ±τ_max", gid="limit_upper", **LIMIT)
            ax.plot(t, -upper, label="_nolegend_", gid="limit_lower", **LIMIT)
            span = max(span, float(np.nanmax(upper)))
        if differs and span > 0 and np.nanmax(np.abs(cmd)) > 1.15 * span:
            ax.set_ylim(-1.15 * span, 1.15 * span)
            clipped = True
        what = "force [N]" if _linear(result, j) else "torque [N m]"
        ax.set_ylabel(f"{_name(result, j)}\n{what}")
        ax.grid(alpha=0.3)
    handles, labels = _unique_legend(panels)
    if clipped:
        labels = [lab + " (cut to view)" if lab == "commanded" else lab for lab in labels]
    fig.legend(handles, labels, loc="outside lower center", ncol=len(labels), frameon=False)
    fig.suptitle(_titled("Arm joint torques", title, result))
    return fig


def plot_angles(result, fig=None, *, title: str | None = None, rows=None):
    """Plot base heading and arm joint angles [rad] vs time: actual solid, reference dashed.

    The heading (and any coordinate marked angular in ``metadata["angular"]``) is unwrapped so
    it does not jump at +-pi.  The heading row is left out for a fixed base.

    Args:
        result: The run.
        fig: Figure (or SubFigure) to draw into, cleared first; ``None`` makes a new one.
        title: Appended to the figure title (``None``: the gains in the metadata, if any).
        rows: Positions in the list of panels (heading first, then the arm joints) to draw
            (default: all; see :func:`panel_pages`).

    """
    t = np.asarray(result.t)
    panels = _angle_rows(result)
    if rows is not None:
        panels = [panels[i] for i in rows]
    fig, axes = _grid_figure(fig, len(panels), 2.0)
    for ax, (name, actual, ref, unit) in zip(axes, panels):
        ax.plot(t, actual, color=_EE_COLOR, label="actual", gid="actual", **ACTUAL)
        ax.plot(t, ref, label="reference", gid="reference", **REFERENCE)
        ax.set_ylabel(f"{name}\n{'position [m]' if unit == 'm' else 'angle [rad]'}")
        ax.grid(alpha=0.3)
    handles, labels = _unique_legend(axes)
    fig.legend(handles, labels, loc="outside lower center", ncol=2, frameon=False)
    fig.suptitle(_titled("Base heading and joint angles", title, result))
    return fig


def _angle_rows(result) -> list[tuple[str, np.ndarray, np.ndarray, str]]:
    """(label, actual, reference, unit) of the heading (moving base) and each arm joint."""
    arm = _arm_index(result)
    ang = _angular_mask(result)
    rows: list[tuple[str, np.ndarray, np.ndarray, str]] = []
    if _has_moving_base(result):
        heading = _continuous(result.base_pose[:, 2], result.base_ref[:, 2])
        rows.append(("base heading", *heading, "rad"))
    for j in arm:
        a, r = np.asarray(result.z)[:, j], np.asarray(result.z_ref)[:, j]
        if ang[j]:
            a, r = _continuous(a, r)
        rows.append((_name(result, j), a, r, "m" if _linear(result, j) else "rad"))
    return rows


def plot_errors(result, fig=None, *, title: str | None = None):
    r"""End-effector error :math:`\|p - p_{ref}\|` [m] and sliding variables :math:`|s_i|` (log).

    Rows: the end-effector error norm; :math:`|s_i|` of the arm joints [rad/s, m/s for a
    prismatic joint]; the wheel-rate errors :math:`|\dot q_w - \dot q_{w,d}|` [rad/s] of a
    diff-drive base; and, for a moving base, :math:`|s_i|` of the base coordinates [m/s for x,
    y; rad/s for yaw], or their pose errors :math:`|z_i - z_{d,i}|` [m, rad] where they have no
    sliding variable (a diff-drive base, steered through its wheels).  Arm joints of a
    controller without sliding variables (``s`` all NaN) get a note instead of curves.

    Args:
        result: The run.
        fig: Figure (or SubFigure) to draw into, cleared first; ``None`` makes a new one.
        title: Appended to the figure title (``None``: the gains in the metadata, if any).

    """
    arm = _arm_index(result)
    t = np.asarray(result.t)
    s = np.asarray(result.s, dtype=float)
    base = [i for i in range(s.shape[1]) if i not in set(arm.tolist())]
    wheels = _wheel_index(result)
    joints = [i for i in arm.tolist() if i not in wheels]
    units = "rad/s, m/s" if any(_linear(result, i) for i in joints) else "rad/s"
    groups = [(f"arm |s| [{units}]", joints, np.abs(s))] if joints else []
    if wheels:
        rate_error = np.abs(np.asarray(result.zd) - np.asarray(result.zd_ref))
        groups.append(("wheel rate\nerror [rad/s]", wheels, rate_error))
    if base and _has_moving_base(result):
        if np.isfinite(s[:, base]).any():
            groups.append(("base |s| [m/s, rad/s]", base, np.abs(s)))
        else:
            groups.append(("base pose\nerror [m, rad]", base, np.abs(result.error)))
    fig, axes = new_figure(fig, 1 + len(groups), 1, figsize=(7.5, 7.0), sharex=True)
    ax = axes[0, 0]
    ax.semilogy(t, np.asarray(result.ee_error), color=_EE_COLOR, gid="ee_error", linewidth=1.2)
    _floor_log_axis(ax, result.ee_error)
    ax.set_ylabel("end-effector\nerror [m]")
    ax.grid(alpha=0.3)
    for row, (ylabel, idx, values) in enumerate(groups, start=1):
        ax = axes[row, 0]
        if not np.isfinite(values[:, idx]).any():
            ax.text(
                0.5,
                0.5,
                "no sliding variables (controller has none)",
                transform=ax.transAxes,
                ha="center",
                va="center",
                color="0.4",
            )
            ax.set_yticks([])
        else:
            for i, color in zip(idx, series_colors(len(idx))):
                label = _name(result, i)
                ax.semilogy(t, values[:, i], linewidth=1.0, color=color, label=label, gid=f"s{i}")
            _floor_log_axis(ax, values[:, idx])
            ax.grid(alpha=0.3)
            ncol = -(-len(idx) // 10)  # at most 10 names per legend column
            ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), frameon=False, ncol=ncol)
        ax.set_ylabel(ylabel)
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(_titled("Tracking error and sliding variables", title, result))
    return fig


def plot_case(result, title: str | None = None) -> dict:
    """Draw the four figures of one run: ``{"paths", "torques", "angles", "errors"}``.

    With more than :data:`PANELS_PER_PAGE` joints the torques and angles continue on pages
    ``torques_2``, ``angles_2``, ... (the first page keeps the plain name).

    Args:
        result: The run.
        title: Appended to every figure title; default: the gains from
            ``metadata["controller"]`` (``"(λ=50, k=10)"``) when it holds ``lambda`` and ``k``.

    """
    n_arm = len(_arm_index(result))
    n_angles = n_arm + int(_has_moving_base(result))
    makers: list = [("paths", plot_paths, {})]
    for i, page in enumerate(panel_pages(n_arm)):
        makers.append((f"torques_{i + 1}" if i else "torques", plot_torques, {"joints": page}))
    for i, page in enumerate(panel_pages(n_angles)):
        makers.append((f"angles_{i + 1}" if i else "angles", plot_angles, {"rows": page}))
    makers.append(("errors", plot_errors, {}))
    figs: dict = {}
    try:
        for name, make, kw in makers:
            figs[name] = make(result, title=title, **kw)
    except BaseException:
        import matplotlib.pyplot as plt

        for fig in figs.values():
            plt.close(fig)
        raise
    return figs


def _floor_log_axis(ax, values, decades: float = 9.0) -> None:
    """Limit a log axis to ``decades`` below the peak, so round-off does not set the scale."""
    v = np.abs(np.asarray(values, dtype=float))
    v = v[np.isfinite(v) & (v > 0)]
    if v.size:
        top = float(v.max())
        bottom = max(float(v.min()), top * 10.0**-decades)
        ax.set_ylim(bottom / 2.0, top * 2.0)


def _unique_legend(axes):
    """Legend handles and labels of several axes, each label once, in first-seen order."""
    seen: dict[str, object] = {}
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            seen.setdefault(label, handle)
    return list(seen.values()), list(seen.keys())
