"""Every smc-mm command end to end in a temporary folder, and the paper's claims on its output."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from smc_mm import SimulationResult
from smc_mm.cli import main

PAPER_CASES = [(50.0, 10.0), (20.0, 50.0), (50.0, 100.0), (100.0, 100.0)]
LABELS = ["lambda=50, k=10", "lambda=20, k=50", "lambda=50, k=100", "lambda=100, k=100"]
CASE_FIGURES = ("paths.png", "torques.png", "angles.png", "errors.png")
PNG = b"\x89PNG\r\n\x1a\n"
STALL = np.array([34.67, 6.45])  # [N m] K11, K21 of Eq. 23
PER_JOINT = ("chattering_index", "saturation_margin", "saturated_fraction")


@pytest.fixture(scope="module")
def paper(cli, tmp_path_factory):
    """`smc-mm paper --out DIR`, run once for this module: (process, DIR, metrics.json)."""
    out = tmp_path_factory.mktemp("paper") / "out"
    proc = cli("paper", "--out", out, timeout=300)  # a safety net for a loaded machine
    assert proc.returncode == 0, proc.stderr
    doc = json.loads((out / "metrics.json").read_text(encoding="utf-8"))
    return proc, out, doc


def test_paper_report_is_one_small_self_contained_file(paper):
    """report.html is at most 5 MB and loads nothing from outside (no src= or href= links)."""
    path = paper[1] / "report.html"
    text = path.read_text(encoding="utf-8")
    assert path.stat().st_size <= 5e6
    assert not re.search(r"<(script|img|iframe)[^>]*\ssrc=|<link[^>]*\shref=", text)


@pytest.fixture(scope="module")
def cases(paper):
    """The four case records of metrics.json, keyed by (lambda, k)."""
    return {(float(c["lambda"]), float(c["k"])): c for c in paper[2]["cases"]}


def _check_case_folder(folder, replay=True):
    for name in CASE_FIGURES:
        assert (folder / name).read_bytes()[:8] == PNG, name
    result = SimulationResult.load(folder / "result.npz")
    if replay:
        html = (folder / "replay.html").read_text(encoding="utf-8")
        assert "<html" in html.lower()
        assert (folder / "replay.html").stat().st_size < 5e6
    return result


# -- smc-mm paper --------------------------------------------------------------------------
def test_paper_prints_the_table(paper):
    """Exit 0, no traceback, the four case labels in the stdout table."""
    proc, _, _ = paper
    assert "Traceback" not in proc.stderr + proc.stdout
    for label in LABELS:
        assert label in proc.stdout
    assert "FAILS" not in proc.stdout


def test_paper_metrics_structure(paper):
    """metrics.json: a scenario table and the four cases in order with the issue's keys."""
    doc = paper[2]
    assert doc["scenario"]["name"] == "paper"
    assert isinstance(doc["scenario"]["controller"], dict)
    got = [(c["lambda"], c["k"]) for c in doc["cases"]]
    assert got == PAPER_CASES
    for c in doc["cases"]:
        assert c["switching"] == "arctan"
        assert c["boundary"] > 0
        for key in ("ee_rms_error_m", "ee_max_error_m"):
            assert math.isfinite(c[key]) and c[key] >= 0
        assert c["ee_max_error_m"] >= c["ee_rms_error_m"]
        for key in PER_JOINT:
            assert len(c[key]) == 2 and all(math.isfinite(x) for x in c[key]), key


def test_paper_files(paper):
    """Per case: four PNG figures, a loadable result of the case's gains, an HTML replay < 5 MB."""
    _, out, doc = paper
    assert (out / "summary.png").read_bytes()[:8] == PNG
    for (lam, k), rec in zip(PAPER_CASES, doc["cases"]):
        result = _check_case_folder(out / rec["dir"])
        assert len(result.t) == 10001 and result.t[-1] == pytest.approx(10.0)
        assert (result.metadata["case"]["lam"], result.metadata["case"]["k"]) == (lam, k)
    assert not list(out.rglob("*.tmp*"))


def test_paper_metrics_match_the_result_files(paper):
    """ee errors, chattering index and saturation margin recomputed from the stored arrays agree.

    Definitions (smc_mm.metrics): errors over t >= transient; chattering = total variation of
    the applied torque per second over the stall torque K_i1 of Eq. 23; margin = min over the run
    of 1 - |tau_applied| / envelope.
    """
    _, out, doc = paper
    for rec in doc["cases"]:
        r = SimulationResult.load(out / rec["result_file"])
        window = r.t >= doc["transient_s"] - 1e-12
        err = np.linalg.norm(r.ee_pos[window] - r.ee_ref[window], axis=1)
        assert rec["ee_rms_error_m"] == pytest.approx(np.sqrt(np.mean(err**2)), rel=1e-9)
        assert rec["ee_max_error_m"] == pytest.approx(err.max(), rel=1e-9)
        tau = r.tau_applied[:, list(r.arm_index)]
        limit = r.tau_limit[:, list(r.arm_index)]
        variation = np.abs(np.diff(tau, axis=0)).sum(axis=0) / (r.t[-1] - r.t[0])
        np.testing.assert_allclose(rec["chattering_index"], variation / STALL, rtol=1e-9)
        with np.errstate(divide="ignore", invalid="ignore"):
            margin = np.where(limit > 0, 1 - np.abs(tau) / limit, 0.0).min(axis=0)
        np.testing.assert_allclose(rec["saturation_margin"], margin, atol=1e-12)


# -- the paper's claims, on the numbers of metrics.json ------------------------------------
def test_claim_every_case_tracks(cases):
    """(i) End-effector RMS error < 1 mm after the transient, in every case."""
    for gains, c in cases.items():
        assert c["ee_rms_error_m"] < 1e-3, gains


def test_claim_chattering_rises(cases):
    """(ii) Joint-1 chattering rises strictly through the cases; (100,100) >= 10 x (50,10)."""
    chat = [cases[g]["chattering_index"][0] for g in PAPER_CASES]
    assert all(a < b for a, b in zip(chat, chat[1:])), chat
    assert chat[3] >= 10 * chat[0], chat


def test_claim_low_gain_keeps_a_margin(cases):
    """(iii) (50, 10) keeps a saturation margin of at least 0.2 on both joints."""
    assert min(cases[(50.0, 10.0)]["saturation_margin"]) >= 0.2


def test_claim_other_cases_reach_a_limit(cases):
    """(iv) Each of the other three cases comes within 0.1 of a limit on some joint."""
    for gains in PAPER_CASES[1:]:
        assert min(cases[gains]["saturation_margin"]) < 0.1, gains


# -- smc-mm run ------------------------------------------------------------------------------
def test_run_example_scenario(example_toml_run):
    """`smc-mm run examples/fast_circle.toml` writes metrics, figures, results and replays."""
    proc, out = example_toml_run("fast_circle.toml", True)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads((out / "metrics.json").read_text(encoding="utf-8"))
    assert doc["scenario"]["name"] == "fast_circle"
    assert [c["switching"] for c in doc["cases"]] == ["sat", "tanh"]
    for rec in doc["cases"]:
        assert rec["label"] in proc.stdout
        for key in PER_JOINT:
            assert len(rec[key]) == 2
        _check_case_folder(out / rec["dir"])
    assert (out / "summary.png").read_bytes()[:8] == PNG


def test_run_in_process_without_figures_or_replays(
    short_scenario, write_scenario, tmp_path, capsys
):
    """main(["run", ...]) returns 0; --no-figures, --no-replay, --no-report leave data files.

    (and the marker file that says smc_mm wrote the folder, see smc_mm.output_dir)
    """
    path = write_scenario(short_scenario, "short")
    out = tmp_path / "out"
    flags = ["--no-figures", "--no-replay", "--no-report", "--quiet"]
    assert main(["run", str(path), "--out", str(out), *flags]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    assert "lambda=50, k=10" in captured.out
    files = sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file())
    assert files == [".smc_mm-output.json", "01_lambda50_k10/result.npz", "metrics.json"]
    assert len(SimulationResult.load(out / "01_lambda50_k10/result.npz").t) == 501


# -- smc-mm replay ---------------------------------------------------------------------------
def test_replay_writes_html(cli, paper, tmp_path):
    """`smc-mm replay RESULT --html FILE` exits 0 and writes a standalone HTML file < 5 MB."""
    _, out, doc = paper
    target = tmp_path / "replays" / "case1.html"
    proc = cli("replay", out / doc["cases"][0]["result_file"], "--html", target)
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    assert "<html" in target.read_text(encoding="utf-8").lower()
    assert target.stat().st_size < 5e6
    assert [p.name for p in target.parent.iterdir()] == ["case1.html"]


# -- help --------------------------------------------------------------------------------------
def test_help(cli):
    """`smc-mm --help` exits 0 and names every command."""
    proc = cli("--help")
    assert proc.returncode == 0
    for command in ("paper", "run", "replay"):
        assert command in proc.stdout


@pytest.mark.parametrize("command", ["paper", "run", "replay"])
def test_subcommand_help(command, capsys):
    """`smc-mm COMMAND --help` exits 0 with a usage line."""
    with pytest.raises(SystemExit) as exc:
        main([command, "--help"])
    assert exc.value.code == 0
    assert f"usage: smc-mm {command}" in capsys.readouterr().out


@pytest.mark.parametrize("follow", [False, True])
def test_run_follow_base_ticks_the_report_and_the_replays(
    follow, short_scenario, write_scenario, tmp_path, capsys
):
    """`run --follow-base` opens report.html and each replay with "follow the base" ticked."""
    path = write_scenario(short_scenario, "short")
    out = tmp_path / "out"
    flags = ["--no-figures", "--quiet", *(["--follow-base"] if follow else [])]
    assert main(["run", str(path), "--out", str(out), *flags]) == 0
    capsys.readouterr()
    for page in (out / "report.html", out / "01_lambda50_k10" / "replay.html"):
        box = re.search(r'<input id="follow" type="checkbox"( checked)?>', page.read_text("utf-8"))
        assert box is not None, page  # the base moves: the page offers to follow it
        assert bool(box.group(1)) == follow, page
