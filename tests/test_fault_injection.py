"""Seeded randomized fault injection: signals over each command's whole life, silent sockets.

Signals: every command (``run``, ``paper``, ``sweep`` and ``compare`` embedded and with
``--workers 2``, ``payload``, ``replay --html``, ``init --out``) writes into an output that
holds an earlier one (a ``run`` folder for ``run``, ``paper``, ``sweep`` and ``compare``), and
is sent SIGINT, SIGTERM or SIGHUP at a seeded random moment of one of three phases:

- ``start``: 0-0.4 s after it installs its handlers, during the imports of numpy, Pinocchio
  and numba;
- ``middle``: a random delay after its first progress line (simulating, a sweep's chunk, a
  payload round, a compared controller's draws);
- ``end``: 0-4 ms after it printed its last line (``wrote ...``; stopped by SIGSTOP the moment
  the line is read, then continued), when the command is over and the process is exiting.

The signal is sent while the process is stopped and alive (:func:`faults.deliver`), so it
must be answered: exit ``128 + n``, the last stderr line ``error: interrupted (SIGTERM)``
and no other such line, no traceback, the earlier output byte for byte (SHA-256 of every
file) or, when the signal came after the swap, the complete new one; no temporary sibling; no
process of the command left in ``/proc``.  A signal that found the process already gone
must leave exit 0 and the complete output.

Silent sockets: ``sweep --dask tcp://127.0.0.1:PORT`` against a local socket that accepts and
never answers, never accepts, answers garbage, or hangs up: one line, exit 1, nothing created.
"""

from __future__ import annotations

import os
import random
import re
import signal
import socket
import sys
import threading
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
from faults import Command, deliver, survivors, tree
from sweep_files import TINY_SWEEP, paper_body

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from conftest import EXAMPLES, to_toml
from test_payload import SCENARIO as PAYLOAD_SCENARIO
from test_payload import URDF as PAYLOAD_URDF

SEED = 20261217
SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
TEMP = (".smc-mm-", ".tmp")


def _compare_scenario() -> str:
    """The paper compare example cut to two controllers, four draws of 0.5 s."""
    data = tomllib.loads((EXAMPLES / "compare_paper.toml").read_text(encoding="utf-8"))
    data["simulation"]["duration"] = 0.5
    data["metrics"]["transient"] = 0.1
    data["compare"].update(samples=4, chunk=2)
    data["compare"]["controllers"] = data["compare"]["controllers"][:2]
    return to_toml(data)


def _run_scenario(n_cases: int, name: str) -> str:
    data = tomllib.loads((EXAMPLES / "fast_circle.toml").read_text(encoding="utf-8"))
    cases = [{"label": "sat"}, {"label": "tanh"}, {"label": "arctan", "switching": "arctan"}]
    data.update(name=name, cases=cases[:n_cases])
    data["simulation"]["duration"] = 0.4
    data["metrics"]["transient"] = 0.1
    return to_toml(data)


@pytest.fixture(scope="module")
def world(tmp_path_factory, cli):
    """Inputs, an earlier output per command (``old``) and a complete new one (``new``)."""
    root = tmp_path_factory.mktemp("faults")
    (root / "old.toml").write_text(_run_scenario(3, "old"), encoding="utf-8")
    (root / "new.toml").write_text(_run_scenario(2, "new"), encoding="utf-8")
    sweep = paper_body() + TINY_SWEEP
    (root / "sweep_new.toml").write_text(sweep, encoding="utf-8")
    (root / "compare_new.toml").write_text(_compare_scenario(), encoding="utf-8")
    (root / "arm1.urdf").write_text(PAYLOAD_URDF, encoding="utf-8")
    coarse = PAYLOAD_SCENARIO.replace("tolerance = 0.002", "tolerance = 0.3")
    (root / "pay_old.toml").write_text(coarse, encoding="utf-8")
    (root / "pay_new.toml").write_text(
        coarse.replace("tolerance = 0.3", "tolerance = 0.2"), encoding="utf-8"
    )
    first = [
        ["run", "old.toml", "--out", "old_run", "--no-replay"],
        ["payload", "pay_old.toml", "--out", "old_pay"],
        ["run", "new.toml", "--out", "new_run", "--no-replay"],
        ["sweep", "sweep_new.toml", "--out", "new_sweep", "--no-figures"],
        ["payload", "pay_new.toml", "--out", "new_pay"],
        ["init", "--out", "new_init.toml"],
        ["compare", "compare_new.toml", "--out", "new_compare", "--no-figures", "--quiet"],
    ]
    then = [["replay", "old_run/01_sat/result.npz", "--html", "new.html"]]
    for batch in (first, then):
        with ThreadPoolExecutor(max_workers=2) as pool:  # a bound, not a speed claim:
            for proc in pool.map(lambda a: cli(*a, cwd=root, timeout=900), batch):
                assert proc.returncode == 0, proc.stderr
    (root / "old.html").write_text("<html>earlier</html>", encoding="utf-8")
    (root / "old_init.toml").write_text("# earlier\n", encoding="utf-8")
    return root


# command -> (args with OUT for the output, earlier output, complete new output, first
# progress line or None, phases)
COMMANDS = {
    "run": (
        ["run", "new.toml", "--out", "OUT", "--no-replay"],
        "old_run",
        "new_run",
        "simulating",
        ("start", "middle", "end"),
    ),
    "paper": (
        ["paper", "--out", "OUT", "--no-replay", "--no-figures"],
        "old_run",
        None,
        "simulating",
        ("start", "middle"),
    ),
    "sweep": (
        ["sweep", "sweep_new.toml", "--out", "OUT", "--no-figures"],
        "old_run",
        "new_sweep",
        "sweep: ",
        ("start", "middle", "end"),
    ),
    "sweep-workers": (
        ["sweep", "sweep_new.toml", "--out", "OUT", "--no-figures", "--workers", "2"],
        "old_run",
        "new_sweep",
        "sweep: ",
        ("start", "middle", "end"),
    ),
    "payload": (
        ["payload", "pay_new.toml", "--out", "OUT"],
        "old_pay",
        "new_pay",
        "payload: round",
        ("start", "middle", "end"),
    ),
    "replay": (
        ["replay", "old_run/01_sat/result.npz", "--html", "OUT"],
        "old.html",
        "new.html",
        None,
        ("start", "end"),
    ),
    "init": (
        ["init", "--out", "OUT", "--force"],
        "old_init.toml",
        "new_init.toml",
        None,
        ("start", "end"),
    ),
    "compare": (
        ["compare", "compare_new.toml", "--out", "OUT", "--no-figures"],
        "old_run",
        "new_compare",
        "compare: ",
        ("start", "middle", "end"),
    ),
    "compare-workers": (
        ["compare", "compare_new.toml", "--out", "OUT", "--no-figures", "--workers", "2"],
        "old_run",
        "new_compare",
        "compare: ",
        ("middle", "end"),
    ),
}
#: Cases per command: every phase of every command at least once (``run``'s three twice); the
#: signal cycles through SIGINT, SIGTERM and SIGHUP over the whole plan, so each phase meets
#: each signal across the commands.  (Fewer than the 40 of the first trial, for CI's time: the
#: three signals take one code path, the phases are what differ.)
CASES = {"run": 6, "paper": 2, "sweep": 3, "sweep-workers": 3, "payload": 3, "replay": 2, "init": 2,
         "compare": 3, "compare-workers": 2}  # fmt: skip


def plan() -> list[dict]:
    """The seeded cases: command, signal, phase, delay."""
    rng = random.Random(SEED)
    cases = []
    for name, n in CASES.items():
        phases = COMMANDS[name][4]
        for i in range(n):
            phase = phases[i % len(phases)]
            delay = {"start": rng.uniform(0, 0.4), "middle": rng.uniform(0, 0.3)}.get(
                phase, rng.uniform(0, 0.004)
            )
            cases.append(
                {
                    "command": name,
                    "i": i,
                    "signal": SIGNALS[len(cases) % 3],
                    "phase": phase,
                    "delay": delay,
                }
            )
    return cases


#: Files of a complete output compared byte for byte with the reference (the rest by name:
#: figures, and files that record the time they were written).
SAME_BYTES = ("results.csv", "payload.csv", "league.csv", "draws.csv")


def _same_output(out: Path, ref: Path) -> bool:
    """Whether ``out`` is the complete new output ``ref`` (its files; tables byte for byte)."""
    if ref.suffix == ".html":  # a page holds fresh uuids: the same size and the same end
        new, want = out.read_bytes(), ref.read_bytes()
        return len(new) == len(want) and new[-16:] == want[-16:]
    if ref.is_file():
        return out.is_file() and out.read_bytes() == ref.read_bytes()
    mine, theirs = tree(out), tree(ref)
    if set(mine) != set(theirs):
        return False
    return all(mine[k] == theirs[k] for k in theirs if k.rsplit("/", 1)[-1] in SAME_BYTES)


def signalled(world: Path, case: dict) -> list[str]:
    """Run one case in its own folder; the broken promises."""
    import shutil
    import time

    args, old, new, progress, _ = COMMANDS[case["command"]]
    folder = world / f"case_{case['command']}_{case['i']}"
    folder.mkdir()
    out = folder / Path(old).name
    src = world / old
    shutil.copytree(src, out) if src.is_dir() else shutil.copy2(src, out)
    before = tree(out)
    argv = [str(out) if a == "OUT" else a for a in args]
    cmd = Command(argv, cwd=world)
    if case["phase"] == "end":  # stopped the moment it prints it, then run on for the delay
        cmd.stop_on("wrote ")
    label = f"{case} pid {cmd.proc.pid}"
    delivered = False
    if cmd.wait_handlers():
        if case["phase"] == "middle":
            cmd.wait_line(progress)
        elif case["phase"] == "end":
            cmd.wait_line("wrote ")
            os.kill(cmd.proc.pid, signal.SIGCONT)
        time.sleep(case["delay"])
        delivered = deliver(cmd.proc.pid, case["signal"])
    rc, stdout, stderr = cmd.finish()
    problems = []
    sig = case["signal"]
    lines = stderr.splitlines()
    interrupted = [x for x in lines if x.startswith("error: interrupted")]
    if "Traceback" in stderr:
        problems.append(f"{label}: traceback {stderr[-400:]!r}")
    if delivered:
        if rc != 128 + sig:
            problems.append(f"{label}: signal delivered, exit {rc}; stderr {stderr[-300:]!r}")
        if interrupted != [f"error: interrupted ({sig.name})"] or lines[-1:] != interrupted:
            problems.append(f"{label}: interruption lines {interrupted}, last {lines[-1:]}")
    elif rc != 0:
        problems.append(f"{label}: not signalled (process gone), exit {rc}: {stderr[-300:]!r}")
    after = tree(out)
    complete = new is not None and _same_output(out, world / new)
    if after != before and not complete:
        problems.append(f"{label}: output neither the earlier one nor complete: {sorted(after)}")
    if case["phase"] == "end" and not complete:
        problems.append(f"{label}: signalled after 'wrote', yet the output is not the new one")
    left = [p.name for p in folder.iterdir() if any(t in p.name for t in TEMP)]
    if left:
        problems.append(f"{label}: left {left}")
    alive = survivors(cmd.token)
    if alive:
        problems.append(f"{label}: processes left: {alive}")
    case["delivered"] = delivered
    return problems


def test_signals_at_random_moments_of_every_command(world):
    """26 seeded signals over the start-up, middle and end of every command: nothing lost."""
    cases = plan()
    assert len(cases) == 26
    with ThreadPoolExecutor(max_workers=3) as pool:
        problems = [p for ps in pool.map(lambda c: signalled(world, c), cases) for p in ps]
    assert not problems, "\n".join(problems)
    # not vacuous: the signal reached a live process in every phase of every command
    hit = {(c["command"], c["phase"]) for c in cases if c["delivered"]}
    for name, spec in COMMANDS.items():
        for phase in spec[4]:
            if phase != "end":  # at the very end the process may be gone already
                assert (name, phase) in hit, (name, phase)
    # The end phase's signals may all find the process gone (exit 0, output complete, checked
    # above): on a loaded machine the few milliseconds between the last line and the exit are
    # shorter than this process's reaction, so that window is not shown to be reached here.


# -- silent sockets ----------------------------------------------------------------------
def _peer(kind: str):
    """A local listening socket that misbehaves as ``kind``; (port, stop)."""
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(1 if kind != "never accepts" else 0)
    held, done = [], threading.Event()

    def serve():
        srv.settimeout(0.1)
        while not done.is_set():
            if kind == "never accepts":
                done.wait(0.1)
                continue
            try:
                conn, _ = srv.accept()
            except OSError:
                continue
            if kind == "garbage":
                conn.sendall(b"HTTP/1.0 200 OK\r\n\r\nhello" * 10)
            if kind == "hangs up":
                conn.close()
            else:
                held.append(conn)

    t = threading.Thread(target=serve, daemon=True)
    t.start()

    def stop():
        done.set()
        t.join()
        for c in held:
            c.close()
        srv.close()

    return srv.getsockname()[1], stop


@pytest.mark.parametrize("seed", [1, 2])
def test_a_silent_or_wrong_dask_peer_fails_within_the_connect_timeout(world, seed):
    """accepts-and-silent, never-accepts, garbage, hangs up: one line, exit 1, no folder."""
    rng = random.Random(seed)
    kinds = ["silent", "never accepts", "garbage", "hangs up"]
    rng.shuffle(kinds)

    def one(kind):
        port, stop = _peer(kind)
        out = world / f"dask_{seed}_{kind.replace(' ', '_')}"
        try:
            cmd = Command(
                ["sweep", "sweep_new.toml", "--out", out, "--dask", f"tcp://127.0.0.1:{port}"],
                cwd=world,
            )
            rc, _, err = cmd.finish(timeout=600)  # a bound on a loaded machine, no speed claim
        finally:
            stop()
        return kind, rc, err, out, survivors(cmd.token)

    with ThreadPoolExecutor(max_workers=4) as pool:
        results = list(pool.map(one, kinds))
    for kind, rc, err, out, alive in results:
        assert rc == 1, (kind, err)
        assert re.fullmatch(
            r"error: --dask tcp://127\.0\.0\.1:\d+: no Dask scheduler answered within 3 s "
            r"\(\w+\)\n",
            err,
        ), (kind, err)
        assert not out.exists() and not alive, (kind, alive)
