"""Microseconds per control step of the paper robot on a differential-drive and an omni base.

Usage: python benchmarks/diff_drive.py [--repeat N] [--case I]

Both runs are the packaged paper scenario (10 s at 1 kHz, base along x at 0.1 m/s, the ee
circle, +0.1 rad on both arm joints), prepared once; only the robot differs:
- holonomic: ``mm2link.urdf`` on the planar (omni) base, the ABA plant;
- diff_drive: ``mm2link_diffdrive.urdf`` (wheels as continuous joints), Kanayama's law turning the
  base path into wheel-rate references, Eq. 12 in reduced coordinates (one RNEA) and the rolling
  plant (one KKT forward-dynamics call per step).
Both carry the paper's Eq. 23 on the arm and no base limit (the wheels unlimited).  The runs
alternate (holonomic, diff_drive, holonomic, ...) so that a noisy, shared machine loads
both alike; the table gives medians of the whole simulate() call and of its control loop, per
control step, and their ratio.  Target (issue 8): diff_drive <= 1.5 x holonomic.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics

from step_time import time_simulate  # this folder's step-time benchmark

from smc_mm.actuators import TorqueSpeedLimit
from smc_mm.paper import paper_scenario_path
from smc_mm.resources import packaged_urdf
from smc_mm.runner import prepare
from smc_mm.scenario import load_scenario

WHEELS = ("wheel_left_joint", "wheel_right_joint")


def _once(scenario, case, prepared) -> tuple[float, float]:
    loops: list[float] = []
    (wall,) = time_simulate(scenario, case, prepared, 1, loops)
    return wall, loops[0]


def main() -> None:
    """Run the benchmark and print its table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=9)
    parser.add_argument("--case", type=int, default=0, help="index of the paper case (0..3)")
    args = parser.parse_args()

    holo = load_scenario(paper_scenario_path())
    # The same limits on both: Eq. 23 on the arm, none on the base (the paper gives none; on the
    # diff-drive base that means the wheels, which would otherwise get their URDF effort).
    actuators = {**holo.actuators, **{w: TorqueSpeedLimit() for w in WHEELS}}
    dd = dataclasses.replace(
        holo,
        urdf=packaged_urdf("mm2link_diffdrive.urdf"),
        base="diff_drive",
        name="paper_dd",
        actuators=actuators,
    )
    runs = {}
    for label, scenario in (("holonomic", holo), ("diff_drive", dd)):
        case = scenario.case_list()[args.case]
        prepared = prepare(scenario)
        _once(scenario, case, prepared)  # warm-up
        runs[label] = (scenario, case, prepared, [], [])
    for _ in range(args.repeat):
        for scenario, case, prepared, total, loop in runs.values():
            t_all, t_loop = _once(scenario, case, prepared)
            total.append(t_all)
            loop.append(t_loop)
    steps = holo.simulation.n_steps + 1
    print(
        f"paper case {runs['holonomic'][1].label!r}: {holo.simulation.duration:g} s at "
        f"{holo.simulation.control_rate:g} Hz = {steps} control steps, median of {args.repeat} "
        "alternating runs"
    )
    print(f"{'base':<12} {'simulate() [us/step]':>22} {'control loop [us/step]':>24}")
    med = {}
    for label, (_, _, _, total, loop) in runs.items():
        med[label] = (statistics.median(total), statistics.median(loop))
        us_all, us_loop = (1e6 * x / steps for x in med[label])
        print(f"{label:<12} {us_all:>22.2f} {us_loop:>24.2f}")
    r_all = med["diff_drive"][0] / med["holonomic"][0]
    r_loop = med["diff_drive"][1] / med["holonomic"][1]
    print(f"ratio diff_drive / holonomic: simulate() {r_all:.2f}, control loop {r_loop:.2f}")


if __name__ == "__main__":
    main()
