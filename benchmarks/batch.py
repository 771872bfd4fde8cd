"""Batched lockstep simulation versus one simulate() call per case, on the paper robot.

Usage: python benchmarks/batch.py [--duration S] [--repeat N] [--sizes 16 64 256] [--threads 1 2]

Prints, measured in this one process (medians over --repeat runs):
- simulate(): one paper case (lambda = 50, k = 10) per call, microseconds per control step;
- simulate_batch(): N cases of a (lambda, k) grid over the paper's range (lambda 20..100,
  k 10..100, Eq. 23 limits, +0.1 rad start), microseconds per case per control step, for the
  whole call (results assembled, then dropped through ``collect`` as a sweep would) and for the
  lockstep loop alone, with 1 and 2 threads in Pinocchio's parallel calls;
- the ratio of each to the single run (target, issue 9: at most 0.3 at N = 64; issue 16: the
  lockstep loop at most 1.5 us per case-step at N = 256);
- Pinocchio's own ``rneaInParallel`` + ``abaInParallel`` on a ``ModelPool`` for the same N (one
  pair per control step, nothing else), microseconds per case per step, the lockstep loop's
  multiple of it, and that of the engine's compiled RNEA + ABA alone (the two alternating);
- the agreement of the four paper cases between the two engines (max |q| difference and the
  chattering index of joint 1), which shows where the saturated start-up is chaotic;
- with --sweep400: the wall time of a 20 x 20 (lambda, k) grid of the paper's run through
  simulate_batch in chunks of 64 (the engine alone, in this process: no sweep files, no
  workers), against 400 times the median single run.
The scenario (models, inverse-kinematics reference, limits) is prepared once.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import time

import numpy as np
import pinocchio as pin
from step_time import time_simulate  # this folder's step-time benchmark

from smc_mm.batch import BatchCase, simulate_batch
from smc_mm.controllers import SmcGains
from smc_mm.engine.compiled_dynamics import lane_dynamics
from smc_mm.metrics import compute_metrics
from smc_mm.paper import paper_scenario_path
from smc_mm.runner import make_controller, prepare
from smc_mm.scenario import load_scenario
from smc_mm.simulator import simulate


def grid_cases(n: int, offset) -> list[BatchCase]:
    """N cases spread over the paper's (lambda, k) range, in a fixed order."""
    side = int(np.ceil(np.sqrt(n)))
    lams = np.linspace(20.0, 100.0, side)
    ks = np.linspace(10.0, 100.0, side)
    pairs = [(lam, k) for lam in lams for k in ks][:n]
    return [BatchCase("smc", SmcGains(lam, k, 0.05), z_offset=offset) for lam, k in pairs]


def time_single(scenario, prepared, repeat: int) -> list[float]:
    """Wall seconds of each of `repeat` simulate() calls of the paper's first case."""
    return time_simulate(scenario, scenario.case_list()[0], prepared, repeat)


def time_batch(scenario, prepared, cases, repeat: int, threads: int):
    """(wall seconds, lockstep-loop seconds) of each of `repeat` simulate_batch() calls."""
    walls, loops = [], []
    for _ in range(repeat):
        timing = {}

        def keep_timing(i, res, timing=timing):
            if i == 0 and not isinstance(res, Exception):
                timing.update(res.metadata["timing"])
            return None

        t0 = time.perf_counter()
        simulate_batch(
            prepared.plant,
            prepared.reference,
            prepared.actuators,
            scenario.simulation,
            cases,
            num_threads=threads,
            collect=keep_timing,
        )
        walls.append(time.perf_counter() - t0)
        loops.append(timing.get("batch_loop_s", float("nan")))
    return walls, loops


def time_pinocchio_parallel(prepared, n: int, steps: int, repeat: int, threads: int) -> tuple:
    """Wall seconds of `steps` RNEA + ABA pairs on n lanes, `repeat` times, alternating.

    Returns (Pinocchio's rneaInParallel + abaInParallel, the engine's compiled kernels).
    """
    model = prepared.plant.model
    pool = pin.ModelPool(model, threads)
    compiled = lane_dynamics(["plant"] * n, {"plant": prepared.plant})
    rng = np.random.default_rng(0)
    Q = np.stack([pin.integrate(model, prepared.q0, 0.1 * rng.normal(size=model.nv))
                  for _ in range(n)])  # fmt: skip
    V = 0.1 * rng.normal(size=(n, model.nv))
    A = rng.normal(size=(n, model.nv))
    T, ACC = np.empty_like(V), np.empty_like(V)
    theirs, ours = [], []
    compiled.rnea(Q, V, A, T)  # compiled (or loaded from the cache) before timing
    compiled.aba(Q, V, T, ACC)
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(steps):
            pin.rneaInParallel(threads, pool, Q.T, V.T, A.T, T.T)
            pin.abaInParallel(threads, pool, Q.T, V.T, T.T, ACC.T)
        theirs.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        for _ in range(steps):
            compiled.rnea(Q, V, A, T)
            compiled.aba(Q, V, T, ACC)
        ours.append(time.perf_counter() - t0)
    return theirs, ours


def agreement(scenario, prepared, offset) -> list[str]:
    """The four paper cases through both engines: max |dq|, |dv|, first |dq| > 1e-9, chat j1."""
    cases = [
        BatchCase("smc", c.controller.gains, z_offset=offset, label=c.label)
        for c in scenario.case_list()
    ]
    batch = simulate_batch(
        prepared.plant, prepared.reference, prepared.actuators, scenario.simulation, cases
    )
    lines = []
    for spec, res in zip(scenario.case_list(), batch):
        ctrl = make_controller(spec.controller, prepared.nominal)
        one = simulate(
            prepared.plant,
            ctrl,
            prepared.reference,
            prepared.actuators,
            scenario.simulation,
            prepared.q0,
            prepared.v0,
        )
        dq = np.abs(one.q - res.q).max(axis=1)
        dv = np.abs(one.v - res.v).max()
        parted = res.t[int(np.argmax(dq > 1e-9))] if np.any(dq > 1e-9) else None
        window = min(scenario.transient, 0.5 * scenario.simulation.duration)
        c1 = compute_metrics(one, window).chattering_index[0]
        c2 = compute_metrics(res, window).chattering_index[0]
        where = "never" if parted is None else f"t = {parted:.3f} s"
        lines.append(
            f"| {spec.label:<18} | {dq.max():9.1e} | {dv:9.1e} | {where:>11} "
            f"| {c1:8.4g} | {c2:8.4g} |"
        )
    return lines


def main() -> None:
    """Run the benchmark and print its tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0, help="simulated seconds")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--sizes", type=int, nargs="+", default=[16, 64, 256])
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--sweep400", action="store_true", help="time a 400-case grid too")
    args = parser.parse_args()

    scenario = load_scenario(paper_scenario_path())
    scenario = dataclasses.replace(
        scenario, simulation=dataclasses.replace(scenario.simulation, duration=args.duration)
    )
    prepared = prepare(scenario)
    names = prepared.plant.coordinate_names
    offset = tuple(dict(scenario.initial_offset).get(n, 0.0) for n in names)
    steps = scenario.simulation.n_steps + 1

    time_single(scenario, prepared, 1)  # warm-up
    single = statistics.median(time_single(scenario, prepared, max(args.repeat, 5)))
    us_single = 1e6 * single / steps
    print(
        f"paper robot, {args.duration:g} s at 1 kHz = {steps} control steps, "
        f"medians of {args.repeat} runs (single: {max(args.repeat, 5)})\n"
    )
    print("| engine | N | threads | us / case / step | loop only | ratio to simulate() |")
    print("|---|---:|---:|---:|---:|---:|")
    print(f"| simulate() | 1 | - | {us_single:.2f} | - | 1 |")
    loop_us = {}
    for n in args.sizes:
        cases = grid_cases(n, offset)
        for threads in args.threads:
            walls, loops = time_batch(scenario, prepared, cases, args.repeat, threads)
            us = 1e6 * statistics.median(walls) / (n * steps)
            us_loop = 1e6 * statistics.median(loops) / (n * steps)
            print(
                f"| simulate_batch() | {n} | {threads} | {us:.2f} | {us_loop:.2f} "
                f"| {us / us_single:.2f} |"
            )
            loop_us[n, threads] = us_loop
    print("\nPinocchio's rneaInParallel + abaInParallel alone, the same N (one pair per step):\n")
    print("| N | threads | us / case / step | lockstep loop / this | compiled RNEA + ABA / this |")
    print("|---:|---:|---:|---:|---:|")
    for n in args.sizes:
        for threads in args.threads:
            par_steps = max(200, steps // 5)
            theirs, ours = time_pinocchio_parallel(prepared, n, par_steps, args.repeat, threads)
            us = 1e6 * statistics.median(theirs) / (n * par_steps)
            own = 1e6 * statistics.median(ours) / (n * par_steps)
            print(f"| {n} | {threads} | {us:.2f} | {loop_us[n, threads] / us:.2f} "
                  f"| {own / us:.2f} |")  # fmt: skip
    if args.sweep400:
        cases = grid_cases(400, offset)
        t0 = time.perf_counter()
        for i in range(0, 400, 64):
            simulate_batch(
                prepared.plant,
                prepared.reference,
                prepared.actuators,
                scenario.simulation,
                cases[i : i + 64],
                collect=lambda i, r: None,
            )
        wall = time.perf_counter() - t0
        print(
            f"\n400-case (lambda, k) grid, chunks of 64, one thread: {wall:.1f} s "
            f"(400 single runs at the median above: {400 * single:.1f} s)"
        )
    print("\nthe paper's four cases, simulate() versus simulate_batch() (same integrator):\n")
    print("| case | max abs dq | max abs dv | dq > 1e-9 from | chat j1 single | chat j1 batch |")
    print("|---|---:|---:|---:|---:|---:|")
    for line in agreement(scenario, prepared, offset):
        print(line)


if __name__ == "__main__":
    main()
