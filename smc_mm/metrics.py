r"""Numbers that summarise a run: tracking error, chattering, saturation, effort.

All are computed from a :class:`~smc_mm.result.SimulationResult` (plain numpy).

- **End-effector error** [m]: RMS and maximum of :math:`\|p_{ee} - p_{ee,d}\|` over the
  samples with :math:`t \ge t_{tr}` (the transient window, default 1 s).
- **Orientation error** [rad], when the scenario holds an orientation (``[ik] orientation``
  not ``"none"``): RMS and maximum over the same window of the rotation angle
  :math:`\theta = \|\log(R_d^T R)\| = \mathrm{atan2}(\|\mathrm{vee}(E - E^T)\|/2,\;
  (\mathrm{tr}\,E - 1)/2)`, :math:`E = R_d^T R`, of the end-effector frame against the held
  world orientation :math:`R_d` (the reference's first sample for ``"initial"``, the given
  roll-pitch-yaw otherwise); ``None`` when no orientation is held.
- **Joint errors**: RMS and maximum of :math:`|z_i - z_{d,i}|` over the same window, per arm
  joint (``joint_rms_error``) and per tracked coordinate, base included
  (``coordinate_rms_error``).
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
- **Control effort** [N m]: RMS of the applied torque over the run, per joint and per
  coordinate.
- **URDF effort** [s]: time the applied torque spent above the URDF's effort limit
  :math:`E_i`, :math:`T_c \cdot \#\{k : |\tau_{i,k}| > E_i\}`, and the peak ratio
  :math:`\max_k |\tau_{i,k}| / E_i` (0 without a limit).  Flagged even when an
  ``[actuators]`` override lets the actuator deliver it.
- **Velocity limit** [s]: time the joint spent above its URDF velocity limit :math:`V_i`,
  :math:`T_c \cdot \#\{k : |\dot q_{i,k}| > V_i\}` over the run, and the peak ratio
  :math:`\max_k |\dot q_{i,k}| / V_i` (0 without a limit).
- **Position limits**: the largest excursion beyond the URDF's :math:`[q^-_i, q^+_i]`,
  :math:`\max_k \max(q^-_i - q_{i,k},\; q_{i,k} - q^+_i,\; 0)` [rad or m], and the time
  outside, :math:`T_c \cdot \#\{k : q_{i,k} \notin [q^-_i, q^+_i]\}` [s], over the run.

The URDF limits come from ``result.metadata["joint_limits"]`` (written by
:func:`~smc_mm.simulator.simulate`; a result without them counts as unlimited).  Lists are
parallel to the names list written just before them: ``joint_names`` (the arm joints; a
diff-drive base's wheels included) or ``coordinate_names`` (every tracked coordinate, base
included, for the ``coordinate_*`` lists); ``by_joint`` repeats every per-joint number keyed
by joint name.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, field

import numpy as np

from ._validate import check_instance, check_real
from .errors import ConfigError
from .lane_metrics import LaneMetrics, limits_of, stalls_of
from .result import SimulationResult

__all__ = [
    "TrackingMetrics",
    "compute_metrics",
    "held_orientation",
    "limit_violations",
    "orientation_angles",
    "orientation_errors",
    "rotation_angle",
    "tracking_metrics",
]


@dataclass(frozen=True)
class TrackingMetrics:
    """Summary numbers of one run.

    The lists after ``joint_names`` are per arm joint, those after ``coordinate_names`` per
    tracked coordinate (base included); ``orientation_*`` are ``None`` when no orientation is
    held.
    """

    transient: float
    ee_rms_error_m: float
    ee_max_error_m: float
    orientation_rms_error_rad: float | None
    orientation_max_error_rad: float | None
    joint_names: list[str]
    joint_rms_error: list[float]
    joint_max_error: list[float]
    chattering_index: list[float]
    chattering_index_steady: list[float]
    saturation_margin: list[float]
    saturated_fraction: list[float]
    control_effort_rms: list[float]
    velocity_limit: list[float | None]
    time_above_velocity_limit_s: list[float]
    peak_speed_ratio: list[float]
    position_limit_excursion: list[float]
    time_outside_position_limits_s: list[float]
    effort_limit: list[float | None]
    time_above_effort_s: list[float]
    peak_effort_ratio: list[float]
    coordinate_names: list[str]
    coordinate_rms_error: list[float]
    coordinate_max_error: list[float]
    coordinate_effort_rms: list[float]
    by_joint: dict[str, dict] = field(default_factory=dict)

    def to_dict(self) -> dict:
        """Plain JSON-friendly dictionary."""
        return asdict(self)

    def limit_violations(self) -> list[str]:
        """One short line per joint that left its URDF position range, speed or effort."""
        return limit_violations(self.to_dict())

    def to_dataframe(self):
        """The per-coordinate numbers as a pandas DataFrame, one row per tracked coordinate.

        Index ``coordinate`` (:attr:`coordinate_names`); columns ``rms_error``,
        ``max_error``, ``effort_rms`` (the ``coordinate_*`` lists), then every per-joint list
        (``joint_rms_error``, ``chattering_index``, ``saturation_margin``, ...) under its own
        name, NaN on the rows of coordinates that are not arm joints (a planar base's x, y,
        yaw).  The run-wide numbers (``transient``, ``ee_rms_error_m``, ``ee_max_error_m``,
        ``orientation_*``) are in ``df.attrs``.
        """
        import pandas as pd

        d = self.to_dict()
        rows = list(self.coordinate_names)
        cols = {
            "rms_error": self.coordinate_rms_error,
            "max_error": self.coordinate_max_error,
            "effort_rms": self.coordinate_effort_rms,
        }
        where = {name: rows.index(name) for name in self.joint_names if name in rows}
        for key, values in d.items():
            if key in _PER_JOINT:
                col = np.full(len(rows), np.nan)
                for name, value in zip(self.joint_names, values):
                    if name in where:
                        col[where[name]] = np.nan if value is None else float(value)
                cols[key] = col
        df = pd.DataFrame(cols, index=pd.Index(rows, name="coordinate"))
        df.attrs.update({k: d[k] for k in _RUN_WIDE})
        return df


_RUN_WIDE = (
    "transient",
    "ee_rms_error_m",
    "ee_max_error_m",
    "orientation_rms_error_rad",
    "orientation_max_error_rad",
)
#: by_joint's keys and the per-joint lists they repeat.
_BY_JOINT = {
    "rms_error": "joint_rms_error",
    "max_error": "joint_max_error",
    "chattering_index": "chattering_index",
    "chattering_index_steady": "chattering_index_steady",
    "saturation_margin": "saturation_margin",
    "saturated_fraction": "saturated_fraction",
    "control_effort_rms": "control_effort_rms",
    "velocity_limit": "velocity_limit",
    "time_above_velocity_limit_s": "time_above_velocity_limit_s",
    "peak_speed_ratio": "peak_speed_ratio",
    "position_limit_excursion": "position_limit_excursion",
    "time_outside_position_limits_s": "time_outside_position_limits_s",
    "effort_limit": "effort_limit",
    "time_above_effort_s": "time_above_effort_s",
    "peak_effort_ratio": "peak_effort_ratio",
}
_PER_JOINT = (
    "joint_rms_error",
    "joint_max_error",
    "chattering_index",
    "chattering_index_steady",
    "saturation_margin",
    "saturated_fraction",
    "control_effort_rms",
    "velocity_limit",
    "time_above_velocity_limit_s",
    "peak_speed_ratio",
    "position_limit_excursion",
    "time_outside_position_limits_s",
    "effort_limit",
    "time_above_effort_s",
    "peak_effort_ratio",
)


def limit_violations(record: Mapping) -> list[str]:
    """The limit lines of a metrics record (a :meth:`TrackingMetrics.to_dict` or metrics.json)."""
    out = []
    names = record.get("joint_names", [])
    for j, name in enumerate(names):
        above = (record.get("time_above_velocity_limit_s") or [0.0] * len(names))[j]
        outside = (record.get("time_outside_position_limits_s") or [0.0] * len(names))[j]
        strained = (record.get("time_above_effort_s") or [0.0] * len(names))[j]
        if above > 0:
            out.append(
                f"{name} above its velocity limit {record['velocity_limit'][j]:g} for "
                f"{above:.3f} s (peak {record['peak_speed_ratio'][j]:.2f} x)"
            )
        if outside > 0:
            out.append(
                f"{name} outside its position limits by up to "
                f"{record['position_limit_excursion'][j]:.3g} for {outside:.3f} s"
            )
        if strained > 0:
            out.append(
                f"{name} above its URDF effort {record['effort_limit'][j]:g} for "
                f"{strained:.3f} s (peak {record['peak_effort_ratio'][j]:.2f} x)"
            )
    return out


def rotation_angle(R_ref: np.ndarray, R: np.ndarray) -> np.ndarray:
    r"""Angle [rad] of the rotation :math:`E = R_{ref}^T R` for stacks of matrices (N, 3, 3).

    :math:`\theta = \mathrm{atan2}(\|\mathrm{vee}(E - E^T)\| / 2, (\mathrm{tr} E - 1) / 2)`,
    in [0, pi], accurate near 0 and near pi (unlike :math:`\arccos`).
    """
    E = np.einsum("...ji,...jk->...ik", R_ref, R)
    w = np.stack(
        [E[..., 2, 1] - E[..., 1, 2], E[..., 0, 2] - E[..., 2, 0], E[..., 1, 0] - E[..., 0, 1]],
        axis=-1,
    )
    cos = (np.trace(E, axis1=-2, axis2=-1) - 1.0) / 2.0
    return np.arctan2(np.linalg.norm(w, axis=-1) / 2.0, cos)


def held_orientation(result: SimulationResult) -> str | list | None:
    """The ``[ik] orientation`` the run's scenario held (``"initial"`` or [roll, pitch, yaw]).

    ``None`` when the metadata says none is held (or holds no scenario).
    """
    scenario = result.metadata.get("scenario") or {}
    held = (scenario.get("ik") or {}).get("orientation", "none")
    return None if held in (None, "none") else held


def orientation_errors(result: SimulationResult) -> np.ndarray | None:
    """Rotation angle [rad] per sample of the end effector against the held orientation.

    ``None`` when no orientation is held (:func:`held_orientation`).  The robot is rebuilt
    from the metadata (:meth:`~smc_mm.result.SimulationResult.rebuild_robot`) for its frame's
    rotations.
    """
    held = held_orientation(result)
    if held is None:
        return None
    return orientation_angles(result.rebuild_robot(), held, result.q, result.z_ref)


def orientation_angles(robot, held, q: np.ndarray, z_ref: np.ndarray) -> np.ndarray:
    """Rotation angle [rad] of the ee frame along configurations q (N, nq) against ``held``.

    ``held`` is ``"initial"`` (the rotation at the reference's first sample ``z_ref[0]``) or
    [roll, pitch, yaw] [rad].
    """
    import pinocchio as pin

    R = robot.frame_rotations(q)
    if held == "initial":
        q_ref0 = robot.coords.configuration(np.asarray(z_ref)[:1])
        R_ref = robot.frame_rotations(q_ref0)[0]
    else:
        R_ref = pin.rpy.rpyToMatrix(*[float(x) for x in held])
    return rotation_angle(np.broadcast_to(R_ref, R.shape), R)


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
    arm = np.asarray(result.arm_index, dtype=int)
    names = [result.coordinate_names[i] for i in arm]
    angle = orientation_errors(result)
    acc = LaneMetrics(
        t,
        transient,
        arm,
        stalls_of(result.metadata.get("actuators") or {}, names),
        limits_of(result.metadata.get("joint_limits") or {}, names),
        oriented=angle is not None,
    )
    acc.add(
        result.error[:, None],
        result.ee_error[:, None],
        np.asarray(result.tau_applied, dtype=float)[:, None],
        np.asarray(result.tau_cmd, dtype=float)[:, None],
        np.asarray(result.tau_limit, dtype=float)[:, None],
        np.asarray(result.v, dtype=float)[:, None],
        np.asarray(result.z, dtype=float)[:, None],
        None if angle is None else angle[:, None],
    )
    (fields,) = acc.finish()
    return tracking_metrics(fields, names, list(result.coordinate_names))


def tracking_metrics(fields: dict, joint_names, coordinate_names) -> TrackingMetrics:
    """The :class:`TrackingMetrics` of one lane of :class:`~smc_mm.lane_metrics.LaneMetrics`."""
    by_joint = {
        n: {key: fields[f][j] for key, f in _BY_JOINT.items()} for j, n in enumerate(joint_names)
    }
    return TrackingMetrics(
        **fields,
        joint_names=list(joint_names),
        coordinate_names=list(coordinate_names),
        by_joint=by_joint,
    )
