"""The ``smc-mm replay`` subcommand (wired into :mod:`smc_mm.cli`).

Usage::

    smc-mm replay RESULT [--speed S] [--loop] [--html FILE [--follow-base]] [--fps N]
                  [--port P] [--no-wait]

Without ``--html`` it starts a meshcat server on 127.0.0.1, prints its URL, waits for a
browser to open it (unless ``--no-wait``) and plays the result; with ``--html FILE`` it writes a
standalone HTML replay instead and serves nothing.  This module imports meshcat only when the
command runs, so the main CLI works (and reports a clear error) without it.
"""

from __future__ import annotations

import argparse
from pathlib import Path

__all__ = ["add_replay_parser", "run_replay"]


def add_replay_parser(subparsers) -> argparse.ArgumentParser:
    """Add the ``replay`` subcommand to an ``argparse`` subparsers object.

    Sets ``func=run_replay`` as the parser's default, for ``args.func(args)`` dispatch.
    """
    parser = subparsers.add_parser(
        "replay",
        help="replay a saved result in a meshcat viewer or write it as one HTML file",
        description=(
            "Replay a saved result (.npz): live in a meshcat viewer served on 127.0.0.1, or as "
            "one self-contained HTML file with --html. Green: end-effector reference; red: "
            "actual end-effector path; purple: base path; a red ball marks torque saturation."
        ),
    )
    parser.add_argument("result", type=Path, help="result file written by smc-mm run/paper")
    parser.add_argument(
        "--speed",
        type=float,
        default=1.0,
        help="playback speed, simulated seconds per second (default 1)",
    )
    parser.add_argument("--loop", action="store_true", help="play again and again until Ctrl-C")
    parser.add_argument(
        "--html",
        type=Path,
        default=None,
        metavar="FILE",
        help="write a standalone HTML replay to FILE instead of serving",
    )
    parser.add_argument(
        "--follow-base",
        action="store_true",
        help="with --html: the camera moves with a moving base (a checkbox in the page)",
    )
    parser.add_argument(
        "--fps",
        type=float,
        default=30.0,
        help="frames per second, of the HTML animation or the live display (default 30)",
    )
    parser.add_argument(
        "--port",
        type=int,
        default=None,
        help="web port on 127.0.0.1 (default: first free port from 7000)",
    )
    parser.add_argument(
        "--no-wait",
        action="store_true",
        help="play at once instead of waiting for a browser to connect",
    )
    parser.set_defaults(func=run_replay)
    return parser


def run_replay(args: argparse.Namespace) -> int:
    """Run ``smc-mm replay``; returns the exit code (0).

    A ``KeyboardInterrupt`` (Ctrl-C, or :class:`smc_mm.signals.Interrupted`) propagates after the
    meshcat server child has been stopped.

    Raises:
        ResultFileError: the result file is missing or unreadable, or its robot cannot be
            rebuilt.
        ViewerError: meshcat is missing, the port is busy, or the server failed.
        ConfigError: a non-positive ``--speed`` or ``--fps``, a ``--speed`` so slow that one
            pass would outlast a day, or a bad ``--port``.
    """
    from ..overlap import refuse_output_onto_inputs
    from ..result import SimulationResult
    from .backend import require_meshcat
    from .replay import check_positive

    require_meshcat()
    speed = check_positive("--speed", args.speed)
    fps = check_positive("--fps", args.fps)
    follow = bool(getattr(args, "follow_base", False))
    if follow and args.html is None:
        from ..errors import ConfigError

        raise ConfigError(
            "--follow-base applies to an HTML replay; give --html FILE (a live replay's camera "
            "is the browser's own)"
        )
    if args.html is not None:
        refuse_output_onto_inputs(args.html, "--html", [("result file", args.result)], False)
    result = SimulationResult.load(args.result)
    robot = result.rebuild_robot()
    if args.html is not None:
        urdf = getattr(robot, "source_urdf", None)
        refuse_output_onto_inputs(args.html, "--html", [("URDF", urdf)], folder=False)

    if args.html is not None:
        from .html import write_html_replay

        path = write_html_replay(result, args.html, fps=fps, robot=robot, follow_base=follow)
        size = path.stat().st_size
        print(f"wrote {path} ({size / 1e6:.2f} MB, {len(result.t)} samples at {fps:g} fps)")
        return 0

    from .replay import Replayer, check_playback
    from .server import MeshcatServer, check_port_free

    check_playback(float(result.t[-1] - result.t[0]), speed)

    if args.port is not None:
        check_port_free(args.port)
    # Ctrl-C (or SIGTERM, SIGHUP: see smc_mm.signals) raises out of this block, which stops the
    # server child; the command line then exits 128 + the signal number.
    with MeshcatServer(port=args.port) as server:
        print(f"meshcat viewer: {server.web_url}", flush=True)
        player = Replayer(result, server.visualizer(), robot=robot, fps=fps)
        if not args.no_wait:
            print("waiting for a browser to open it (Ctrl-C to stop) ...", flush=True)
            server.wait_for_browser()
        print(
            f"playing {player.duration:.2f} s at {speed:g}x"
            + (" in a loop (Ctrl-C to stop)" if args.loop else ""),
            flush=True,
        )
        player.play(speed=speed, loop=args.loop)
    return 0
