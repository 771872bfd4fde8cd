"""Tables of a :class:`~smc_mm.result.SimulationResult` for notebooks (pandas and HTML).

- :func:`result_dataframe`: the time series, one row per control instant, named columns;
- :func:`summary_html`: the compact summary table a notebook shows for a result
  (robot, control law and gains, end-effector RMS error, limits hit).

Plain numpy and pandas; the metrics are those of :func:`smc_mm.metrics.compute_metrics`.
"""

from __future__ import annotations

import html as _html

import numpy as np

__all__ = ["result_dataframe", "summary_html", "transient_of"]

_PER_COORDINATE = ("z", "z_ref", "e", "zd", "zd_ref", "tau_cmd", "tau_applied", "tau_limit", "s")
_XYZ = ("x", "y", "z")


def result_dataframe(result):
    """The time series of ``result`` as a pandas DataFrame, one row per control instant.

    Columns: ``t`` [s]; ``<signal>.<coordinate>`` for every tracked coordinate and each of
    ``z``, ``z_ref``, ``e`` (the wrapped error :attr:`~smc_mm.result.SimulationResult.error`),
    ``zd``, ``zd_ref``, ``tau_cmd``, ``tau_applied``, ``tau_limit``, ``s``; ``ee.x``,
    ``ee.y``, ``ee.z``, ``ee_ref.x`` ... [m] and ``ee_error`` (the norm) [m];
    ``base.x``, ``base.y``, ``base.yaw`` and ``base_ref.*``; and every controller-state
    history as ``<state>.<coordinate>``.
    """
    import pandas as pd

    names = list(result.coordinate_names)
    cols: dict[str, np.ndarray] = {"t": np.asarray(result.t, dtype=float)}
    signals = {
        "z": result.z,
        "z_ref": result.z_ref,
        "e": result.error,
        "zd": result.zd,
        "zd_ref": result.zd_ref,
        "tau_cmd": result.tau_cmd,
        "tau_applied": result.tau_applied,
        "tau_limit": result.tau_limit,
        "s": result.s,
    }
    for key in _PER_COORDINATE:
        values = np.asarray(signals[key], dtype=float)
        for i, name in enumerate(names):
            cols[f"{key}.{name}"] = values[:, i]
    for key, values in (("ee", result.ee_pos), ("ee_ref", result.ee_ref)):
        for i, axis in enumerate(_XYZ):
            cols[f"{key}.{axis}"] = np.asarray(values, dtype=float)[:, i]
    cols["ee_error"] = result.ee_error
    for key, values in (("base", result.base_pose), ("base_ref", result.base_ref)):
        for i, axis in enumerate(("x", "y", "yaw")):
            cols[f"{key}.{axis}"] = np.asarray(values, dtype=float)[:, i]
    for state, values in result.controller_state.items():
        for i, name in enumerate(names):
            cols[f"{state}.{name}"] = np.asarray(values, dtype=float)[:, i]
    return pd.DataFrame(cols)


def transient_of(result, default: float = 1.0) -> float:
    """The metrics' transient window [s]: the scenario's ``[metrics] transient`` or ``default``."""
    scenario = result.metadata.get("scenario") if isinstance(result.metadata, dict) else None
    metrics = scenario.get("metrics") if isinstance(scenario, dict) else None
    value = metrics.get("transient") if isinstance(metrics, dict) else None
    return float(value) if isinstance(value, (int, float)) else default


def _gain_text(value) -> str:
    """A gain as text: one number when every coordinate shares it, else the list."""
    if isinstance(value, (list, tuple)) and value and all(v == value[0] for v in value):
        value = value[0]
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in value) + "]"
    return str(value)


def _robot_text(meta: dict) -> str:
    robot = meta.get("robot") if isinstance(meta.get("robot"), dict) else {}
    urdf = str(robot.get("urdf", "?")).rsplit("/", 1)[-1]
    return f"{robot.get('name') or urdf} (base {robot.get('base', '?')})"


def summary_html(result, transient: float | None = None) -> str:
    r"""The compact HTML summary of ``result`` (what ``_repr_html_`` shows in a notebook).

    Rows: robot, control law and its gains, samples and duration, end-effector RMS and
    maximum error over :math:`t \ge t_{tr}` (``transient``, default :func:`transient_of`),
    the saturated share of steps per saturated joint, and the URDF limits hit
    (:meth:`smc_mm.metrics.TrackingMetrics.limit_violations`, "none" when none).
    """
    from .metrics import compute_metrics

    meta = result.metadata if isinstance(result.metadata, dict) else {}
    tr = transient_of(result) if transient is None else float(transient)
    rows: list[tuple[str, str]] = [("robot", _robot_text(meta))]
    ctrl = meta.get("controller") if isinstance(meta.get("controller"), dict) else {}
    gains = ", ".join(
        f"{k}={_gain_text(v)}" for k, v in ctrl.items() if k not in ("law", "nominal_model")
    )
    rows.append(("controller", f"{ctrl.get('law', '?')}" + (f" ({gains})" if gains else "")))
    n = len(result.t)
    span = float(result.t[-1] - result.t[0]) if n else 0.0
    rows.append(("samples", f"{n} over {span:g} s (Tc = {result.dt:g} s)"))
    if np.count_nonzero(np.asarray(result.t) >= tr) >= 2:
        m = compute_metrics(result, tr)
        rows.append((f"ee RMS error (t ≥ {tr:g} s)", f"{m.ee_rms_error_m:.6g} m"))
        rows.append((f"ee max error (t ≥ {tr:g} s)", f"{m.ee_max_error_m:.6g} m"))
        sat = [
            f"{name} {100 * f:.1f} %"
            for name, f in zip(m.joint_names, m.saturated_fraction)
            if f > 0
        ]
        rows.append(("torque saturated", ", ".join(sat) or "never"))
        rows.append(("limits hit", "; ".join(m.limit_violations()) or "none"))
    else:
        rows.append(("ee RMS error", f"run shorter than the transient window {tr:g} s"))
    body = "".join(
        f"<tr><th style='text-align:left'>{_html.escape(k)}</th>"
        f"<td style='text-align:left'>{_html.escape(v)}</td></tr>"
        for k, v in rows
    )
    return f"<table class='smc-mm-result'><caption>SimulationResult</caption>{body}</table>"
