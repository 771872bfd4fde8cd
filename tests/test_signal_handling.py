"""smc_mm.signals: SIGINT/SIGTERM/SIGHUP as exceptions, held back where a step must not be cut."""

from __future__ import annotations

import os
import signal

import pytest

from smc_mm.cli import report
from smc_mm.signals import Interrupted, signals_as_exceptions, signals_deferred


@pytest.mark.parametrize(
    ("sig", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143), (signal.SIGHUP, 129)]
)
def test_each_signal_raises_interrupted_with_its_exit_code(sig, code):
    """Inside the block a signal raises Interrupted (a KeyboardInterrupt), exit code 128 + n."""
    before = signal.getsignal(sig)
    with pytest.raises(KeyboardInterrupt) as err:
        with signals_as_exceptions():
            os.kill(os.getpid(), sig)
    assert isinstance(err.value, Interrupted)
    assert (err.value.exit_code, err.value.signal_name) == (code, sig.name)
    assert signal.getsignal(sig) == before  # the previous handler is back


def test_a_second_signal_still_stops_when_the_first_was_swallowed():
    """If code swallows the first Interrupted, the next signal raises again."""
    with pytest.raises(Interrupted):
        with signals_as_exceptions():
            try:
                os.kill(os.getpid(), signal.SIGTERM)
            except Interrupted:
                pass  # e.g. raised inside a finalizer, where Python only prints it
            os.kill(os.getpid(), signal.SIGTERM)


def test_a_deferred_signal_arrives_after_the_block():
    """A signal inside signals_deferred does not cut the block; it is raised when it ends."""
    steps = []
    with pytest.raises(Interrupted):
        with signals_as_exceptions():
            with signals_deferred():
                os.kill(os.getpid(), signal.SIGINT)
                steps.append("after the signal")
            steps.append("after the block")  # pragma: no cover - must not run
    assert steps == ["after the signal"]


def test_an_error_raised_while_a_signal_unwinds_is_an_interruption(capsys):
    """Cleanup failing because the signal cut an import in two: reported as the interruption."""
    try:
        try:
            raise Interrupted(signal.SIGTERM)
        except Interrupted:
            raise AttributeError("module 'matplotlib' has no attribute 'get_data_path'")  # noqa: B904
    except AttributeError as exc:
        assert report(exc) == 143
    assert capsys.readouterr().err == "error: interrupted (SIGTERM)\n"


def test_a_bug_is_not_reported_as_one_line():
    """An exception that is neither smc_mm's, an OSError nor a signal: left to propagate."""
    assert report(RuntimeError("bug")) is None


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP])
def test_a_signal_during_an_atomic_write_waits_for_the_writer(tmp_path, signum):
    """A signal in the middle of an atomic write never cuts the writer: it is raised once the
    writer has finished, before the rename, so the earlier file stays (a writer cut mid-way,
    e.g. zipfile inside numpy.savez, printed a finalizer's traceback after the one line)."""
    import numpy as np

    from smc_mm.atomic import atomic_path

    path = tmp_path / "r.npz"
    path.write_bytes(b"earlier")
    finished = []
    with pytest.raises(Interrupted) as exc, signals_as_exceptions():
        with atomic_path(path) as tmp:
            with open(tmp, "wb") as fh:
                fh.write(b"")  # the writer has started
                os.kill(os.getpid(), signum)  # delivered now, inside the write
                np.savez(fh, a=np.arange(1000.0))
                finished.append(True)
    assert exc.value.signum == signum
    assert finished  # the writer ran to its end
    assert path.read_bytes() == b"earlier"  # the interrupted write changed nothing
    assert [p.name for p in tmp_path.iterdir()] == ["r.npz"]  # no temporary left
