"""From a scenario to simulation results: build the models, the reference and the controller."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .actuators import ActuatorLimits
from .batch import BatchCase
from .controllers import Controller
from .errors import ConfigError
from .reference import JointReference, joint_reference
from .result import SimulationResult
from .robot import RobotModel
from .scenario import CaseSpec, ControllerSpec, Scenario
from .scenario.by_name import resolve_by_name
from .scenario.plant import resolve_actuators
from .simulator import initial_state, simulate

__all__ = ["Prepared", "make_controller", "prepare", "run_case", "run_cases"]


@dataclass(frozen=True)
class Prepared:
    """Everything a scenario's runs share: plant, nominal model, reference, limits, start."""

    plant: RobotModel
    nominal: RobotModel
    reference: JointReference
    actuators: ActuatorLimits
    q0: np.ndarray
    v0: np.ndarray


def _by_name(names, values, what: str) -> np.ndarray:
    """Offsets by name (``default`` for the rest, else 0) or a positional list of len(names)."""
    arr = np.array(resolve_by_name(values, names, 0.0, what), dtype=float, ndmin=1)
    if arr.shape != (len(names),):
        raise ConfigError(
            f"{what} must have {len(names)} numbers (coordinates: {', '.join(names)}), "
            f"got {len(arr)}"
        )
    return arr


def prepare(scenario: Scenario, reference: JointReference | None = None) -> Prepared:
    """Build the models and the reference of a scenario (all validation happens here).

    Args:
        scenario: The scenario.
        reference: Its reference when already computed (a sweep computes it once and ships it
            to every worker); ``None``: solve the inverse kinematics here.

    Raises:
        UrdfError, FrameError, ConfigError, UnreachableError: see the called constructors.
    """
    plant = scenario.robot_spec().model(scenario.plant)
    nominal = plant.with_variant(scenario.nominal)
    runs = len(scenario.case_list())  # every case's result is kept until the report is written
    scenario.simulation.check_memory(
        plant.nq, plant.nv, runs, what=f"{scenario.source}: simulation."
    )
    t = scenario.simulation.time_grid()
    if reference is None:
        reference = joint_reference(
            plant,
            t,
            scenario.base_path,
            scenario.ee_path,
            ik=scenario.ik,
            elbow=scenario.elbow,
            options=scenario.ik_options,
        )
    elif reference.z.shape != (len(t), plant.nv) or not np.array_equal(reference.t, t):
        raise ConfigError(
            f"{scenario.source}: the shipped reference has {reference.z.shape} samples, the "
            f"scenario's grid needs ({len(t)}, {plant.nv})"
        )
    actuators = resolve_actuators(plant, scenario.actuators, scenario.source)
    names = plant.coordinate_names
    q0, v0 = initial_state(
        plant,
        reference,
        _by_name(names, scenario.initial_offset, "initial.offset"),
        _by_name(names, scenario.initial_rate_offset, "initial.rate_offset"),
    )
    for spec in (scenario.disturbance, scenario.noise):
        if spec is not None:
            spec.check_names(names)
    return Prepared(plant, nominal, reference, actuators, q0, v0)


def make_controller(spec: ControllerSpec, nominal: RobotModel) -> Controller:
    """The controller of a spec, on the nominal model (gains by name resolved on its names)."""
    spec = spec.resolved(nominal.coordinate_names)
    return BatchCase(spec.law, spec.gains).controller(nominal)


def run_case(
    scenario: Scenario, case: CaseSpec, prepared: Prepared | None = None
) -> SimulationResult:
    """Simulate one case of a scenario."""
    p = prepared if prepared is not None else prepare(scenario)
    controller = make_controller(case.controller, p.nominal)
    meta = {
        "scenario": scenario.describe(),
        "case": {"label": case.label, **case.controller.describe()},
    }
    return simulate(
        p.plant,
        controller,
        p.reference,
        p.actuators,
        scenario.simulation,
        p.q0,
        p.v0,
        meta,
        disturbance=scenario.disturbance,
        noise=scenario.noise,
    )


def run_cases(scenario: Scenario, progress=None) -> list[tuple[CaseSpec, SimulationResult]]:
    """Simulate every case; controllers are all built (and validated) before the first run."""
    p = prepare(scenario)
    cases = scenario.case_list()
    for case in cases:
        make_controller(case.controller, p.nominal)
    out = []
    for i, case in enumerate(cases):
        if progress is not None:
            progress(i, len(cases), case)
        out.append((case, run_case(scenario, case, p)))
    return out
