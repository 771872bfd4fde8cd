"""Reproduce the paper's four gain cases, write figures and metrics, and check its claims."""

import argparse
import sys
from pathlib import Path

from smc_mm import load_scenario
from smc_mm.paper import check_claims, paper_scenario_path
from smc_mm.report import format_table, write_report
from smc_mm.runner import run_cases

parser = argparse.ArgumentParser(description=__doc__)
parser.add_argument(
    "--out",
    type=Path,
    default=Path("out") / "paper_reproduction",
    help="output folder (metrics.json, figures, results)",
)
parser.add_argument("--replay", action="store_true", help="also write HTML replays")
args = parser.parse_args()

# 1. The packaged scenario: base on a line at 0.1 m/s, end effector on a 0.15 m circle, and the
#    paper's four (lambda, k) cases as [[cases]] (see smc_mm/scenarios/paper.toml).
scenario = load_scenario(paper_scenario_path())
print(f"{scenario.name}: {scenario.description}")

# 2. Simulate every case (10 s at 1 kHz each); nothing is written until all have finished.
runs = run_cases(scenario, lambda i, n, case: print(f"[{i + 1}/{n}] {case.label}"))

# 3. Write metrics.json, one folder per case (result.npz and the figures of Figs. 5-16) and
#    summary.png; the records are the per-case rows of metrics.json.
records = write_report(args.out, scenario, runs, replay=args.replay)
print(format_table(records))

# 4. The paper's claims, evaluated on the measured numbers.
claims = check_claims(records)
for claim in claims:
    print(f"[{'holds' if claim.holds else 'FAILS'}] {claim.claim}: {claim.detail}")
print(f"wrote {args.out / 'metrics.json'}")
sys.exit(0 if all(c.holds for c in claims) else 1)
