r"""The metrics of :mod:`smc_mm.metrics` for N lanes at once, streamed over blocks of time.

:class:`LaneMetrics` is the one implementation of every metric:
:func:`~smc_mm.metrics.compute_metrics` feeds it one run as one lane, a sweep feeds it a
whole lockstep batch straight from the engine's histories, a block of samples at a time
(:mod:`smc_mm.batch_metrics`), so no case becomes a :class:`~smc_mm.result.SimulationResult`
and no temporary of the whole run's (n, N, nv) signals is built.

What is kept between blocks, per lane and coordinate (the formulas are in
:mod:`smc_mm.metrics`):

- running sums of squares for every RMS (errors over the window, applied torque over the run);
- running sums of :math:`|\tau_{k+1} - \tau_k|` for the chattering index (the last sample of a
  block is carried into the next);
- running maxima (errors, speed, load, limit excursion) and minima (saturation margin);
- counts (saturated steps, samples beyond a URDF limit).

Bits: one compiled kernel (:func:`_accumulate`, IEEE arithmetic, no fused multiply-add)
folds the samples in time order, lane by lane, so a sum is
:math:`((x_0 + x_1) + x_2) + \dots` whatever the number of lanes and wherever the blocks are
cut: a lane gives the same bits alone (``compute_metrics``) and in any batch.
"""

from __future__ import annotations

import numpy as np

from ._jit import njit

__all__ = ["LaneMetrics", "limits_of", "stalls_of"]


def limits_of(joint_limits: dict, names) -> tuple[np.ndarray, ...]:
    """(lower, upper, velocity, effort) per named joint from described URDF limits (inf if none)."""
    out = np.empty((4, len(names)))
    for j, name in enumerate(names):
        entry = joint_limits.get(name) or {}
        for row, key, none in (
            (0, "lower", -np.inf),
            (1, "upper", np.inf),
            (2, "velocity", np.inf),
            (3, "effort", np.inf),
        ):
            x = entry.get(key)
            out[row, j] = none if x is None else float(x)
    return out[0], out[1], out[2], out[3]


def stalls_of(actuators: dict, names) -> np.ndarray:
    """Stall torque :math:`K_{i1}` per named joint from described actuators (NaN if none)."""
    out = np.full(len(names), np.nan)
    for j, name in enumerate(names):
        k1 = (actuators.get(name) or {}).get("stall")
        if k1 is not None and np.isfinite(k1):
            out[j] = float(k1)
    return out


#: The running state of :class:`LaneMetrics`, in the order :func:`_accumulate` takes it.
_STATE = (
    "e_sq", "e_max", "effort_sq",  # (N, nv)
    "ee_sq", "ee_max", "ang_sq", "ang_max",  # (N,)
    "tv", "tv_steady", "load_max", "margin", "saturated", "effort_over", "speed_max",
    "speed_over", "beyond_max", "outside", "prev",  # (N, n_arm)
)  # fmt: skip


def _state(lanes: int, nv: int, na: int) -> tuple:
    """Fresh running state: sums and counts 0, maxima -inf (speeds, excursions 0), minima inf."""
    out = []
    for name in _STATE:
        shape = (
            (lanes, nv) if name in _STATE[:3] else (lanes,) if name in _STATE[3:7] else (lanes, na)
        )
        fill = -np.inf if name in ("e_max", "ee_max", "ang_max", "load_max") else 0.0
        out.append(np.full(shape, np.inf if name == "margin" else fill))
    return tuple(out)


def _up(m, x):
    """max(m, x) that keeps a NaN, as numpy's maximum does."""
    return x if (x > m or x != x) else m


def _accumulate(k0, kw, arm, lower, upper, vlim, elim, err, ee, app, cmd, lim, v, z, ang,
                e_sq, e_max, effort_sq, ee_sq, ee_max, ang_sq, ang_max, tv, tv_steady,
                load_max, margin, saturated, effort_over, speed_max, speed_over, beyond_max,
                outside, prev) -> None:  # fmt: skip
    """Fold samples k0 .. k0 + b - 1 of every lane into the running state, sample by sample."""
    b, lanes, nv = err.shape
    for r in range(b):
        k = k0 + r
        inside = k >= kw
        for i in range(lanes):
            if inside:
                for j in range(nv):
                    e = abs(err[r, i, j])
                    e_sq[i, j] += e * e
                    e_max[i, j] = _up(e_max[i, j], e)
                x = ee[r, i]
                ee_sq[i] += x * x
                ee_max[i] = _up(ee_max[i], x)
                x = ang[r, i]
                ang_sq[i] += x * x
                ang_max[i] = _up(ang_max[i], x)
            for j in range(nv):
                x = app[r, i, j]
                effort_sq[i, j] += x * x
            for m in range(arm.size):
                j = arm[m]
                a = app[r, i, j]
                if k > 0:
                    jump = abs(a - prev[i, m])
                    tv[i, m] += jump
                    if k - 1 >= kw:
                        tv_steady[i, m] += jump
                prev[i, m] = a
                load = abs(a)
                load_max[i, m] = _up(load_max[i, m], load)
                bound = lim[r, i, j]
                ratio = load / bound if bound > 0 else 1.0
                left = 1.0 - ratio
                if left < margin[i, m] or left != left:
                    margin[i, m] = left
                if abs(cmd[r, i, j]) > bound:
                    saturated[i, m] += 1.0
                if load > elim[m]:
                    effort_over[i, m] += 1.0
                speed = abs(v[r, i, j])
                speed_max[i, m] = _up(speed_max[i, m], speed)
                if speed > vlim[m]:
                    speed_over[i, m] += 1.0
                pos = z[r, i, j]
                below, above = lower[m] - pos, pos - upper[m]
                beyond = _up(_up(below, above), 0.0)
                beyond_max[i, m] = _up(beyond_max[i, m], beyond)
                if beyond > 0:
                    outside[i, m] += 1.0


_up = njit(_up)
_accumulate = njit(_accumulate)


class LaneMetrics:
    """Streaming metrics of N lanes of one robot over consecutive blocks of samples.

    Args:
        t: Sample times [s], (n,), increasing.
        transient: Start of the evaluation window t_tr [s] (checked by the caller).
        arm: Indices of the arm (actuated) joints among the nv coordinates.
        stall: Stall torque per arm joint [N m] (NaN: the run's peak torque normalises).
        limits: URDF (lower, upper, velocity, effort) per arm joint (``inf`` when none).
        oriented: Whether an orientation error series is given.
    """

    def __init__(self, t, transient: float, arm, stall, limits, oriented: bool = False) -> None:
        self.t = np.asarray(t, dtype=float)
        self.n = len(self.t)
        self.kw = int(np.argmax(self.t >= transient - 1e-12))
        self.transient = float(transient)
        self.arm = np.asarray(arm, dtype=int)
        self.stall = np.asarray(stall, dtype=float)
        self.lower, self.upper, self.vlim, self.elim = (np.asarray(x, float) for x in limits)
        self.oriented = oriented
        self.k = 0
        self.s = None  # running sums, maxima, minima and counts (_STATE), built on first add

    def add(self, err, ee, applied, commanded, limit, v, z, angle=None) -> None:
        """Take the next block of b samples of every lane.

        Args:
            err: Tracking error z - z_ref, angles wrapped (b, N, nv) [m or rad].
            ee: End-effector position error norm (b, N) [m].
            applied: Applied torque (b, N, nv) [N m].
            commanded: Commanded torque (b, N, nv) [N m].
            limit: Torque envelope (b, N, nv) [N m].
            v: Velocities (b, N, nv) [m/s or rad/s].
            z: Tracked coordinates (b, N, nv) [m or rad].
            angle: Orientation error (b, N) [rad] when ``oriented``.
        """
        b, lanes, nv = np.shape(err)
        if self.s is None:
            self.s = _state(lanes, nv, len(self.arm))
        ang = np.zeros((b, lanes)) if angle is None else angle
        args = (err, ee, applied, commanded, limit, v, z, ang)
        args = tuple(np.ascontiguousarray(x, dtype=float) for x in args)
        _accumulate(self.k, self.kw, self.arm, self.lower, self.upper, self.vlim, self.elim,
                    *args, *self.s)  # fmt: skip
        self.k += b

    def finish(self) -> list[dict]:
        """Per lane, the fields of :class:`~smc_mm.metrics.TrackingMetrics` (names excepted).

        ``joint_names``, ``coordinate_names`` and ``by_joint`` are left to the caller.
        """
        if self.k != self.n:
            raise ValueError(f"LaneMetrics took {self.k} of {self.n} samples")
        s, t, n, kw = dict(zip(_STATE, self.s)), self.t, self.n, self.kw
        nw = n - kw
        na = len(self.arm)
        lanes = s["effort_sq"].shape[0]
        zero = np.zeros((lanes, na))
        norm = np.where(np.isfinite(self.stall), self.stall, s["load_max"])
        norm = np.where(np.isfinite(self.stall) | (norm > 0), norm, 1.0)
        span = t[-1] - t[0]
        chat = s["tv"] / span / norm if n >= 2 else zero
        chat_steady = s["tv_steady"] / (t[-1] - t[kw]) / norm
        dt = float((t[-1] - t[0]) / (n - 1)) if n > 1 else 0.0
        with np.errstate(divide="ignore", invalid="ignore"):
            peak_ratio = np.where(np.isfinite(self.vlim), s["speed_max"] / self.vlim, 0.0)
            effort_ratio = np.where(np.isfinite(self.elim), s["load_max"] / self.elim, 0.0)
        coord_rms = np.sqrt(s["e_sq"] / nw)
        cols = {
            "ee_rms_error_m": np.sqrt(s["ee_sq"] / nw),
            "ee_max_error_m": s["ee_max"],
            "joint_rms_error": coord_rms[:, self.arm],
            "joint_max_error": s["e_max"][:, self.arm],
            "chattering_index": chat,
            "chattering_index_steady": chat_steady,
            "saturation_margin": np.clip(s["margin"], 0.0, 1.0),
            "saturated_fraction": s["saturated"] / n,
            "control_effort_rms": np.sqrt(s["effort_sq"] / n)[:, self.arm],
            "time_above_velocity_limit_s": s["speed_over"] * dt,
            "peak_speed_ratio": peak_ratio,
            "position_limit_excursion": s["beyond_max"],
            "time_outside_position_limits_s": s["outside"] * dt,
            "time_above_effort_s": s["effort_over"] * dt,
            "peak_effort_ratio": effort_ratio,
            "coordinate_rms_error": coord_rms,
            "coordinate_max_error": s["e_max"],
            "coordinate_effort_rms": np.sqrt(s["effort_sq"] / n),
        }
        if self.oriented:
            cols["orientation_rms_error_rad"] = np.sqrt(s["ang_sq"] / nw)
            cols["orientation_max_error_rad"] = s["ang_max"]
        lists = {k: v.tolist() for k, v in cols.items()}
        vlim = [float(x) if np.isfinite(x) else None for x in self.vlim]
        elim = [float(x) if np.isfinite(x) else None for x in self.elim]
        out = []
        for i in range(lanes):
            rec = {"transient": self.transient}
            for k, v in lists.items():
                rec[k] = v[i]
            if not self.oriented:
                rec["orientation_rms_error_rad"] = rec["orientation_max_error_rad"] = None
            rec["velocity_limit"] = list(vlim)
            rec["effort_limit"] = list(elim)
            out.append(rec)
        return out
