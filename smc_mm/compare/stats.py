r"""The league table's numbers: per-draw scalar metrics and their confidence intervals.

Per draw (one sweep record; :mod:`smc_mm.sweep.engine`), with :math:`J` the arm joints and
:math:`T` the run's duration [s]:

- ``ee_rms_m``, ``ee_max_m``: end-effector RMS and max error [m] after the transient;
- ``chattering``: :math:`\frac{1}{|J|}\sum_{j\in J}` ``chattering_index.<j>`` [-] (the
  mean over arm joints of the total-variation rate of the applied torque, normalised as in
  :func:`smc_mm.metrics.compute_metrics`);
- ``energy``: :math:`T \sum_{j\in J} \tau_{rms,j}^2 \approx \int_0^T \sum_j \tau_j^2\,dt`
  [N² m² s] from ``control_effort_rms.<j>`` (RMS of the applied torque over the whole run);
- ``saturated``: :math:`\max_{j\in J}` ``saturated_fraction.<j>`` [-], the share of control
  steps at which the most saturated joint's command exceeded its envelope.

A draw *fails* when its status is not ``ok`` (diverged, or a drawn value out of range); the
metrics are summarised over the draws that did not fail, the failure rate over all draws.

Intervals, at level :math:`c` (``compare.confidence``):

- a metric's mean: seeded percentile bootstrap: :math:`B` = :data:`BOOTSTRAP` resamples of
  the :math:`n` values with replacement, indices ``default_rng([seed, i, m]).integers(0, n,
  (B, n))`` for controller :math:`i` and metric :math:`m` (in :data:`METRICS` order); the
  bounds are the :math:`(1-c)/2` and :math:`(1+c)/2` quantiles (``numpy.quantile``, linear)
  of the :math:`B` resampled means.  ``NaN`` with fewer than 2 values.
- the failure rate :math:`\hat p = f/n`: Wilson score interval,
  :math:`\frac{\hat p + z^2/2n}{1 + z^2/n} \pm \frac{z}{1 + z^2/n}
  \sqrt{\hat p(1-\hat p)/n + z^2/4n^2}` with :math:`z = \Phi^{-1}((1+c)/2)`.
"""

from __future__ import annotations

import math
from statistics import NormalDist

import numpy as np

__all__ = [
    "BOOTSTRAP",
    "METRICS",
    "bootstrap_ci",
    "draw_metrics",
    "league_row",
    "wilson",
]

#: Scalar metrics per draw: column -> (label, unit).
METRICS = {
    "ee_rms_m": ("ee RMS error", "m"),
    "ee_max_m": ("ee max error", "m"),
    "chattering": ("chattering index", "-"),
    "energy": ("control energy", "N^2 m^2 s"),
    "saturated": ("saturated share", "-"),
}

#: Bootstrap resamples per interval.
BOOTSTRAP = 2000


def draw_metrics(record: dict, joints, duration: float) -> dict:
    """The scalar metrics of one sweep record (NaN for a failed draw); see the module docs."""
    if record.get("status") != "ok":
        return {m: math.nan for m in METRICS}
    chat = [float(record[f"chattering_index.{j}"]) for j in joints]
    effort = [float(record[f"control_effort_rms.{j}"]) for j in joints]
    sat = [float(record[f"saturated_fraction.{j}"]) for j in joints]
    return {
        "ee_rms_m": float(record["ee_rms_error_m"]),
        "ee_max_m": float(record["ee_max_error_m"]),
        "chattering": float(np.mean(chat)) if chat else math.nan,
        "energy": float(duration * sum(x * x for x in effort)),
        "saturated": float(max(sat)) if sat else math.nan,
    }


def bootstrap_ci(values, confidence: float, seed: int, controller: int, metric: int):
    """(lower, upper) percentile-bootstrap bounds of the mean of ``values``."""
    x = np.asarray(values, dtype=float)
    n = x.size
    if n < 2:
        return math.nan, math.nan
    rng = np.random.default_rng([seed, controller, metric])
    means = x[rng.integers(0, n, (BOOTSTRAP, n))].mean(axis=1)
    lo, hi = np.quantile(means, [(1 - confidence) / 2, (1 + confidence) / 2])
    return float(lo), float(hi)


def wilson(failures: int, n: int, confidence: float) -> tuple[float, float]:
    """Wilson score interval of a proportion ``failures / n`` (NaN, NaN when n = 0)."""
    if n == 0:
        return math.nan, math.nan
    z = NormalDist().inv_cdf((1 + confidence) / 2)
    p = failures / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z / denom * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    lo = 0.0 if failures == 0 else max(0.0, centre - half)  # exact at the ends: no rounding
    hi = 1.0 if failures == n else min(1.0, centre + half)
    return lo, hi


def league_row(name: str, law: str, rows: list[dict], confidence: float, seed: int, i: int):
    """One league-table row from the per-draw rows (``status`` and :data:`METRICS` columns)."""
    n = len(rows)
    ok = [r for r in rows if r["status"] == "ok"]
    f = n - len(ok)
    lo, hi = wilson(f, n, confidence)
    out = {
        "controller": name,
        "law": law,
        "draws": n,
        "failed": f,
        "failure_rate": f / n if n else math.nan,
        "failure_rate_lo": lo,
        "failure_rate_hi": hi,
    }
    for m, col in enumerate(METRICS):
        x = np.array([r[col] for r in ok], dtype=float)
        out[f"{col}_mean"] = float(x.mean()) if x.size else math.nan
        out[f"{col}_lo"], out[f"{col}_hi"] = bootstrap_ci(x, confidence, seed, i, m)
        out[f"{col}_median"] = float(np.median(x)) if x.size else math.nan
    return out
