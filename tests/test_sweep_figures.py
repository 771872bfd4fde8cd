"""Sweep heat maps and Pareto front: cells centred on the grid, values and the paper's cases in
them, and Pareto labels that name the parameters without covering one another."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402
from figure_checks import text_overlaps, texts_outside  # noqa: E402

from smc_mm.paper import PAPER_CASES  # noqa: E402
from smc_mm.plotting.sweep import plot_heatmaps, plot_pareto  # noqa: E402
from smc_mm.scenario.sweep import GridAxis  # noqa: E402


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def table(x_axis, y_axis, draws: int = 2, seed: int = 4) -> pd.DataFrame:
    """A sweep table over two axes, ``draws`` rows per grid point, seeded random metrics."""
    rng = np.random.default_rng(seed)
    rows = []
    for a in x_axis.values:
        for b in y_axis.values:
            for _ in range(draws):
                i = len(rows)
                rows.append(
                    {
                        "case": i,
                        "case_id": f"c{i}",
                        x_axis.name: a,
                        y_axis.name: b,
                        "status": "ok",
                        "ee_rms_error_m": rng.uniform(1e-4, 1e-2),
                        "chattering_index.joint_1": rng.uniform(0.1, 100),
                        "chattering_index.joint_2": rng.uniform(0.1, 100),
                        "saturation_margin.joint_1": rng.uniform(0, 1),
                        "saturation_margin.joint_2": rng.uniform(0, 1),
                    }
                )
    return pd.DataFrame(rows)


def _mesh_edges(ax):
    coords = ax.collections[0].get_coordinates()  # (ny + 1, nx + 1, 2) corners
    return coords[0, :, 0], coords[:, 0, 1]


def test_log_cells_are_centred_on_a_logspace_grid_linear_on_a_linspace_one():
    """logspace: log axis, each value the geometric centre of its cell; linspace: arithmetic."""
    lam = GridAxis("lambda", tuple(np.geomspace(10.0, 1000.0, 5)), "logspace")
    k = GridAxis("k", tuple(np.linspace(5.0, 45.0, 5)), "linspace")
    fig = plot_heatmaps(table(lam, k), lam, k)
    for ax in fig.axes[:3]:  # the three maps (their colour bars come after)
        ex, ey = _mesh_edges(ax)
        assert ax.get_xscale() == "log" and ax.get_yscale() == "linear"
        assert len(ex) == 6 and len(ey) == 6  # one cell per grid point
        np.testing.assert_allclose(np.sqrt(ex[:-1] * ex[1:]), lam.values, rtol=1e-12)
        np.testing.assert_allclose((ey[:-1] + ey[1:]) / 2, k.values, rtol=1e-12)
        assert ax.get_xlim() == pytest.approx((ex[0], ex[-1]))


def test_uneven_list_grid_puts_edges_halfway_between_values():
    """A listed grid: inner edges at the midpoints, outer cells as wide as their neighbours."""
    lam = GridAxis("lambda", (20.0, 50.0, 100.0))
    k = GridAxis("k", (10.0, 50.0, 100.0))
    ex, ey = _mesh_edges(plot_heatmaps(table(lam, k), lam, k).axes[0])
    np.testing.assert_allclose(ex, [5.0, 35.0, 75.0, 125.0])
    np.testing.assert_allclose(ey, [-10.0, 30.0, 75.0, 125.0])


def test_small_grid_writes_each_cells_median_in_it():
    """Each cell's text is the median of its rows (two draws), placed at the grid point."""
    lam = GridAxis("lambda", (20.0, 50.0, 100.0), "logspace")
    k = GridAxis("k", (10.0, 50.0, 100.0))
    df = table(lam, k, draws=2)
    fig = plot_heatmaps(df, lam, k)
    medians = df.groupby(["lambda", "k"])["ee_rms_error_m"].median() * 1e3
    texts = [t for t in fig.axes[0].texts if t.get_gid() == "cell_value"]
    assert len(texts) == 9
    for t in texts:
        x, y = t.get_position()
        assert float(t.get_text()) == pytest.approx(medians[(x, y)], rel=5e-3)
    worst = df.groupby(["lambda", "k"])[["chattering_index.joint_1", "chattering_index.joint_2"]]
    chatter = worst.apply(lambda g: np.median(g.max(axis=1)))
    for t in (t for t in fig.axes[1].texts if t.get_gid() == "cell_value"):
        assert float(t.get_text()) == pytest.approx(chatter[t.get_position()], rel=5e-3)
    assert not text_overlaps(fig) and not texts_outside(fig)


def test_large_grid_writes_no_values_and_narrow_cells_drop_theirs():
    """11 columns: no values; a listed grid with a sliver cell: values only where they fit."""
    lam = GridAxis("lambda", tuple(np.geomspace(10.0, 200.0, 11)), "logspace")
    k = GridAxis("k", (10.0, 100.0), "logspace")
    fig = plot_heatmaps(table(lam, k, draws=1), lam, k)
    assert not [t for ax in fig.axes for t in ax.texts if t.get_gid() == "cell_value"]
    lam = GridAxis("lambda", (10.0, 10.2, 100.0))
    fig = plot_heatmaps(table(lam, k, draws=1), lam, k)
    shown = {t.get_position()[0] for t in fig.axes[0].texts if t.get_gid() == "cell_value"}
    assert shown == {100.0}  # 10 in [9.9, 10.1], too narrow; 10.2 in [10.1, 55.1], off centre
    assert not text_overlaps(fig) and not texts_outside(fig)


def test_paper_cases_are_outlined_on_the_grid_and_marked_between():
    """On the grid: the cell holding (lambda, k) outlined; inside it but off the grid: a marker."""
    lam = GridAxis("lambda", (20.0, 50.0, 100.0))
    k = GridAxis("k", (10.0, 50.0, 100.0))
    ax = plot_heatmaps(table(lam, k), lam, k).axes[0]
    boxes = [p for p in ax.patches if p.get_gid() == "paper_case"]
    centres = {(p.get_x() + p.get_width() / 2, p.get_y() + p.get_height() / 2) for p in boxes}
    cell_of = {20.0: 20.0, 50.0: 55.0, 100.0: 100.0}  # lambda cells [5,35], [35,75], [75,125]
    k_cell = {10.0: 10.0, 50.0: 52.5, 100.0: 100.0}  # k cells [-10,30], [30,75], [75,125]
    assert centres == {(cell_of[a], k_cell[b]) for a, b in PAPER_CASES}
    k = GridAxis("k", (5.0, 30.0, 120.0), "logspace")  # k = 10, 50, 100 between grid points
    ax = plot_heatmaps(table(lam, k), lam, k).axes[0]
    marks = [ln for ln in ax.lines if ln.get_gid() == "paper_case"]
    assert sorted((ln.get_xdata()[0], ln.get_ydata()[0]) for ln in marks) == sorted(PAPER_CASES)
    swapped = plot_heatmaps(table(k, lam), k, lam).axes[0]  # k across: marks at (k, lambda)
    got = sorted((ln.get_xdata()[0], ln.get_ydata()[0]) for ln in swapped.lines)
    assert got == sorted((b, a) for a, b in PAPER_CASES)
    other = GridAxis("boundary", (0.01, 0.1))
    assert not plot_heatmaps(table(lam, other), lam, other).axes[0].lines


def test_pareto_labels_name_the_parameters_of_front_points():
    """Labels read "λ=…, k=…" of non-dominated cases (brute force), inside the axes, apart."""
    lam = GridAxis("lambda", (10.0, 20.0, 50.0, 100.0))
    k = GridAxis("k", (5.0, 10.0, 50.0, 100.0))
    df = table(lam, k, draws=1, seed=9)
    fig = plot_pareto(df)
    ax = fig.axes[0]
    ee = df["ee_rms_error_m"].to_numpy() * 1e3
    ch = df[["chattering_index.joint_1", "chattering_index.joint_2"]].max(axis=1).to_numpy()
    front = [
        i
        for i in range(len(df))
        if not any(
            ee[j] <= ee[i] and ch[j] <= ch[i] and (ee[j], ch[j]) != (ee[i], ch[i])
            for j in range(len(df))
        )
    ]
    expected = {f"λ={df['lambda'][i]:g}, k={df['k'][i]:g}": (ee[i], ch[i]) for i in front}
    labels = [t for t in ax.texts if t.get_gid() == "pareto_label"]
    assert labels and len(labels) <= len(front)
    for t in labels:
        assert t.get_text() in expected and t.xy == pytest.approx(expected[t.get_text()])
    assert not text_overlaps(fig) and not texts_outside(fig)


def test_a_crowded_front_keeps_its_labels_apart():
    """Forty front points on a tight curve: at most max_labels labels, none over another."""
    n = 40
    x = np.geomspace(1e-4, 1.1e-4, n)  # a crowded front: the points nearly coincide
    df = pd.DataFrame(
        {
            "case_id": [f"c{i}" for i in range(n)],
            "lambda": np.linspace(10, 100, n),
            "k": np.linspace(5, 50, n),
            "status": "ok",
            "ee_rms_error_m": x,
            "chattering_index.joint_1": 1.0 / x,
            "saturation_margin.joint_1": 0.5,
        }
    )
    fig = plot_pareto(df, max_labels=12)
    labels = [t for t in fig.axes[0].texts if t.get_gid() == "pareto_label"]
    assert 1 <= len(labels) <= 12
    assert not text_overlaps(fig) and not texts_outside(fig)


def test_label_obstacle_check_agrees_with_matplotlibs_bbox_overlaps():
    """The vectorised obstacle test decides as Bbox.overlaps does, on seeded random boxes."""
    from matplotlib.transforms import Bbox

    from smc_mm.plotting.sweep import _overlaps

    rng = np.random.default_rng(1)
    hits = 0
    for _ in range(2000):
        a = rng.uniform(0, 10, 2)
        box = Bbox([a, a + rng.uniform(0.1, 3, 2)])
        c = rng.uniform(0, 10, (5, 2))
        d = c + rng.uniform(0.1, 3, (5, 2))
        want = any(box.overlaps(Bbox([ci, di])) for ci, di in zip(c, d))
        assert _overlaps(box, np.hstack([c, d])) == want
        hits += want
    assert 200 < hits < 1800  # both answers were tried
    assert not _overlaps(box, np.empty((0, 4)))
