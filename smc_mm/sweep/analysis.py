"""What the sweep pictures show, computed in plain numpy (the figures only draw it).

- :func:`pareto_front`: the non-dominated cases of two costs to minimise;
- :func:`grid_map`: a metric over two swept grid parameters (median over the others);
- :func:`ecdf`: the empirical distribution function of a metric;
- :func:`derived_metrics`: per case, the ee RMS [m], the largest chattering index over the
  arm joints and the smallest saturation margin over them.
"""

from __future__ import annotations

import numpy as np

from ..paper import PAPER_CASES

__all__ = ["PAPER_CASES", "derived_metrics", "ecdf", "grid_map", "pareto_front"]


def pareto_front(x, y) -> np.ndarray:
    """Mask of the points no other point dominates, both costs minimised.

    Point ``j`` dominates ``i`` when ``x_j <= x_i`` and ``y_j <= y_i`` with one inequality
    strict.  Non-finite points are never on the front (and dominate nothing).  Exact
    duplicates of a front point are on the front too.  O(n log n).

    Args:
        x: First cost, shape (n,).
        y: Second cost, shape (n,).

    Returns:
        Boolean array (n,).
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    on = np.zeros(len(x), dtype=bool)
    idx = np.flatnonzero(np.isfinite(x) & np.isfinite(y))
    order = idx[np.lexsort((y[idx], x[idx]))]  # by x, then y
    best_y = np.inf
    prev = None
    for i in order:
        if prev is not None and x[i] == x[prev] and y[i] == y[prev]:
            on[i] = on[prev]
        elif y[i] < best_y:
            on[i] = True
            best_y = y[i]
        prev = i
    return on


def ecdf(values) -> tuple[np.ndarray, np.ndarray]:
    """(sorted finite values, fraction of values <= each)."""
    v = np.sort(np.asarray(values, dtype=float)[np.isfinite(values)])
    return v, np.arange(1, len(v) + 1) / max(len(v), 1)


def derived_metrics(df) -> dict[str, np.ndarray]:
    """Per case: ``ee_rms`` [m], ``chattering`` (max over arm joints), ``margin`` (min)."""
    n = len(df)

    def reduce(prefix, fn):
        cols = [c for c in df.columns if c.startswith(prefix)]
        if not cols:
            return np.full(n, np.nan)
        a = df[cols].to_numpy(dtype=float)
        with np.errstate(all="ignore"):
            out = fn(a, axis=1)
        return np.where(np.all(np.isfinite(a), axis=1), out, np.nan)

    ee = (
        df["ee_rms_error_m"].to_numpy(dtype=float) if "ee_rms_error_m" in df else np.full(n, np.nan)
    )
    return {
        "ee_rms": ee,
        "chattering": reduce("chattering_index.", np.max),
        "margin": reduce("saturation_margin.", np.min),
    }


def grid_map(params: dict, values, xs, ys) -> np.ndarray:
    """A metric on the (y, x) grid of two swept parameters: the median over other axes.

    Args:
        params: Per case, the values of the two parameters: ``{"x": (n,), "y": (n,)}``.
        values: The metric per case (n,); NaN (a failed case) is left out of the median.
        xs: Grid values of x.
        ys: Grid values of y.

    Returns:
        Array (len(ys), len(xs)); NaN where no finite value falls.
    """
    px = np.asarray(params["x"], dtype=float)
    py = np.asarray(params["y"], dtype=float)
    v = np.asarray(values, dtype=float)
    out = np.full((len(ys), len(xs)), np.nan)
    col = {float(x): c for c, x in reversed(list(enumerate(xs)))}  # first index of a value
    row = {float(y): r for r, y in reversed(list(enumerate(ys)))}
    cell = np.array(
        [row.get(b, -1) * len(xs) + col.get(a, -1) if a in col and b in row else -1
         for a, b in zip(px.tolist(), py.tolist())], dtype=np.int64,
    )  # fmt: skip
    ok = (cell >= 0) & np.isfinite(v)
    cell, v = cell[ok], v[ok]
    order = np.lexsort((v, cell))  # by cell, then by value: each cell's values sorted
    cell, v = cell[order], v[order]
    starts = np.flatnonzero(np.r_[True, cell[1:] != cell[:-1]]) if len(cell) else cell
    ends = np.r_[starts[1:], len(cell)]
    m = ends - starts
    lo, hi = v[starts + (m - 1) // 2], v[starts + m // 2]
    # np.median of the sorted values: the middle one, or the mean of the two middle ones
    med = np.where(m % 2 == 1, lo, (lo + hi) / 2)
    out.flat[cell[starts]] = med
    return out
