"""A worker's lifeline to the sweep that started it: when the sweep ends, so does the worker.

A worker process blocked on its task queue does not notice that its parent was killed
(SIGKILL runs no cleanup, and the queue's other end stays open in the sibling workers): it
would live on, owned by pid 1, holding the caller's pipes, and keep multiprocessing's
resource tracker alive with it (the tracker ends when the last holder of its pipe does).
:func:`bind_to_parent` runs first thing in every worker (the ``initializer`` of
``--workers N``, a preload of ``--dask local``) and ties the worker to its parent twice:

- on Linux, ``prctl(PR_SET_PDEATHSIG, SIGKILL)``: the kernel kills the worker the moment
  its parent dies, even in the middle of a computation;
- everywhere, a daemon thread that polls ``os.getppid()`` every :data:`POLL_S` seconds and
  ends the process (``os._exit``) once it differs from the parent's pid: the parent is gone
  and the worker was re-parented.

Checking ``getppid()`` right after ``prctl`` closes the window in which the parent died
before the death signal was armed.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import signal
import sys
import threading
import time

__all__ = ["POLL_S", "bind_to_parent", "dask_preload"]

#: Seconds between two checks of the watchdog thread.
POLL_S = 0.25
_PR_SET_PDEATHSIG = 1
_THREAD = "smc_mm-lifeline"
#: Exit status of a worker whose parent is gone.
ORPHANED = 70


def _arm_death_signal() -> bool:
    """``prctl(PR_SET_PDEATHSIG, SIGKILL)``; False where the system has no such call."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or None, use_errno=True)
        return libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def _watch(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(POLL_S)
    os._exit(ORPHANED)


def bind_to_parent(parent: int) -> None:
    """Make this process end as soon as process ``parent`` (its parent) has ended.

    Args:
        parent: The pid of the process that started this one (the sweep).
    """
    _arm_death_signal()
    if os.getppid() != parent:  # the parent died before the death signal was armed
        os._exit(ORPHANED)
    if not any(t.name == _THREAD for t in threading.enumerate()):
        threading.Thread(target=_watch, args=(parent,), name=_THREAD, daemon=True).start()


def dask_preload(parent: int) -> str:
    """A Dask ``preload`` (script text) that binds each worker process to ``parent``."""
    return f"from smc_mm.sweep.lifeline import bind_to_parent; bind_to_parent({int(parent)})"
