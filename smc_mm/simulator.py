r"""Closed-loop simulation: a sampled controller with a zero-order hold, a plant on the manifold.

At each control instant :math:`t_k = k T_c` the controller reads the state and the reference
sample and commands :math:`\tau_k`; the plant then integrates over :math:`[t_k, t_{k+1})` with
:math:`\tau_k` held and clipped to the actuator envelope (see :mod:`smc_mm.integrators`).
The loop stops with :class:`~smc_mm.errors.SimulationDivergedError` naming the time as soon as
the state is non-finite, :math:`\|v\|` exceeds ``max_speed``, or a joint's speed exceeds
``velocity_limit_factor`` times its URDF velocity limit (naming the joint, its speed and limit).
Both checks run every 16 control steps; the first offending sample is then found in the record.

Optional robustness inputs (:mod:`smc_mm.robustness`): a matched disturbance torque added to
the actuators' output, and measurement noise on the state the controller reads.  Both are
sampled on the control grid before the loop starts and recorded in the result's metadata.
:func:`smc_mm.batch.simulate_batch` runs many cases of this same loop in lockstep.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ._validate import check_int, check_number, check_str
from .actuators import ActuatorLimits
from .controllers import Controller, LawController
from .engine import Lane, run
from .engine.outcome import Runaway, assemble, check_reference, run_metadata, torque_error
from .errors import ConfigError
from .integrators import INTEGRATORS
from .memory import available_memory, format_bytes, run_memory
from .result import SimulationResult
from .robot import RobotModel
from .robustness import Disturbance, MeasurementNoise
from .simulation_inputs import check_initial_state_inputs, check_simulate_inputs, check_state

if TYPE_CHECKING:
    from .reference import JointReference

__all__ = ["SimulationConfig", "check_passive_step", "engine_lane", "initial_state", "simulate"]


@dataclass(frozen=True)
class SimulationConfig:
    """Timing and integration of a run.

    Attributes:
        duration: Simulated time [s], > 0.
        control_rate: Controller rate 1/Tc [Hz], > 0 (default 1 kHz).
        integrator: ``"semi_implicit_euler"`` (default) or ``"rk4"``.
        substeps: Plant integration steps per control period, >= 1.
        max_speed: Runaway threshold on the norm of the velocity vector [SI], > 0.
        velocity_limit_factor: A run stops as diverged once a joint's speed exceeds this
            multiple of its URDF velocity limit [-], > 0 (``inf`` disables the check).
    """

    duration: float = 10.0
    control_rate: float = 1000.0
    integrator: str = "semi_implicit_euler"
    substeps: int = 1
    max_speed: float = 1.0e3
    velocity_limit_factor: float = 10.0

    def __post_init__(self) -> None:
        duration = check_number("duration", self.duration, unit="s")
        if not duration > 0:
            raise ConfigError(f"duration must be a positive number of seconds, got {duration!r}")
        rate = check_number("control_rate", self.control_rate, unit="Hz")
        if not rate > 0:
            raise ConfigError(f"control_rate must be > 0 Hz, got {rate!r}")
        check_str("integrator", self.integrator, tuple(INTEGRATORS))
        check_int("substeps", self.substeps, minimum=1)
        max_speed = check_number("max_speed", self.max_speed, allow_inf=True)
        if not max_speed > 0:
            raise ConfigError(f"max_speed must be > 0 (or inf), got {max_speed!r}")
        factor = check_number("velocity_limit_factor", self.velocity_limit_factor, allow_inf=True)
        if not factor > 0:
            raise ConfigError(f"velocity_limit_factor must be > 0 (or inf), got {factor!r}")
        object.__setattr__(self, "duration", duration)
        object.__setattr__(self, "control_rate", rate)
        object.__setattr__(self, "max_speed", max_speed)
        object.__setattr__(self, "velocity_limit_factor", factor)
        if self.n_steps < 1:
            raise ConfigError(
                f"duration {self.duration} s is shorter than one control period {self.dt} s"
            )

    def memory_estimate(self, nq: int, nv: int, runs: int = 1) -> int:
        """Estimated peak memory [bytes] of ``runs`` kept runs of a robot of sizes (nq, nv).

        See :mod:`smc_mm.memory` for the count of floats per sample and the measured factor.
        """
        return run_memory(self.n_steps + 1, nq, nv, runs)

    def check_memory(self, nq: int, nv: int, runs: int = 1, what: str = "") -> None:
        """Refuse at once a run that will not fit in the memory available now.

        Raises:
            ConfigError: the estimate exceeds the available memory (both are in the message).
        """
        need = self.memory_estimate(nq, nv, runs)
        avail = available_memory()
        if avail is None or need <= avail:
            return
        runs_text = f" x {runs} runs" if runs > 1 else ""
        raise ConfigError(
            f"{what}duration = {self.duration:g} s at {self.control_rate:g} Hz is "
            f"{self.n_steps + 1} samples{runs_text} and would run out of memory: it needs about "
            f"{format_bytes(need)}, {format_bytes(avail)} are available; shorten the duration "
            "or lower the control rate"
        )

    @property
    def dt(self) -> float:
        """Control period Tc [s]."""
        return 1.0 / self.control_rate

    @property
    def n_steps(self) -> int:
        """Number of control periods."""
        return int(round(self.duration * self.control_rate))

    def time_grid(self) -> np.ndarray:
        """Control instants t_k = k Tc, k = 0 .. n_steps [s]."""
        return np.arange(self.n_steps + 1) * self.dt


def initial_state(robot: RobotModel, reference: JointReference, z_offset=None, zd_offset=None):
    """(q0, v0) on the reference at t_0, shifted by offsets in tracked coordinates.

    On a diff-drive base the base rates follow from the wheel rates (v0 = S nu0, rolling
    without slip); offsets of the base rates are then ignored, those of the wheels act.

    Raises:
        ArgumentTypeError: robot or reference of the wrong type, a non-numeric offset.
        ConfigError: an offset that is not nv finite numbers.
    """
    z_offset, zd_offset = check_initial_state_inputs(robot, reference, z_offset, zd_offset)
    z0 = np.array(reference.z[0], dtype=float)
    zd0 = np.array(reference.zd[0], dtype=float)
    if z_offset is not None:
        z0 = z0 + np.asarray(z_offset, dtype=float)
    if zd_offset is not None:
        zd0 = zd0 + np.asarray(zd_offset, dtype=float)
    v0 = robot.coords.velocity(z0, zd0)
    if getattr(robot, "rolling", None) is not None:
        v0 = robot.rolling.velocity(v0[3:])
    return robot.coords.configuration(z0), v0


def simulate(
    plant: RobotModel,
    controller: Controller,
    reference: JointReference,
    actuators: ActuatorLimits | None = None,
    config: SimulationConfig | None = None,
    q0: np.ndarray | None = None,
    v0: np.ndarray | None = None,
    metadata: dict | None = None,
    disturbance: Disturbance | None = None,
    noise: MeasurementNoise | None = None,
) -> SimulationResult:
    """Run the closed loop and return every sampled signal.

    Args:
        plant: The true robot (may differ from ``controller.model``).
        controller: Any :class:`~smc_mm.controllers.Controller`.
        reference: Joint reference sampled on ``config.time_grid()``.
        actuators: Limits applied in the plant (default: unlimited).
        config: Timing and integrator (default: 10 s at 1 kHz, semi-implicit Euler).
        q0: Initial configuration (nq,) (default: on the reference at t = 0).
        v0: Initial Pinocchio velocity (nv,) (default: on the reference at t = 0).
        metadata: Extra plain data stored in the result (scenario, case label, ...).
        disturbance: Matched disturbance torque added to the actuators' output (default none).
        noise: Measurement noise on the (q, v) the controller reads (default none).

    Raises:
        ArgumentTypeError: an argument of the wrong type (see :mod:`smc_mm.simulation_inputs`).
        ConfigError: mismatched sizes or reference grid, a non-finite initial state or one off
            the manifold, a run too long for the available memory.
        SimulationDivergedError: non-finite or runaway state (names the time).
    """
    actuators, config, metadata = check_simulate_inputs(
        plant, controller, reference, actuators, config, q0, v0, metadata, disturbance, noise
    )
    nv = plant.nv
    if actuators is None:
        actuators = ActuatorLimits.unlimited(plant.coordinate_names)
    t = config.time_grid()
    n = len(t)
    check_reference(reference, t, nv, config)
    if q0 is None or v0 is None:
        q_init, v_init = initial_state(plant, reference)
        q0 = q_init if q0 is None else q0
        v0 = v_init if v0 is None else v0
    q, v = check_state(plant, q0, v0)
    if plant.rolling is not None:
        slip = plant.rolling.A @ v
        if not np.all(np.abs(slip) < 1e-9):
            raise ConfigError(
                "initial velocity v0 does not roll without slip: lateral, right and left wheel "
                f"slip {np.round(slip, 6).tolist()} m/s; build it as robot.rolling.velocity(nu)"
            )

    check_passive_step(plant, q, config)
    names = plant.coordinate_names
    D = None if disturbance is None else disturbance.sample(t, names)
    dQ, dV = (None, None) if noise is None else noise.sample(n, names)
    key = plant.variant
    lane = engine_lane(controller, key, q, v, dQ, dV, D)
    nominals = {key: controller.model}
    wall_start = time.perf_counter()
    out = run(plant, [lane], reference, actuators, config, {key: plant}, nominals)
    runaway = Runaway(plant, config)
    Q, V, TAU, S = out.lane(0)
    if 0 in out.stopped:
        k = out.stopped[0]
        runaway.raise_at(t[: k + 1], Q[: k + 1], V[: k + 1])
    error = torque_error(t, TAU)
    if error is not None:
        raise error
    meta = run_metadata(disturbance, noise, metadata)
    result = assemble(
        plant, controller.describe(), reference, actuators, config, t, Q, V, TAU, S,
        out.X[0], meta,
    )  # fmt: skip
    result.metadata["timing"] = {
        "loop_s": out.loop_s,
        "total_s": time.perf_counter() - wall_start,
        "steps": n,
    }
    return result


def check_passive_step(plant: RobotModel, q0, config: SimulationConfig) -> None:
    """Refuse passive dynamics too stiff for an explicit plant step (RK4).

    The semi-implicit Euler step integrates them linearly implicitly (unconditionally stable
    for this dissipative term; :mod:`smc_mm.engine.dynamics`), so only RK4 is checked.

    Raises:
        ConfigError: h lambda_max(M(q0)^-1 C) > 1 for the plant step h = Tc / substeps.
    """
    if config.integrator != "semi_implicit_euler" and not plant.passive.is_zero:
        plant.passive.check_step(plant.mass_matrix(q0), config.dt, config.substeps)


def engine_lane(controller, nominal_key, q0, v0, dq=None, dv=None, d=None) -> Lane:
    """The engine's :class:`~smc_mm.engine.Lane` for a controller: its law, or its compute()."""
    if isinstance(controller, LawController):
        return Lane(controller.law, controller.params, None, nominal_key, nominal_key, q0, v0,
                    dq, dv, d)  # fmt: skip
    return Lane(None, None, controller.compute, nominal_key, nominal_key, q0, v0, dq, dv, d)
