"""Build a scenario in code: robot, paths, SMC gains and limits, then simulate, plot and save."""

import argparse
import math
from pathlib import Path

from smc_mm import (
    PAPER_ARM_LIMITS,
    ActuatorLimits,
    CirclePath,
    RobotModel,
    SimulationConfig,
    SlidingModeController,
    SmcGains,
    StraightLinePath,
    compute_metrics,
    initial_state,
    joint_reference,
    simulate,
)
from smc_mm.plotting import plot_case, save_figures

parser = argparse.ArgumentParser(description=__doc__)
parser.add_argument(
    "--out",
    type=Path,
    default=Path("out") / "custom_scenario",
    help="output folder (result.npz and the figures)",
)
args = parser.parse_args()

# 1. The paper's robot (the URDF shipped with smc_mm) on a planar base.
robot = RobotModel(base="planar", ee_frame="ee")
print("tracked coordinates:", ", ".join(robot.coordinate_names))

# 2. Paths: the base drives diagonally (heading 30 deg) after a 0.5 s ramp; the end effector
#    draws a 0.12 m circle every 3 s, 0.55 m ahead of joint 1, riding on the base.
config = SimulationConfig(duration=4.0, control_rate=1000.0)
base_path = StraightLinePath(start=(0.0, 0.0), heading=math.radians(30), speed=0.15, ramp_time=0.5)
ee_path = CirclePath(center=(0.8, 0.0, 0.3), radius=0.12, period=3.0)
reference = joint_reference(robot, config.time_grid(), base_path, ee_path, elbow="up")

# 3. SMC with one (lambda, k, Phi) per coordinate (x, y, yaw, joint_1, joint_2) and tanh
#    switching; the arm joints get the paper's torque-speed envelopes (Eq. 23).
gains = SmcGains(lam=(20, 20, 20, 40, 40), k=(5, 5, 5, 15, 15), boundary=0.05, switching="tanh")
controller = SlidingModeController(robot, gains)
limits = ActuatorLimits.from_mapping(
    robot.coordinate_names, dict(zip(("joint_1", "joint_2"), PAPER_ARM_LIMITS))
)

# 4. Start 0.05 rad off on joint 2 and simulate.
q0, v0 = initial_state(robot, reference, z_offset=[0, 0, 0, 0, 0.05])
result = simulate(robot, controller, reference, limits, config, q0, v0)

# 5. Metrics after a 1 s transient, the four per-case figures and the result file
#    (`smc-mm replay OUT/result.npz` plays it back).
m = compute_metrics(result, transient=1.0)
print(f"ee RMS error {1e3 * m.ee_rms_error_m:.4f} mm, saturation margin {m.saturation_margin}")
save_figures(plot_case(result, title="(custom scenario)"), args.out)
result.save(args.out / "result.npz")
print(f"wrote {args.out}")
