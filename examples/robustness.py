"""Model mismatch: SMC versus computed torque on a plant heavier than the controller's model."""

import argparse
import dataclasses
from pathlib import Path

from smc_mm import ModelVariant, PDGains, SmcGains, compute_metrics, load_scenario
from smc_mm.paper import paper_scenario_path
from smc_mm.plotting import plot_summary, save_figures
from smc_mm.runner import run_cases
from smc_mm.scenario import CaseSpec, ControllerSpec

parser = argparse.ArgumentParser(description=__doc__)
parser.add_argument(
    "--out", type=Path, default=Path("out") / "robustness", help="folder for the summary figure"
)
args = parser.parse_args()

# 1. The paper's scenario, 5 s, and two controllers on the nominal (URDF) model: the paper's
#    SMC (lambda=50, k=10) and computed torque (CT), critically damped at 10 rad/s.
paper = load_scenario(paper_scenario_path())
cases = (
    CaseSpec("SMC", ControllerSpec("smc", SmcGains(lam=50.0, k=10.0))),
    CaseSpec("CT", ControllerSpec("computed_torque", PDGains.critically_damped(10.0))),
)
five_s = dataclasses.replace(paper.simulation, duration=5.0)
base = dataclasses.replace(paper, simulation=five_s, cases=cases)

# 2. The true plant: link masses and inertias +20 %, a 0.5 kg payload at the end effector.
heavy = ModelVariant(mass_scale=1.2, payload_mass=0.5)

# 3. Run both controllers on the exact plant and on the heavy one (the nominal model stays).
rows, records, results = [], [], []
for plant_name, plant in (("exact", ModelVariant()), ("heavy", heavy)):
    for case, result in run_cases(dataclasses.replace(base, plant=plant)):
        m = compute_metrics(result, base.transient)
        label = f"{case.label}, {plant_name}"
        rows.append((label, m))
        records.append({"label": label, **m.to_dict()})
        results.append(result)

# 4. Print the comparison: tracking error after the transient, and how close the torques came
#    to the limits.
print(f"{'case':<12} {'ee RMS [mm]':>12} {'ee max [mm]':>12} {'min margin':>11}")
for label, m in rows:
    print(
        f"{label:<12} {1e3 * m.ee_rms_error_m:>12.4f} {1e3 * m.ee_max_error_m:>12.4f} "
        f"{min(m.saturation_margin):>11.3f}"
    )

# 5. One summary figure of the four runs.
paths = save_figures({"robustness": plot_summary(records, results)}, args.out)
print(f"wrote {paths[0]}")
