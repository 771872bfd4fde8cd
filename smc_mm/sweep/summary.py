"""The results table of a sweep (one row per case) and its ``summary.json``.

Columns: ``case`` (index), ``case_id``, the swept parameters, ``status`` (``ok``,
``diverged``, ``invalid``), ``diverged_at_s``, ``message``, then every metric of
:func:`~smc_mm.metrics.compute_metrics` flattened per coordinate name (NaN where a case has
no metrics).  The best and worst cases are those of smallest and largest end-effector RMS
error among the ``ok`` cases (the first in case order on a tie).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["best_worst", "build_table", "summarise", "write_table"]

RANKED_BY = "ee_rms_error_m"


def build_table(records: list[dict], params, metric_cols):
    """The table as a pandas DataFrame, rows in case order, columns as in the module docs."""
    import pandas as pd

    head = ["case", "case_id", *params, "status", "diverged_at_s", "message"]
    cols = head + [c for c in metric_cols if c not in head]
    extra = sorted({k for r in records for k in r} - set(cols))
    df = pd.DataFrame.from_records(records, columns=cols + extra)
    df = df.sort_values("case", kind="stable").reset_index(drop=True)
    for c in metric_cols + extra + ["diverged_at_s"]:
        if c in df and df[c].dtype == object:
            df[c] = pd.to_numeric(df[c])
    return df


def write_table(df, folder) -> list[str]:
    """Write ``results.csv`` and ``results.parquet`` atomically; returns their names."""
    from ..atomic import atomic_path

    with atomic_path(folder / "results.csv") as tmp:
        df.to_csv(tmp, index=False, float_format="%.17g")
    with atomic_path(folder / "results.parquet") as tmp:
        df.to_parquet(tmp, index=False)
    return ["results.csv", "results.parquet"]


def best_worst(df) -> tuple[int | None, int | None]:
    """Case indices of the smallest and the largest end-effector RMS among ``ok`` cases."""
    ok = df[(df["status"] == "ok") & np.isfinite(df.get(RANKED_BY, np.nan))]
    if ok.empty:
        return None, None
    values = ok[RANKED_BY].to_numpy()
    cases = ok["case"].to_numpy()
    return int(cases[int(np.argmin(values))]), int(cases[int(np.argmax(values))])


def _row(df, index: int, params) -> dict:
    row = df[df["case"] == index].iloc[0]
    out = {"case": int(index), "case_id": str(row["case_id"])}
    for p in params:
        v = row[p]
        out[p] = v.item() if hasattr(v, "item") else v
    out[RANKED_BY] = float(row[RANKED_BY])
    return out


def summarise(df, params, *, digest, seed, executor, timings, kept) -> dict:
    """The content of ``summary.json``."""
    n = len(df)
    counts = {s: int((df["status"] == s).sum()) for s in ("ok", "diverged", "invalid")}
    best, worst = best_worst(df)
    ok = df[df["status"] == "ok"]

    def stats(col):
        if col not in ok or ok.empty:
            return None
        x = ok[col].to_numpy(dtype=float)
        return {
            "min": float(np.nanmin(x)),
            "median": float(np.nanmedian(x)),
            "max": float(np.nanmax(x)),
        }

    metric_cols = [
        c for c in df.columns if c.startswith(("ee_", "chattering_index.", "saturation_margin."))
    ]
    return {
        "cases": n,
        "counts": counts,
        "failure_rate": (counts["diverged"] + counts["invalid"]) / n if n else math.nan,
        "best": _row(df, best, params) if best is not None else None,
        "worst": _row(df, worst, params) if worst is not None else None,
        "ranked_by": RANKED_BY,
        "metrics": {c: stats(c) for c in metric_cols},
        "spec_hash": digest,
        "seed": seed,
        "executor": executor,
        "timings": timings,
        "kept": kept,
    }
