r"""The time series that ``report.html`` draws beside the replay, decimated for drawing.

Each case gives a list of panels (end-effector error, joint errors, torques with their
envelopes and URDF efforts, sliding variables, base pose errors for a moving base), each a list
of traces.  Only what is *drawn* is decimated, never what is stored (``result.npz`` keeps every
sample):

**Min-max decimation.**  A trace of N samples longer than :data:`MAX_POINTS` is cut into
:math:`B = \lfloor M / 2 \rfloor` consecutive buckets of about N / B samples; each bucket keeps
its smallest and its largest sample, in time order (plus the first and the last sample).  The
drawn line therefore touches every extreme of the signal: a torque that chatters between its
limits still fills its envelope, and a 1 ms spike is not averaged away, while a 10 s run at
1 kHz draws at most M + 2 points per trace.  Values are written with :data:`DIGITS`
significant digits.
"""

from __future__ import annotations

import numpy as np

__all__ = ["DIGITS", "MAX_POINTS", "case_panels", "decimate_minmax"]

MAX_POINTS = 800
"""At most this many points (plus the two ends) are drawn per trace."""

DIGITS = 5
"""Significant digits of the drawn values."""

_PALETTE = (
    "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf",
    "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#393b79", "#ad494a",
)  # fmt: skip


def decimate_minmax(y: np.ndarray, max_points: int = MAX_POINTS) -> np.ndarray:
    """Sample indices that keep every bucket's minimum and maximum (see the module docstring).

    Args:
        y: Values, shape (N,) (NaN allowed: a bucket of NaN keeps its first sample).
        max_points: Budget M of points (at least 4).

    Returns:
        Sorted unique indices into y, at most ``max_points + 2`` of them.
    """
    y = np.asarray(y, dtype=float)
    n = y.size
    if n <= max_points + 2:
        return np.arange(n)
    buckets = max(2, max_points // 2)
    edges = np.linspace(0, n, buckets + 1).astype(int)
    filled = np.where(np.isfinite(y), y, np.nan)
    out = [0, n - 1]
    for a, b in zip(edges[:-1], edges[1:]):
        seg = filled[a:b]
        if np.all(np.isnan(seg)):
            out.append(a)
            continue
        out += [a + int(np.nanargmin(seg)), a + int(np.nanargmax(seg))]
    return np.unique(np.asarray(out, dtype=np.intp))


def _round(values: np.ndarray) -> list:
    """Plain floats with DIGITS significant digits; NaN and inf become None (JSON null)."""
    out = []
    for v in np.asarray(values, dtype=float).tolist():
        out.append(float(f"{v:.{DIGITS}g}") if np.isfinite(v) else None)
    return out


def _trace(t, y, name: str, color: str, dash: str = "solid", group: str | None = None) -> dict:
    idx = decimate_minmax(y)
    return {
        "name": name,
        "x": _round(t[idx]),
        "y": _round(y[idx]),
        "color": color,
        "dash": dash,
        "group": group or name,
    }


def _color(i: int) -> str:
    return _PALETTE[i % len(_PALETTE)]


def _moving_base(result) -> bool:
    base = np.asarray(result.base_pose, dtype=float)
    return base.ndim == 2 and base.shape[1] >= 3 and bool(np.ptp(base, axis=0).max() > 0)


def _efforts(result, names) -> list[float | None]:
    limits = result.metadata.get("joint_limits") or {}
    return [(limits.get(n) or {}).get("effort") for n in names]


def case_panels(result) -> list[dict]:
    """The panels of one case: ``{"id", "title", "yaxis", "traces"}`` each (JSON-ready).

    Args:
        result: A :class:`smc_mm.result.SimulationResult`.
    """
    t = np.asarray(result.t, dtype=float)
    names = list(result.coordinate_names)
    arm = [int(i) for i in np.asarray(result.arm_index, dtype=int)]
    err = result.error
    panels = [
        {
            "id": "ee",
            "title": "end-effector position error",
            "yaxis": "|p_ee - p_ref| [mm]",
            "traces": [_trace(t, 1e3 * result.ee_error, "ee error", _color(0))],
        },
        {
            "id": "joints",
            "title": "joint tracking errors z - z_ref",
            "yaxis": "[rad or m]",
            "traces": [_trace(t, err[:, i], names[i], _color(c)) for c, i in enumerate(arm)],
        },
    ]
    tau = np.asarray(result.tau_applied, dtype=float)
    lim = np.asarray(result.tau_limit, dtype=float)
    torque = []
    for c, (i, effort) in enumerate(zip(arm, _efforts(result, [names[i] for i in arm]))):
        color = _color(c)
        torque.append(_trace(t, tau[:, i], names[i], color, group=names[i]))
        if np.isfinite(lim[:, i]).any():
            env = np.where(np.isfinite(lim[:, i]), lim[:, i], np.nan)
            torque.append(_trace(t, env, f"{names[i]} envelope", color, "dash", names[i]))
            torque.append(_trace(t, -env, f"{names[i]} -envelope", color, "dash", names[i]))
        if effort is not None:
            flat = np.array([t[0], t[-1]])
            for sign, label in ((1.0, "URDF effort"), (-1.0, "-URDF effort")):
                torque.append(
                    {
                        "name": f"{names[i]} {label}",
                        "x": _round(flat),
                        "y": _round(sign * np.array([effort, effort])),
                        "color": color,
                        "dash": "dot",
                        "group": names[i],
                    }
                )
    panels.append(
        {
            "id": "torques",
            "title": "applied torques, actuator envelopes (dashed), URDF efforts (dotted)",
            "yaxis": "[N m or N]",
            "traces": torque,
        }
    )
    s = np.asarray(result.s, dtype=float)
    if s.ndim == 2 and np.isfinite(s).any():
        show = [i for i in range(s.shape[1]) if np.isfinite(s[:, i]).any()]
        panels.append(
            {
                "id": "sliding",
                "title": "sliding variables s",
                "yaxis": "s [rad/s or m/s]",
                "traces": [_trace(t, s[:, i], names[i], _color(c)) for c, i in enumerate(show)],
            }
        )
    if _moving_base(result):
        from ..robot.coordinates import wrap_angle

        be = np.asarray(result.base_pose, float) - np.asarray(result.base_ref, float)
        be[:, 2] = wrap_angle(be[:, 2])
        labels = ("base x [m]", "base y [m]", "base yaw [rad]")
        panels.append(
            {
                "id": "base",
                "title": "base pose errors (pose - reference)",
                "yaxis": "[m or rad]",
                "traces": [_trace(t, be[:, j], labels[j], _color(j)) for j in range(3)],
            }
        )
    return panels
