"""The ``smc-mm sweep`` and ``smc-mm payload`` subcommands, and what they share with ``compare``.

:func:`add_executor_options` (``--workers N | --dask ADDR``) and :func:`scenario_for_output`
(the checks before a command that writes a folder reads its scenario's work) serve every
command that runs cases through the sweep engine.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

__all__ = ["MAX_WORKERS", "add_executor_options", "add_sweep_parsers", "scenario_for_output"]


#: Most worker processes ``--workers`` starts (each holds its own robot model and batch).
MAX_WORKERS = 256


def _workers(text: str) -> int:
    want = f"must be an integer from 1 to {MAX_WORKERS}, got {text!r}"
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(want) from None
    if not 1 <= n <= MAX_WORKERS:
        raise argparse.ArgumentTypeError(want)
    return n


def add_executor_options(p: argparse.ArgumentParser) -> None:
    """``--workers N`` or ``--dask ADDR`` (one of them; see :func:`.executors.make_executor`)."""
    ex = p.add_mutually_exclusive_group()
    ex.add_argument("--workers", type=_workers, metavar="N", help="N local worker processes")
    ex.add_argument("--dask", metavar="ADDR", help="Dask scheduler tcp://host:port, or 'local'")


def scenario_for_output(args, section: str | None = None):
    """The scenario ``args.scenario`` of a command writing the folder ``args.out``.

    Checks, in this order and before any work: ``--out`` names a folder, the scenario loads
    (and has ``[section]`` when given), the output is not one of its inputs; then prints the
    scenario's ``note:`` lines unless ``args.quiet``.

    Raises:
        ConfigError: ``--out`` empty or ``.``, no ``[section]``, or the output is (or holds)
            one of the scenario's inputs (:mod:`smc_mm.overlap`).
        ScenarioFileError: the scenario cannot be read.
    """
    from ..errors import ConfigError
    from ..overlap import refuse_output_onto_inputs, scenario_inputs
    from ..scenario import load_scenario

    if str(args.out) in ("", "."):
        raise ConfigError(f"--out must name a folder, got {str(args.out)!r}")
    scenario = load_scenario(args.scenario)
    if section is not None and getattr(scenario, section) is None:
        raise ConfigError(f"{scenario.source} has no [{section}] section; nothing to {section}")
    refuse_output_onto_inputs(args.out, "--out", scenario_inputs(scenario), folder=True)
    for note in [] if args.quiet else scenario.notes():
        print(f"note: {note}", file=sys.stderr, flush=True)
    return scenario


def add_sweep_parsers(sub) -> None:
    """Register ``sweep`` and ``payload`` on the ``smc-mm`` subparsers."""
    s = sub.add_parser(
        "sweep",
        help="run a scenario's [sweep] (grids, Monte Carlo), resumable",
        description="Run every case of a scenario's [sweep] section into a results table "
        "(CSV, Parquet), summary.json and figures. Interrupted? Run the same command again.",
    )
    s.add_argument("scenario", type=Path, help="scenario TOML file with a [sweep] section")
    s.add_argument("--out", type=Path, required=True, metavar="DIR", help="output folder")
    add_executor_options(s)
    s.add_argument("--case", metavar="ID", help="re-run one case alone, full outputs in --out")
    s.add_argument(
        "--keep",
        metavar="LIST",
        help="cases whose time series are kept: best,worst and/or case ids (default: the file's)",
    )
    s.add_argument("--reproducible", action="store_true", help="refuse random draws without a seed")
    s.add_argument("--no-figures", action="store_true", help="do not write figures")
    s.add_argument("--no-replay", action="store_true", help="--case: do not write the HTML replay")
    s.add_argument("--no-report", action="store_true", help="do not write report.html")
    s.add_argument("--quiet", action="store_true", help="no progress output")
    s.set_defaults(func=_cmd_sweep)

    p = sub.add_parser(
        "payload",
        help="largest payload per gain case (batched bisection)",
        description="Per gain case ([sweep] controller grid, [[cases]] or [controller]), "
        "the largest payload mass keeping the ee RMS under [payload] max_ee_rms and the "
        "commanded torque inside the envelope after the start-up window.",
    )
    p.add_argument("scenario", type=Path, help="scenario TOML file with a [payload] section")
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="output folder")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.set_defaults(func=_cmd_payload)


def _cmd_sweep(args) -> int:
    from .executors import make_executor
    from .run import run_sweep

    scenario = scenario_for_output(args)
    keep = None
    if args.keep is not None:
        keep = [k.strip() for k in args.keep.split(",") if k.strip()]
    if args.case is not None:
        from .single import run_single_case

        rec = run_single_case(
            scenario,
            args.case,
            args.out,
            reproducible=args.reproducible,
            figures=not args.no_figures,
            replay=not args.no_replay,
        )
        print(f"case {rec['label']}: ee RMS {1e3 * rec['ee_rms_error_m']:.4f} mm")
        print(f"wrote {args.out / 'metrics.json'}")
        return 0
    executor = make_executor(args.workers, args.dask)
    summary = run_sweep(
        scenario,
        args.out,
        executor=executor,
        keep=keep,
        reproducible=args.reproducible,
        figures=not args.no_figures,
        stream=sys.stderr,
        quiet=args.quiet,
        report=not args.no_report,
    )
    c = summary["counts"]
    state = "already complete; " if summary.get("already_complete") else ""
    print(
        f"sweep {scenario.name}: {state}{summary['cases']} cases, {c['ok']} ok, "
        f"{c['diverged']} diverged, {c['invalid']} invalid"
    )
    for which in ("best", "worst"):
        b = summary.get(which)
        if b:
            print(f"  {which}: {b['case_id']} ee RMS {1e3 * b['ee_rms_error_m']:.4f} mm")
    print(f"wrote {args.out / 'results.parquet'} and {args.out / 'summary.json'}")
    return 0


def _cmd_payload(args) -> int:
    from .payload import run_payload

    scenario = scenario_for_output(args)
    doc = run_payload(scenario, args.out, stream=None if args.quiet else sys.stderr)
    for row in doc["cases"]:
        lo, hi = row["mass_lo_kg"], row["mass_hi_kg"]
        print(f"{row['label']}: payload {row['payload_kg']:.4g} kg (bracket [{lo:.4g}, {hi:.4g}])")
    print(f"wrote {args.out / 'payload.json'}")
    return 0
