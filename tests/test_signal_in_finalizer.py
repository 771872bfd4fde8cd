"""A signal handled inside a finalizer prints no traceback and is still recorded.

Python passes an exception raised in a finalizer to ``sys.unraisablehook``, whose default
prints "Exception ignored in ..." and a traceback, and the program goes on. Run in a fresh
interpreter: pytest installs its own hook.
"""

from __future__ import annotations

import subprocess
import sys

SCRIPT = """
import os, signal, sys, time
from smc_mm import signals

class Finalized:
    def __del__(self):  # the handler runs here
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(0.05)

class Bad:
    def __del__(self):
        raise ValueError("boom")

with signals.signals_as_exceptions():
    obj = Finalized()
    del obj
    print("received", signals._RECEIVED, file=sys.stderr)
    if sys.argv[1] == "other":
        bad = Bad()
        del bad
print("done")
"""


def _run(mode: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", SCRIPT, mode], capture_output=True, text=True, timeout=120
    )


def test_interrupted_in_a_finalizer_prints_no_traceback():
    out = _run("signal")
    assert out.returncode == 0 and out.stdout.strip() == "done", out.stderr
    assert "Traceback" not in out.stderr and "Exception ignored" not in out.stderr, out.stderr
    assert "received [15]" in out.stderr  # SIGTERM


def test_other_exceptions_in_finalizers_still_reach_the_hook():
    out = _run("other")
    assert "ValueError: boom" in out.stderr and "Exception ignored" in out.stderr, out.stderr
