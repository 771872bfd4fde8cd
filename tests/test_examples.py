"""Every example runs headless and writes what it promises, and only into its --out folder."""

from __future__ import annotations

import ast
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from smc_mm import SimulationResult, load_scenario

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

CASE_FIGURES = ("paths.png", "torques.png", "angles.png", "errors.png")
PAPER_DIRS = ("01_lambda50_k10", "02_lambda20_k50", "03_lambda50_k100", "04_lambda100_k100")

# The files each example script promises inside its --out folder.
PROMISED = {
    "paper_reproduction.py": ["metrics.json", "summary.png"]
    + [f"{d}/{f}" for d in PAPER_DIRS for f in ("result.npz", *CASE_FIGURES)],
    "custom_scenario.py": ["result.npz", *CASE_FIGURES],
    "robustness.py": ["robustness.png"],
    "diff_drive.py": ["result.npz", "replay.html", *CASE_FIGURES],
    "real_robots.py": ["panda/metrics.json", "panda/summary.png"]
    + [f"panda/01_lambda30_k10/{f}" for f in ("result.npz", "replay.html", *CASE_FIGURES)],
}
# The example scenario files, and whether their run also writes the HTML replays.
TOML_REPLAY = {
    "fast_circle.toml": True,
    "fixed_arm.toml": False,
    "paper_diffdrive_scurve.toml": True,
    "tiago_diffdrive_arc.toml": False,
}
# The example sweep files (run by `smc-mm sweep`) and the figures each run writes.
SWEEP_TOMLS = {
    "paper_gain_map.toml": ("heatmaps.png", "pareto.png"),
    "mass_error_mc.toml": ("montecarlo.png", "pareto.png"),
}
# The example compare files (run by `smc-mm compare`): the controllers each races.
COMPARE_TOMLS = {
    "compare_paper.toml": 7,
    "compare_tiago.toml": 4,
}
# The robot scenario files (TIAGo, UR5, Panda): run short by tests/test_robot_examples.py;
# PR2's by tests/test_pr2_example.py.
ROBOT_TOMLS = (
    "panda_tilted_circle.toml",
    "pr2_circle.toml",
    "tiago_arc.toml",
    "ur5_figure_eight.toml",
)

PNG = b"\x89PNG\r\n\x1a\n"


def test_every_example_is_listed():
    """Each examples/*.py and *.toml is covered here and has a line in examples/README.md."""
    scripts = sorted(p.name for p in EXAMPLES.glob("*.py"))
    tomls = sorted(p.name for p in EXAMPLES.glob("*.toml"))
    assert scripts == sorted(PROMISED)
    assert tomls == sorted([*TOML_REPLAY, *ROBOT_TOMLS, *SWEEP_TOMLS, *COMPARE_TOMLS])
    readme = (EXAMPLES / "README.md").read_text(encoding="utf-8")
    for name in scripts + tomls:
        assert f"`{name}`" in readme, name


@pytest.mark.parametrize("name", sorted(PROMISED))
def test_example_script_is_a_short_headless_story(name):
    """One-line module docstring, an --out option, no plt.show(), under ~60 lines."""
    source = (EXAMPLES / name).read_text(encoding="utf-8")
    doc = ast.get_docstring(ast.parse(source))
    assert doc and "\n" not in doc.strip()
    assert '"--out"' in source
    assert "show(" not in source and "subprocess" not in source
    assert len(source.splitlines()) <= 65


@pytest.mark.parametrize("name", sorted(PROMISED))
def test_example_script_runs(name, tmp_path):
    """The script exits 0 in a clean folder and writes its promised files under --out only."""
    out = tmp_path / "out"
    proc = subprocess.run(
        [sys.executable, str(EXAMPLES / name), "--out", str(out)],
        cwd=tmp_path,
        env={**os.environ, "MPLBACKEND": "Agg"},
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    assert "Warning" not in proc.stderr, proc.stderr  # issue 14: examples run without warnings
    assert [p.name for p in tmp_path.iterdir()] == ["out"]
    for rel in PROMISED[name]:
        path = out / rel
        assert path.is_file(), rel
        if rel.endswith(".png"):
            assert path.read_bytes()[:8] == PNG, rel
        if rel.endswith(".npz"):
            assert len(SimulationResult.load(path).t) > 1
    assert not list(out.rglob("*.tmp*"))


@pytest.mark.parametrize("name", sorted([*TOML_REPLAY, *ROBOT_TOMLS, *SWEEP_TOMLS, *COMPARE_TOMLS]))
def test_example_scenario_is_documented(name):
    """The file starts with a comment block, loads, and has a description."""
    path = EXAMPLES / name
    assert path.read_text(encoding="utf-8").startswith("# ")
    scenario = load_scenario(path)
    assert scenario.description


@pytest.mark.parametrize("name", sorted(TOML_REPLAY))
def test_example_scenario_runs_and_tracks(name, example_toml_run):
    """`smc-mm run` exits 0, writes every case, and each case tracks (ee RMS < 1 mm)."""
    replay = TOML_REPLAY[name]
    proc, out = example_toml_run(name, replay)
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    assert "Warning" not in proc.stderr, proc.stderr  # issue 14: examples run without warnings
    doc = json.loads((out / "metrics.json").read_text(encoding="utf-8"))
    scenario = load_scenario(EXAMPLES / name)
    assert len(doc["cases"]) == max(1, len(scenario.cases))
    assert (out / "summary.png").read_bytes()[:8] == PNG
    for rec in doc["cases"]:
        assert rec["label"] in proc.stdout
        assert rec["law"] == scenario.controller.law
        assert rec["ee_rms_error_m"] < 1e-3
        folder = out / rec["dir"]
        assert (folder / "result.npz").is_file()
        for fig in CASE_FIGURES:
            assert (folder / fig).read_bytes()[:8] == PNG
        assert (folder / "replay.html").is_file() == replay


@pytest.mark.parametrize("name", sorted(SWEEP_TOMLS))
def test_example_sweep_runs(name, tmp_path, cli):
    """`smc-mm sweep` on the example (shortened to 0.2 s) writes every case and its figures."""
    text = (EXAMPLES / name).read_text(encoding="utf-8")
    text = text.replace("duration = 10.0", "duration = 0.2").replace(
        "transient = 1.0", "transient = 0.1"
    )
    short = tmp_path / name
    short.write_text(text, encoding="utf-8")
    out = tmp_path / "out"
    proc = cli("sweep", short, "--out", out, "--reproducible", "--quiet", timeout=300)
    assert proc.returncode == 0, proc.stderr
    scenario = load_scenario(EXAMPLES / name)
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["cases"] == scenario.sweep.n_cases == sum(summary["counts"].values())
    for fig in SWEEP_TOMLS[name]:
        assert (out / fig).read_bytes()[:8] == PNG
    assert summary["counts"]["ok"] > 0 and summary["kept"]
    for kept in summary["kept"]:
        assert kept["reproduced"] is True
        assert (out / kept["result_file"]).is_file()


@pytest.mark.parametrize("name", sorted(COMPARE_TOMLS))
def test_example_compare_runs(name, tmp_path, cli):
    """`smc-mm compare` on the example (0.3 s, 3 draws) writes its league, json and figures."""
    text = (EXAMPLES / name).read_text(encoding="utf-8")
    for key in ("duration", "transient", "samples"):
        assert f"\n{key} = " in text, key
    lines = []
    for line in text.splitlines():
        key = line.split("=")[0].strip()
        value = {"duration": "0.3", "transient": "0.1", "samples": "3"}.get(key)
        lines.append(f"{key} = {value}" if value else line)
    short = tmp_path / name
    short.write_text("\n".join(lines) + "\n", encoding="utf-8")
    out = tmp_path / "out"
    proc = cli("compare", short, "--out", out, "--quiet", timeout=600)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads((out / "compare.json").read_text(encoding="utf-8"))
    assert (
        len(doc["league"])
        == COMPARE_TOMLS[name]
        == len(load_scenario(EXAMPLES / name).compare.controllers)
    )
    assert all(r["draws"] == 3 for r in doc["league"])
    for fig in ("compare_metrics.png", "compare_traces.png"):
        assert (out / fig).read_bytes()[:8] == PNG
    for f in ("league.csv", "league.parquet", "draws.parquet"):
        assert (out / f).is_file()
