"""The ``smc-mm compare`` subcommand."""

from __future__ import annotations

import sys
from pathlib import Path

__all__ = ["add_compare_parser"]


def add_compare_parser(sub) -> None:
    """Register ``compare`` on the ``smc-mm`` subparsers."""
    from ..sweep.cli import _workers

    c = sub.add_parser(
        "compare",
        help="race a scenario's [compare] controllers under the same draws",
        description="Run every controller of a scenario's [compare] section on the same robot, "
        "paths and Monte Carlo draws (through the sweep engine) and write a league table "
        "(CSV, Parquet) with confidence intervals, compare.json and figures.",
    )
    c.add_argument("scenario", type=Path, help="scenario TOML file with a [compare] section")
    c.add_argument("--out", type=Path, required=True, metavar="DIR", help="output folder")
    ex = c.add_mutually_exclusive_group()
    ex.add_argument("--workers", type=_workers, metavar="N", help="N local worker processes")
    ex.add_argument("--dask", metavar="ADDR", help="Dask scheduler tcp://host:port, or 'local'")
    c.add_argument("--no-figures", action="store_true", help="do not write figures")
    c.add_argument("--quiet", action="store_true", help="no progress output")
    c.set_defaults(func=_cmd_compare)


def _fmt(x: float, scale: float = 1.0) -> str:
    return "nan" if x != x else f"{scale * x:.4g}"


def _cmd_compare(args) -> int:
    from ..errors import ConfigError
    from ..overlap import refuse_output_onto_inputs, scenario_inputs
    from ..scenario import load_scenario
    from ..sweep.executors import make_executor
    from .run import run_compare

    if str(args.out) in ("", "."):
        raise ConfigError(f"--out must name a folder, got {str(args.out)!r}")
    scenario = load_scenario(args.scenario)
    if scenario.compare is None:
        raise ConfigError(f"{scenario.source} has no [compare] section; nothing to compare")
    refuse_output_onto_inputs(args.out, "--out", scenario_inputs(scenario), folder=True)
    executor = make_executor(args.workers, args.dask)
    doc = run_compare(
        scenario,
        args.out,
        executor=executor,
        figures=not args.no_figures,
        stream=None if args.quiet else sys.stderr,
    )
    c = doc["confidence"]
    print(f"compare {scenario.name}: {doc['draws']['samples']} draws, {100 * c:g} % intervals")
    print(f"{'controller':<18} {'ee RMS [mm]':>26} {'chattering':>24} {'failures':>22}")
    for r in doc["league"]:

        def ci(m, scale=1.0):
            lo, hi = _fmt(r[f"{m}_lo"], scale), _fmt(r[f"{m}_hi"], scale)
            return f"{_fmt(r[f'{m}_mean'], scale)} [{lo}, {hi}]"

        lo, hi = _fmt(r["failure_rate_lo"]), _fmt(r["failure_rate_hi"])
        fr = f"{r['failed']}/{r['draws']} [{lo}, {hi}]"
        print(f"{r['controller']:<18} {ci('ee_rms_m', 1e3):>26} {ci('chattering'):>24} {fr:>22}")
    print(f"wrote {args.out / 'league.parquet'} and {args.out / 'compare.json'}")
    return 0
