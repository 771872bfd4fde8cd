"""Microseconds per control step of every registered law: single run against a batch of 64.

Usage: python benchmarks/controllers.py [--duration S] [--repeat N] [--size 64]

On the paper robot (packaged paper scenario: Eq. 23 limits, +0.1 rad start), for each law of
``smc_mm.laws.LAWS`` with its default gains:

- single: one ``simulate()`` call (the law's single-run controller, ``BatchCase.controller``),
  wall microseconds per control step;
- batched: one ``simulate_batch()`` call of ``--size`` copies of the case (metrics dropped
  through ``collect`` as a sweep would), wall microseconds per case per control step;
- the ratio batched / single (target, issue 13: at most 0.3 for every law).

Single and batched runs alternate (single, batch, single, batch, ...) in this one process, so
a change in the machine's load hits both; each figure is the median of ``--repeat`` runs.
Every law is run once before timing (its numba kernels compile on first call).
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import time

from smc_mm.batch import BatchCase, simulate_batch
from smc_mm.laws import LAWS
from smc_mm.paper import paper_scenario_path
from smc_mm.runner import prepare
from smc_mm.scenario import load_scenario
from smc_mm.simulator import simulate


def main() -> None:
    """Run the benchmark and print its table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=2.0, help="simulated seconds")
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--size", type=int, default=64)
    args = parser.parse_args()
    base = load_scenario(paper_scenario_path())
    sim = dataclasses.replace(base.simulation, duration=args.duration)
    scenario = dataclasses.replace(base, simulation=sim)
    p = prepare(scenario)
    steps = len(sim.time_grid())
    offset = tuple(resolve_offset(scenario, p))
    print(f"paper robot, {args.duration:g} s at {sim.control_rate:g} Hz ({steps} steps), "
          f"batch of {args.size}, medians of {args.repeat} alternating runs")  # fmt: skip
    print("| law | single [µs/step] | batched [µs/case/step] | batched / single |")
    print("|---|---:|---:|---:|")
    for name, law in LAWS.items():
        case = BatchCase(name, law.gains_type(), z_offset=offset)

        def one():
            ctrl = case.controller(p.nominal)
            return simulate(p.plant, ctrl, p.reference, p.actuators, sim, p.q0, p.v0)

        def many():
            simulate_batch(p.plant, p.reference, p.actuators, sim, [case] * args.size,
                           collect=lambda i, r: None)  # fmt: skip

        one()  # compile the law's kernels before timing
        many()
        singles, batches = [], []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            one()
            singles.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            many()
            batches.append(time.perf_counter() - t0)
        s = 1e6 * statistics.median(singles) / steps
        b = 1e6 * statistics.median(batches) / (steps * args.size)
        print(f"| {name} | {s:.2f} | {b:.2f} | {b / s:.3f} |", flush=True)


def resolve_offset(scenario, prepared):
    """The scenario's initial offset as one number per coordinate."""
    from smc_mm.scenario.by_name import resolve_by_name

    names = prepared.plant.coordinate_names
    arr = resolve_by_name(scenario.initial_offset, names, 0.0, "initial.offset")
    try:
        return [float(x) for x in arr]
    except TypeError:
        return [float(arr)] * len(names)


if __name__ == "__main__":
    main()
