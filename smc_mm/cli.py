"""The ``smc-mm`` command line.

Commands::

    smc-mm paper --out DIR            the paper's four gain cases on the packaged scenario
    smc-mm run SCENARIO.toml --out DIR    any scenario file (one case, or its [[cases]])
    smc-mm replay RESULT [--html FILE]    live meshcat replay, or a standalone HTML file
    smc-mm sweep SCENARIO.toml --out DIR  a [sweep] of gains / plant errors (resumable)
    smc-mm payload SCENARIO.toml --out DIR    largest payload per gain case
    smc-mm compare SCENARIO.toml --out DIR  controllers of [compare] under the same draws
    smc-mm init [NAME] [--out FILE]       a packaged scenario file to start your own from
    smc-mm --version

``python -m smc_mm ...`` is the same.  Errors are one line on stderr (``error: ...``) with exit
code 1; bad usage exits 2.  SIGINT, SIGTERM and SIGHUP end a command through its cleanup (an
output folder is left as it was, a viewer's server child is stopped) with one line
``error: interrupted (SIGTERM)`` and exit code 128 + the signal number (130, 143, 129).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from .errors import SmcMmError

__all__ = ["main", "report", "run"]


def _add_output_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--out",
        required=True,
        metavar="DIR",
        help="output folder: created, or replaced whole if smc_mm wrote it (or it is empty)",
    )
    p.add_argument("--no-replay", action="store_true", help="do not write HTML replays")
    p.add_argument("--no-figures", action="store_true", help="do not write figures")
    p.add_argument("--no-report", action="store_true", help="do not write report.html (see README)")
    p.add_argument(
        "--replay-fps",
        type=float,
        default=30.0,
        metavar="N",
        help="frames per second of the HTML replays (default 30)",
    )
    p.add_argument(
        "--follow-base",
        action="store_true",
        help="open report.html and the replays with 'follow the base' ticked (a moving base)",
    )
    p.add_argument("--quiet", action="store_true", help="print only the results table")


def _parser() -> argparse.ArgumentParser:
    from . import __version__
    from .templates import add_init_parser
    from .viewer.cli import add_replay_parser

    parser = argparse.ArgumentParser(
        prog="smc-mm",
        description="Sliding-mode trajectory tracking of URDF mobile manipulators.",
    )
    parser.add_argument("--version", action="version", version=f"smc-mm {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    p = sub.add_parser(
        "paper",
        help="reproduce the paper's four gain cases",
        description="Run the paper's four (lambda, k) cases on the packaged "
        "scenario and check its claims.",
    )
    _add_output_options(p)
    p.set_defaults(func=_cmd_paper)
    r = sub.add_parser(
        "run",
        help="run a scenario file",
        description="Run a scenario TOML file (see examples/ and "
        "smc_mm/scenarios/paper.toml for the keys).",
    )
    r.add_argument("scenario", type=Path, help="scenario TOML file")
    _add_output_options(r)
    r.set_defaults(func=_cmd_run)
    add_replay_parser(sub)
    from .sweep.cli import add_sweep_parsers

    add_sweep_parsers(sub)
    from .compare.cli import add_compare_parser

    add_compare_parser(sub)
    add_init_parser(sub)
    return parser


def _run_and_report(scenario, args, command: str, extra_fn=None) -> list[dict]:
    from .errors import ConfigError
    from .output_dir import OutputFolder
    from .overlap import refuse_output_onto_inputs, scenario_inputs
    from .report import format_table, write_report
    from .runner import run_cases

    if not args.replay_fps > 0:  # argument checks first: prepare() may clean up leftovers
        raise ConfigError(f"--replay-fps must be > 0, got {args.replay_fps!r}")
    refuse_output_onto_inputs(args.out, "--out", scenario_inputs(scenario), folder=True)
    folder = OutputFolder(args.out, command, what="--out", info={"scenario": scenario.name})
    for note in folder.prepare():  # refuse a folder smc_mm did not write before simulating
        print(f"note: {note}", file=sys.stderr, flush=True)

    def progress(i, n, case):
        if not args.quiet:
            print(f"[{i + 1}/{n}] simulating {case.label} ...", file=sys.stderr, flush=True)

    runs = run_cases(scenario, progress)
    extra = extra_fn(runs, scenario) if extra_fn else None
    if not args.quiet:
        print("writing results, figures and replays ...", file=sys.stderr, flush=True)
    records = write_report(
        folder,
        scenario,
        runs,
        figures=not args.no_figures,
        replay=not args.no_replay,
        replay_fps=args.replay_fps,
        extra=extra,
        report=not args.no_report,
        follow_base=args.follow_base,
    )
    print(
        f"scenario: {scenario.name} ({scenario.source}); errors after t >= {scenario.transient:g} s"
    )
    print(format_table(records))
    return records


def _cmd_paper(args) -> int:
    from .paper import check_claims, paper_scenario_path
    from .report import case_record
    from .scenario import load_scenario

    scenario = load_scenario(paper_scenario_path())

    def claims(runs, scen):
        recs = [case_record(c, r, scen.transient) for c, r in runs]
        return {"claims": [c._asdict() for c in check_claims(recs)]}

    records = _run_and_report(scenario, args, "paper", claims)
    print("\nthe paper's claims:")
    for c in check_claims(records):
        print(f"  [{'holds' if c.holds else 'FAILS'}] {c.claim}: {c.detail}")
    print(f"\nwrote {Path(args.out) / 'metrics.json'}")
    return 0


def _cmd_run(args) -> int:
    from .scenario import load_scenario

    scenario = load_scenario(args.scenario)
    for note in scenario.notes():  # defaults the file relies on silently
        print(f"note: {note}", file=sys.stderr, flush=True)
    _run_and_report(scenario, args, "run")
    print(f"\nwrote {Path(args.out) / 'metrics.json'}")
    return 0


def run(argv: list[str] | None = None) -> int:
    """Parse ``argv`` and run its command; returns its exit code, raises what stops it.

    SIGINT, SIGTERM and SIGHUP raise :class:`~smc_mm.signals.Interrupted` inside the command.
    The console script (:mod:`smc_mm_entry`) calls this and reports what it raises itself, with
    handlers that cover the imports before and the exit after; :func:`main` reports with
    :func:`report`.
    """
    from .signals import signals_as_exceptions

    os.environ.setdefault("MPLBACKEND", "Agg")
    parser = _parser()
    args = parser.parse_args(argv)
    with signals_as_exceptions():
        return int(args.func(args) or 0)


def main(argv: list[str] | None = None) -> int:
    """Run ``smc-mm`` inside a program; returns the exit code (errors reported as one line)."""
    try:
        return run(argv)
    except BaseException as exc:
        code = report(exc)
        if code is None:
            raise
        return code


def _interruption(exc: BaseException | None) -> KeyboardInterrupt | None:
    """The signal behind ``exc``: itself, one it was raised while handling, or ``None``.

    A signal can cut an import or a write in two; cleanup code that then fails raises a second
    exception "during handling of" the first.  That is still an interruption, not a bug.
    """
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return exc
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return None


def report(exc: BaseException) -> int | None:
    """Print the one error line of ``exc`` and return the exit code; ``None`` for a bug.

    An interruption is any ``KeyboardInterrupt``: its ``signum`` attribute (that of
    :class:`~smc_mm.signals.Interrupted` or of the console script's own) names the signal; a
    bare one is Ctrl-C, SIGINT.  Exit code ``128 + signum``.
    """
    import signal

    stop = _interruption(exc)
    if stop is not None:
        signum = int(getattr(stop, "signum", signal.SIGINT))
        print(f"error: interrupted ({signal.Signals(signum).name})", file=sys.stderr)
        return 128 + signum
    if isinstance(exc, SmcMmError):
        msg = " ".join(str(exc).split("\n"))
        print(f"error: {msg}", file=sys.stderr)
        return 1
    if isinstance(exc, MemoryError):  # e.g. a duration * control_rate too large to sample
        msg = " ".join(str(exc).split()) or "MemoryError"
        print(f"error: out of memory: {msg}", file=sys.stderr)
        return 1
    if isinstance(exc, OSError):
        print(f"error: {exc.strerror or exc}: {exc.filename or ''}".rstrip(": "), file=sys.stderr)
        return 1
    return None


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
