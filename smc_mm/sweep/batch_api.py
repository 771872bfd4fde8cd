"""The batched engine a sweep calls: ``simulate_batch`` and ``BatchCase``.

The batched lockstep engine (issue 9 item 1) has the agreed interface
``simulate_batch(robot, reference, actuators, config, cases)`` -> one
:class:`~smc_mm.result.SimulationResult` or :class:`~smc_mm.errors.SimulationDivergedError`
per case.  Until it is in the package, this module provides a stand-in with the same
signature that runs each case through :func:`~smc_mm.simulator.simulate`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..actuators import ActuatorLimits
from ..controllers import ComputedTorqueController, PDGains, SlidingModeController, SmcGains
from ..errors import SimulationDivergedError
from ..reference import JointReference
from ..robot import ModelVariant, RobotModel
from ..simulator import SimulationConfig, initial_state, simulate

__all__ = ["BatchCase", "simulate_batch"]


@dataclass(frozen=True)
class BatchCase:
    """One case of a batch: control law and gains, plant and nominal variants, offsets."""

    law: str = "smc"
    gains: SmcGains | PDGains = field(default_factory=SmcGains)
    plant: ModelVariant = field(default_factory=ModelVariant)
    nominal: ModelVariant = field(default_factory=ModelVariant)
    z_offset: Any = None
    zd_offset: Any = None
    disturbance: Any = None
    noise: Any = None
    label: str = ""


def simulate_batch(
    robot: RobotModel,
    reference: JointReference,
    actuators: ActuatorLimits,
    config: SimulationConfig,
    cases,
    *,
    models: dict | None = None,
):
    """Run each case (stand-in for the lockstep engine; same results as ``simulate``).

    Args:
        robot: The robot (its URDF, base and frame; the variant comes from each case).
        reference: Joint reference on ``config.time_grid()``.
        actuators: Actuator limits of the plant.
        config: Timing and integrator.
        cases: :class:`BatchCase` sequence.
        models: Optional cache of models by variant, reused across calls.

    Returns:
        Per case, its ``SimulationResult`` or the ``SimulationDivergedError`` that stopped it.
    """
    models = {} if models is None else models

    def model(variant: ModelVariant) -> RobotModel:
        key = repr(variant)
        if key not in models:
            models[key] = robot.with_variant(variant)
        return models[key]

    out = []
    for case in cases:
        plant, nominal = model(case.plant), model(case.nominal)
        q0, v0 = initial_state(
            plant,
            reference,
            None if case.z_offset is None else np.asarray(case.z_offset, float),
            None if case.zd_offset is None else np.asarray(case.zd_offset, float),
        )
        law = SlidingModeController if case.law == "smc" else ComputedTorqueController
        try:
            out.append(
                simulate(plant, law(nominal, case.gains), reference, actuators, config, q0, v0)
            )
        except SimulationDivergedError as exc:
            out.append(exc)
    return out
