"""Argument checks of :func:`~smc_mm.simulator.simulate` and its `initial_state`.

They run before anything is allocated or integrated, so a wrong type, a wrong shape, a
non-finite entry or a configuration off the manifold is reported as one of the package's own
errors naming the argument, never as a Boost ``ArgumentError`` with a C++ signature, a numpy
broadcasting error or a "diverged at t = 0.013 s" much later.
"""

from __future__ import annotations

import numpy as np

from ._validate import check_instance, check_vector
from .actuators import ActuatorLimits
from .controllers import Controller
from .errors import ArgumentTypeError, ConfigError
from .reference import JointReference
from .robot import RobotModel
from .robustness import Disturbance, MeasurementNoise

__all__ = [
    "UNIT_TOLERANCE",
    "check_initial_state_inputs",
    "check_on_manifold",
    "check_simulate_inputs",
    "check_state",
]

UNIT_TOLERANCE = 1e-9
"""How far from 1 the norm of a (cos, sin) pair of a configuration may be."""


def check_on_manifold(name: str, q: np.ndarray, robot: RobotModel) -> None:
    """Refuse a configuration whose (cos, sin) pairs (planar yaw, continuous joints) are not unit.

    Raises:
        ConfigError: names the pair, its value and its norm.
    """
    cm = robot.coords
    for ic, is_ in zip(cm.cos_idx.tolist(), cm.sin_idx.tolist()):
        c, s = float(q[ic]), float(q[is_])
        norm = float(np.hypot(c, s))
        if not abs(norm - 1.0) <= UNIT_TOLERANCE:
            raise ConfigError(
                f"{name}[{ic}], {name}[{is_}] = ({c:g}, {s:g}) is a (cos, sin) pair of norm "
                f"{norm:.6g}; it must have norm 1 within {UNIT_TOLERANCE:g} (an angle a gives "
                "(cos a, sin a))"
            )


def check_state(robot: RobotModel, q0, v0) -> tuple[np.ndarray, np.ndarray]:
    """(q0, v0) as fresh float arrays of shapes (nq,) and (nv,), finite and on the manifold."""
    q = check_vector("q0", q0, robot.nq, what="nq")
    v = check_vector("v0", v0, robot.nv, what="nv")
    check_on_manifold("q0", q, robot)
    return q, v


def check_initial_state_inputs(robot, reference, z_offset, zd_offset):
    """Arguments of ``initial_state``: (z_offset, zd_offset) as arrays of nv floats or None."""
    check_instance("robot", robot, RobotModel)
    check_instance("reference", reference, JointReference)
    nv = robot.nv
    if reference.z.shape[1:] != (nv,):
        raise ConfigError(
            f"reference has {reference.z.shape[1:]} coordinates per sample, the robot has {nv}"
        )
    names = ", ".join(robot.coordinate_names)
    out = []
    for label, x in (("z_offset", z_offset), ("zd_offset", zd_offset)):
        out.append(None if x is None else check_vector(label, x, nv, what=f"one per {names}"))
    return tuple(out)


def check_simulate_inputs(
    plant, controller, reference, actuators, config, q0, v0, metadata, disturbance=None, noise=None
):
    """Check and default the arguments of ``simulate``; returns (actuators, config, metadata).

    ``q0`` and ``v0`` are checked by :func:`check_state` once their defaults are known.

    Raises:
        ArgumentTypeError: an argument of the wrong type (names it and what was expected).
        ConfigError: sizes that do not match between plant, controller, actuators, reference.
    """
    from .simulator import SimulationConfig

    check_instance("plant", plant, RobotModel)
    check_instance(
        "controller", controller, Controller, "a Controller (e.g. SlidingModeController)"
    )
    check_instance("reference", reference, JointReference, "a JointReference (joint_reference())")
    if actuators is not None:
        check_instance("actuators", actuators, ActuatorLimits)
    config = config if config is not None else SimulationConfig()
    check_instance("config", config, SimulationConfig)
    if disturbance is not None:
        check_instance("disturbance", disturbance, Disturbance, "a Disturbance or None")
    if noise is not None:
        check_instance("noise", noise, MeasurementNoise, "a MeasurementNoise or None")
    if metadata is not None and not isinstance(metadata, dict):
        raise ArgumentTypeError(f"metadata must be a dict or None, got {type(metadata).__name__}")
    if controller.model.nq != plant.nq or controller.model.nv != plant.nv:
        raise ConfigError(
            f"controller model has nq={controller.model.nq}, nv={controller.model.nv}; "
            f"the plant has nq={plant.nq}, nv={plant.nv}"
        )
    if actuators is not None and len(actuators.limits) != plant.nv:
        raise ConfigError(
            f"{len(actuators.limits)} actuator limits for nv={plant.nv} coordinates "
            f"({', '.join(plant.coordinate_names)})"
        )
    config.check_memory(plant.nq, plant.nv)
    return actuators, config, metadata
