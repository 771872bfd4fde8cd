"""Helpers of the fault-injection suite (not a test module itself).

- :class:`Command` runs the ``smc-mm`` console script with a token in its environment (every
  process it starts inherits it, so :func:`survivors` finds them all in ``/proc``) and drains
  its output in threads, so a test can wait for a line while the command runs.
- :func:`handlers_installed` reads ``SigCgt`` in ``/proc/PID/status``: the moment the command
  catches SIGTERM and SIGHUP, the start of its own window (before it, the interpreter itself
  is starting up and the kernel's default action applies).
- :func:`deliver` stops the process (SIGSTOP), checks that it is alive (not a zombie), sends
  the signal, and continues it (SIGCONT): a signal it reports as delivered reached a live
  process, so the command must answer it, whatever moment it was.
"""

from __future__ import annotations

import hashlib
import os
import signal
import subprocess
import threading
import time
import uuid
from pathlib import Path

from conftest import _console_script

TOKEN_VAR = "SMC_MM_FAULT_TOKEN"


def tree(root: Path) -> dict[str, str]:
    """Relative path -> sha256 of every file (and 'dir' for every folder) under ``root``."""
    root = Path(root)
    if root.is_file():
        return {".": hashlib.sha256(root.read_bytes()).hexdigest()}
    out = {}
    for p in sorted(root.rglob("*")):
        rel = p.relative_to(root).as_posix()
        out[rel] = hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else "dir"
    return out


def _state(pid: int) -> str | None:
    """The process state letter of ``/proc/PID/stat`` (R, S, T, Z, ...), None when gone."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return text[text.rindex(")") + 2]


def handlers_installed(pid: int) -> bool | None:
    """True once ``pid`` catches SIGTERM and SIGHUP; None when the process is gone."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return None
    line = next(x for x in status.splitlines() if x.startswith("SigCgt:"))
    mask = int(line.split()[1], 16)
    return all(mask & (1 << (s - 1)) for s in (signal.SIGTERM, signal.SIGHUP))


def deliver(pid: int, sig: int) -> bool:
    """Send ``sig`` to ``pid`` while it is stopped and alive; True when it was delivered."""
    try:
        os.kill(pid, signal.SIGSTOP)
    except ProcessLookupError:
        return False
    deadline = time.monotonic() + 10
    while (state := _state(pid)) not in (None, "T", "t", "Z", "X"):
        if time.monotonic() > deadline:  # pragma: no cover - never seen
            raise AssertionError(f"pid {pid} did not stop (state {state})")
        time.sleep(0.0005)
    alive = state in ("T", "t")
    if alive:
        os.kill(pid, sig)
    try:
        os.kill(pid, signal.SIGCONT)
    except ProcessLookupError:
        pass
    return alive


def survivors(token: str, wait: float = 5.0) -> list[str]:
    """Processes whose environment holds ``token`` after waiting up to ``wait`` s for none."""
    deadline = time.monotonic() + wait
    while True:
        found = []
        for d in Path("/proc").iterdir():
            if not d.name.isdigit() or int(d.name) == os.getpid():
                continue
            try:
                env = (d / "environ").read_bytes()
            except OSError:
                continue
            if token.encode() in env and _state(int(d.name)) not in (None, "Z", "X"):
                found.append(f"{d.name} {(d / 'cmdline').read_bytes()[:120]!r}")
        if not found or time.monotonic() > deadline:
            return found
        time.sleep(0.05)


class Command:
    """One ``smc-mm`` process: its output gathered in threads, lines awaited by substring."""

    def __init__(self, args, cwd: Path | None = None):
        self.token = uuid.uuid4().hex
        env = {**os.environ, "MPLBACKEND": "Agg", "PYTHONUNBUFFERED": "1", TOKEN_VAR: self.token}
        self.proc = subprocess.Popen(
            [_console_script(), *map(str, args)],
            cwd=cwd,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        self.out: list[str] = []
        self.err: list[str] = []
        self._stop_on: str | None = None
        self._new = threading.Condition()
        self._threads = [
            threading.Thread(target=self._drain, args=(self.proc.stdout, self.out), daemon=True),
            threading.Thread(target=self._drain, args=(self.proc.stderr, self.err), daemon=True),
        ]
        for t in self._threads:
            t.start()

    def stop_on(self, text: str) -> None:
        """SIGSTOP the process from the reading thread the moment a line holds ``text``."""
        self._stop_on = text

    def _drain(self, stream, lines) -> None:
        for line in stream:
            if self._stop_on is not None and self._stop_on in line:
                self._stop_on = None
                try:
                    os.kill(self.proc.pid, signal.SIGSTOP)
                except ProcessLookupError:
                    pass
            with self._new:
                lines.append(line)
                self._new.notify_all()
        with self._new:
            self._new.notify_all()

    def wait_handlers(self, timeout: float = 600) -> bool:
        """Wait until the command catches its signals; False if it ended first."""
        deadline = time.monotonic() + timeout
        while (ok := handlers_installed(self.proc.pid)) is False:
            if time.monotonic() > deadline:
                raise AssertionError("the command never installed its signal handlers")
            time.sleep(0.001)
        return bool(ok)

    def wait_line(self, text: str, timeout: float = 900) -> bool:
        """Wait for a stdout or stderr line containing ``text``; False if the output ended."""
        deadline = time.monotonic() + timeout
        with self._new:
            while not any(text in x for x in self.out + self.err):
                if not any(t.is_alive() for t in self._threads):
                    return False
                if not self._new.wait(timeout=max(0.0, deadline - time.monotonic())):
                    raise AssertionError(f"no line with {text!r} within {timeout} s")
            return True

    def finish(self, timeout: float = 900) -> tuple[int, str, str]:
        """Wait for the end; (exit code, stdout, stderr)."""
        rc = self.proc.wait(timeout=timeout)
        for t in self._threads:
            t.join(timeout)
        return rc, "".join(self.out), "".join(self.err)
