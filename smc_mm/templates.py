"""Packaged scenario files as templates: ``smc-mm init [NAME] [--out FILE]``.

A user who installed the wheel has no ``examples/`` folder; ``smc-mm init paper > my.toml``
gives them the packaged, annotated paper scenario (every key with its unit and choices) to edit
and run with ``smc-mm run my.toml --out results/mine``.  The text is the packaged file byte for
byte, so it loads exactly as ``smc-mm paper`` does (its URDF is a ``package://`` reference,
valid from any folder).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .atomic import write_text_atomic
from .errors import ConfigError, ResultFileError
from .overlap import refuse_output_onto_inputs
from .resources import packaged_scenario

__all__ = ["add_init_parser", "scenario_names", "scenario_text"]


def scenario_names() -> list[str]:
    """Names of the packaged scenarios (``smc_mm/scenarios/<name>.toml``), sorted."""
    folder = packaged_scenario().parent
    return sorted(p.stem for p in folder.glob("*.toml"))


def scenario_text(name: str = "paper") -> str:
    """The text of the packaged scenario ``name`` (a stem such as ``"paper"``, or ``"paper.toml"``).

    Raises:
        ConfigError: no packaged scenario has that name (the message lists those that do).
    """
    names = scenario_names()
    stem = name[: -len(".toml")] if name.endswith(".toml") else name
    if stem not in names:
        raise ConfigError(
            f"unknown packaged scenario {name!r}; available: {', '.join(names) or '(none)'}"
        )
    return packaged_scenario(f"{stem}.toml").read_text(encoding="utf-8")


def add_init_parser(subparsers) -> argparse.ArgumentParser:
    """Add the ``init`` subcommand to an ``argparse`` subparsers object."""
    parser = subparsers.add_parser(
        "init",
        help="write a packaged scenario file to start your own from",
        description="Write an annotated packaged scenario (default: paper) to stdout, or to "
        "FILE with --out, to edit and run with 'smc-mm run FILE --out DIR'.",
    )
    parser.add_argument(
        "name",
        nargs="?",
        default="paper",
        help=f"packaged scenario ({', '.join(scenario_names())})",
    )
    parser.add_argument("--out", metavar="FILE", default=None, help="write to FILE (atomically)")
    parser.add_argument("--force", action="store_true", help="replace FILE if it exists")
    parser.set_defaults(func=run_init)
    return parser


def run_init(args: argparse.Namespace) -> int:
    """Run ``smc-mm init``; returns the exit code (0).

    Raises:
        ConfigError: an unknown name, an empty ``--out``, or ``--out`` exists without ``--force``.
        ResultFileError: ``--out`` is a folder.
    """
    text = scenario_text(args.name)
    if args.out is None:
        sys.stdout.write(text)
        sys.stdout.flush()
        return 0
    if args.out.strip() == "":
        raise ConfigError("--out must name a file, got ''")
    out = Path(args.out)
    stem = args.name[: -len(".toml")] if args.name.endswith(".toml") else args.name
    template = packaged_scenario(f"{stem}.toml")
    refuse_output_onto_inputs(out, "--out", [("packaged scenario", template)], folder=False)
    if out.is_dir():
        raise ResultFileError(f"--out {out} is a folder; name a .toml file")
    if out.exists() and not args.force:
        raise ConfigError(f"--out {out} exists; choose another name, or add --force to replace it")
    write_text_atomic(out, text)
    print(f"wrote {out}; run it with: smc-mm run {out} --out DIR")
    return 0
