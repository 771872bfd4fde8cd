"""The owner lock of a sweep's work folder: one live sweep per folder, a dead one's taken over.

The lock is the file ``<work>/.lock``.  Its owner holds an exclusive :func:`fcntl.flock` on
it for as long as it runs (the kernel drops the lock when the process ends, however it
ends) and writes its identity into it::

    {"pid": 4242, "start": 1234567}

``start`` is the process start time (field 22 of ``/proc/<pid>/stat``, clock ticks since
boot; ``null`` where there is no ``/proc``), so a recycled pid is not taken for the owner.

An owner is *live* when the flock is held, or when the recorded pid runs and started at the
recorded time (a lock on a file system whose flock does not reach other machines).  A live
owner is never displaced and its work never offered for deletion; a dead owner's lock is
taken over by the next sweep.  An owner that ends normally empties the file first, so a
process that ran a sweep and lives on is not taken for its owner.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
from pathlib import Path

from ..errors import ConfigError

__all__ = ["OwnerLock", "process_alive", "process_start"]


def process_start(pid: int) -> int | None:
    """Start time of process ``pid`` (clock ticks since boot), or None if unknown or gone."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = stat[stat.rfind(")") + 2 :].split()  # after "pid (comm) "; comm may hold spaces
    try:
        return None if fields[0] in ("Z", "X") else int(fields[19])
    except (IndexError, ValueError):
        return None


def process_alive(pid: int, start: int | None = None) -> bool:
    """Whether ``pid`` runs (not a zombie) and, when ``start`` is given, started then."""
    if not isinstance(pid, int) or isinstance(pid, bool) or pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process: it runs
        pass
    except OverflowError:
        return False
    now = process_start(pid)
    if now is None:  # a zombie, or no /proc: only a zombie has a stat without a start
        return not Path(f"/proc/{pid}/stat").exists() and not Path("/proc/self/stat").exists()
    return start is None or now == start


class OwnerLock:
    """The owner lock at ``path`` (see the module docs).

    Args:
        path: The lock file (``<work>/.lock``).
        what: How messages name the folder the lock guards.
    """

    def __init__(self, path: Path, what: str) -> None:
        self.path = Path(path)
        self.what = what
        self._fd: int | None = None

    @property
    def held(self) -> bool:
        """Whether this process holds the lock."""
        return self._fd is not None

    def owner(self) -> dict:
        """The recorded owner (``pid``, ``start``), empty when none is readable."""
        try:
            doc = json.loads(self.path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return {}
        return doc if isinstance(doc, dict) else {}

    def acquire(self, *, same_sweep: bool) -> None:
        """Take the lock, taking over a dead owner's; refuse a live owner's.

        Args:
            same_sweep: Whether the folder holds this very sweep (only changes the message).

        Raises:
            ConfigError: a live sweep owns the folder (the message names its pid).
        """
        if self._fd is not None:
            return
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            self._refuse(self.owner().get("pid"), same_sweep)
        prior = self.owner()
        pid = prior.get("pid")
        if pid != os.getpid() and process_alive(pid, prior.get("start")):
            os.close(fd)  # runs, started when recorded, yet no flock: a lock flock cannot see
            self._refuse(pid, same_sweep)
        me = {"pid": os.getpid(), "start": process_start(os.getpid())}
        os.ftruncate(fd, 0)
        os.pwrite(fd, (json.dumps(me) + "\n").encode("utf-8"), 0)
        self._fd = fd

    def _refuse(self, pid, same_sweep: bool) -> None:
        who = f"a live sweep (pid {pid})" if isinstance(pid, int) else "a live sweep"
        if same_sweep:
            raise ConfigError(
                f"{who} is already running this sweep in {self.what}; wait for it to finish, "
                "then run the command again"
            )
        raise ConfigError(
            f"{self.what} belongs to {who} of another spec; wait for it to finish, or choose "
            "another --out"
        )

    def release(self) -> None:
        """Release the lock; the file stays, naming nobody (this process may live on)."""
        if self._fd is not None:
            with contextlib.suppress(OSError):
                os.ftruncate(self._fd, 0)
            with contextlib.suppress(OSError):
                os.close(self._fd)
            self._fd = None
