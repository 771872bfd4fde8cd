"""The ``smc-mm`` console script: signal handlers first, then the command line.

A signal can arrive at any moment of a command's life, and each of SIGINT, SIGTERM and SIGHUP
must end it with exit code ``128 + n`` (130, 143, 129) and the one line
``error: interrupted (SIGTERM)``.  Three windows escape
:func:`smc_mm.signals.signals_as_exceptions` alone:

1. the start-up imports (numpy, Pinocchio, numba: about half a second of CPU) before any
   smc_mm code runs.  This package imports nothing heavy, so :func:`main` installs its
   handlers first; during the imports they only *record* a signal (an exception raised inside
   a C extension's initialisation comes out as a misleading ``ImportError``, or worse), and
   the command exits by it as soon as the imports are done;
2. the end, after the command's own handlers are restored: they are restored to these, never
   to the defaults, and these again only record;
3. the interpreter's shutdown (atexit functions, worker pools): the last atexit function
   flushes the output, blocks the three signals (``pthread_sigmask``), takes every signal
   recorded or pending, and ends the process (``os._exit``) with the exit code of the first,
   printing its line unless one was printed.  Only the microseconds between that check and the
   exit remain.

Whatever a command raised, once a signal was received the exit is the signal's: its
``Interrupted`` may have come out of a C extension as another exception, or been swallowed.

It lives outside the ``smc_mm`` package because importing ``smc_mm.anything`` imports
``smc_mm/__init__.py``, which loads the whole library.
"""

from __future__ import annotations

import atexit
import os
import signal
import sys

__all__ = ["SignalExit", "main"]

_HANDLED = tuple(getattr(signal, n) for n in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, n))


class SignalExit(KeyboardInterrupt):
    """A signal stopped the command outside :mod:`smc_mm.signals`' handlers.

    Attributes:
        signum: The signal number; the exit code is ``128 + signum``.
    """

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = int(signum)


class _State:
    raising = False  # True while the command runs: a signal then raises SignalExit
    received: list[int] = []  # every signal these handlers saw, in order
    code = 0  # the exit code decided so far
    reported = False  # the "error: interrupted" line was printed


def _handler(signum, frame):
    _State.received.append(int(signum))
    if _State.raising:
        raise SignalExit(signum)


def _all_received() -> list[int]:
    """Signals seen by these handlers and by :mod:`smc_mm.signals` (if it was imported)."""
    lib = sys.modules.get("smc_mm.signals")
    theirs = list(lib.received()) if lib is not None and hasattr(lib, "received") else []
    return _State.received + theirs


def _signum_of(exc: BaseException | None) -> int | None:
    """The signal behind ``exc`` or an exception it was raised while handling, else None."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return int(getattr(exc, "signum", signal.SIGINT))
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return None


def _say(line: str) -> None:
    try:
        sys.stderr.write(line + "\n")
        sys.stderr.flush()
    except (OSError, ValueError):  # stderr closed or a broken pipe: the exit code still tells
        pass


def _interrupted(signum: int) -> int:
    if not _State.reported:
        _say(f"error: interrupted ({signal.Signals(signum).name})")
        _State.reported = True
    return 128 + signum


def _from_exception(exc: BaseException) -> int:
    """The exit code of what stopped the command line, its one line printed."""
    signum = _signum_of(exc)
    if signum is None and _all_received():
        signum = _all_received()[0]
    if signum is not None:
        return _interrupted(signum)
    if isinstance(exc, SystemExit):  # argparse (usage errors, --help, --version), sys.exit
        if exc.code is None or isinstance(exc.code, int):
            return int(exc.code or 0)
        _say(str(exc.code))
        return 1
    try:
        from smc_mm.cli import report

        code = report(exc)
    except Exception:  # noqa: BLE001 - the library itself failed to import
        code = None
    if code is None:  # a bug: show it
        import traceback

        traceback.print_exception(type(exc), exc, exc.__traceback__)
        return 1
    return code


def _flush() -> None:
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError, AttributeError):  # closed, or a reader gone
            pass


def _final() -> None:
    """The last atexit function: exit by the first signal received or pending, else the code.

    The output is flushed first, while a signal is still only recorded; then the three signals
    are blocked, and one that arrived since is found pending.
    """
    _State.raising = False
    _flush()
    try:
        signal.pthread_sigmask(signal.SIG_BLOCK, _HANDLED)
        pending = [s for s in signal.sigpending() if s in _HANDLED]
    except (AttributeError, OSError):  # pragma: no cover - no sigmask on this platform
        pending = []
    signals = _all_received() + pending
    code = _State.code
    if signals and not _State.reported:
        code = _interrupted(signals[0])
    os._exit(code)


def main(argv: list[str] | None = None) -> int:
    """Run ``smc-mm`` as a process: handlers first, the command, then exit by any signal.

    For the console script only: at exit it ends the process itself (``os._exit``).  Call
    :func:`smc_mm.cli.main` to run a command inside a program.
    """
    for s in _HANDLED:
        signal.signal(s, _handler)
    atexit.register(_final)  # registered first, so it runs last
    try:
        try:
            from smc_mm.cli import run  # the imports: signals are recorded, not raised

            if _State.received:
                raise SignalExit(_State.received[0])
            _State.raising = True
            _State.code = run(argv)
        finally:
            _State.raising = False
    except BaseException as exc:  # noqa: BLE001 - every way out gets its exit code
        _State.raising = False
        _State.code = _from_exception(exc)
    return _State.code
