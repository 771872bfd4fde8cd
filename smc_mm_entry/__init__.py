"""The ``smc-mm`` console script: signal handlers first, then the command line.

A signal can arrive at any moment of a command's life, and each of SIGINT, SIGTERM and SIGHUP
must end it with exit code ``128 + n`` (130, 143, 129) and the one line
``error: interrupted (SIGTERM)``.  Three windows escape :func:`smc_mm.signals.signals_as_exceptions`
alone:

1. the start-up imports (numpy, Pinocchio, numba: about half a second), before any smc_mm code
   runs; this package imports nothing heavy, so :func:`main` installs the handlers before
   ``import smc_mm`` starts them;
2. the end, after a command's handlers are restored: they are never restored to the defaults
   here; after the command the handlers only *record* a signal;
3. the interpreter's shutdown (atexit functions, worker pools): the last atexit function holds
   the three signals back (``pthread_sigmask``), takes those recorded or pending, and ends the
   process with the exit code of the first (``os._exit``), printing its line unless one was
   printed.  Only the few microseconds between that check and the exit remain.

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
    """A signal stopped the command before or after :mod:`smc_mm.signals` took over.

    Attributes:
        signum: the signal number; the exit code is ``128 + signum``.
    """

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = int(signum)


class _State:
    raising = True  # False once the command is over: a signal is then only recorded
    late: list[int] = []  # signals recorded after the command was over
    code = 0  # the exit code decided so far
    reported = False  # an "error: interrupted" line was printed


def _handler(signum, frame):
    if _State.raising:
        raise SignalExit(signum)
    _State.late.append(int(signum))


def _interruption_code(exc: BaseException) -> int | None:
    """128 + n if ``exc`` (or an exception it was raised while handling) is a signal's."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return 128 + int(getattr(exc, "signum", signal.SIGINT))
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return None


def _say(line: str) -> None:
    try:
        sys.stderr.write(line + "\n")
        sys.stderr.flush()
    except (OSError, ValueError):  # stderr closed or a broken pipe: the exit code still tells
        pass


def _from_exception(exc: BaseException) -> int:
    """The exit code of what stopped the command line, its one line printed."""
    if isinstance(exc, SystemExit):  # argparse (usage errors, --help, --version), sys.exit
        if exc.code is None or isinstance(exc.code, int):
            return int(exc.code or 0)
        _say(str(exc.code))
        return 1
    code = _interruption_code(exc)
    if code is None:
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
    _say(f"error: interrupted ({signal.Signals(code - 128).name})")
    _State.reported = True
    return code


def _flush() -> None:
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError, AttributeError):  # closed, or a reader gone
            pass


def _final() -> None:
    """The last atexit function: exit by the first signal recorded or pending, else the code.

    The output is flushed first, while a signal is still recorded; then the three signals are
    blocked, and one that arrived since is found pending.
    """
    _flush()
    try:
        signal.pthread_sigmask(signal.SIG_BLOCK, _HANDLED)
        late = list(_State.late) + [s for s in signal.sigpending() if s in _HANDLED]
    except (AttributeError, OSError):  # pragma: no cover - no sigmask on this platform
        late = list(_State.late)
    code = _State.code
    if late and code not in {128 + s for s in _HANDLED}:
        if not _State.reported:
            _say(f"error: interrupted ({signal.Signals(late[0]).name})")
        code = 128 + late[0]
    os._exit(code)


def main(argv: list[str] | None = None) -> int:
    """Run ``smc-mm`` as a process: handlers first, the command, then exit by any late signal.

    For the console script only: at exit it ends the process itself (``os._exit``).  Call
    :func:`smc_mm.cli.main` to run a command inside a program.
    """
    for s in _HANDLED:
        signal.signal(s, _handler)
    atexit.register(_final)  # registered first, so it runs last
    try:
        try:
            from smc_mm.cli import run

            _State.code = run(argv)
        finally:
            _State.raising = False
    except BaseException as exc:  # noqa: BLE001 - every way out gets its exit code
        _State.raising = False
        _State.code = _from_exception(exc)
    return _State.code
