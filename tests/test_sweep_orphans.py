"""No process outlives its command: a sweep SIGKILLed with its workers running leaves none behind.

Each case starts ``smc-mm sweep --workers 2`` (or ``--dask local``) with an environment
variable that marks every process it starts (workers, multiprocessing's resource tracker),
SIGKILLs the sweep at a seeded random moment and scans ``/proc`` for marked processes until
none is left.  Without the workers' lifeline (:mod:`smc_mm.sweep.lifeline`) a worker that
finished its imports waits on its task queue for ever, and the resource tracker with it.
The bound below only limits how long a failing test waits: it is no speed claim (a worker
still importing when its parent dies ends when the import is done).
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest
from sweep_files import paper_body, write

MARK = "SMC_MM_ORPHAN_TEST"
#: How long a failing case waits for the survivors to go (seconds; 2 cores under load).
PATIENCE_S = 60.0


def _exe() -> str:
    return str(Path(sys.executable).parent / "smc-mm")


def marked(tag: str) -> dict[int, str]:
    """Running (non-zombie) processes whose environment carries ``MARK=tag``: pid -> cmdline."""
    needle = f"{MARK}={tag}".encode()
    found = {}
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            if needle not in (d / "environ").read_bytes().split(b"\0"):
                continue
            stat = (d / "stat").read_text()
            if stat[stat.rfind(")") + 2] in "ZX":
                continue
            found[int(d.name)] = (d / "cmdline").read_bytes().replace(b"\0", b" ").decode()
        except OSError:
            continue
    return found


@pytest.fixture(scope="module")
def scenario(tmp_path_factory):
    """A 40-case sweep in chunks of 2: long enough to be killed while workers run."""
    root = tmp_path_factory.mktemp("orphans")
    text = paper_body(duration=0.6) + "\n[sweep]\nlambda = { linspace = [20.0, 100.0, 8] }\n"
    return write(root, text + "k = [10.0, 30.0, 50.0, 70.0, 100.0]\nchunk = 2\nkeep = []\n")


def kill_and_scan(scenario: Path, out: Path, executor: list[str], moment) -> tuple[int, dict]:
    """Start the sweep, SIGKILL it when ``moment(tag, chunks)`` says so; survivors left after."""
    tag = uuid.uuid4().hex
    chunks = out.parent / f".{out.name}.sweep-partial" / "chunks"
    proc = subprocess.Popen(
        [_exe(), "sweep", str(scenario), "--out", str(out), "--quiet", "--no-figures", *executor],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
        env={**os.environ, MARK: tag, "MPLBACKEND": "Agg"},
    )  # fmt: skip
    try:
        moment(tag, chunks, proc)
        proc.send_signal(signal.SIGKILL)
        code = proc.wait(timeout=30)
        deadline = time.monotonic() + PATIENCE_S
        while marked(tag) and time.monotonic() < deadline:
            time.sleep(0.05)
        return code, marked(tag)
    finally:
        for pid in marked(tag):  # a failing case must not leave its orphans to the others
            os.kill(pid, signal.SIGKILL)
        proc.kill()
        proc.wait()
        proc.stderr.close()


def _workers_running(rng, n_workers: int):
    """Kill once ``n_workers`` marked workers run and k of the 20 chunks are written, k ~ U{1..8}.

    Counting chunks, not seconds, keeps the kill inside the run on a machine of any speed.
    """
    k = rng.randint(1, 8)

    def moment(tag, chunks, proc):
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:
            workers = [c for c in marked(tag).values() if "spawn_main" in c]
            if len(workers) >= n_workers and chunks.is_dir():
                if len(list(chunks.glob("chunk_*"))) >= k:
                    break
            time.sleep(0.002)
        assert proc.poll() is None, "the sweep ended before the kill"

    return moment


def _any_time(rng, window_s: float):
    """Kill at U(0, window_s) s after the start: imports, spawning workers, or running chunks."""
    delay = rng.uniform(0.0, window_s)

    def moment(tag, chunks, proc):
        time.sleep(delay)

    return moment


@pytest.fixture(scope="module")
def full_run_s(scenario, tmp_path_factory):
    """Wall time (s) of the whole ``--workers 2`` sweep on this machine, measured unkilled.

    The "any moment" draws are spread over this run's own length, not a fixed window: a fixed
    window outlived the whole sweep on a fast machine (exit 0, nothing was killed).
    """
    out = tmp_path_factory.mktemp("orphans_full") / "out"
    start = time.monotonic()
    subprocess.run(
        [_exe(), "sweep", str(scenario), "--out", str(out), "--quiet", "--no-figures",
         "--workers", "2"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True,
        env={**os.environ, "MPLBACKEND": "Agg"}, timeout=600,
    )  # fmt: skip
    return time.monotonic() - start


@pytest.mark.parametrize("seed", range(2))
def test_sigkill_while_local_workers_run_leaves_no_process(scenario, tmp_path, seed):
    """--workers 2 killed mid-run (seeded moment): exit -9, no worker or tracker survives."""
    rng = random.Random(seed)
    code, left = kill_and_scan(scenario, tmp_path / "out", ["--workers", "2"],
                               _workers_running(rng, 2))  # fmt: skip
    assert code == -signal.SIGKILL and left == {}


@pytest.mark.parametrize("seed", range(2))
def test_sigkill_at_any_moment_with_workers_leaves_no_process(scenario, full_run_s, tmp_path, seed):
    """--workers 2 killed at a seeded moment of its run: nothing it started lives on.

    The moment is drawn over 80 % of the measured run.  Should this run be faster than the
    measured one and end first (exit 0, which must leave no process either), the draw is
    repeated in half the window, at most three times; the test needs one real kill.
    """
    rng = random.Random(100 + seed)
    window = 0.8 * full_run_s
    for attempt in range(4):
        code, left = kill_and_scan(scenario, tmp_path / f"out{attempt}", ["--workers", "2"],
                                   _any_time(rng, window))  # fmt: skip
        assert left == {}
        if code != 0:
            break
        window /= 2
    assert code == -signal.SIGKILL


def test_sigkill_while_dask_local_workers_run_leaves_no_process(scenario, tmp_path):
    """--dask local killed mid-run: no Dask worker process (nor tracker) survives."""
    rng = random.Random(7)
    code, left = kill_and_scan(scenario, tmp_path / "out", ["--dask", "local"],
                               _workers_running(rng, 2))  # fmt: skip
    assert code == -signal.SIGKILL and left == {}


@pytest.mark.parametrize("seed", range(1))
def test_a_bound_process_ends_when_its_parent_exits(seed):
    """bind_to_parent, the parent exiting before or after it ran: the child ends by itself."""
    tag = uuid.uuid4().hex
    rng_delay = random.Random(seed).uniform(0.0, 3.0)
    code = (
        "import os, subprocess, sys, time\n"
        "subprocess.Popen([sys.executable, '-c', 'import sys, time; "
        "from smc_mm.sweep.lifeline import bind_to_parent; "
        "bind_to_parent(int(sys.argv[1])); time.sleep(120)', str(os.getpid())])\n"
        f"time.sleep({rng_delay})\n"
    )
    env = {**os.environ, MARK: tag}
    parent = subprocess.run([sys.executable, "-c", code], env=env, timeout=120)
    assert parent.returncode == 0
    deadline = time.monotonic() + PATIENCE_S
    while marked(tag) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert marked(tag) == {}
