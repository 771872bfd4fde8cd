"""`smc-mm replay RESULT` leaves no meshcat server child behind, whatever signal ends it.

The console script is started in a subprocess on a port of its own; once it waits for a browser
(or plays in a loop) it is sent SIGINT, SIGTERM, SIGHUP or SIGKILL.  Its exit code is 128 + the
signal (or -9), and then no process whose parent it was, and no ``smc_mm.viewer.server`` with
its ``--parent-pid``, is left (looked up in /proc), and the port is free again.  After SIGKILL
the child notices its parent is gone by itself (its watchdog), within a bounded wait.
"""

from __future__ import annotations

import signal
import socket
import subprocess
import time
from pathlib import Path

import pytest
from conftest import _console_script
from test_viewer_scene import synthetic_result

pytest.importorskip("meshcat")


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def children_of(pid: int) -> list[int]:
    """Pids of live processes whose parent is ``pid`` (from /proc/<pid>/stat)."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid and fields[0] != "Z":
            found.append(int(stat.parent.name))
    return found


def servers_for(parent_pid: int) -> list[int]:
    """Pids of live ``smc_mm.viewer.server`` processes started with ``--parent-pid parent_pid``."""
    found = []
    for cmdline in Path("/proc").glob("[0-9]*/cmdline"):
        try:
            args = cmdline.read_bytes().split(b"\0")
            state = (cmdline.parent / "stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if b"smc_mm.viewer.server" in args and str(parent_pid).encode() in args and state != "Z":
            found.append(int(cmdline.parent.name))
    return found


def port_listening(port: int) -> bool:
    with socket.socket() as client:
        return client.connect_ex(("127.0.0.1", port)) == 0


@pytest.fixture(scope="module")
def result_file(tmp_path_factory):
    return synthetic_result().save(tmp_path_factory.mktemp("viewer_signals") / "run.npz")


def start_replay(result_file, port: int, *options: str):
    """Start `smc-mm replay` and return it once it waits (or plays), with its server child."""
    proc = subprocess.Popen(
        [_console_script(), "replay", str(result_file), "--port", str(port), *options],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    ready = "playing" if "--no-wait" in options else "waiting for a browser"
    for line in proc.stdout:
        if ready in line:
            break
    assert proc.poll() is None, proc.stderr.read()
    servers = servers_for(proc.pid)
    assert len(servers) == 1 and servers == children_of(proc.pid)
    assert port_listening(port)
    return proc, servers[0]


def wait_gone(pid: int, port: int, deadline_s: float = 20.0) -> bool:
    """Whether the server ``pid`` has ended and ``port`` is free within the (generous) bound."""
    end = time.monotonic() + deadline_s
    while time.monotonic() < end:
        if not Path(f"/proc/{pid}").exists() or _zombie(pid):
            if not port_listening(port):
                return True
        time.sleep(0.05)
    return False


def _zombie(pid: int) -> bool:
    try:
        return (Path(f"/proc/{pid}") / "stat").read_text().rsplit(")", 1)[1].split()[0] == "Z"
    except OSError:
        return True


CASES = [
    ("sigint_waiting", signal.SIGINT, (), 130),
    ("sigterm_waiting", signal.SIGTERM, (), 143),
    ("sighup_waiting", signal.SIGHUP, (), 129),
    ("sigkill_waiting", signal.SIGKILL, (), -9),
    ("sigterm_playing", signal.SIGTERM, ("--no-wait", "--loop", "--speed", "0.5"), 143),
]


@pytest.mark.parametrize(
    ("sig", "options", "code"), [c[1:] for c in CASES], ids=[c[0] for c in CASES]
)
def test_no_server_child_outlives_the_replay(result_file, sig, options, code):
    """Signalled replay: exit 128 + signal (or -9), one error line, its server child gone."""
    port = free_port()
    proc, server = start_replay(result_file, port, *options)
    proc.send_signal(sig)
    _, stderr = proc.communicate(timeout=30)
    assert proc.returncode == code, stderr
    if sig != signal.SIGKILL:
        assert stderr.splitlines() == [f"error: interrupted ({sig.name})"]
    assert wait_gone(server, port), f"server {server} still running"
    assert servers_for(proc.pid) == []
