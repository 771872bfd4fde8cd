"""`smc-mm run` signalled with SIGINT, SIGTERM and SIGKILL at 15 seeded-random moments.

Three lanes, each an output folder, run in parallel threads; each lane runs the console script
five times into its folder, alternating a 2-case and a 3-case scenario (so a mix of two
outputs would show), with or without figures and replays.  Each run is signalled a seeded
random delay after it starts simulating or after it starts writing.  After every run the folder
is byte for byte what it was (sha256 of every file), or, when the signal came too late to stop
the run, the complete new output: never a mix, never half a folder.  SIGINT and SIGTERM exit
130 and 143 with one line and leave no temporary sibling; SIGKILL (-9) may leave its own
temporary sibling, which the next run into the folder removes.  A last unsignalled run per lane
must find nothing left to clean but what the lane's last kill left.
"""

from __future__ import annotations

import hashlib
import json
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import threading
import time

import pytest

from smc_mm.output_dir import MARKER

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from conftest import EXAMPLES, _console_script, to_toml

SEED = 20261216
LANES, RUNS_PER_LANE = 3, 5
SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGKILL)
EXIT = {signal.SIGINT: 130, signal.SIGTERM: 143, signal.SIGKILL: -9}
CASES = {2: ["01_sat", "02_tanh"], 3: ["01_sat", "02_tanh", "03_arctan"]}
OPTIONS = ([], ["--no-replay"], ["--no-figures"])
FIGURES = ("paths.png", "torques.png", "angles.png", "errors.png")
SIBLING = re.compile(r"^\.out\.smc-mm-(tmp|old)-(\d+)-[0-9a-f]+$")


def tree(root):
    """Relative path -> sha256 of every file (and 'dir' for every folder) under root."""
    out = {}
    for p in sorted(root.rglob("*")):
        rel = p.relative_to(root).as_posix()
        out[rel] = hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else "dir"
    return out


def expected_files(n_cases: int, options: list[str]) -> set[str]:
    """The files a complete run of the n-case scenario with these options writes."""
    per_case = ["result.npz"]
    per_case += [] if "--no-figures" in options else list(FIGURES)
    per_case += [] if "--no-replay" in options else ["replay.html"]
    files = {f"{c}/{f}" for c in CASES[n_cases] for f in per_case} | {"metrics.json", MARKER}
    files |= set() if "--no-report" in options else {"report.html"}
    return files | (set() if "--no-figures" in options else {"summary.png"})


def _scenario(path, n_cases: int) -> None:
    data = tomllib.loads((EXAMPLES / "fast_circle.toml").read_text(encoding="utf-8"))
    cases = [{"label": "sat"}, {"label": "tanh"}, {"label": "arctan", "switching": "arctan"}]
    data.update(name=f"signals_{n_cases}", cases=cases[:n_cases])
    data["simulation"]["duration"] = 6.0  # about 0.15 s of simulation per case
    path.write_text(to_toml(data), encoding="utf-8")


def plan() -> list[list[dict]]:
    """Per lane, per run: the signal, the phase it waits for, the delay, options, case count."""
    rng = random.Random(SEED)
    lanes = []
    for lane in range(LANES):
        runs = []
        for i in range(RUNS_PER_LANE):
            j = lane * RUNS_PER_LANE + i  # signal j % 3, phase (j // 3) % 2: all six pairs
            phase = ("simulating", "writing")[(j // 3) % 2]
            runs.append(
                {
                    "signal": SIGNALS[j % len(SIGNALS)],
                    "phase": phase,
                    "delay": rng.uniform(0.0, 0.3 if phase == "simulating" else 1.5),
                    "options": OPTIONS[rng.randrange(2)] if phase == "writing" else OPTIONS[2],
                    "cases": 2 + (i % 2),
                }
            )
        lanes.append(runs)
    return lanes


def start(scenario, out, options):
    env = {**os.environ, "MPLBACKEND": "Agg"}
    cmd = [_console_script(), "run", str(scenario), "--out", str(out), *options]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)


def signalled_run(scenarios, out, run) -> tuple[subprocess.Popen, str, str]:
    """Start a run, wait for its phase line, sleep the delay, send the signal; wait for the end."""
    proc = start(scenarios[run["cases"]], out, run["options"])
    seen = []
    trigger = "simulating" if run["phase"] == "simulating" else "writing results"
    for line in proc.stderr:
        seen.append(line)
        if trigger in line:
            break
    time.sleep(run["delay"])
    if proc.poll() is None:
        proc.send_signal(run["signal"])
    stdout, rest = proc.communicate(timeout=120)
    return proc, stdout, "".join(seen) + rest


def check_run(out, before, proc, stdout, stderr, run, problems) -> dict:
    """Record every broken promise of one run in ``problems``; return the folder's new tree."""
    sig, rc, label = run["signal"], proc.returncode, f"{run} pid {proc.pid}: rc {proc.returncode}"
    after = tree(out)
    finished = "wrote " in stdout  # the run got through; the signal came after the commit
    if rc == EXIT[sig] and sig != signal.SIGKILL and not finished:
        if stderr.splitlines()[-1:] != [f"error: interrupted ({sig.name})"]:
            problems.append(f"{label}: last stderr line {stderr.splitlines()[-1:]}")
        if "Traceback" in stderr:
            problems.append(f"{label}: traceback")
    elif rc not in (0, EXIT[sig], -sig) and not (rc == EXIT[sig] and finished):
        problems.append(f"{label}: unexpected exit code; stderr {stderr[-300:]!r}")
    if after != before:
        files = {k for k, v in after.items() if v != "dir"}
        if files != expected_files(run["cases"], run["options"]):
            problems.append(f"{label}: folder is neither the old one nor complete: {sorted(files)}")
        elif len(json.loads((out / "metrics.json").read_text())["cases"]) != run["cases"]:
            problems.append(f"{label}: metrics.json does not match the new run")
    for name in sorted(p.name for p in out.parent.iterdir() if ".smc-mm-" in p.name):
        m = SIBLING.match(name)
        own_kill = m is not None and int(m[2]) == proc.pid and sig == signal.SIGKILL
        if not own_kill:
            problems.append(f"{label}: left {name}")
    return after


def lane_worker(scenarios, old_output, folder, runs, problems, counts):
    out = folder / "out"
    shutil.copytree(old_output, out)
    before = tree(out)
    try:
        for run in runs:
            proc, stdout, stderr = signalled_run(scenarios, out, run)
            if proc.returncode == EXIT[run["signal"]]:
                counts[run["signal"]] += 1
            before = check_run(out, before, proc, stdout, stderr, run, problems)
        final = start(scenarios[2], out, ["--no-figures", "--no-replay", "--quiet"])
        stdout, stderr = final.communicate(timeout=120)
        if final.returncode != 0:
            problems.append(f"final run failed: {stderr}")
        left = [p.name for p in out.parent.iterdir() if ".smc-mm-" in p.name]
        if left:
            problems.append(f"final run left {left}")
        if any(line and not line.startswith("note: removed") for line in stderr.splitlines()):
            problems.append(f"final run stderr: {stderr!r}")
    except Exception as exc:  # pragma: no cover - reported by the test
        problems.append(f"lane crashed: {exc!r}")


@pytest.fixture(scope="module")
def scenarios(tmp_path_factory):
    folder = tmp_path_factory.mktemp("signals")
    paths = {n: folder / f"s{n}.toml" for n in (2, 3)}
    for n, p in paths.items():
        _scenario(p, n)
    return paths


@pytest.fixture(scope="module")
def old_output(cli, scenarios, tmp_path_factory):
    """A complete 3-case output, the earlier result every lane starts from."""
    out = tmp_path_factory.mktemp("signals_old") / "out"
    proc = cli("run", scenarios[3], "--out", out, "--no-replay", "--quiet")
    assert proc.returncode == 0, proc.stderr
    return out


def test_signals_at_random_moments_lose_nothing(scenarios, old_output, tmp_path):
    """15 runs signalled at seeded-random moments: the old folder intact or the new one whole."""
    lanes = plan()
    assert sum(len(r) for r in lanes) == 15
    problems: list[str] = []
    counts = dict.fromkeys(SIGNALS, 0)
    threads = []
    for i, runs in enumerate(lanes):
        folder = tmp_path / f"lane{i}"
        folder.mkdir()
        t = threading.Thread(
            target=lane_worker, args=(scenarios, old_output, folder, runs, problems, counts)
        )
        threads.append(t)
        t.start()
    for t in threads:
        t.join()
    assert not problems, "\n".join(problems)
    # the test is not vacuous: every kind of signal did stop some run
    assert all(counts[s] > 0 for s in SIGNALS), counts
