"""Microseconds per lane-step of each compiled kernel of the lockstep loop outside the dynamics.

Usage: python benchmarks/lane_kernels.py [--sizes 64 256] [--steps 2000] [--repeat 5]

On the paper robot (packaged paper scenario, 2 s at 1 kHz), for each batch size N:

- every law's ``step`` kernel (its default gains, N copies of the paper case), called on the
  arrays of a real lockstep run's last step (the engine's own buffers, captured as the loop
  hands them to :func:`smc_mm.engine.steps.run_steps`);
- the per-step glue: :func:`~smc_mm.engine.kernels.tangent`, :func:`~.kernels.clip`,
  :func:`~.kernels.advance_measure` (advance + record + measure), and
  :func:`~.kernels.measure` alone;
- the lane metrics of the batch: :func:`smc_mm.batch_metrics.batch_metrics` whole, and its
  compiled fold (:class:`smc_mm.lane_metrics.LaneMetrics`) alone on the same signals.

Each kernel is called ``--steps`` times from one compiled loop (no Python dispatch per call:
the figure is the kernel's own cost, as inside ``run_steps``); each figure is the median of
``--repeat`` such loops, divided by steps x N, in process CPU time (``time.process_time``: on
a shared machine the other processes' load moves wall time far more than the kernels' cost).
Timing only; nothing is checked here.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import statistics
import time

import numpy as np

from smc_mm._jit import compiled, njit
from smc_mm.batch import BatchCase, run_batch
from smc_mm.engine import kernels as kn
from smc_mm.engine import loop
from smc_mm.laws import LAWS
from smc_mm.paper import paper_scenario_path
from smc_mm.runner import prepare
from smc_mm.scenario import load_scenario


@njit
def _law_loop(step, m, W, P, X, h, cols):
    for _ in range(m):
        step(W[kn.E], W[kn.ED], W[kn.ZDD], P, X, h, cols, W[kn.U], W[kn.S])


@njit
def _tangent_loop(m, Qm, W, lay):
    for _ in range(m):
        kn.tangent(Qm, W, lay)


@njit
def _clip_loop(m, k, W, V, lim, IN, inp, Th, Sh):
    for _ in range(m):
        kn.clip(k, W[kn.TAU], V, W, lim, IN, inp, Th, Sh)


@njit
def _advance_loop(m, Q, V, cfg, lay, lim, inp, Qh, Vh, Qm, W, IN, R):
    last = Qh.shape[0] - 1
    for j in range(m):
        kn.advance_measure(j % last, Q, V, W[kn.ACC], cfg, lay, lim, inp, Qh, Vh, Qm, W, IN, R)


@njit
def _measure_loop(m, Q, V, Qm, W, IN, inp, R, lay):
    last = R.shape[1]
    for j in range(m):
        kn.measure(j % last, Q, V, Qm, W, IN, inp, R, lay)


def capture(p, sim, cases):
    """A lockstep run of ``cases``; the arguments the loop gave run_steps (copied at the end)."""
    seen = {}
    real = compiled(loop.run_steps)

    def spy(*args):
        out = real(*args)
        seen["args"] = tuple(a.copy() if isinstance(a, np.ndarray) else a for a in args)
        return out

    loop.run_steps = spy
    try:
        br = run_batch(p.plant, p.reference, p.actuators, sim, cases)
    finally:
        loop.run_steps = real
    return br, seen["args"]


def timed(fn, repeat):
    """Median CPU seconds of ``repeat`` calls of fn()."""
    fn()
    walls = []
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        walls.append(time.process_time() - t0)
    return statistics.median(walls)


def main() -> None:
    """Run the benchmark and print its table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="*", default=[64, 256])
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    from smc_mm.batch_metrics import batch_metrics

    base = load_scenario(paper_scenario_path())
    sim = dataclasses.replace(base.simulation, duration=2.0)
    scenario = dataclasses.replace(base, simulation=sim)
    p = prepare(scenario)
    m = args.steps
    print(
        f"load average at start: {os.getloadavg()[0]:.2f}; paper robot, {m} calls per loop, "
        f"medians of {args.repeat} [us per lane-step]"
    )
    rows: dict[str, list[float]] = {}
    for N in args.sizes:
        us = 1e6 / (m * N)
        for name, law in LAWS.items():
            cases = [BatchCase(name, law.gains_type())] * N
            br, a = capture(p, sim, cases)
            step, W, P, X, h, cols = a[2], a[3], a[4], a[5], a[8], a[9]
            W0, X0 = W.copy(), X.copy()

            def law_call(step=step, W=W, P=P, X=X, h=h, cols=cols, W0=W0, X0=X0):
                W[:] = W0
                X[:] = X0
                _law_loop(step, m, W, P, X, h, cols)

            rows.setdefault(f"law {name}", []).append(us * timed(law_call, args.repeat))
            if name != "smc":
                continue
            (Qm, lay, Q, V, cfg, lim, IN, inp, R, Th, Sh, Qh, Vh) = (
                a[10],
                a[11],
                a[21],
                a[22],
                a[23],
                a[24],
                a[25],
                a[26],
                a[27],
                a[28],
                a[29],
                a[30],
                a[31],
            )
            kk = Qh.shape[0] - 2
            rows.setdefault("tangent", []).append(
                us * timed(lambda: _tangent_loop(m, Qm, W, lay), args.repeat)
            )
            rows.setdefault("clip", []).append(
                us * timed(lambda: _clip_loop(m, kk, W, V, lim, IN, inp, Th, Sh), args.repeat)
            )
            Q0, V0 = Q.copy(), V.copy()

            def adv():
                Q[:] = Q0
                V[:] = V0
                W[kn.ACC] = 0.0
                _advance_loop(m, Q, V, cfg, lay, lim, inp, Qh, Vh, Qm, W, IN, R)

            rows.setdefault("advance_measure", []).append(us * timed(adv, args.repeat))
            rows.setdefault("  of which measure", []).append(
                us * timed(lambda: _measure_loop(m, Q, V, Qm, W, IN, inp, R, lay), args.repeat)
            )
            n = len(br.t)
            per = 1e6 / (n * N)
            rows.setdefault("metrics (batch_metrics)", []).append(
                per * timed(lambda: batch_metrics(br, p.reference, scenario.transient), args.repeat)
            )
            rows.setdefault("  of which the fold", []).append(
                per * fold_time(br, p, scenario, args.repeat)
            )
    print("| kernel | " + " | ".join(f"N = {N}" for N in args.sizes) + " |")
    print("|---|" + "---:|" * len(args.sizes))
    order = sorted(rows, key=lambda key: not key.startswith("law "))  # laws first
    for key in order:
        vals = rows[key]
        print(f"| {key} | " + " | ".join(f"{x:.4f}" for x in vals) + " |")
    print(f"load average at end: {os.getloadavg()[0]:.2f}")


def fold_time(br, p, scenario, repeat):
    """Seconds of LaneMetrics.add on the batch's signals (derived once, outside the timing)."""
    from smc_mm import batch_metrics as bm

    blocks = []
    real = bm.LaneMetrics

    class Spy(real):
        def add(self, *sig):
            blocks.append(tuple(np.ascontiguousarray(x) if x is not None else None for x in sig))
            super().add(*sig)

    bm.LaneMetrics = Spy
    try:
        bm.batch_metrics(br, p.reference, scenario.transient)
    finally:
        bm.LaneMetrics = real
    first = None

    def run():
        nonlocal first
        acc = None
        for sig in blocks:
            if acc is None:
                acc = make(br, p, scenario)
            acc.add(*sig)
        first = acc

    return timed(run, repeat)


def make(br, p, scenario):
    """The LaneMetrics batch_metrics builds for the paper plant."""
    from smc_mm.engine.outcome import describe_plant
    from smc_mm.lane_metrics import LaneMetrics, limits_of, stalls_of

    plant = p.plant
    arm = np.asarray(plant.arm_v_index, dtype=int)
    joints = [plant.coordinate_names[i] for i in arm]
    described = describe_plant(plant, br.actuators)
    return LaneMetrics(
        br.t,
        scenario.transient,
        arm,
        stalls_of(described["actuators"], joints),
        limits_of(described["joint_limits"], joints),
    )


if __name__ == "__main__":
    main()
