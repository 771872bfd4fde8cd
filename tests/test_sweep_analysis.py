"""What the sweep pictures show: Pareto front, grid maps, ECDFs (plain numpy), and the figures."""

from __future__ import annotations

import numpy as np
import pandas as pd

from smc_mm.scenario.sweep import GridAxis
from smc_mm.sweep.analysis import derived_metrics, ecdf, grid_map, pareto_front


def brute_front(x, y):
    n = len(x)
    on = np.zeros(n, dtype=bool)
    for i in range(n):
        if not (np.isfinite(x[i]) and np.isfinite(y[i])):
            continue
        dominated = False
        for j in range(n):
            if not (np.isfinite(x[j]) and np.isfinite(y[j])):
                continue
            if x[j] <= x[i] and y[j] <= y[i] and (x[j] < x[i] or y[j] < y[i]):
                dominated = True
                break
        on[i] = not dominated
    return on


def test_pareto_front_matches_the_brute_force_definition():
    """On seeded random clouds with ties, duplicates and NaNs: same mask as the O(n^2) rule."""
    rng = np.random.default_rng(11)
    for trial in range(30):
        n = int(rng.integers(1, 60))
        x = rng.integers(0, 8, n).astype(float)  # coarse values: many ties
        y = rng.integers(0, 8, n).astype(float)
        if trial % 3 == 0:
            x[rng.integers(0, n)] = np.nan
        assert np.array_equal(pareto_front(x, y), brute_front(x, y)), trial


def test_ecdf_is_the_fraction_at_or_below():
    """ecdf: sorted finite values and i/n."""
    v, f = ecdf([3.0, np.nan, 1.0, 2.0])
    assert v.tolist() == [1.0, 2.0, 3.0] and f.tolist() == [1 / 3, 2 / 3, 1.0]


def test_grid_map_is_the_median_over_other_axes():
    """Cell (y, x) holds the median of the cases at (x, y), NaN left out; empty cells NaN."""
    params = {"x": [1, 1, 1, 2, 2], "y": [5, 5, 5, 5, 5]}
    z = grid_map(params, [1.0, 3.0, np.nan, 4.0, 6.0], [1, 2], [5, 7])
    assert z[0].tolist() == [2.0, 5.0] and np.isnan(z[1]).all()


def test_derived_metrics_reduce_over_joints():
    """Chattering: max over the joints; margin: min over them; NaN rows stay NaN."""
    df = pd.DataFrame(
        {
            "ee_rms_error_m": [0.1, np.nan],
            "chattering_index.j1": [1.0, np.nan],
            "chattering_index.j2": [3.0, np.nan],
            "saturation_margin.j1": [0.2, np.nan],
            "saturation_margin.j2": [0.5, np.nan],
        }
    )
    d = derived_metrics(df)
    assert d["chattering"][0] == 3.0 and d["margin"][0] == 0.2
    assert np.isnan(d["chattering"][1]) and np.isnan(d["margin"][1])


def test_figures_draw_from_a_table():
    """Heat maps (log axes for logspace), Pareto and Monte Carlo figures build from a table."""
    import matplotlib

    matplotlib.use("Agg")
    from smc_mm.plotting.sweep import plot_heatmaps, plot_montecarlo, plot_pareto

    lam = GridAxis("lambda", (20.0, 50.0, 100.0), "logspace")
    k = GridAxis("k", (10.0, 50.0, 100.0))
    rows = []
    rng = np.random.default_rng(2)
    for i, (a, b) in enumerate([(a, b) for a in lam.values for b in k.values]):
        rows.append(
            {
                "case": i,
                "case_id": f"c{i}",
                "lambda": a,
                "k": b,
                "status": "ok",
                "ee_rms_error_m": rng.uniform(1e-4, 1e-2),
                "chattering_index.joint_1": rng.uniform(0.1, 100),
                "saturation_margin.joint_1": rng.uniform(0, 1),
            }
        )
    df = pd.DataFrame(rows)
    fig = plot_heatmaps(df, lam, k)
    ax = fig.axes[0]
    assert ax.get_xscale() == "log" and ax.get_yscale() == "linear"
    marked = [p for p in ax.patches if p.get_gid() == "paper_case"]
    assert len(marked) == 4  # the paper's four cases are all on this grid: their cells outlined
    plot_pareto(df)
    plot_montecarlo(df)
    import matplotlib.pyplot as plt

    plt.close("all")


def test_grid_map_is_the_median_of_each_cells_finite_values():
    """Per cell, np.median of its cases' finite values (odd and even counts, NaN cases, cases
    off the grid, empty cells NaN), against the definition evaluated cell by cell."""
    rng = np.random.default_rng(7)
    xs, ys = np.array([10.0, 20.0, 50.0, 70.0]), np.array([1.0, 5.0, 9.0])
    n = 300
    px, py = rng.choice(xs[:3], n), rng.choice(ys, n)  # x = 70 stays empty
    px[:4] = 99.0  # off the grid
    v = rng.standard_normal(n)
    v[rng.random(n) < 0.2] = np.nan
    want = np.full((3, 4), np.nan)
    for r, y in enumerate(ys):
        for c, x in enumerate(xs):
            sel = v[(px == x) & (py == y)]
            sel = sel[np.isfinite(sel)]
            if len(sel):
                want[r, c] = np.median(sel)
    got = grid_map({"x": px, "y": py}, v, xs, ys)
    assert np.array_equal(got, want, equal_nan=True) and np.isnan(got[:, 3]).all()
