"""A signal while ``--workers N`` starts its workers leaves no half-started worker talking.

``ProcessPoolExecutor.submit`` spawns each worker and then writes the worker's start-up data
into its pipe.  A signal handled in that gap used to unwind the sweep before the write: the
new worker read a cut pipe and printed ``EOFError: Ran out of input`` with a traceback on the
caller's stderr, after the sweep's one ``error: interrupted`` line (found by the seeded fault
injection, ``sweep --workers 2`` with SIGINT).  The signal is injected here at exactly that
moment, right after the spawn returns, by wrapping ``multiprocessing.util.spawnv_passfds``.
"""

from __future__ import annotations

import subprocess
import sys

SCRIPT = """
import multiprocessing.util, signal
from smc_mm.sweep.executors import LocalWorkers

real = multiprocessing.util.spawnv_passfds
spawned = []

def spawn_then_signal(path, args, passfds):
    pid = real(path, args, passfds)
    if any("spawn_main" in str(a) for a in args):  # a worker (not the resource tracker)
        spawned.append(pid)
    if len(spawned) == 1 and pid in spawned:
        signal.raise_signal(signal.SIGINT)  # handled at the next bytecode: before the write
    return pid

class Stop(Exception):
    pass

def stop(signum, frame):
    raise Stop

multiprocessing.util.spawnv_passfds = spawn_then_signal
signal.signal(signal.SIGINT, stop)
try:
    LocalWorkers(2).run({}, [0, 1], lambda *a: None)
except Stop:
    print("stopped after", len(spawned), "spawn(s)")
"""


def test_a_signal_between_spawn_and_start_up_data_leaves_no_worker_traceback():
    """SIGINT handled right after a worker's spawn: the run unwinds, no worker prints.

    The script exits after the interruption, as the sweep does; its workers share its stderr,
    and ``subprocess.run`` returns once the last of them has closed it.
    """
    proc = subprocess.run(
        [sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=120
    )
    assert proc.stdout.startswith("stopped after"), proc.stdout + proc.stderr
    assert "Traceback" not in proc.stderr and "EOFError" not in proc.stderr, proc.stderr
