"""Microseconds per control step and real-time factor of one paper case (10 s at 1 kHz).

Usage: python benchmarks/step_time.py [--repeat N] [--case I]

Prints medians over N runs, measured in this one process:
- simulate(): the whole closed-loop call (controller + plant + result assembly) per control step,
  and the part of it spent in the control loop itself;
- the same with the RK4 integrator;
- the floor: the bare Pinocchio calls one step needs (RNEA for the controller, ABA and
  integrate for the plant) in a Python loop, with nothing else;
- MuJoCo stepping the same robot (hand-built MJCF, ``mujoco_robot.py``) with the same law
  written as a Python controller per step, and the ratio simulate() / MuJoCo (issue 13: at most
  0.5), the runs alternating in this one process.
The scenario (models, inverse-kinematics reference, limits) is prepared once, as in a gain
sweep, and each timed run builds a fresh controller.
Targets: at most 10 us per control step with the default integrator (issue 2), at most 9.4 us
and 0.5 x MuJoCo (issue 13).
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import time

import numpy as np
import pinocchio as pin
from mujoco_robot import run_mujoco  # this folder's MuJoCo model of the paper robot

from smc_mm.paper import paper_scenario_path
from smc_mm.runner import make_controller, prepare
from smc_mm.scenario import load_scenario
from smc_mm.simulator import simulate


def time_simulate(scenario, case, prepared, repeat: int, loops: list | None = None) -> list[float]:
    """Wall seconds of each of `repeat` full simulate() calls (control-loop seconds to `loops`)."""
    out = []
    for _ in range(repeat):
        controller = make_controller(case.controller, prepared.nominal)
        t0 = time.perf_counter()
        result = simulate(
            prepared.plant,
            controller,
            prepared.reference,
            prepared.actuators,
            scenario.simulation,
            prepared.q0,
            prepared.v0,
        )
        out.append(time.perf_counter() - t0)
        if loops is not None:
            loops.append(result.metadata["timing"]["loop_s"])
    return out


def time_floor(prepared, steps: int, repeat: int) -> list[float]:
    """Wall seconds of `steps` iterations of rnea + aba + integrate, `repeat` times."""
    model = prepared.plant.model
    d1, d2 = model.createData(), model.createData()
    q, v = prepared.q0.copy(), prepared.v0.copy()
    a = np.zeros(model.nv)
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        qq, vv = q, v
        for _ in range(steps):
            tau = pin.rnea(model, d1, qq, vv, a)
            acc = pin.aba(model, d2, qq, vv, tau)
            qq = pin.integrate(model, qq, 1e-3 * vv)
            del acc
        out.append(time.perf_counter() - t0)
    return out


def main() -> None:
    """Run the benchmark and print its table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--case", type=int, default=0, help="index of the paper case (0..3)")
    args = parser.parse_args()

    scenario = load_scenario(paper_scenario_path())
    case = scenario.case_list()[args.case]
    prepared = prepare(scenario)
    steps = scenario.simulation.n_steps + 1
    sim_time = scenario.simulation.duration

    rk4 = dataclasses.replace(
        scenario, simulation=dataclasses.replace(scenario.simulation, integrator="rk4")
    )
    time_simulate(scenario, case, prepared, 1)  # warm-up
    loops: list[float] = []
    default: list[float] = []
    mj: list[float] = []
    ref = prepared.reference
    cm = prepared.plant.coords
    z0, zd0 = cm.coordinates(prepared.q0), cm.rates(prepared.q0, prepared.v0)
    g = case.controller.gains
    mj_args = (ref.z, ref.zd, ref.zdd, z0, zd0, g.lam, g.k, g.boundary, scenario.simulation.dt)
    for _ in range(args.repeat):  # alternate, so both see the same machine load
        default += time_simulate(scenario, case, prepared, 1, loops)
        mj.append(run_mujoco(*mj_args)[0])
    rk = time_simulate(rk4, case, prepared, max(3, args.repeat // 2))
    floor = time_floor(prepared, steps, args.repeat)

    def row(name, samples):
        med = statistics.median(samples)
        print(
            f"{name:<44} {1e6 * med / steps:>8.2f} us/step"
            f"   real-time factor {sim_time / med:>7.1f}"
            f"   (min {1e6 * min(samples) / steps:.2f}, max {1e6 * max(samples) / steps:.2f})"
        )
        return med

    print(
        f"paper case {case.label!r}: {sim_time:g} s at {scenario.simulation.control_rate:g} Hz "
        f"= {steps} control steps, median of {args.repeat} runs"
    )
    m_default = row("simulate(), semi-implicit Euler (default)", default)
    row("  of which the control loop (no result assembly)", loops)
    m_rk = row("simulate(), RK4 (4 ABA per step)", rk)
    m_floor = row("floor: rnea + aba + integrate calls only", floor)
    m_mj = row("MuJoCo mj_step + mj_inverse, Python SMC", mj)
    print(
        f"ratio default / floor: {m_default / m_floor:.2f}   RK4 / default: {m_rk / m_default:.2f}"
        f"   default / MuJoCo: {m_default / m_mj:.2f} (target <= 0.5)"
    )


if __name__ == "__main__":
    main()
