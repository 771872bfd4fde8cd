"""Microseconds per sample to build the joint reference of a 10 s path at 1 kHz, per arm.

Usage: python benchmarks/ik.py [--repeat N] [--duration S]

For each robot (example-robot-data URDFs): the UR5 preset (mounted on its base body, on a
planar base) and a UR5 directly on a planar base on a vertical 0.2 m circle
(posture "elbow up, tool down"), a Panda on a planar base on a tilted circle holding its initial
hand orientation, TIAGo reduced (base, torso, 7 arm joints) on its base arc with a vertical
0.08 m gripper circle, and the paper's 2R arm through the same constrained solver
(ik="pinocchio") and through the analytic 2R (ik="analytic") for scale.  Prints the median of
N runs measured in this one process, wall and CPU (``time.process_time``, less sensitive to a
loaded machine) microseconds per sample, the largest FK error of the reference and the largest
joint rate over its URDF velocity limit; beside them, the CPU cost before the fast solver
(issue 14: per-sample Newton with finite-difference curvature), measured with this script on
main at e13300d (3 s paths, one run) on the same 2-core machine at load average 14.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

from smc_mm.ik import IKOptions
from smc_mm.reference import joint_reference
from smc_mm.robot import RobotModel
from smc_mm.trajectories import ArcPath, CirclePath, StraightLinePath

ERD = Path(pin.__file__).parents[4] / "share" / "example-robot-data" / "robots"
H = np.pi / 2
UR_READY = {
    "shoulder_pan_joint": 0.0,
    "shoulder_lift_joint": -H,
    "elbow_joint": H,
    "wrist_1_joint": -H,
    "wrist_2_joint": -H,
    "wrist_3_joint": 0.0,
}


BEFORE = {  # CPU us per sample, main at e13300d, 3 s paths (module docstring)
    "UR5 preset": None,  # not measured before
    "UR5": 1525,
    "Panda": 1492,
    "TIAGo": 1418,
    "paper 2R, constrained": 1181,
    "paper 2R, analytic": 1,
}


def cases():
    """(label, robot, base path, ee path, ik, options)."""
    line = StraightLinePath(speed=0.1)
    ur5 = RobotModel(ERD / "ur_description/urdf/ur5_robot.urdf", base="planar", ee_frame="tool0")
    panda = RobotModel(
        ERD / "panda_description/urdf/panda.urdf", base="planar", ee_frame="panda_hand_tcp"
    )
    paper = RobotModel()
    vertical = CirclePath((0.5, 0.1, 0.4), 0.2, 5.0, plane="xz")
    tilted = CirclePath((0.55, 0.0, 0.45), 0.15, 4.0, normal=(1.0, 0.0, 1.0))
    flat = CirclePath((0.85, 0.0, 0.3), 0.15, 5.0)
    tiago = RobotModel.from_name("tiago")
    arc = ArcPath(center=(0.0, 1.5), radius=1.5, speed=0.1, ramp_time=1.0)
    gripper = CirclePath((0.65, 0.0, 0.85), 0.08, 4.0, normal=(1.0, 0.0, 0.0))
    return [
        (
            "UR5 preset, mounted on its base, vertical circle",
            RobotModel.from_name("ur5"),
            line,
            vertical,
            "pinocchio",
            IKOptions(),
        ),
        (
            "UR5, planar base, vertical circle",
            ur5,
            line,
            vertical,
            "pinocchio",
            IKOptions(posture=UR_READY),
        ),
        (
            "Panda, planar base, tilted circle, held orientation",
            panda,
            line,
            tilted,
            "pinocchio",
            IKOptions(orientation="initial"),
        ),
        (
            "TIAGo reduced, base arc, vertical gripper circle",
            tiago,
            arc,
            gripper,
            "pinocchio",
            IKOptions(),
        ),
        ("paper 2R, constrained solver", paper, line, flat, "pinocchio", IKOptions()),
        ("paper 2R, analytic", paper, line, flat, "analytic", IKOptions()),
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--duration", type=float, default=10.0)
    args = parser.parse_args()
    t = np.arange(0.0, args.duration + 5e-4, 1e-3)
    print(f"{t.size} samples ({args.duration:g} s at 1 kHz), median of {args.repeat} runs")
    print(f"{'':52s} {'wall':>9s} {'CPU':>9s} {'CPU before':>11s}  (us/sample)")
    for label, robot, base, ee, ik, options in cases():
        walls, cpus = [], []
        for _ in range(args.repeat):
            t0, c0 = time.perf_counter(), time.process_time()
            ref = joint_reference(robot, t, base, ee, ik=ik, options=options)
            walls.append(time.perf_counter() - t0)
            cpus.append(time.process_time() - c0)
        fk = robot.frame_positions(robot.coords.configuration(ref.z))
        err = float(np.max(np.linalg.norm(fk - ref.ee.p, axis=1)))
        limit = np.asarray(robot.joint_limits.velocity)
        arm = robot.arm_v_index
        speed = float(np.max(np.max(np.abs(ref.zd[:, arm]), axis=0) / limit[arm]))
        before = next(v for k, v in BEFORE.items() if label.startswith(k))
        wall, cpu = (1e6 * statistics.median(x) / t.size for x in (walls, cpus))
        before = "-" if before is None else str(before)
        print(
            f"{label:52s} {wall:9.0f} {cpu:9.0f} {before:>11s}  FK {err:.1e} m, "
            f"rate <= {speed:.2f} x limit"
        )


if __name__ == "__main__":
    main()
