"""Sweep speed: the marginal cost of a case-step against one simulate() per step, and the 10^4 map.

Usage: python benchmarks/sweep.py [--duration 2] [--small 64] [--big 512] [--workers 2]
                                  [--robots paper tiago diff_drive] [--profile]
                                  [--cases 10000] [--dask | --compare-dask R]

Every sweep runs as the command a user types, ``smc-mm sweep FILE --out DIR --workers 2
--no-figures --no-report --quiet``, in a fresh temporary folder, on a (lambda, k) grid of the
robot's example scenario (examples/paper_gain_map.toml, tiago_arc.toml,
paper_diffdrive_scurve.toml) at ``--duration`` seconds, 1 kHz, default chunk size.
Per robot it prints, measured side by side in this one run:

- one ``simulate()`` per control step (median of 22 runs of the scenario's own case, 11 before
  and 11 after the sweeps) [us];
- the marginal cost of one case-step of the sweep, with start-up costs (interpreter and
  worker start, imports, models, the IK, kernel compilation) removed by differencing two
  sweep sizes: ``(wall(big) - wall(small)) / ((big - small) * steps)`` [us];
- their ratio (issue 16's target: at most 0.12);
- the fixed cost of a sweep, the small sweep's wall time less its cases at the marginal cost
  (interpreter, imports, models and IK, worker start-up, kernels loaded, table written).

``--profile`` splits one chunk of the paper map (in this process) into its parts: context
(models, IK, kernel compilation), lanes, the lockstep loop, the metrics on the batch's arrays,
the records, the chunk file; and, for comparison, what assembling a SimulationResult per case
and ``compute_metrics`` on it cost.

``--cases N`` also runs the paper's N-case 10 s (lambda, k) map end to end (sqrt(N) x sqrt(N)
grid over lambda 10..200, k 5..100; table, summary, heat maps and report) with ``--workers``,
and with ``--dask`` the same on ``--dask local`` (two single-threaded worker processes),
printing each wall time and the peak resident memory of the whole process tree (the command
and every worker it started): RSS summed over the processes (shared pages counted once per
process, an upper bound) and PSS (shared pages split between their processes).
``--compare-dask R`` runs the map R times each way, alternating ``--workers`` and ``--dask
local`` in ABBA order so both see the same load, with the load average before each run and
the CPU time of each run's process tree, and prints the median walls and CPU times, their
ratios and the median ratio of the R side-by-side pairs (issue 16: within 10 %).
``--robots`` with no name skips the marginal-cost rows:
``python benchmarks/sweep.py --robots --cases 2025 --compare-dask 4``.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
ROBOTS = {
    "paper": EXAMPLES / "paper_gain_map.toml",
    "tiago": EXAMPLES / "tiago_arc.toml",
    "diff_drive": EXAMPLES / "paper_diffdrive_scurve.toml",
}
K_VALUES = 16  # k values of the marginal-cost grids (the lambda count sets the size)


def sweep_text(robot: str, n_lambda: int, n_k: int, duration: float, keep="[]") -> str:
    """The robot's example scenario at ``duration`` s with an n_lambda x n_k (lambda, k) grid."""
    text = ROBOTS[robot].read_text(encoding="utf-8")
    text = text[: text.index("[sweep]")] if "[sweep]" in text else text
    text = re.sub(r"(?m)^duration = [0-9.]+", f"duration = {duration!r}", text)
    text = re.sub(r"(?m)^transient = [0-9.]+", f"transient = {min(1.0, duration / 2)!r}", text)
    return text + (
        "\n[sweep]\n"
        f"lambda = {{ linspace = [10.0, 200.0, {n_lambda}] }}\n"
        f"k = {{ linspace = [5.0, 100.0, {n_k}] }}\n"
        f"keep = {keep}\n"
    )


def _memory_kb(pid: int) -> tuple[int, int]:
    """(resident, proportional) set size [kB] of a process (PSS splits shared pages)."""
    rss = pss = 0
    try:
        with open(f"/proc/{pid}/smaps_rollup", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Rss:"):
                    rss = int(line.split()[1])
                elif line.startswith("Pss:"):
                    pss = int(line.split()[1])
    except OSError:
        pass
    return rss, pss


def _tree(root: int) -> list[int]:
    """``root`` and all its descendants (from /proc/*/stat parent ids)."""
    parent = {}
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/stat", encoding="ascii", errors="replace") as fh:
                    parent[int(d)] = int(fh.read().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                pass
    out, todo = [], [root]
    while todo:
        p = todo.pop()
        out.append(p)
        todo += [c for c, pp in parent.items() if pp == p]
    return out


def run_cli(path: Path, out: Path, *args: str) -> tuple[float, float, float, float]:
    """Run ``smc-mm sweep path --out out *args``; (wall [s], peak tree RSS, PSS [MB], CPU [s]).

    CPU: user + system time of the command and every process it started and waited for
    (``RUSAGE_CHILDREN``), which the machine's other load changes far less than the wall.
    """
    import resource

    exe = str(Path(sys.executable).parent / "smc-mm")
    env = {**os.environ, "MPLBACKEND": "Agg"}
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    cmd = [exe, "sweep", str(path), "--out", str(out), "--quiet", *args]
    proc = subprocess.Popen(
        cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
    )
    peak = [0, 0]

    def watch() -> None:
        while proc.poll() is None:
            sizes = [_memory_kb(p) for p in _tree(proc.pid)]
            peak[0] = max(peak[0], sum(r for r, _ in sizes))
            peak[1] = max(peak[1], sum(p for _, p in sizes))
            time.sleep(0.2)

    th = threading.Thread(target=watch, daemon=True)
    th.start()
    _, err = proc.communicate()
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    th.join()
    if proc.returncode != 0:
        raise SystemExit(f"smc-mm sweep failed: {err.strip()}")
    cpu = r1.ru_utime + r1.ru_stime - r0.ru_utime - r0.ru_stime
    return wall, peak[0] / 1024, peak[1] / 1024, cpu


def single_step_us(path: Path, repeat: int = 11) -> list[float]:
    """``repeat`` simulate() runs of the scenario's own case, each per control step [us].

    A 2 s run lasts about 10 ms: a single run timed right after a sweep's worker processes
    exit is slowed by their teardown, so :func:`marginal` times these before and after its
    sweeps and takes the median of both sets.
    """
    from smc_mm.runner import prepare, run_case
    from smc_mm.scenario import load_scenario

    scenario = load_scenario(path)
    p = prepare(scenario)
    case = scenario.case_list()[0]
    run_case(scenario, case, p)  # kernels compiled
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        run_case(scenario, case, p)
        times.append((time.perf_counter() - t0) / (scenario.simulation.n_steps + 1) * 1e6)
    return times


def marginal(robot: str, args, tmp: Path) -> tuple[float, float, float, float]:
    """(single us/step, marginal us/case-step, wall small, wall big) for ``robot``.

    The single-run figure is the median of :func:`single_step_us` runs before and after the
    two sweeps (side by side with them, in this process).
    """
    steps = int(round(args.duration * 1000)) + 1
    walls = {}
    paths = {n: tmp / f"{robot}_{n}.toml" for n in (args.small, args.big)}
    for n, path in paths.items():
        path.write_text(sweep_text(robot, n // K_VALUES, K_VALUES, args.duration), "utf-8")
    singles = single_step_us(paths[args.small])
    for n, path in paths.items():
        walls[n], *_ = run_cli(path, tmp / f"{robot}_{n}", "--workers", str(args.workers),
                              "--no-figures", "--no-report")  # fmt: skip
    time.sleep(1.0)  # the workers' teardown
    single = statistics.median(singles + single_step_us(paths[args.small]))
    cost = (walls[args.big] - walls[args.small]) / ((args.big - args.small) * steps) * 1e6
    return single, cost, walls[args.small], walls[args.big]


def profile(tmp: Path, duration: float) -> None:
    """Time the parts of one chunk of the paper map, in this process."""
    from smc_mm import strict_json
    from smc_mm.atomic import write_text_atomic
    from smc_mm.batch import run_batch, simulate_batch
    from smc_mm.batch_metrics import batch_metrics
    from smc_mm.metrics import compute_metrics
    from smc_mm.scenario import load_scenario
    from smc_mm.sweep import engine
    from smc_mm.sweep.cases import batch_case, chunk_cases
    from smc_mm.sweep.run import payload_of
    from smc_mm.sweep.store import spec_hash

    path = tmp / "profile.toml"
    path.write_text(sweep_text("paper", 20, 20, duration), "utf-8")
    scenario = load_scenario(path)
    spec = scenario.sweep
    t0 = time.perf_counter()
    ctx = engine.context_for(payload_of(scenario, spec_hash(scenario), None))
    ctx.records(chunk_cases(spec, None, 0)[:2])  # kernels compiled (or loaded from the cache)
    t_ctx = time.perf_counter() - t0
    cases = chunk_cases(spec, None, 1)
    p, sim = ctx.prepared, scenario.simulation
    t0 = time.perf_counter()
    batch = [batch_case(scenario, c, ctx.coordinates) for c in cases]
    br = run_batch(p.plant, p.reference, p.actuators, sim, batch)
    t_batch = time.perf_counter() - t0
    t0 = time.perf_counter()
    metrics = batch_metrics(br, p.reference, scenario.transient, ctx.orientation)
    t_metrics = time.perf_counter() - t0
    t0 = time.perf_counter()
    records = [engine.record(ctx, c, engine.metrics_dict(*metrics[i])) for i, c in
               enumerate(cases)]  # fmt: skip
    t_records = time.perf_counter() - t0
    t0 = time.perf_counter()
    data = strict_json.dumps({"chunk": 1, "records": records}) + "\n"
    write_text_atomic(tmp / "chunk.json", data)
    t_write = time.perf_counter() - t0
    loops = []

    def old(i, r):
        loops.append(r.metadata["timing"]["batch_loop_s"])
        return compute_metrics(r, scenario.transient)

    t0 = time.perf_counter()
    simulate_batch(p.plant, p.reference, p.actuators, sim, batch, collect=old)
    t_old = time.perf_counter() - t0 - loops[0]  # its own loop left out
    n = len(cases) * (sim.n_steps + 1)
    print(f"\none chunk of {len(cases)} paper cases, {duration:g} s runs ({n} case-steps):")
    rows = [
        ("context: models, IK, kernels (once per process)", t_ctx),
        ("lanes: batch cases, noise, initial states", t_batch - br.run.loop_s),
        ("lockstep loop", br.run.loop_s),
        ("metrics on the batch's arrays", t_metrics),
        ("records (flattened per coordinate)", t_records),
        ("chunk file (strict JSON, atomic write)", t_write),
        ("[before] lanes + a SimulationResult per case + metrics", t_old),
    ]
    for name, s in rows:
        print(f"  {name:<56} {s:8.3f} s {s / n * 1e6:8.3f} us/case-step")


def dask_ratio(workers: list[float], dask: list[float], what: str) -> str:
    """The --dask local / --workers lines of ``what``: medians, their ratio, median pair ratio."""
    w, d = statistics.median(workers), statistics.median(dask)
    pairs = statistics.median(b / a for a, b in zip(workers, dask))
    return (f"  {what}, median of {len(workers)}: --workers {w:.1f} s, --dask local {d:.1f} s; "
            f"--dask local / --workers {d / w:.3f} (medians), {pairs:.3f} (median of the "
            f"{len(workers)} side-by-side pairs; target <= 1.10)")  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=2.0)
    ap.add_argument("--small", type=int, default=64)
    ap.add_argument("--big", type=int, default=512)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--robots", nargs="*", default=list(ROBOTS), choices=list(ROBOTS))
    ap.add_argument("--profile", action="store_true")
    ap.add_argument("--cases", type=int, default=None)
    ap.add_argument("--dask", action="store_true", help="also run the map on --dask local")
    ap.add_argument("--compare-dask", type=int, default=0, metavar="R",
                    help="run the map R times on --workers and --dask local, alternating; "
                    "print the medians and their ratio")  # fmt: skip
    args = ap.parse_args()
    print(f"load average at start: {os.getloadavg()[0]:.2f}, {os.cpu_count()} cores")
    with tempfile.TemporaryDirectory() as td:
        tmp = Path(td)
        if args.profile:
            profile(tmp, args.duration)
        if args.robots:
            print(f"\n--workers {args.workers}, {args.duration:g} s runs, sizes {args.small} and "
                  f"{args.big} cases:")  # fmt: skip
            print(f"{'robot':<11} {'simulate [us/step]':>19} {'sweep [us/case-step]':>21} "
                  f"{'ratio':>6} {'wall small/big [s]':>19} {'fixed [s]':>9}")  # fmt: skip
        for robot in args.robots:
            single, cost, ws, wb = marginal(robot, args, tmp)
            fixed = ws - cost * 1e-6 * args.small * (round(args.duration * 1000) + 1)
            print(f"{robot:<11} {single:>19.2f} {cost:>21.3f} {cost / single:>6.3f} "
                  f"{ws:>9.1f}/{wb:<9.1f} {fixed:>9.1f}", flush=True)  # fmt: skip
        if args.cases:
            side = round(math.sqrt(args.cases))
            path = tmp / "map.toml"
            path.write_text(sweep_text("paper", side, side, 10.0, '["best", "worst"]'), "utf-8")
            print(f"\nthe paper's {side * side}-case 10 s (lambda, k) map, end to end:")
            dask = args.dask or args.compare_dask > 0
            runs = [("--workers", str(args.workers))] + ([("--dask", "local")] if dask else [])
            walls: dict[str, list[float]] = {opt[0]: [] for opt in runs}
            cpus: dict[str, list[float]] = {opt[0]: [] for opt in runs}
            for r in range(max(1, args.compare_dask)):
                # ABBA order (workers, dask; dask, workers; ...): a load that drifts up or
                # down during the run does not favour whichever executor always ran first
                for i, opt in enumerate(runs if r % 2 == 0 else runs[::-1]):
                    load = os.getloadavg()[0]
                    wall, rss, pss, cpu = run_cli(path, tmp / f"map{r}_{i}", *opt)
                    walls[opt[0]].append(wall)
                    cpus[opt[0]].append(cpu)
                    print(f"  {' '.join(opt):<14} wall {wall:7.1f} s  CPU {cpu:6.1f} s  peak "
                          f"resident {rss:5.0f} MB (RSS summed over processes; PSS {pss:5.0f} MB)"
                          f"  load {load:.2f}", flush=True)  # fmt: skip
            if dask:
                print(dask_ratio(walls["--workers"], walls["--dask"], "wall"))
                print(dask_ratio(cpus["--workers"], cpus["--dask"], "CPU"))
    print(f"load average at end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
