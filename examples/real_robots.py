"""TIAGo, a UR5 and a Panda on mobile bases: run their scenarios, write what smc-mm paper does."""

import argparse
import dataclasses
from pathlib import Path

from smc_mm.report import format_table, write_report
from smc_mm.runner import run_cases
from smc_mm.scenario import load_scenario

HERE = Path(__file__).resolve().parent
SCENARIOS = {
    "tiago": "tiago_arc.toml",  # base on an arc, gripper on a vertical circle
    "ur5": "ur5_figure_eight.toml",  # base on a line, tool on a tilted figure-eight
    "panda": "panda_tilted_circle.toml",  # base still, hand on a tilted circle, orientation held
}


def shortened(scenario, duration: float):
    """The scenario cut to ``duration`` seconds (0: as written), its metrics window inside it."""
    if duration <= 0:
        return scenario
    sim = dataclasses.replace(scenario.simulation, duration=duration)
    return dataclasses.replace(
        scenario, simulation=sim, transient=min(scenario.transient, duration / 2)
    )


def main() -> None:
    """Run the chosen robots' scenarios and write each one's report under --out."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", default="out/real_robots", help="output folder")
    parser.add_argument("--robot", choices=[*SCENARIOS, "all"], default="panda")
    parser.add_argument(
        "--duration", type=float, default=1.0, help="seconds simulated (0: the file's)"
    )
    parser.add_argument("--no-replay", action="store_true", help="skip the HTML replays")
    args = parser.parse_args()
    names = list(SCENARIOS) if args.robot == "all" else [args.robot]
    for name in names:
        # 1. Read the scenario: the robot by name (reduced to its controlled joints), the paths,
        #    the gains, the URDF limits.
        scenario = shortened(load_scenario(HERE / SCENARIOS[name]), args.duration)
        # 2. Inverse kinematics within the joint limits, then the closed loop.
        runs = run_cases(scenario)
        # 3. metrics.json, figures, result files and replays with the robot's meshes.
        records = write_report(Path(args.out) / name, scenario, runs, replay=not args.no_replay)
        print(f"{name}: {scenario.description}")
        print(format_table(records))


if __name__ == "__main__":
    main()
