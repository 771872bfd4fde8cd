"""Every figure the package writes is readable: no text on text, no text off the canvas, and no
two series of one axes (or one legend) in the same style.

The commands that write figures (``run``, ``paper``, ``sweep``, ``compare``; ``payload`` and
``replay`` write none) run in this process on tiny scenarios, with ``Figure.savefig`` wrapped to
check each figure as it is saved. The checks are in :mod:`figure_checks`; the last tests show
that each of them fails on a figure made bad on purpose.
"""

from __future__ import annotations

import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from figure_checks import colour_clashes, recording, text_overlaps, texts_outside  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from sweep_files import TINY_SWEEP, paper_body, write  # noqa: E402

import smc_mm.paper  # noqa: E402
from smc_mm.cli import main  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
FLAGS = ["--no-replay", "--no-report", "--quiet"]


def _short(name: str, duration: float = 0.15) -> str:
    """An example scenario's text, ``duration`` seconds long (transient 0.05 s)."""
    text = (EXAMPLES / name).read_text(encoding="utf-8")
    text = re.sub(r"(?m)^duration = [0-9.]+", f"duration = {duration}", text)
    return re.sub(r"(?m)^transient = [0-9.]+", "transient = 0.05", text)


def _compare_toml(tmp: Path) -> Path:
    """The paper compare example: every controller, 3 draws of 0.15 s."""
    text = _short("compare_paper.toml")
    text = re.sub(r"(?m)^samples = \d+", "samples = 3", text)
    return write(tmp, re.sub(r"(?m)^chunk = \d+", "chunk = 3", text), "compare")


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """{figure file: (overlaps, outside, clashes)} of every figure the commands saved."""
    root = tmp_path_factory.mktemp("figures")
    checks: dict[str, tuple] = {}
    save = Figure.savefig

    def checked(self, fname, *args, **kwargs):
        path = Path(fname)
        name = re.sub(r"^\.(.+?)\.[^.]+\.tmp\.\w+$", r"\1", path.name)  # atomic_path's temp
        top, *rest = path.parent.relative_to(root).parts  # outputs go to a hidden temp first
        top = re.sub(r"^\.([^.]+)\..*$", r"\1", top)
        key = "/".join([top, *rest, name])
        with recording() as texts:  # checked as drawn by the save itself
            save(self, fname, *args, **kwargs)
        checks[key] = (text_overlaps(texts), texts_outside(texts), colour_clashes(self))

    paper = write(root, _short_paper(), "paper")
    runs = {
        "run_spatial": _short("panda_tilted_circle.toml"),
        "run_diffdrive": _short("tiago_diffdrive_arc.toml"),
    }
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(Figure, "savefig", checked)
        mp.setattr(smc_mm.paper, "paper_scenario_path", lambda: paper)
        for out, text in runs.items():
            path = write(root, text, out)
            assert main(["run", str(path), "--out", str(root / out), *FLAGS]) == 0
        assert main(["paper", "--out", str(root / "paper"), *FLAGS]) == 0
        sweep = write(root, paper_body(0.15, 0.05) + TINY_SWEEP, "sweep_in")
        assert main(["sweep", str(sweep), "--out", str(root / "sweep"), "--quiet"]) == 0
        cmp = _compare_toml(root)
        assert main(["compare", str(cmp), "--out", str(root / "compare"), "--quiet"]) == 0
    plt.close("all")
    return root, checks


def _short_paper() -> str:
    text = smc_mm.paper.paper_scenario_path().read_text(encoding="utf-8")
    text = text.replace("duration = 10.0", "duration = 0.15")
    return text.replace("transient = 1.0", "transient = 0.05")


def test_every_figure_written_was_checked(written):
    """Each PNG in the outputs passed through the check, and every kind of figure is there."""
    root, checks = written
    pngs = {f"{p.parent.relative_to(root)}/{p.name}" for p in root.rglob("*.png")}
    assert pngs == set(checks)
    stems = {Path(k).stem for k in checks}
    expected = {"paths", "torques", "angles", "errors", "summary"}
    expected |= {"heatmaps", "pareto", "montecarlo", "compare_metrics", "compare_traces"}
    assert expected <= stems
    for folder in ("run_spatial", "run_diffdrive", "paper", "sweep", "compare"):
        assert any(k.startswith(folder) for k in checks), folder
    assert len([k for k in checks if k.startswith("paper/") and k.endswith("/paths.png")]) == 4


def test_no_text_overlaps_another(written):
    """Tick labels, titles, legends, bar and cell values: no two drawn texts intersect."""
    bad = {name: c[0] for name, c in written[1].items() if c[0]}
    assert not bad, bad


def test_no_text_leaves_the_figure(written):
    """Every drawn text lies inside the saved canvas."""
    bad = {name: c[1] for name, c in written[1].items() if c[1]}
    assert not bad, bad


def test_series_of_one_axes_are_told_apart(written):
    """No two legend entries of one axes or one figure legend share a colour and style."""
    bad = {name: c[2] for name, c in written[1].items() if c[2]}
    assert not bad, bad


def _many_joint_result(n_arm: int):
    from test_plotting_many_joints import _result

    return _result(n_arm)


@pytest.mark.parametrize("n_arm", [7, 12])
def test_summary_and_errors_give_up_to_12_joints_distinct_colours(n_arm):
    """summary.png's bars and the sliding-variable curves: one colour per joint, up to 12."""
    from smc_mm.plotting import plot_errors, plot_summary

    res = _many_joint_result(n_arm)
    rng = np.random.default_rng(3)
    cases = [
        {
            "lambda": lam,
            "k": k,
            "ee_rms_error_m": 1e-3,
            "chattering_index": list(rng.uniform(0.1, 2, n_arm)),
            "saturation_margin": list(rng.uniform(0, 1, n_arm)),
            "saturated_fraction": list(rng.uniform(0, 0.2, n_arm)),
        }
        for lam, k in smc_mm.paper.PAPER_CASES
    ]
    fig = plot_summary(cases)
    bars = fig.axes[1].get_legend_handles_labels()[0]
    colours = {tuple(b.patches[0].get_facecolor()) for b in bars}
    assert len(bars) == n_arm and len(colours) == n_arm
    assert not colour_clashes(fig) and not text_overlaps(fig) and not texts_outside(fig)
    fig = plot_errors(res)
    arm = [ln for ln in fig.axes[1].get_lines() if ln.get_gid() and ln.get_gid().startswith("s")]
    assert len(arm) == n_arm and len({ln.get_color() for ln in arm}) == n_arm
    assert not colour_clashes(fig)
    plt.close("all")


def test_each_check_fails_on_a_bad_figure():
    """Overlapping texts, a text off the canvas and two same-coloured series are all caught."""
    fig, ax = plt.subplots(figsize=(4, 3))
    ax.set_title("a title")
    assert not text_overlaps(fig) and not texts_outside(fig)
    ax.text(0.5, 1.02, "a title too", transform=ax.transAxes, ha="center")  # onto the title
    assert text_overlaps(fig) and not texts_outside(fig)
    fig.text(0.98, 0.5, "off the right edge")
    assert "off the right edge" in texts_outside(fig)
    ax.plot([0, 1], [0, 1], color="tab:blue", label="joint 1")
    ax.plot([0, 1], [1, 0], color="tab:green", label="joint 2")
    assert not colour_clashes(fig)
    ax.plot([0, 1], [0.5, 0.5], color="tab:blue", label="joint 7")
    assert colour_clashes(fig) == [("joint 1", "joint 7")]
    fig2, ax2 = plt.subplots()
    ax2.bar([0], [1], color="C0", label="a")
    ax2.bar([1], [2], color="C0", label="b")
    fig2.legend()
    assert ("a", "b") in colour_clashes(fig2)
    plt.close("all")


def test_a_tight_tick_axis_is_an_overlap():
    """Crowded tick labels (a hundred on a 3-inch axis) count as overlapping text."""
    fig, ax = plt.subplots(figsize=(3, 2))
    ax.set_xticks(np.arange(100), [f"tick {i}" for i in range(100)])
    assert text_overlaps(fig)
    plt.close("all")
