"""``smc-mm compare``: league statistics, common draws, failures, bad input, tuning.

The truths: the league's numbers recomputed here from the per-draw table by their formulas
(mean; percentile bootstrap with the documented generator; Wilson's interval against
tabulated values), the draws against ``numpy.random.default_rng([seed, axis])`` directly,
the per-draw metrics against ``compute_metrics`` on the kept run, and the tuning's choice
against a brute force over the same grid with ``smc_mm.runner.run_cases``.
"""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import tomllib
from conftest import to_toml

from smc_mm.cli import main
from smc_mm.compare import run_compare
from smc_mm.compare.stats import BOOTSTRAP, METRICS, draw_metrics, wilson
from smc_mm.compare.table import format_league
from smc_mm.metrics import compute_metrics
from smc_mm.result import SimulationResult
from smc_mm.scenario import scenario_from_dict

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
SAMPLES, SEED = 5, 31


def short(controllers, **compare) -> dict:
    """The paper compare example, 0.6 s long, with these controllers and compare keys."""
    d = tomllib.loads((EXAMPLES / "compare_paper.toml").read_text())
    d["simulation"]["duration"] = 0.6
    d["metrics"]["transient"] = 0.2
    d["compare"].update(samples=SAMPLES, seed=SEED, chunk=3, **compare)
    d["compare"]["controllers"] = controllers
    return d


def scenario(d):
    return scenario_from_dict(d, EXAMPLES, str(EXAMPLES / "compare_paper.toml"))


CONTROLLERS = [
    {"name": "classic", "law": "smc", "lambda": 50.0, "k": 10.0},
    {"name": "st", "law": "super_twisting", "lambda": 50.0, "L": 100.0},
    # a PD far too stiff for a 1 kHz zero-order hold: the sampled loop is unstable
    {"name": "wild", "law": "computed_torque", "kp": 1e8, "kd": 1e5},
]


@pytest.fixture(scope="module")
def league(tmp_path_factory):
    out = tmp_path_factory.mktemp("cmp") / "out"
    doc = run_compare(scenario(short(copy.deepcopy(CONTROLLERS))), out)
    return doc, out


def test_same_draws_reach_every_controller(league):
    doc, out = league
    draws = pd.read_parquet(out / "draws.parquet")
    axes = doc["draws"]["axes"]
    for a, axis in enumerate(axes):
        want = np.random.default_rng([SEED, a]).uniform(axis["a"], axis["b"], SAMPLES)
        for name in ("classic", "st", "wild"):
            got = draws.loc[draws["controller"] == name].sort_values("draw")[axis["name"]]
            np.testing.assert_array_equal(got.to_numpy(), want)


def test_league_statistics_recomputed_from_draws(league):
    doc, out = league
    draws = pd.read_parquet(out / "draws.parquet")
    table = pd.read_csv(out / "league.csv")
    c = doc["confidence"]
    for i, row in table.iterrows():
        mine = draws[draws["controller"] == row["controller"]]
        ok = mine[mine["status"] == "ok"]
        f = len(mine) - len(ok)
        assert row["failed"] == f and row["failure_rate"] == pytest.approx(f / len(mine))
        z = 1.959963984540054
        p, n = f / len(mine), len(mine)
        centre = (p + z * z / (2 * n)) / (1 + z * z / n)
        half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
        assert row["failure_rate_lo"] == pytest.approx(max(0.0, centre - half), abs=1e-12)
        assert row["failure_rate_hi"] == pytest.approx(min(1.0, centre + half), abs=1e-12)
        assert (row["failure_rate_lo"] == 0.0) == (f == 0)  # exactly 0 without failures
        for m, col in enumerate(METRICS):
            x = ok[col].to_numpy(dtype=float)
            if x.size < 2:
                assert math.isnan(row[f"{col}_lo"])
                continue
            assert row[f"{col}_mean"] == pytest.approx(x.sum() / x.size, rel=1e-12)
            idx = np.random.default_rng([SEED, i, m]).integers(0, x.size, (BOOTSTRAP, x.size))
            means = np.sort(x[idx].mean(axis=1))
            lo_pos, hi_pos = (BOOTSTRAP - 1) * (1 - c) / 2, (BOOTSTRAP - 1) * (1 + c) / 2
            lo = np.interp(lo_pos, np.arange(BOOTSTRAP), means)
            hi = np.interp(hi_pos, np.arange(BOOTSTRAP), means)
            assert row[f"{col}_lo"] == pytest.approx(lo, rel=1e-9, abs=1e-15)
            assert row[f"{col}_hi"] == pytest.approx(hi, rel=1e-9, abs=1e-15)
            assert x.min() <= row[f"{col}_lo"] <= row[f"{col}_mean"] <= row[f"{col}_hi"]


def test_wilson_against_tabulated_values():
    """Wilson 95 % intervals as tabulated (Newcombe 1998, method 3; z = 1.96)."""
    lo, hi = wilson(0, 10, 0.95)
    assert lo == 0.0 and hi == pytest.approx(0.2775, abs=1e-4)
    lo, hi = wilson(81, 263, 0.95)
    assert (lo, hi) == (pytest.approx(0.2553, abs=1e-4), pytest.approx(0.3662, abs=1e-4))
    lo, hi = wilson(15, 148, 0.95)
    assert (lo, hi) == (pytest.approx(0.0624, abs=1e-4), pytest.approx(0.1605, abs=1e-4))


def test_diverging_controller_counts_in_failure_rate(league):
    doc, out = league
    rows = {r["controller"]: r for r in doc["league"]}
    draws = pd.read_parquet(out / "draws.parquet")
    wild = draws[draws["controller"] == "wild"]
    assert (wild["status"] == "diverged").all()
    assert rows["wild"]["failure_rate"] == 1.0 and rows["wild"]["failed"] == SAMPLES
    assert rows["wild"]["failure_rate_lo"] > 0.5
    assert rows["classic"]["failed"] == 0 and rows["classic"]["failure_rate_hi"] < 0.5
    assert math.isnan(rows["wild"]["ee_rms_m_mean"])  # no metric from failed draws


def test_median_run_reproduces_its_draw_metrics(league):
    """The kept median-draw run, scored by compute_metrics, gives that draw's table row."""
    doc, out = league
    draws = pd.read_parquet(out / "draws.parquet")
    k = doc["median_draw"]["draw"]
    res = SimulationResult.load(out / "median" / "0" / "result.npz")
    met = compute_metrics(res, 0.2)
    joints = met.joint_names
    tau = res.tau_applied[:, list(res.arm_index)]
    energy = float(np.sum(np.mean(tau**2, axis=0)) * 0.6)
    row = draws[(draws["controller"] == "classic") & (draws["draw"] == k)].iloc[0]
    assert row["ee_rms_m"] == pytest.approx(met.ee_rms_error_m, rel=1e-12)
    assert row["chattering"] == pytest.approx(np.mean(met.chattering_index), rel=1e-12)
    assert row["energy"] == pytest.approx(energy, rel=1e-9)
    assert row["saturated"] == pytest.approx(max(met.saturated_fraction), abs=1e-15)
    assert len(joints) == 2
    ok = json.loads((out / "compare.json").read_text())
    assert ok["median_draw"]["draw"] == k and "compare_traces.png" in ok["files"]


def test_report_holds_the_league_and_each_median_run(league):
    """report.html: one league row per controller with its means and intervals (as league.csv,
    4 significant digits), and a case per controller whose median-draw run did not fail."""
    import re

    doc, out = league
    page = (out / "report.html").read_text(encoding="utf-8")
    assert "report.html" in doc["files"]
    body = re.search(r'<table class="data sortable" id="league-table">(.*?)</table>', page, re.S)
    assert body is not None
    rows = re.findall(r"<tr>(.*?)</tr>", body.group(1).split("<tbody>")[1], re.S)
    cells = [re.findall(r"<td[^>]*>(.*?)</td>", r) for r in rows]
    table = pd.read_csv(out / "league.csv")
    assert [c[0] for c in cells] == list(table["controller"])
    for c, (_, row) in zip(cells, table.iterrows()):
        assert c[3:6] == [f"{row[k]:.4g}" for k in ("ee_rms_m_mean", "ee_rms_m_lo", "ee_rms_m_hi")]
        assert c[-3] == f"{row['failure_rate']:.4g}"
    failed = {
        c["name"] for c, r in zip(CONTROLLERS, range(3)) if not (out / "median" / str(r)).is_dir()
    }
    for c in CONTROLLERS:
        label = f"{c['name']} ({c['law']}), median draw"
        assert (label in page) == (c["name"] not in failed), label


def test_draw_metrics_of_a_failed_draw_are_nan():
    m = draw_metrics({"status": "diverged"}, ["joint_1"], 1.0)
    assert all(math.isnan(v) for v in m.values())


def test_tune_picks_least_chattering_admissible_gains(tmp_path):
    """Brute force over the same grid on the nominal case with run_cases, then compare."""
    from smc_mm.runner import run_cases

    grid = {"lambda": [20.0, 50.0], "k": [2.0, 10.0]}
    ctrl = [{"name": "c", "law": "smc", "lambda": 50.0, "k": 10.0, "tune_grid": grid}]
    d = short(ctrl, tune=True, max_ee_rms=0.05)
    d["compare"]["samples"] = 2
    doc = run_compare(scenario(d), tmp_path / "t", figures=False)
    chosen = doc["controllers"][0]["tuning"]["chosen"]
    brute = []
    for lam in grid["lambda"]:
        for k in grid["k"]:
            b = copy.deepcopy(d)
            b.pop("compare")
            b["controller"] = {"law": "smc", "lambda": lam, "k": k}
            ((_, res),) = run_cases(scenario(b))
            m = compute_metrics(res, 0.2)
            brute.append((lam, k, m.ee_rms_error_m, float(np.mean(m.chattering_index))))
    good = [x for x in brute if x[2] <= 0.05]
    assert good and len(good) < len(brute)  # the bound bites: a real choice
    best = min(good, key=lambda x: x[3])
    assert (chosen["lambda"], chosen["k"]) == (best[0], best[1])
    assert doc["controllers"][0]["gains"]["k"] == best[1]


def _toml(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(map(_toml, v)) + "]"
    return "{ " + ", ".join(f"{json.dumps(k)} = {_toml(x)}" for k, x in v.items()) + " }"


def compare_toml(compare: dict) -> str:
    """A [compare] section (and its [[compare.controllers]]) as TOML text."""
    lines = ["[compare]"]
    lines += [f"{json.dumps(k)} = {_toml(v)}" for k, v in compare.items() if k != "controllers"]
    for c in compare.get("controllers", []):
        lines += ["", "[[compare.controllers]]"]
        lines += [f"{json.dumps(k)} = {_toml(v)}" for k, v in c.items()]
    if not compare.get("controllers"):
        lines.append("controllers = []")
    return "\n".join(lines) + "\n"


BAD = [
    ({"controllers": []}, "compare.controllers"),
    ({"controllers": [{"law": "pid"}]}, "'pid' unknown"),
    ({"controllers": [{"law": "smc", "kp": 3.0}]}, "kp is a gain of"),
    ({"plant.mass_scale": [0.9, 1.1]}, "is a grid"),
    ({"seed": None}, "needs compare.seed"),
    ({"tune": True, "max_ee_rms": None}, "needs compare.max_ee_rms"),
    ({"controllers": [{"name": "a", "law": "smc"}, {"name": "a", "law": "smc"}]}, "twice"),
    ({"k": {"uniform": [1.0, 2.0]}}, "is a controller gain"),
    ({"controllers": [{"law": "smc", "tune_grid": {"kp": [1.0]}}]}, "not a gain of law"),
    ({"confidence": 1.5}, "confidence must be in (0, 1)"),
    ({"plant.mass_scale": {"uniform": [1.2, 0.8]}}, "compare.plant.mass_scale.uniform"),
]


@pytest.mark.parametrize(("change", "needle"), BAD, ids=[b[1] for b in BAD])
def test_bad_compare_input_refused_in_one_line(tmp_path, capsys, change, needle):
    d = short(copy.deepcopy(CONTROLLERS[:1]))
    for key, value in change.items():
        if value is None:
            d["compare"].pop(key)
        else:
            d["compare"][key] = value
    text = (EXAMPLES / "compare_paper.toml").read_text()
    path = tmp_path / "bad.toml"
    path.write_text(text[: text.index("[compare]")] + compare_toml(d["compare"]))
    out = tmp_path / "out"
    assert main(["compare", str(path), "--out", str(out)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and needle in err[0], err
    assert not out.exists() and not list(tmp_path.glob("out*"))


def test_tune_without_admissible_gains_is_one_line_and_writes_nothing(tmp_path, capsys):
    grid = {"k": [2.0, 10.0]}
    ctrl = [{"name": "c", "law": "smc", "tune_grid": grid}]
    d = short(ctrl, tune=True, max_ee_rms=1e-9)
    text = (EXAMPLES / "compare_paper.toml").read_text()
    text = text.replace("duration = 10.0", "duration = 0.3").replace(
        "transient = 1.0", "transient = 0.1"
    )
    path = tmp_path / "t.toml"
    path.write_text(text[: text.index("[compare]")] + compare_toml(d["compare"]))
    out = tmp_path / "out"
    assert main(["compare", str(path), "--out", str(out), "--quiet"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no gains of controller 'c'" in err[0] and "1e-09" in err[0], err
    assert not out.exists() and not list(tmp_path.glob("out*"))


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """Two controllers, 0.3 s: the scenario file, its dict and its embedded (in-process) run."""
    root = tmp_path_factory.mktemp("small")
    d = short(copy.deepcopy(CONTROLLERS[:2]))
    d["simulation"]["duration"] = 0.3
    d["metrics"]["transient"] = 0.1
    path = root / "small.toml"
    path.write_text(to_toml(d), encoding="utf-8")
    doc = run_compare(scenario(d), root / "embedded", figures=False)
    return {"root": root, "path": path, "dict": d, "doc": doc, "out": root / "embedded"}


def _same_tables(a: Path, b: Path) -> None:
    for name in ("league", "draws"):
        pd.testing.assert_frame_equal(
            pd.read_parquet(a / f"{name}.parquet"), pd.read_parquet(b / f"{name}.parquet")
        )


def test_workers_give_the_embedded_league(small, tmp_path):
    """--workers runs the same chunks through the sweep engine's worker processes: same bits."""
    from smc_mm.sweep.executors import make_executor

    b = run_compare(
        scenario(small["dict"]), tmp_path / "b", executor=make_executor(2, None), figures=False
    )
    assert json.dumps(small["doc"]["league"]) == json.dumps(b["league"])
    _same_tables(small["out"], tmp_path / "b")


def test_dask_local_gives_the_embedded_league(small, cli):
    """`smc-mm compare --dask local` (a LocalCluster of two worker processes): the same draws
    and league, bit for bit, as the embedded run, and it prints that league."""
    out = small["root"] / "dask"
    proc = cli("compare", small["path"], "--out", out, "--dask", "local", "--no-figures",
               timeout=600)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    _same_tables(small["out"], out)
    assert format_league(small["doc"]["league"]) in proc.stdout
    assert json.loads((out / "compare.json").read_text())["executor"] == "dask=local"
    assert small["doc"]["executor"] == "embedded"
    assert "Traceback" not in proc.stderr


def test_box_plots_hold_each_controllers_draws(league):
    """Each panel's mean markers are the controllers' means over their non-failed draws
    (end-effector errors drawn in mm); a controller whose draws all failed has no box."""
    from smc_mm.plotting.compare import plot_metric_boxes

    _, out = league
    draws = pd.read_parquet(out / "draws.parquet")
    names = ["classic", "st", "wild"]
    fig = plot_metric_boxes(draws, names)
    for ax, col in zip(fig.axes, METRICS):
        scale = 1e3 if col.startswith("ee_") else 1.0
        means = [ln.get_xdata()[0] for ln in ax.lines if ln.get_marker() == "^"]  # horizontal
        means = [m for m in means if np.isfinite(m)]
        want = []
        for n in names:
            v = draws.loc[draws["controller"] == n, col].to_numpy(dtype=float)
            if np.isfinite(v).any():
                want.append(scale * v[np.isfinite(v)].mean())
        assert len(want) == 2 and means == pytest.approx(want, rel=1e-12), col
        assert ax.get_title().endswith("[mm]") == (scale == 1e3)
