"""Notebook views of results: DataFrames, the HTML summary, plot(), show(), sweep.load."""

from __future__ import annotations

import copy
import csv
import html
import json
import shutil

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from sweep_files import paper_body, write  # noqa: E402

import smc_mm.sweep  # noqa: E402
from smc_mm import compute_metrics, load_scenario  # noqa: E402
from smc_mm.errors import ConfigError, OutputFolderError, ResultFileError  # noqa: E402
from smc_mm.runner import run_case  # noqa: E402
from smc_mm.viewer import notebook  # noqa: E402

TRANSIENT = 0.1


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    """0.3 s of the paper's first case (lambda=50, k=10) through the scenario runner."""
    folder = tmp_path_factory.mktemp("nb")
    scenario = load_scenario(write(folder, paper_body(duration=0.3, transient=TRANSIENT)))
    return run_case(scenario, scenario.case_list()[0])


def _ee_rms(r, tr: float) -> float:
    keep = np.asarray(r.t) >= tr
    d = np.asarray(r.ee_pos)[keep] - np.asarray(r.ee_ref)[keep]
    return float(np.sqrt(np.mean(np.sum(d * d, axis=1))))


def test_to_dataframe_columns_are_the_arrays(result):
    """Every named column equals its array; e wraps angles; ee_error is the distance."""
    df = result.to_dataframe()
    assert len(df) == len(result.t)
    np.testing.assert_array_equal(df["t"], result.t)
    for i, name in enumerate(result.coordinate_names):
        for key in ("z", "z_ref", "zd", "zd_ref", "tau_cmd", "tau_applied", "tau_limit", "s"):
            np.testing.assert_array_equal(df[f"{key}.{name}"], getattr(result, key)[:, i])
        raw = result.z[:, i] - result.z_ref[:, i]
        want = np.angle(np.exp(1j * raw)) if name == "base_yaw" else raw
        np.testing.assert_allclose(df[f"e.{name}"], want, rtol=0, atol=1e-12)
    for i, axis in enumerate("xyz"):
        np.testing.assert_array_equal(df[f"ee.{axis}"], result.ee_pos[:, i])
        np.testing.assert_array_equal(df[f"ee_ref.{axis}"], result.ee_ref[:, i])
    dist = np.sqrt(np.sum((result.ee_pos - result.ee_ref) ** 2, axis=1))
    np.testing.assert_allclose(df["ee_error"], dist, rtol=1e-12, atol=0)
    for i, axis in enumerate(("x", "y", "yaw")):
        np.testing.assert_array_equal(df[f"base.{axis}"], result.base_pose[:, i])


def test_to_dataframe_holds_the_controller_state(result):
    """A law's state histories appear as <state>.<coordinate> columns."""
    r = copy.copy(result)
    r.controller_state = {"k_hat": np.arange(len(r.t) * 5, dtype=float).reshape(-1, 5)}
    df = r.to_dataframe()
    np.testing.assert_array_equal(df["k_hat.joint_2"], r.controller_state["k_hat"][:, 4])


def test_repr_html_shows_robot_law_gains_and_the_ee_rms(result):
    """The summary names the robot and law, its gains, and the ee RMS computed from the arrays."""
    text = result._repr_html_()
    assert "mm2link.urdf" in text and "planar" in text
    assert "smc (lambda=50, k=10, boundary=0.05, switching=arctan)" in text
    assert f"{_ee_rms(result, TRANSIENT):.6g} m" in text
    assert "limits hit</th><td style='text-align:left'>none" in text
    assert "torque saturated</th><td style='text-align:left'>never" in text


def test_repr_html_names_saturated_joints_and_limits_hit(result):
    """A joint commanded past its envelope half the time, and one past its URDF range, show."""
    r = copy.deepcopy(result)
    n = len(r.t)
    r.tau_cmd[: n // 2, 4] = 2.0 * r.tau_limit[: n // 2, 4]
    r.z[n - 5 :, 3] = 4.0  # joint_1, URDF range [-pi, pi]
    text = html.unescape(r._repr_html_())
    frac = 100.0 * np.count_nonzero(np.abs(r.tau_cmd[:, 4]) > r.tau_limit[:, 4]) / n
    assert f"joint_2 {frac:.1f} %" in text
    assert "joint_1 outside its position limits" in text


def test_repr_html_of_a_run_shorter_than_its_transient(result):
    """No metrics when fewer than two samples lie past the transient: said, not raised."""
    r = copy.deepcopy(result)
    r.metadata["scenario"]["metrics"]["transient"] = 5.0
    assert "run shorter than the transient window 5 s" in r._repr_html_()


def test_metrics_to_dataframe(result):
    """One row per coordinate; per-joint columns NaN on the base rows; run-wide in attrs."""
    m = compute_metrics(result, TRANSIENT)
    df = m.to_dataframe()
    assert list(df.index) == list(result.coordinate_names)
    assert df.attrs["ee_rms_error_m"] == pytest.approx(_ee_rms(result, TRANSIENT), rel=1e-12)
    keep = result.t >= TRANSIENT
    err = result.z[keep, 4] - result.z_ref[keep, 4]
    assert df.loc["joint_2", "rms_error"] == pytest.approx(np.sqrt(np.mean(err**2)), rel=1e-12)
    assert df.loc["joint_2", "joint_max_error"] == pytest.approx(np.max(np.abs(err)), rel=1e-12)
    assert df.loc["joint_1", "effort_limit"] == 34.67
    assert np.isnan(df.loc["base_x", "chattering_index"])
    for j, name in enumerate(m.joint_names):
        assert df.loc[name, "saturation_margin"] == m.saturation_margin[j]


@pytest.mark.parametrize("kind", ["errors", "paths", "torques", "angles"])
def test_plot_returns_a_figure(result, kind):
    """plot() draws without showing and returns the figure; nothing else is left open."""
    plt.close("all")
    fig = result.plot(kind)
    assert isinstance(fig, Figure) and fig.axes
    assert plt.get_fignums() in ([], [fig.number])
    plt.close("all")


def test_plot_rejects_an_unknown_kind(result):
    with pytest.raises(ConfigError, match=r"^plot kind 'bars' is not one of \['angles', "):
        result.plot("bars")


def test_show_outside_a_notebook_writes_the_replay(result, tmp_path):
    """Without a kernel show() writes the standalone replay and returns its path."""
    path = result.show(tmp_path / "r.html", fps=10)
    text = path.read_text(encoding="utf-8")
    assert path == tmp_path / "r.html" and "<html" in text.lower() and "meshcat" in text.lower()
    default = result.show(fps=10)
    assert default.is_file()
    shutil.rmtree(default.parent)


def test_show_in_a_notebook_displays_an_iframe(result, monkeypatch):
    """In a kernel show() displays the replay page inside an iframe (no file, no server)."""
    shown = []
    monkeypatch.setattr(notebook, "in_notebook", lambda: True)
    monkeypatch.setattr("IPython.display.display", lambda obj: shown.append(obj))
    assert result.show(fps=10) is None
    (obj,) = shown
    body = obj.data
    head = '<div class="smc-mm-replay"><iframe srcdoc="'
    assert body.startswith(head) and body.endswith("</iframe></div>")
    page = html.unescape(body[len(head) : body.index('" style=')])
    assert page.lower().lstrip().startswith(("<!doctype", "<html")) and "meshcat" in page.lower()


def test_not_in_a_notebook_here():
    """The test process is no kernel."""
    assert notebook.in_notebook() is False


@pytest.fixture(scope="module")
def sweep_dir(tmp_path_factory):
    folder = tmp_path_factory.mktemp("sw")
    text = paper_body(duration=0.2) + "\n[sweep]\nlambda = [20.0, 50.0]\nk = [10.0, 100.0]\n"
    scenario = load_scenario(write(folder, text))
    out = folder / "out"
    smc_mm.sweep.run_sweep(scenario, out, figures=False, report=False, quiet=True)
    return out


def test_sweep_load_is_the_written_table(sweep_dir):
    """load() gives the rows of results.csv (read here with the csv module) in case order."""
    df = smc_mm.sweep.load(sweep_dir)
    with open(sweep_dir / "results.csv", newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    assert len(df) == len(rows) == 4
    assert list(df["case"]) == [0, 1, 2, 3]
    for row, (_, got) in zip(rows, df.iterrows()):
        assert got["case_id"] == row["case_id"] and got["status"] == row["status"]
        assert got["lambda"] == float(row["lambda"]) and got["k"] == float(row["k"])
        assert got["ee_rms_error_m"] == float(row["ee_rms_error_m"])
    summary = json.loads((sweep_dir / "summary.json").read_text(encoding="utf-8"))
    assert df.attrs["summary"]["cases"] == summary["cases"] == 4


def _one_line(exc) -> str:
    text = str(exc.value)
    assert "\n" not in text
    return text


def test_sweep_load_bad_folders(sweep_dir, tmp_path):
    """Missing, not a folder, no sweep, damaged summary or table, disagreeing counts."""
    with pytest.raises(OutputFolderError) as e:
        smc_mm.sweep.load(tmp_path / "nope")
    assert _one_line(e).startswith("sweep folder not found: ")
    (tmp_path / "f").write_text("x")
    with pytest.raises(OutputFolderError, match="is not a folder"):
        smc_mm.sweep.load(tmp_path / "f")
    with pytest.raises(OutputFolderError) as e:
        smc_mm.sweep.load(tmp_path)
    assert "holds no finished sweep" in _one_line(e)
    bad = tmp_path / "bad"
    shutil.copytree(sweep_dir, bad)
    (bad / "summary.json").write_text("{not json")
    with pytest.raises(ResultFileError) as e:
        smc_mm.sweep.load(bad)
    assert "summary.json" in _one_line(e)
    (bad / "summary.json").write_text(json.dumps({"cases": 5}))
    with pytest.raises(ResultFileError) as e:
        smc_mm.sweep.load(bad)
    assert "has 4 rows but" in _one_line(e) and "counts 5 cases" in _one_line(e)
    (bad / "summary.json").write_text(json.dumps({"cases": 4}))
    (bad / "results.parquet").write_bytes(b"PAR1 damaged")
    with pytest.raises(ResultFileError) as e:
        smc_mm.sweep.load(bad)
    assert "results.parquet" in _one_line(e)
    (bad / "results.parquet").unlink()
    assert len(smc_mm.sweep.load(bad)) == 4  # the CSV stands in
    (bad / "results.csv").write_text("a,b\n1,2\n")
    with pytest.raises(ResultFileError, match="no column 'case'"):
        smc_mm.sweep.load(bad)
