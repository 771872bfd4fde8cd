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

Bits: every sum runs over time sample after sample, the order of numpy's ``axis=0``
reduction, whatever the number of lanes and wherever the blocks are cut (a block's first row
gets the running sum added before the block is reduced).  A single column, which numpy would
reduce pairwise instead, is reduced beside a zero column.  So a lane gives the same bits alone
(``compute_metrics``) and in any batch.
"""

from __future__ import annotations

import numpy as np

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


def _running_sum(acc: np.ndarray | None, block: np.ndarray) -> np.ndarray:
    """``acc + block[0] + block[1] + ...`` row after row (``block`` (b, ...) may be overwritten).

    numpy reduces ``axis=0`` row after row only over a C-ordered block of two or more columns;
    a fancy-indexed (F-ordered) block or a lone column it would reduce pairwise.
    """
    shape = block.shape[1:]
    flat = np.ascontiguousarray(block).reshape(len(block), -1)  # C order: rows are samples
    if acc is not None:
        flat[0] += acc.reshape(-1)
    if flat.shape[1] == 1:  # numpy reduces a lone column pairwise: keep it row after row
        flat = np.concatenate([flat, np.zeros_like(flat)], axis=1)
        return np.add.reduce(flat, axis=0)[:1].reshape(shape)
    return np.add.reduce(flat, axis=0).reshape(shape)


def _max(acc, block):
    m = np.max(block, axis=0)
    return m if acc is None else np.maximum(acc, m)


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
        self.prev = None  # the applied arm torques of the last sample seen
        self.s = {}  # running sums, maxima, minima and counts by name

    def _sum(self, key, block) -> None:
        if len(block):
            self.s[key] = _running_sum(self.s.get(key), block)

    def _max(self, key, block) -> None:
        if len(block):
            self.s[key] = _max(self.s.get(key), block)

    def _count(self, key, flags) -> None:
        c = flags.sum(axis=0)
        self.s[key] = c if key not in self.s else self.s[key] + c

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
        b, arm = len(ee), self.arm
        k0 = self.k
        self.k += b
        w = max(self.kw - k0, 0)  # first row of the block inside the window
        e = np.abs(err[w:])
        self._max("e_max", e)
        self._sum("e_sq", e**2)
        self._max("ee_max", ee[w:])
        self._sum("ee_sq", ee[w:] ** 2)
        if self.oriented:
            self._max("ang_max", angle[w:])
            self._sum("ang_sq", angle[w:] ** 2)
        self._sum("effort_sq", applied**2)
        a = applied[:, :, arm]
        x = a if self.prev is None else np.concatenate([self.prev[None], a])
        first = k0 if self.prev is None else k0 - 1  # sample of x[0]
        self.prev = a[-1].copy()
        jump = np.abs(np.diff(x, axis=0))  # row j: samples first + j, first + j + 1
        self._sum("tv", jump.copy())
        self._sum("tv_steady", jump[max(self.kw - first, 0) :])
        load = np.abs(a)
        self._max("load_max", load)
        lim = limit[:, :, arm]
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(lim > 0, load / lim, 1.0)
        m = np.min(1.0 - ratio, axis=0)
        self.s["margin"] = m if "margin" not in self.s else np.minimum(self.s["margin"], m)
        self._count("saturated", np.abs(commanded[:, :, arm]) > lim)
        self._count("effort_over", load > self.elim)
        speed = np.abs(v[:, :, arm])
        self._max("speed_max", speed)
        self._count("speed_over", speed > self.vlim)
        pos = z[:, :, arm]
        beyond = np.maximum(np.maximum(self.lower - pos, pos - self.upper), 0.0)
        self._max("beyond_max", beyond)
        self._count("outside", beyond > 0)

    def finish(self) -> list[dict]:
        """Per lane, the fields of :class:`~smc_mm.metrics.TrackingMetrics` (names excepted).

        ``joint_names``, ``coordinate_names`` and ``by_joint`` are left to the caller.
        """
        if self.k != self.n:
            raise ValueError(f"LaneMetrics took {self.k} of {self.n} samples")
        s, t, n, kw = self.s, self.t, self.n, self.kw
        nw = n - kw
        na = len(self.arm)
        lanes = s["effort_sq"].shape[0]
        zero = np.zeros((lanes, na))
        norm = np.where(np.isfinite(self.stall), self.stall, s.get("load_max", zero))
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
