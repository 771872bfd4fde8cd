"""The ``smc-mm compare`` subcommand."""

from __future__ import annotations

import sys
from pathlib import Path

__all__ = ["add_compare_parser"]


def add_compare_parser(sub) -> None:
    """Register ``compare`` on the ``smc-mm`` subparsers."""
    from ..sweep.cli import add_executor_options

    c = sub.add_parser(
        "compare",
        help="race a scenario's [compare] controllers under the same draws",
        description="Run every controller of a scenario's [compare] section on the same robot, "
        "paths and Monte Carlo draws (through the sweep engine) and write a league table "
        "(CSV, Parquet) with confidence intervals, draws.csv/.parquet, compare.json and "
        "figures. Prints the league: each metric's mean over the draws that did not fail "
        "[its bootstrap interval], and the failures [the failure rate's Wilson interval]. "
        "See docs/compare.md.",
    )
    c.add_argument("scenario", type=Path, help="scenario TOML file with a [compare] section")
    c.add_argument(
        "--out",
        type=Path,
        required=True,
        metavar="DIR",
        help="output folder: created, or replaced whole if smc_mm wrote it (or it is empty)",
    )
    add_executor_options(c)
    c.add_argument("--no-figures", action="store_true", help="do not write figures")
    c.add_argument("--no-report", action="store_true", help="do not write report.html")
    c.add_argument("--quiet", action="store_true", help="no progress output")
    c.set_defaults(func=_cmd_compare)


def _cmd_compare(args) -> int:
    from ..sweep.cli import scenario_for_output
    from ..sweep.executors import make_executor
    from .run import run_compare
    from .table import format_league

    scenario = scenario_for_output(args, "compare")
    executor = make_executor(args.workers, args.dask)
    doc = run_compare(
        scenario,
        args.out,
        executor=executor,
        figures=not args.no_figures,
        report=not args.no_report,
        stream=None if args.quiet else sys.stderr,
    )
    c = doc["confidence"]
    print(
        f"compare {scenario.name}: {doc['draws']['samples']} draws; mean over the draws that "
        f"did not fail [{100 * c:g} % bootstrap interval], failures [Wilson interval]"
    )
    print(format_league(doc["league"]))
    print(f"wrote {args.out / 'league.parquet'} and {args.out / 'compare.json'}")
    return 0
