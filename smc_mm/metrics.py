r"""Numbers that summarise a run: tracking error, chattering, saturation, effort.

All are computed from a :class:`~smc_mm.result.SimulationResult` (plain numpy).

- **End-effector error** [m]: RMS and maximum of :math:`\|p_{ee} - p_{ee,d}\|` over the
  samples with :math:`t \ge t_{tr}` (the transient window, default 1 s).
- **Joint errors**: RMS and maximum of :math:`|z_i - z_{d,i}|` over the same window.
- **Chattering index** of arm joint :math:`i` [-]: the total variation of the applied torque
  per second, in units of the joint's stall torque :math:`K_{i1}`,

  .. math:: C_i = \frac{1\,\mathrm{s}}{K_{i1} (t_b - t_a)} \sum_k |\tau_{i,k+1} - \tau_{i,k}|,

  so :math:`C_i = 1` means the torque travels :math:`K_{i1}` once a second.  A smooth run of
  the paper's scenario scores about 0.01-0.1; chattering at 1 kHz scores 10-1000.  For a
  joint without a finite limit the peak :math:`|\tau_i|` of the run replaces :math:`K_{i1}`.
  ``chattering_index`` uses the whole run, ``chattering_index_steady`` only :math:`t \ge t_{tr}`.
- **Saturation margin** of joint :math:`i` [-]: :math:`\min_k (1 - |\tau^{app}_{i,k}| /
  \bar\tau_{i,k})` over the run (0 when the envelope is zero); 1 means never loaded,
  0 means at the limit at some instant.
- **Saturated fraction** [-]: share of control steps with :math:`|\tau^{cmd}_i| > \bar\tau_i`.
- **Control effort** [N m]: RMS of the applied torque per coordinate over the run.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ._validate import check_instance, check_real
from .errors import ConfigError
from .result import SimulationResult

__all__ = ["TrackingMetrics", "compute_metrics"]


@dataclass(frozen=True)
class TrackingMetrics:
    """Summary numbers of one run.

    Lists are per arm joint (``joint_names``), except ``joint_rms_error`` and
    ``joint_max_error``, which are per tracked coordinate (``coordinate_names``, base included).
    """

    transient: float
    ee_rms_error_m: float
    ee_max_error_m: float
    joint_names: list[str]
    coordinate_names: list[str]
    joint_rms_error: list[float]
    joint_max_error: list[float]
    chattering_index: list[float]
    chattering_index_steady: list[float]
    saturation_margin: list[float]
    saturated_fraction: list[float]
    control_effort_rms: list[float]

    def to_dict(self) -> dict:
        """Plain JSON-friendly dictionary."""
        return asdict(self)


def _total_variation_rate(tau: np.ndarray, t: np.ndarray) -> np.ndarray:
    if len(t) < 2:
        return np.zeros(tau.shape[1])
    return np.abs(np.diff(tau, axis=0)).sum(axis=0) / (t[-1] - t[0])


def compute_metrics(result: SimulationResult, transient: float = 1.0) -> TrackingMetrics:
    """Metrics of a run (see module docs).

    Args:
        result: The run.
        transient: Start of the evaluation window t_tr [s], >= 0 and before the end of the run.

    Raises:
        ArgumentTypeError: ``result`` is not a SimulationResult, ``transient`` not a number.
        ConfigError: the window is empty or ``transient`` is negative.
    """
    check_instance("result", result, SimulationResult, "a SimulationResult (from simulate())")
    transient = check_real("transient", transient, unit="s")
    t = result.t
    if not (np.isfinite(transient) and transient >= 0):
        raise ConfigError(f"transient window must be >= 0 s, got {transient!r}")
    window = t >= transient - 1e-12
    if window.sum() < 2:
        raise ConfigError(
            f"transient window t >= {transient} s leaves fewer than 2 samples of a run "
            f"ending at {t[-1]:.3f} s"
        )
    ee_err = result.ee_error[window]
    e = np.abs(result.error[window])
    arm = np.asarray(result.arm_index, dtype=int)
    names = [result.coordinate_names[i] for i in arm]

    applied = result.tau_applied[:, arm]
    commanded = result.tau_cmd[:, arm]
    limit = result.tau_limit[:, arm]
    stall_meta = result.metadata.get("actuators", {})
    norm = np.empty(len(arm))
    for j, name in enumerate(names):
        k1 = (stall_meta.get(name) or {}).get("stall")
        if k1 is None or not np.isfinite(k1):
            peak = float(np.max(np.abs(applied[:, j]))) if len(applied) else 0.0
            k1 = peak if peak > 0 else 1.0
        norm[j] = k1

    chat = _total_variation_rate(applied, t) / norm
    chat_steady = _total_variation_rate(applied[window], t[window]) / norm
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(limit > 0, np.abs(applied) / limit, 1.0)
    margin = np.min(1.0 - ratio, axis=0) if len(t) else np.ones(len(arm))
    saturated = np.mean(np.abs(commanded) > limit, axis=0)
    effort = np.sqrt(np.mean(result.tau_applied**2, axis=0))
    return TrackingMetrics(
        transient=float(transient),
        ee_rms_error_m=float(np.sqrt(np.mean(ee_err**2))),
        ee_max_error_m=float(np.max(ee_err)),
        joint_names=names,
        coordinate_names=list(result.coordinate_names),
        joint_rms_error=np.sqrt(np.mean(e**2, axis=0)).tolist(),
        joint_max_error=np.max(e, axis=0).tolist(),
        chattering_index=chat.tolist(),
        chattering_index_steady=chat_steady.tolist(),
        saturation_margin=np.clip(margin, 0.0, 1.0).tolist(),
        saturated_fraction=saturated.tolist(),
        control_effort_rms=effort.tolist(),
    )
