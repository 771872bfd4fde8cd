"""Every law of the family runs on the paper robot, TIAGo on its wheels and a mounted UR5.

Short runs (0.2 s) from the examples' scenarios: each law's case gives the very bits alone
(``simulate`` through the scenario runner) and inside a batch of all the laws
(``simulate_batch``), its controller state is stored per coordinate under the law's names, and
the run stays finite.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from smc_mm.batch import simulate_batch
from smc_mm.laws import LAWS
from smc_mm.runner import prepare, run_case
from smc_mm.scenario import CaseSpec, ControllerSpec, load_scenario
from smc_mm.sweep.cases import SweepCase, batch_case

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
FAMILY = ("integral_smc", "terminal_smc", "super_twisting", "adaptive_smc", "fuzzy_smc")
FIELDS = ("q", "v", "tau_cmd", "tau_applied", "s")


@pytest.fixture(scope="module", params=["fast_circle", "tiago_diffdrive_arc", "ur5_figure_eight"])
def scenario(request):
    sc = load_scenario(EXAMPLES / f"{request.param}.toml")
    sim = dataclasses.replace(sc.simulation, duration=0.2)
    return dataclasses.replace(sc, simulation=sim, cases=(), sweep=None)


def test_each_law_runs_and_batch_equals_single_bit_for_bit(scenario):
    """simulate == simulate_batch (np.array_equal) for every law, state arrays included."""
    p = prepare(scenario)
    names = p.plant.coordinate_names
    specs = {law: ControllerSpec(law, LAWS[law].gains_type()) for law in FAMILY}
    cases = [
        batch_case(scenario.with_controller(s), SweepCase(0, {}), names) for s in specs.values()
    ]
    batch = simulate_batch(p.plant, p.reference, p.actuators, scenario.simulation, cases)
    for (law, spec), b in zip(specs.items(), batch):
        assert not isinstance(b, Exception), (law, b)
        single = run_case(scenario, CaseSpec(law, spec), p)
        for f in FIELDS:
            assert np.array_equal(getattr(single, f), getattr(b, f), equal_nan=True), (law, f)
        assert sorted(single.controller_state) == sorted(LAWS[law].state_names)
        for name, x in single.controller_state.items():
            assert x.shape == single.v.shape, (law, name)
            assert np.array_equal(x, b.controller_state[name]), (law, name)
            assert np.all(np.isfinite(x))
        if single.controller_state:  # the state evolves (a fuzzy corner rule may never fire)
            assert max(np.ptp(x, axis=0).max() for x in single.controller_state.values()) > 0
        assert np.all(np.isfinite(single.q)) and np.all(np.isfinite(single.tau_cmd))
