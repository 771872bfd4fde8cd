"""Microseconds per control step: the paper robot, TIAGo, a UR5 and a Panda on a base, in one run.

Usage: python benchmarks/robots.py [--repeat N] [--duration S]

For each robot: the sliding-mode controller (lambda = 50, k = 10, arctan) on the nominal model,
the URDF's effort limits in the plant, semi-implicit Euler at 1 kHz, tracking a joint-space
reference (the base along x at 0.1 m/s, every joint a 0.1 rad sine around its preset posture),
so the timing does not depend on any inverse kinematics.  Each timed run is one whole
``simulate()`` call (controller + plant + result assembly) on a fresh controller; the numbers
are medians over N runs, per control step, of the whole call and of its control loop alone.
All robots are measured in this one process, in turns (one run of each per round), so the
ratios compare like with like on a shared machine.

Robots: the paper's 2-link arm on its planar base (5 coordinates); TIAGo reduced to its base,
torso and 7 arm joints (11), and TIAGo with every joint kept (for comparison: hands, head and
wheels, 51); the UR5 (9) and the Panda (10) mounted on a planar base.  The last lines fit
``us/step = a + b * nv`` over the reduced models: the cost grows with the degrees of freedom.
Target (issue 7): TIAGo's reduced model within 2.5 x the paper robot.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from smc_mm import (
    ActuatorLimits,
    JointReference,
    PathSample,
    RobotModel,
    SimulationConfig,
    SlidingModeController,
    SmcGains,
    simulate,
)


def build(name: str) -> RobotModel:
    """The robot of a benchmark row."""
    if name == "paper":
        return RobotModel()
    if name == "tiago (all joints)":
        from smc_mm.resources import example_robot_data_dir

        urdf = example_robot_data_dir() / "robots/tiago_description/robots/tiago.urdf"
        return RobotModel(urdf, base="planar", ee_frame="hand_grasping_frame")
    return RobotModel.from_name(name)


def sine_reference(robot: RobotModel, config: SimulationConfig) -> JointReference:
    """Base along x at 0.1 m/s; each joint 0.1 sin(pi t) rad around its start, in closed form."""
    t = config.time_grid()
    q0 = getattr(robot, "posture", None)
    q0 = robot.neutral() if q0 is None else q0
    z0 = robot.coords.coordinates(np.asarray(q0)[None])[0]
    w = np.pi
    arm = robot.arm_v_index
    z = np.tile(z0, (len(t), 1))
    zd = np.zeros_like(z)
    zdd = np.zeros_like(z)
    z[:, arm] += 0.1 * np.sin(w * t)[:, None]
    zd[:, arm] = 0.1 * w * np.cos(w * t)[:, None]
    zdd[:, arm] = -0.1 * w * w * np.sin(w * t)[:, None]
    if robot.base.nv:
        z[:, 0] = 0.1 * t
        zd[:, 0] = 0.1
    zero = np.zeros((len(t), 3))
    return JointReference(t, z, zd, zdd, PathSample(zero, zero, zero), PathSample(zero, zero, zero))


def prepared(name: str, duration: float):
    """(robot, reference, limits, config) of one benchmark row, built before any timing."""
    robot = build(name)
    config = SimulationConfig(duration=duration)
    return robot, sine_reference(robot, config), ActuatorLimits.from_urdf(robot), config


def time_once(robot, ref, limits, config) -> tuple[float, float]:
    """Seconds per control step of one simulate() call, and of its control loop alone."""
    controller = SlidingModeController(robot, SmcGains(50.0, 10.0, 0.05, "arctan"))
    t0 = time.perf_counter()
    result = simulate(robot, controller, ref, limits, config)
    n = len(result.t)
    return (time.perf_counter() - t0) / n, result.metadata["timing"]["loop_s"] / n


def time_robots(names, repeat: int, duration: float) -> dict[str, tuple[int, float, float]]:
    """Name -> (nv, median us/step of simulate(), of its loop), the robots taken in turns.

    Round-robin (every robot once per round, ``repeat`` rounds) so a change in the load of a
    shared machine hits every robot alike.
    """
    setups = {name: prepared(name, duration) for name in names}
    times: dict[str, list[tuple[float, float]]] = {name: [] for name in names}
    for _ in range(repeat):
        for name, setup in setups.items():
            times[name].append(time_once(*setup))
    return {
        name: (
            setups[name][0].nv,
            1e6 * statistics.median(t for t, _ in runs),
            1e6 * statistics.median(loop for _, loop in runs),
        )
        for name, runs in times.items()
    }


ROBOTS = ("paper", "tiago", "ur5", "panda", "tiago (all joints)")


def main() -> None:
    """Time every robot and print the table, the ratios and the fit against nv."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=9, help="timed runs per robot (median)")
    parser.add_argument("--duration", type=float, default=2.0, help="simulated seconds per run")
    args = parser.parse_args()
    rows = time_robots(ROBOTS, args.repeat, args.duration)
    paper = rows["paper"][1]
    steps = int(round(args.duration * 1000)) + 1
    print(f"{steps} control steps at 1 kHz per run, median of {args.repeat} runs per robot")
    print(f"{'robot':<20} {'nv':>4} {'us/step':>9} {'x paper':>8} {'loop only':>10} {'x paper':>8}")
    loop_paper = rows["paper"][2]
    for name, (nv, us, loop) in rows.items():
        print(
            f"{name:<20} {nv:>4} {us:>9.2f} {us / paper:>8.2f} {loop:>10.2f} "
            f"{loop / loop_paper:>8.2f}"
        )
    reduced = [rows[n] for n in ROBOTS if "all joints" not in n]
    nv = np.array([r[0] for r in reduced], dtype=float)
    us = np.array([r[1] for r in reduced])
    b, a = np.polyfit(nv, us, 1)
    print(f"fit over the reduced models: us/step = {a:.2f} + {b:.2f} * nv (simulate())")
    verdict = "met" if rows["tiago"][1] <= 2.5 * paper else "NOT met"
    print(f"target TIAGo (reduced) <= 2.5 x paper: {rows['tiago'][1] / paper:.2f} x, {verdict}")


if __name__ == "__main__":
    main()
