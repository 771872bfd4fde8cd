"""A 400-case (lambda, k) sweep of the paper's 10 s run: embedded, local workers, Dask LocalCluster.

Usage: python benchmarks/sweep.py [--duration S] [--repeat N] [--cases 100 400] [--workers 2]

Runs examples/paper_gain_map.toml (20 x 20 grid, lambda 10..200, k 5..100, chunks of 40) through
``run_sweep`` in this process, into a fresh temporary folder each time, figures off, and prints
the wall time (median over --repeat runs) of:
- the embedded executor (chunk after chunk, one lockstep batch per chunk), for each --cases
  (the first N cases of the grid: how the cost grows with N);
- --workers local worker processes (spawned; each builds its models once);
- a Dask LocalCluster of two single-threaded worker processes (started inside the timing);
with cases per second and the ratio to the embedded run, and, for scale, the estimated cost
of the same cases as one ``simulate()`` call each (median of 5 single runs times N).
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

try:
    import tomllib
except ImportError:  # pragma: no cover
    import tomli as tomllib

from smc_mm.runner import prepare, run_case
from smc_mm.scenario import load_scenario, scenario_from_dict
from smc_mm.sweep import run_sweep
from smc_mm.sweep.executors import DaskExecutor, Embedded, LocalWorkers

MAP = Path(__file__).resolve().parents[1] / "examples" / "paper_gain_map.toml"


def scenario_with(n_cases: int, duration: float):
    """The gain map restricted to its first ``n_cases`` cases (whole rows of k), at ``duration``."""
    raw = tomllib.loads(MAP.read_text(encoding="utf-8"))
    lam = load_scenario(MAP).sweep.grid[0]
    rows = max(1, n_cases // 20)
    raw["simulation"]["duration"] = duration
    raw["metrics"]["transient"] = min(raw["metrics"]["transient"], duration / 2)
    raw["sweep"]["lambda"] = list(lam.values[:rows])
    raw["sweep"]["keep"] = []
    return scenario_from_dict(raw, base_dir=MAP.parent, source=str(MAP))


def timed(scenario, executor) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        summary = run_sweep(
            scenario, Path(tmp) / "out", executor=executor, figures=False, quiet=True
        )
        wall = time.perf_counter() - t0
    assert summary["cases"] == scenario.sweep.n_cases
    return wall


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--cases", type=int, nargs="+", default=[100, 400])
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()

    big = scenario_with(max(args.cases), args.duration)
    n_big = big.sweep.n_cases
    p = prepare(big)
    case = big.case_list()[0]
    singles = []
    for _ in range(5):
        t0 = time.perf_counter()
        run_case(big, case, p)
        singles.append(time.perf_counter() - t0)
    single = statistics.median(singles)
    print(f"paper gain map, {args.duration:g} s runs at 1 kHz, chunks of {big.sweep.chunk}")
    print(f"one simulate() call: {single:.3f} s (median of 5)\n")
    print(
        f"{'executor':<26} {'cases':>6} {'wall [s]':>9} {'cases/s':>8} {'vs embedded':>12} "
        f"{'vs simulate() loop':>19}"
    )
    timed(scenario_with(20, min(args.duration, 0.1)), Embedded())  # warm-up: imports, caches
    rows = []
    embedded_big = None
    for n in sorted(args.cases):
        s = scenario_with(n, args.duration)
        wall = statistics.median(timed(s, Embedded()) for _ in range(args.repeat))
        rows.append(("embedded", s.sweep.n_cases, wall))
        if s.sweep.n_cases == n_big:
            embedded_big = wall
    for name, ex in (
        (f"--workers {args.workers}", lambda: LocalWorkers(args.workers)),
        ("--dask local (2 workers)", lambda: DaskExecutor("local")),
    ):
        wall = statistics.median(timed(big, ex()) for _ in range(args.repeat))
        rows.append((name, n_big, wall))
    for name, n, wall in rows:
        ref = embedded_big if n == n_big else None
        ratio = f"{wall / ref:.2f}" if ref else "-"
        print(
            f"{name:<26} {n:>6} {wall:>9.1f} {n / wall:>8.1f} {ratio:>12} "
            f"{wall / (single * n):>19.2f}"
        )


if __name__ == "__main__":
    main()
