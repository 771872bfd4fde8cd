"""Signals as exceptions: SIGINT, SIGTERM and SIGHUP end a command through ``finally`` blocks.

Python turns only SIGINT into an exception (``KeyboardInterrupt``); SIGTERM and SIGHUP kill the
process at once, so no cleanup runs: an output folder half built, a meshcat server child left
running.  :func:`signals_as_exceptions` makes each of the three raise :class:`Interrupted` (a
``KeyboardInterrupt``), so every ``with`` block unwinds, and the command line exits with
``128 + signal number`` (130, 143, 129) after one line ``error: interrupted (SIGTERM)``.

:func:`signals_deferred` holds the three signals back for the few steps that must not be cut in
two, such as the renames that put a finished output folder in place; a signal that arrives
meanwhile is delivered when the block ends.
"""

from __future__ import annotations

import contextlib
import signal
import sys
import threading
from collections.abc import Iterator

__all__ = [
    "HANDLED_SIGNALS",
    "Interrupted",
    "received",
    "signals_as_exceptions",
    "signals_deferred",
]

_RECEIVED: list[int] = []  # every signal the handlers below saw, in order


def received() -> tuple[int, ...]:
    """The signals this process received inside :func:`signals_as_exceptions`, in order.

    The console script exits by the first of them whatever the command did after it: an
    ``Interrupted`` raised inside a C extension's import can come out as an ``ImportError``,
    and a library may swallow a ``KeyboardInterrupt``; the signal still decides the exit.
    """
    return tuple(_RECEIVED)


HANDLED_SIGNALS: tuple[signal.Signals, ...] = tuple(
    getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name)
)
"""The signals turned into :class:`Interrupted`: SIGINT (Ctrl-C), SIGTERM (kill), SIGHUP."""


class Interrupted(KeyboardInterrupt):
    """A command was stopped by a signal (``except KeyboardInterrupt`` catches it too).

    Attributes:
        signum: The signal number.
        exit_code: The conventional exit status of a process ended by it, ``128 + signum``.
    """

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = int(signum)

    @property
    def signal_name(self) -> str:
        """``"SIGINT"``, ``"SIGTERM"``, ..."""
        return signal.Signals(self.signum).name

    @property
    def exit_code(self) -> int:
        """``128 + signum``: 130 for SIGINT, 143 for SIGTERM, 129 for SIGHUP."""
        return 128 + self.signum


@contextlib.contextmanager
def signals_as_exceptions() -> Iterator[None]:
    """Raise :class:`Interrupted` on every SIGINT, SIGTERM or SIGHUP inside the block.

    Every signal raises, a second one too: if the first was swallowed somewhere (Python only
    prints an exception raised in a finalizer), the next still stops the command.  The cleanup
    that must not be cut short runs under :func:`signals_deferred`.  The previous handlers are
    restored on exit.  Outside the main thread (where Python cannot set handlers) this does
    nothing.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        _RECEIVED.append(int(signum))
        raise Interrupted(signum)

    hook = sys.unraisablehook

    def quiet(info):
        # Interrupted raised in a finalizer: Python would print its traceback and go on; the
        # signal is recorded in _RECEIVED, and the command reports it in its one error line.
        if not isinstance(info.exc_value, Interrupted):
            hook(info)

    previous = {s: signal.signal(s, handler) for s in HANDLED_SIGNALS}
    sys.unraisablehook = quiet
    try:
        yield
    finally:
        sys.unraisablehook = hook
        for s, old in previous.items():
            signal.signal(s, old if old is not None else signal.SIG_DFL)


@contextlib.contextmanager
def signals_deferred() -> Iterator[None]:
    """Hold SIGINT, SIGTERM and SIGHUP back inside the block; deliver them after it.

    Inside the block each of them is only recorded; at its end the previous handlers are put
    back and each recorded signal is raised again (``signal.raise_signal``), so it then does
    what it would have done (raise :class:`Interrupted`, ``KeyboardInterrupt``, or end the
    process).  Python runs signal handlers in the main thread only, so a block in another thread
    is never cut by one and needs no deferral.  SIGKILL cannot be held back: what it can leave
    behind is handled by :mod:`smc_mm.output_dir`'s recovery.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    pending: list[int] = []

    def hold(signum, frame):
        _RECEIVED.append(int(signum))
        pending.append(signum)

    previous = {}
    for s in HANDLED_SIGNALS:
        old = signal.getsignal(s)
        if old is not None:  # None: a handler set outside Python, leave it alone
            previous[s] = old
            signal.signal(s, hold)
    try:
        yield
    finally:
        for s, old in previous.items():
            signal.signal(s, old)
        for s in dict.fromkeys(pending):
            signal.raise_signal(s)
