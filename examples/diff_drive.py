"""The paper robot on its two wheels: a circle-arc base path, SMC in reduced coordinates, replay."""

import argparse
from pathlib import Path

import numpy as np

from smc_mm import (
    PAPER_ARM_LIMITS,
    ActuatorLimits,
    CirclePath,
    RobotModel,
    SimulationConfig,
    SlidingModeController,
    SmcGains,
    compute_metrics,
    initial_state,
    joint_reference,
    simulate,
)
from smc_mm.plotting import plot_case, save_figures
from smc_mm.resources import packaged_urdf
from smc_mm.trajectories import ArcPath
from smc_mm.viewer import write_html_replay

parser = argparse.ArgumentParser(description=__doc__)
parser.add_argument("--out", type=Path, default=Path("out") / "diff_drive", help="output folder")
args = parser.parse_args()

# 1. The paper robot with continuous wheels; radius and half-track are read from the URDF.
robot = RobotModel(packaged_urdf("mm2link_diffdrive.urdf"), base="diff_drive")
print("wheels:", robot.rolling.describe(), "coordinates:", ", ".join(robot.coordinate_names))

# 2. The axle midpoint drives a 1 m circle arc at 0.15 m/s; the ee draws the paper's circle.
config = SimulationConfig(duration=6.0)
base_path = ArcPath(center=(0.0, 1.0), radius=1.0, speed=0.15)
ee_path = CirclePath(center=(0.85, 0.0, 0.3), radius=0.15, period=5.0)
reference = joint_reference(robot, config.time_grid(), base_path, ee_path)

# 3. SMC: arctan switching; Kanayama's law gives the wheels their rate references in the loop.
controller = SlidingModeController(robot, SmcGains(lam=50, k=10, boundary=0.05))
limits = ActuatorLimits.from_mapping(
    robot.coordinate_names, dict(zip(robot.arm_joint_names, PAPER_ARM_LIMITS))
)

# 4. Start +0.1 rad off on both arm joints, simulate.
offset = np.zeros(robot.nv)
offset[robot.arm_v_index] = 0.1
q0, v0 = initial_state(robot, reference, z_offset=offset)
result = simulate(robot, controller, reference, limits, config, q0, v0)

# 5. Errors like the holonomic runs', the no-slip check, figures, result and HTML replay.
m = compute_metrics(result, transient=1.0)
err = dict(zip(m.coordinate_names, m.coordinate_max_error))
print(
    f"ee RMS {1e3 * m.ee_rms_error_m:.4f} mm; max base error x {err['base_x']:.2e} m, "
    f"y {err['base_y']:.2e} m, yaw {err['base_yaw']:.2e} rad"
)
print(f"max lateral axle velocity {np.abs(robot.rolling.lateral_velocity(result.v)).max():.1e} m/s")
save_figures(plot_case(result, title="(diff drive, arc)"), args.out)
result.save(args.out / "result.npz")
write_html_replay(result, args.out / "replay.html")
print(f"wrote {args.out}")
