"""``smc-mm replay``: argument parsing, both modes, and a one-line error for each bad input."""

from __future__ import annotations

import argparse
import socket
import sys

import numpy as np
import pytest
from test_viewer_scene import synthetic_result

from smc_mm.errors import ConfigError, ResultFileError, SmcMmError, ViewerError
from smc_mm.viewer.cli import add_replay_parser, run_replay


def parse(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="smc-mm")
    add_replay_parser(parser.add_subparsers(dest="command", required=True))
    return parser.parse_args(["replay", *argv])


@pytest.fixture(scope="module")
def result_file(tmp_path_factory):
    return synthetic_result().save(tmp_path_factory.mktemp("cli") / "run.npz")


def one_line_error(excinfo) -> str:
    message = str(excinfo.value)
    assert message and "\n" not in message
    assert isinstance(excinfo.value, SmcMmError)
    return message


def test_parser_defaults_and_dispatch(result_file):
    """The subcommand parses every option and dispatches to run_replay."""
    args = parse(str(result_file))
    assert (args.speed, args.loop, args.html, args.fps, args.port, args.no_wait) == (
        1.0,
        False,
        None,
        30.0,
        None,
        False,
    )
    assert args.func is run_replay
    args = parse(
        str(result_file),
        "--speed",
        "2",
        "--loop",
        "--html",
        "x.html",
        "--fps",
        "60",
        "--port",
        "7123",
        "--no-wait",
    )
    assert (args.speed, args.loop, str(args.html), args.fps, args.port, args.no_wait) == (
        2.0,
        True,
        "x.html",
        60.0,
        7123,
        True,
    )


def test_html_mode_writes_the_file(result_file, tmp_path, capsys):
    """--html FILE writes the replay, reports its size and serves nothing."""
    out = tmp_path / "sub" / "replay.html"
    assert run_replay(parse(str(result_file), "--html", str(out), "--fps", "10")) == 0
    assert out.stat().st_size > 100_000
    assert str(out) in capsys.readouterr().out


def test_live_mode_prints_a_loopback_url_and_plays(result_file, capsys):
    """Live mode with --no-wait needs no browser: it prints the 127.0.0.1 URL and plays."""
    assert run_replay(parse(str(result_file), "--no-wait", "--speed", "50")) == 0
    out = capsys.readouterr().out
    assert "meshcat viewer: http://127.0.0.1:" in out
    assert "playing 2.00 s at 50x" in out


def test_missing_result_file(tmp_path):
    """A result path that does not exist is a ResultFileError naming it."""
    with pytest.raises(ResultFileError) as err:
        run_replay(parse(str(tmp_path / "nope.npz"), "--no-wait"))
    assert "result file not found" in one_line_error(err) and "nope.npz" in str(err.value)


def test_unreadable_result_file(tmp_path):
    """A file that is not a result is a ResultFileError, not a traceback from numpy."""
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"this is not a zip archive")
    with pytest.raises(ResultFileError) as err:
        run_replay(parse(str(bad), "--html", str(tmp_path / "r.html")))
    assert "bad.npz" in one_line_error(err)


def test_result_whose_robot_cannot_be_rebuilt(tmp_path):
    """A result pointing at a URDF that is gone names the URDF; no server is started."""
    r = synthetic_result()
    r.metadata["robot"]["urdf"] = str(tmp_path / "moved_away.urdf")
    path = r.save(tmp_path / "run.npz")
    with pytest.raises(ResultFileError) as err:
        run_replay(parse(str(path), "--no-wait"))
    assert "cannot rebuild the result's robot" in one_line_error(err)
    assert "moved_away.urdf" in str(err.value)


def test_busy_port(result_file):
    """--port on a taken port says which port and suggests --port."""
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen(1)
        port = taken.getsockname()[1]
        with pytest.raises(ViewerError) as err:
            run_replay(parse(str(result_file), "--port", str(port), "--no-wait"))
    message = one_line_error(err)
    assert f"port {port}" in message and "--port" in message


@pytest.mark.parametrize("port", ["0", "70000"])
def test_port_out_of_range(result_file, port):
    """Ports outside 1..65535 are a ConfigError."""
    with pytest.raises(ConfigError, match="port must be an integer in 1..65535"):
        run_replay(parse(str(result_file), "--port", port, "--no-wait"))


@pytest.mark.parametrize("option", ["--speed", "--fps"])
def test_non_positive_speed_or_fps(result_file, option):
    """--speed and --fps must be positive."""
    with pytest.raises(ConfigError, match=f"{option} must be a positive"):
        run_replay(parse(str(result_file), option, "0", "--no-wait"))


def test_a_playback_longer_than_a_day_is_refused_before_serving(result_file):
    """--speed bounds the live loop: one pass of the run must end within a day of wall time."""
    from smc_mm.result import SimulationResult

    duration = float(np.ptp(SimulationResult.load(result_file).t))
    slow = duration / 86400.0 / 2  # two days of playback
    with pytest.raises(ConfigError, match=r"--speed .* would play this .* s run") as exc:
        run_replay(parse(str(result_file), "--speed", repr(slow), "--no-wait"))
    assert f"--speed >= {duration / 86400.0:.3g}" in one_line_error(exc)


def test_meshcat_not_importable(result_file, monkeypatch):
    """Without meshcat the command fails with one line that says how to install it."""
    monkeypatch.setitem(sys.modules, "meshcat", None)
    with pytest.raises(ViewerError) as err:
        run_replay(parse(str(result_file), "--no-wait"))
    assert "pip install meshcat" in one_line_error(err)


def test_package_imports_without_meshcat(monkeypatch):
    """smc_mm.viewer.cli imports without meshcat; library names then raise ViewerError."""
    import smc_mm.viewer as viewer

    monkeypatch.setitem(sys.modules, "meshcat", None)
    assert callable(viewer.add_replay_parser)
    with pytest.raises(ViewerError, match="meshcat is not importable"):
        viewer.write_html_replay  # noqa: B018


@pytest.mark.browser
def test_live_mode_waits_for_a_browser_then_plays(result_file):
    """Without --no-wait the command serves, waits until a browser opens the URL, then plays."""
    import threading
    import time

    from browser import browser_page

    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    outcome: dict = {}

    def run() -> None:
        try:
            outcome["code"] = run_replay(
                parse(str(result_file), "--port", str(port), "--speed", "20")
            )
        except BaseException as exc:  # pragma: no cover - reported below
            outcome["error"] = exc

    worker = threading.Thread(target=run, daemon=True)
    worker.start()
    deadline = time.monotonic() + 30.0
    while True:  # wait for the server to listen (bounded)
        with socket.socket() as client:
            if client.connect_ex(("127.0.0.1", port)) == 0:
                break
        assert time.monotonic() < deadline and worker.is_alive(), outcome
        time.sleep(0.05)
    assert worker.is_alive()  # still waiting: no browser yet
    with browser_page() as page:
        page.goto(f"http://127.0.0.1:{port}/static/")
        worker.join(timeout=60.0)
    assert outcome == {"code": 0}
