"""`smc-mm sweep` end to end: table, summary, kept cases, executors, resume, progress, bad input."""

from __future__ import annotations

import fcntl
import json
import os
import pty
import random
import signal
import struct
import subprocess
import sys
import termios
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from sweep_files import TINY_SWEEP, paper_body, write

from smc_mm import SimulationResult, compute_metrics, load_scenario
from smc_mm.sweep.engine import flatten_metrics

PNG = b"\x89PNG\r\n\x1a\n"


def _exe() -> str:
    return str(Path(sys.executable).parent / "smc-mm")


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """A 12-case sweep (2 x 3 grid x 2 draws, chunks of 3) and its embedded run."""
    root = tmp_path_factory.mktemp("tiny")
    path = write(root, paper_body() + TINY_SWEEP)
    out = root / "embedded"
    proc = subprocess.run(
        [_exe(), "sweep", path, "--out", out, "--keep", "best,worst,c4"],
        capture_output=True,
        text=True,
        timeout=300,  # a safety net, not a timing: the machine may be loaded
        env={**os.environ, "MPLBACKEND": "Agg"},
    )
    assert proc.returncode == 0, proc.stderr
    return {"path": path, "out": out, "proc": proc, "root": root}


def table(out: Path) -> pd.DataFrame:
    return pd.read_parquet(out / "results.parquet")


def test_table_has_one_row_per_case_with_parameters_and_every_metric(tiny):
    """Parquet and CSV: cases 0..11 once each, swept parameters, flattened metrics per name."""
    df = table(tiny["out"])
    csv = pd.read_csv(tiny["out"] / "results.csv")
    assert df["case"].tolist() == list(range(12)) == csv["case"].tolist()
    for col in ("lambda", "k", "plant.mass_scale", "status", "ee_rms_error_m"):
        assert col in df.columns
    for name in ("joint_1", "joint_2"):
        assert f"chattering_index.{name}" in df and f"saturation_margin.{name}" in df
    assert "coordinate_rms_error.base_x" in df and "coordinate_effort_rms.base_yaw" in df
    metrics = [c for c in df.columns if df[c].dtype == float]
    assert np.array_equal(
        df[metrics].to_numpy(), csv[metrics].to_numpy(dtype=float), equal_nan=True
    )


def test_kept_case_metrics_equal_its_row_bit_for_bit(tiny):
    """cases/<id>/result.npz of the best, worst and c4: compute_metrics equals the table row."""
    df = table(tiny["out"]).set_index("case_id")
    summary = json.loads((tiny["out"] / "summary.json").read_text())
    ids = {k["case_id"] for k in summary["kept"]}
    assert ids == {summary["best"]["case_id"], summary["worst"]["case_id"], "c4"}
    ee = df.loc[df["status"] == "ok", "ee_rms_error_m"]
    assert summary["best"]["case_id"] == ee.idxmin() and summary["worst"]["case_id"] == ee.idxmax()
    for cid in ids:
        res = SimulationResult.load(tiny["out"] / "cases" / cid / "result.npz")
        flat = flatten_metrics(compute_metrics(res, 0.1).to_dict())
        assert len(flat) > 20
        for k, v in flat.items():
            both_nan = v != v and df.loc[cid, k] != df.loc[cid, k]  # no orientation held
            assert df.loc[cid, k] == v or both_nan, (cid, k)
        # one independent anchor: the ee RMS after the 0.1 s transient, from the stored arrays
        err = np.linalg.norm(res.ee_pos - res.ee_ref, axis=1)[res.t >= 0.1 - 1e-12]
        assert abs(df.loc[cid, "ee_rms_error_m"] - np.sqrt(np.mean(err**2))) <= 1e-12
    assert sorted(p.name for p in (tiny["out"] / "cases").iterdir()) == sorted(ids)


def test_summary_counts_and_spec_hash(tiny):
    """summary.json: 12 cases, counts that add up, failure rate, the hash stored in sweep.json."""
    s = json.loads((tiny["out"] / "summary.json").read_text())
    marker = json.loads((tiny["out"] / "sweep.json").read_text())
    assert s["cases"] == 12 and sum(s["counts"].values()) == 12
    assert s["failure_rate"] == (12 - s["counts"]["ok"]) / 12
    assert s["spec_hash"] == marker["hash"] and len(marker["hash"]) == 64
    assert s["timings"]["chunks_run"] == 4 and s["timings"]["chunks_resumed"] == 0


def test_pictures_are_written(tiny):
    """Heat maps (two grid axes), Pareto front and Monte Carlo figures are PNG files."""
    for name in ("heatmaps.png", "pareto.png", "montecarlo.png"):
        assert (tiny["out"] / name).read_bytes()[:8] == PNG


def test_case_rerun_alone_reproduces_its_row(tiny, tmp_path, cli):
    """`--case c7` writes run-style outputs whose metrics equal row c7 bit for bit."""
    args = ("--case", "c7", "--no-replay", "--no-figures")
    proc = cli("sweep", tiny["path"], "--out", tmp_path / "one", *args)
    assert proc.returncode == 0, proc.stderr
    rec = json.loads((tmp_path / "one" / "metrics.json").read_text())["cases"][0]
    row = table(tiny["out"]).set_index("case_id").loc["c7"]
    from smc_mm.metrics import TrackingMetrics

    fields = TrackingMetrics.__dataclass_fields__
    flat = flatten_metrics({k: v for k, v in rec.items() if k in fields})
    assert len(flat) > 20
    for k, v in flat.items():
        assert row[k] == v or (v != v and row[k] != row[k]), k  # NaN: no orientation held
    assert (tmp_path / "one" / rec["result_file"]).is_file()


def test_local_workers_give_the_embedded_table(tiny, cli):
    """`--workers 2` (spawned processes) writes the same table as the embedded run."""
    out = tiny["root"] / "workers"
    proc = cli("sweep", tiny["path"], "--out", out, "--workers", "2", "--no-figures")
    assert proc.returncode == 0, proc.stderr
    pd.testing.assert_frame_equal(table(out), table(tiny["out"]))


def test_dask_local_cluster_gives_the_embedded_table(tiny, cli):
    """`--dask local`: a real LocalCluster of two worker processes; same table as embedded."""
    out = tiny["root"] / "dask"
    proc = cli("sweep", tiny["path"], "--out", out, "--dask", "local", "--no-figures")
    assert proc.returncode == 0, proc.stderr
    pd.testing.assert_frame_equal(table(out), table(tiny["out"]))
    assert json.loads((out / "summary.json").read_text())["executor"] == "dask=local"


def _sweep_proc(path, out, **kw):
    return subprocess.Popen(
        [_exe(), "sweep", str(path), "--out", str(out), "--no-figures"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "MPLBACKEND": "Agg"},
        **kw,
    )


@pytest.fixture(scope="module")
def longer(tmp_path_factory):
    """A 40-case sweep in chunks of 2 (20 chunks), long enough to interrupt, and its table."""
    root = tmp_path_factory.mktemp("longer")
    text = paper_body(duration=1.5) + "\n[sweep]\nlambda = { linspace = [20.0, 100.0, 8] }\n"
    text += "k = [10.0, 30.0, 50.0, 70.0, 100.0]\nchunk = 2\n"
    path = write(root, text)
    ref = root / "reference"
    proc = subprocess.run(
        [_exe(), "sweep", path, "--out", ref, "--no-figures", "--quiet"],
        capture_output=True,
        text=True,
        timeout=180,
    )
    assert proc.returncode == 0, proc.stderr
    return {"path": path, "root": root, "reference": table(ref)}


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGINT])
def test_interrupted_sweep_resumes_to_the_same_table(longer, sig):
    """Killed at random moments after a chunk of its own, rerun: missing chunks only, same table."""
    rng = random.Random(sig)
    out = longer["root"] / f"resumed_{int(sig)}"
    chunks = out.parent / f".{out.name}.sweep-partial" / "chunks"
    kills = 0
    for _ in range(2):
        have = len(list(chunks.glob("chunk_*.json"))) if chunks.is_dir() else 0
        proc = _sweep_proc(longer["path"], out)
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and proc.poll() is None:
            if chunks.is_dir() and len(list(chunks.glob("chunk_*.json"))) > have:
                break  # this run has written a chunk of its own
            time.sleep(0.005)
        time.sleep(rng.uniform(0.0, 0.4))
        if proc.poll() is None:
            proc.send_signal(sig)
            kills += 1
        _, err = proc.communicate(timeout=60)
        if proc.returncode == 0:
            break
        assert proc.returncode == (-9 if sig == signal.SIGKILL else 130), err
        if sig == signal.SIGINT:
            assert err.strip().splitlines()[-1].startswith("error: interrupted")
        assert not out.exists()  # never half-written under the name given
    assert kills >= 1
    done_before = len(list(chunks.glob("chunk_*.json"))) if chunks.is_dir() else 20
    proc = _sweep_proc(longer["path"], out)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    s = json.loads((out / "summary.json").read_text())
    if done_before < 20:
        assert s["timings"]["chunks_resumed"] == done_before
        assert s["timings"]["chunks_run"] == 20 - done_before
    df = table(out)
    assert df["case"].tolist() == list(range(40))
    pd.testing.assert_frame_equal(df, longer["reference"])


def test_progress_is_plain_lines_when_not_a_tty(tiny):
    """Captured stderr: a header line and one 'sweep: i/12 cases' line per chunk, no \\r."""
    err = tiny["proc"].stderr
    assert "\r" not in err
    lines = [ln for ln in err.splitlines() if ln.startswith("sweep: ")]
    assert lines[0] == "sweep: 12 cases"
    assert [ln.split()[1] for ln in lines[1:]] == ["3/12", "6/12", "9/12", "12/12"]
    assert all("cases/s" in ln and "ETA" in ln for ln in lines[1:])


def test_progress_is_a_tqdm_bar_on_a_tty(tiny, tmp_path):
    """With stderr on a pseudo-terminal the bar redraws in place and shows case/s."""
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 120, 0, 0))
    proc = subprocess.Popen(
        [_exe(), "sweep", str(tiny["path"]), "--out", str(tmp_path / "tty"), "--no-figures"],
        stdout=subprocess.DEVNULL,
        stderr=slave,
        env={**os.environ, "MPLBACKEND": "Agg", "COLUMNS": "120"},
    )
    os.close(slave)
    chunks = []
    while True:
        try:
            data = os.read(master, 4096)
        except OSError:
            break
        if not data:
            break
        chunks.append(data)
    proc.wait(timeout=120)
    os.close(master)
    text = b"".join(chunks).decode("utf-8", "replace")
    assert proc.returncode == 0, text
    assert "\r" in text and "12/12" in text and "case/s" in text
    assert "sweep: 3/12 cases" not in text


def _one_line_error(proc):
    assert proc.returncode not in (0, None)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), proc.stderr
    assert "Traceback" not in proc.stderr
    return lines[0]


def test_changed_sweep_file_is_refused_for_resume(longer, cli, tmp_path):
    """A work folder from another spec: one line naming the change, nothing written."""
    out = tmp_path / "out"
    work = tmp_path / ".out.sweep-partial"
    proc = _sweep_proc(longer["path"], out)
    while not (work / "chunks").is_dir() or not any((work / "chunks").glob("chunk_*")):
        time.sleep(0.005)
    proc.send_signal(signal.SIGKILL)
    proc.communicate()
    changed = write(tmp_path, longer["path"].read_text().replace("chunk = 2", "chunk = 4"))
    before = sorted(p.name for p in (work / "chunks").iterdir())
    line = _one_line_error(cli("sweep", changed, "--out", out))
    assert "changed since the interrupted sweep" in line and str(work) in line
    assert sorted(p.name for p in (work / "chunks").iterdir()) == before and not out.exists()


def test_output_folder_of_another_sweep_is_refused(tiny, cli, tmp_path):
    """--out holding a finished different sweep, or a folder not written by sweep: one line."""
    other = write(tmp_path, tiny["path"].read_text().replace("seed = 7", "seed = 8"))
    line = _one_line_error(cli("sweep", other, "--out", tiny["out"]))
    assert "holds a different sweep" in line
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine")
    assert "did not write" in _one_line_error(cli("sweep", other, "--out", foreign))
    assert [p.name for p in foreign.iterdir()] == ["notes.txt"]


@pytest.mark.parametrize(
    ("extra", "args", "message"),
    [
        (
            "\n[sweep]\nmass = [1.0]\n",
            [],
            "sweep.mass is not a parameter a sweep can vary; valid: ",
        ),
        ("\n[sweep]\nk = []\n", [], "sweep.k is an empty grid"),
        (
            "\n[sweep]\nk = { uniform = [1.0, 2.0] }\nsamples = 2\n",
            ["--reproducible"],
            "--reproducible needs one",
        ),
        ("\n[sweep]\nk = [1.0]\n", ["--dask", "tcp://127.0.0.1:9"], "no Dask scheduler answered"),
        ("\n[sweep]\nkp = [1.0]\n", [], "gain of another law"),
        ("\n[sweep]\ninitial.offset.joint_9 = [0.1]\n", [], "unknown coordinate 'joint_9'"),
        ("\n[sweep]\nk = [1.0]\n", ["--keep", "best,c5"], "case 'c5' is not a case"),
        ("", [], "has no [sweep] section"),
    ],
)
def test_bad_input_is_one_line_and_writes_nothing(tmp_path, cli, extra, args, message):
    """Each bad input: exit != 0, one error line naming it, no output or work folder left."""
    path = write(tmp_path, paper_body() + extra)
    line = _one_line_error(cli("sweep", path, "--out", tmp_path / "out", *args, timeout=60))
    assert message in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sweep.toml"]


def test_random_draws_without_seed_run_and_record_their_seed(tmp_path, cli):
    """Without --reproducible a seedless draw runs; summary.json records the seed it used."""
    path = write(tmp_path, paper_body() + "\n[sweep]\nk = { uniform = [5.0, 20.0] }\nsamples = 2\n")
    proc = cli("sweep", path, "--out", tmp_path / "out", "--no-figures")
    assert proc.returncode == 0, proc.stderr
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    scen = load_scenario(path)
    from smc_mm.sweep.cases import sweep_cases

    ks = [c.params["k"] for c in sweep_cases(scen.sweep, s["seed"])]
    assert table(tmp_path / "out")["k"].tolist() == ks


def _worker_pids(parent: int) -> list[int]:
    """Spawned multiprocessing workers among the children of ``parent`` (from /proc)."""
    pids = []
    for task in Path(f"/proc/{parent}/task").iterdir():
        kids = (task / "children").read_text().split()
        for pid in map(int, kids):
            try:
                cmd = Path(f"/proc/{pid}/cmdline").read_bytes()
            except OSError:
                continue
            if b"spawn_main" in cmd and b"resource_tracker" not in cmd:
                pids.append(pid)
    return pids


def test_lost_local_worker_is_one_line_and_the_rerun_finishes(longer):
    """A --workers process killed mid-sweep: one error line; the same command then completes."""
    out = longer["root"] / "lost_worker"
    chunks = out.parent / f".{out.name}.sweep-partial" / "chunks"
    proc = subprocess.Popen(
        [_exe(), "sweep", str(longer["path"]), "--out", str(out), "--no-figures", "--workers", "2"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline and proc.poll() is None:
        if chunks.is_dir() and any(chunks.glob("chunk_*.json")) and _worker_pids(proc.pid):
            break
        time.sleep(0.005)
    victims = _worker_pids(proc.pid)
    if proc.poll() is None and victims:
        os.kill(victims[0], signal.SIGKILL)
    _, err = proc.communicate(timeout=90)
    assert victims and proc.returncode == 1, err  # the kill landed before the last chunk
    assert err.strip().splitlines()[-1] == (
        "error: a local worker process died; run the same command again to finish the sweep"
    )
    assert not out.exists()
    proc = _sweep_proc(longer["path"], out)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    pd.testing.assert_frame_equal(table(out), longer["reference"])


def test_every_json_the_sweep_writes_is_strict(tiny):
    """Chunks (diverged_at_s is NaN for ok cases), marker, summary, metrics: no NaN tokens."""
    from test_strict_json import assert_strict_files

    assert assert_strict_files(tiny["out"]) >= 6
    chunk = json.loads((tiny["out"] / "chunks" / "chunk_000000.json").read_text())
    assert chunk["records"][0]["diverged_at_s"] is None
    df = table(tiny["out"])
    assert df["diverged_at_s"].dtype == float and df["diverged_at_s"].isna().all()


def test_report_holds_the_sweep_and_its_kept_cases(tiny):
    """report.html: every case in its table, one heat-map cell per grid point, kept replays."""
    import base64
    import gzip
    import re

    text = (tiny["out"] / "report.html").read_text(encoding="utf-8")
    blob = re.search(r'id="report-data" type="application/octet-stream">([^<]*)<', text)
    data = json.loads(gzip.decompress(base64.b64decode(blob.group(1))))
    summary = json.loads((tiny["out"] / "summary.json").read_text())
    kept = [k["case_id"] for k in summary["kept"] if "result_file" in k]
    assert [c["case_id"] for c in data["cases"]] == kept
    assert [r["case_id"] for r in data["sweep"]["rows"]] == table(tiny["out"])["case_id"].tolist()
    heat = data["sweep"]["heatmaps"][0]
    assert (len(heat["y"]), len(heat["x"])) == (len(heat["z"]), len(heat["z"][0])) == (3, 2)
    assert text.count("<tr data-kept=") == len(kept)
