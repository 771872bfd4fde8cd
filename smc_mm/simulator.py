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

import math
import time
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ._validate import check_int, check_number, check_str
from .actuators import ActuatorLimits
from .controllers import Controller
from .errors import ConfigError, SimulationDivergedError
from .integrators import INTEGRATORS, PlantStepper, semi_implicit_euler
from .memory import available_memory, format_bytes, run_memory
from .result import SimulationResult
from .robot import RobotModel
from .robustness import Disturbance, MeasurementNoise
from .rolling_plant import RollingPlantStepper
from .simulation_inputs import check_initial_state_inputs, check_simulate_inputs, check_state

if TYPE_CHECKING:
    from .reference import JointReference

__all__ = ["SimulationConfig", "initial_state", "simulate"]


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
    _check_reference(reference, t, nv, config)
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

    stepper = plant_stepper(plant, actuators, config)
    names = plant.coordinate_names
    D = None if disturbance is None else disturbance.sample(t, names)
    dQ, dV = (None, None) if noise is None else noise.sample(n, names)
    # q and v are fresh arrays every step (integrate and `v + a` allocate), so the loop
    # keeps references and stacks them once at the end; tau may be Pinocchio's reused buffer.
    Qs: list[np.ndarray] = []
    Vs: list[np.ndarray] = []
    TAU = np.empty((n, nv))
    # References as lists of float rows: the controllers' per-step arithmetic runs on floats.
    rows = getattr(reference, "rows", None)
    if rows is None:
        rows = tuple(
            np.asarray(a, dtype=float).tolist() for a in (reference.z, reference.zd, reference.zdd)
        )
    zr, zdr, zddr = rows
    h = config.dt
    vmax2 = config.max_speed**2
    runaway = _Runaway(plant, config)
    cap, capped = runaway.cap, runaway.capped
    absolute, less = np.abs, np.less
    compute = controller.compute
    integrate = stepper.integrate
    acceleration = stepper.acceleration
    fast = config.integrator == "semi_implicit_euler" and config.substeps == 1
    noisy = dQ is not None or dV is not None
    step = stepper.step
    substeps = config.substeps
    last = n - 1
    q_append, v_append = Qs.append, Vs.append
    wall_start = time.perf_counter()
    for k in range(n):
        q_append(q)
        v_append(v)
        if not k & 15:  # cheap runaway check every 16 steps; the exact time is found below
            vv = v.dot(v)
            if not vv < vmax2 or (capped and not less(absolute(v), cap).all()):
                runaway.raise_at(t, np.array(Qs), np.array(Vs))
        if noisy:  # the controller reads q (+) dq, v + dv
            qm = q if dQ is None else integrate(q, dQ[k])
            vm = v if dV is None else v + dV[k]
            tau = compute(qm, vm, zr[k], zdr[k], zddr[k])
        else:
            tau = compute(q, v, zr[k], zdr[k], zddr[k])
        TAU[k] = tau
        if k == last:
            break
        d = None if D is None else D[k]
        if fast:
            q, v = semi_implicit_euler(q, v, acceleration(q, v, tau, d), h, integrate)
        else:
            q, v = step(q, v, tau, h, substeps, d)
    Q = np.array(Qs)
    V = np.array(Vs)
    vv = V[-1].dot(V[-1])
    if not vv < vmax2 or (capped and not less(absolute(V[-1]), cap).all()):
        runaway.raise_at(t, Q, V)
    error = _torque_error(t, TAU)
    if error is not None:
        raise error
    loop_s = time.perf_counter() - wall_start
    meta = _run_metadata(disturbance, noise, metadata)
    result = _assemble(plant, controller, reference, actuators, config, t, Q, V, TAU, meta)
    result.metadata["timing"] = {
        "loop_s": loop_s,
        "total_s": time.perf_counter() - wall_start,
        "steps": n,
    }
    return result


def plant_stepper(plant: RobotModel, actuators: ActuatorLimits, config: SimulationConfig):
    """The object that steps this plant over one control period (see :mod:`smc_mm.integrators`).

    ``simulate`` and the per-lane path of :func:`smc_mm.batch.simulate_batch` both build it here.
    """
    cm = plant.coords
    if getattr(plant, "rolling", None) is not None:  # diff-drive base: the reduced dynamics
        return RollingPlantStepper(
            plant.model, plant.rolling, actuators.stall, actuators.slope, config.integrator
        )
    return PlantStepper(
        plant.model,
        actuators.stall,
        actuators.slope,
        config.integrator,
        None if cm.planar is None else cm.planar[1],
    )


def _check_reference(reference, t, nv, config) -> None:
    """ConfigError unless the reference is sampled on the control grid t with width nv."""
    n = len(t)
    if reference.z.shape != (n, nv) or not np.allclose(reference.t, t, atol=1e-9):
        raise ConfigError(
            f"reference has {len(reference.t)} samples of width {reference.z.shape[1:]} ; "
            f"the control grid needs {n} samples of width ({nv},) at {config.control_rate} Hz"
        )


class _Runaway:
    """The runaway thresholds of a run: max_speed on |v|, a multiple of each URDF speed limit."""

    def __init__(self, plant: RobotModel, config: SimulationConfig) -> None:
        self.max_speed = config.max_speed
        self.factor = config.velocity_limit_factor
        self.names = plant.coordinate_names
        self.limit = np.asarray(plant.joint_limits.velocity, dtype=float)
        with np.errstate(invalid="ignore"):
            self.cap = self.factor * self.limit  # inf where the URDF gives no speed limit
        self.capped = bool(np.any(np.isfinite(self.cap)))

    def raise_at(self, t, Q, V):
        """Raise at the first recorded sample whose state is non-finite or too fast."""
        finite = np.all(np.isfinite(Q), axis=1) & np.all(np.isfinite(V), axis=1)
        with np.errstate(invalid="ignore", over="ignore"):
            speed2 = np.einsum("ij,ij->i", V, V)
            over = np.abs(V) >= self.cap
        bad = ~finite | ~(speed2 < self.max_speed**2) | np.any(over, axis=1)
        k = int(np.argmax(bad))
        where = f"simulation diverged at t = {t[k]:.4f} s"
        if not finite[k]:
            raise SimulationDivergedError(f"{where}: state is not finite")
        if over[k].any():
            i = int(np.argmax(np.abs(V[k]) / self.cap))
            raise SimulationDivergedError(
                f"{where}: {self.names[i]} speed {abs(V[k, i]):.3g} exceeds "
                f"{self.factor:g} x its URDF velocity limit {self.limit[i]:g} "
                f"(velocity_limit_factor)"
            )
        vk = np.abs(V[k])
        peak = float(vk.max())
        speed = peak * math.sqrt(float(np.sum((vk / peak) ** 2)))  # |v| without overflow
        if math.isinf(self.max_speed):  # then only an overflow of |v|^2 stops the run
            raise SimulationDivergedError(
                f"{where}: |v| = {speed:.3g} is too large to integrate (|v|^2 overflows "
                f"float64; max_speed = inf)"
            )
        raise SimulationDivergedError(
            f"{where}: |v| = {speed:.3g} exceeds max_speed = {self.max_speed:g}"
        )


def describe_plant(plant: RobotModel, actuators: ActuatorLimits) -> dict:
    """The plant-side descriptions a result's metadata holds."""
    return {
        "robot": plant.describe(),
        "actuators": actuators.describe(),
        "joint_limits": plant.joint_limits.describe(),
    }


def _torque_error(t, TAU) -> SimulationDivergedError | None:
    """The error for the first control instant whose commanded torque is not finite, if any."""
    finite = np.all(np.isfinite(TAU), axis=1)
    if finite.all():
        return None
    bad = int(np.argmax(~finite))
    return SimulationDivergedError(f"controller returned a non-finite torque at t = {t[bad]:.4f} s")


def _run_metadata(disturbance, noise, metadata) -> dict:
    """A run's robustness inputs (described) followed by the caller's metadata."""
    return {
        "disturbance": None if disturbance is None else disturbance.describe(),
        "noise": None if noise is None else noise.describe(),
        **(metadata or {}),
    }


def _assemble(
    plant, controller, reference, actuators, config, t, Q, V, TAU, metadata, described=None
):
    """The SimulationResult of a run.

    ``described`` may hold the plant-side descriptions (:func:`describe_plant`) already
    computed: a batch shares them between its cases.
    """
    cm = plant.coords
    z = cm.coordinates(Q)
    zd = cm.rates(Q, V)
    limit = actuators.envelope(V)
    applied = actuators.apply(TAU, V)
    e = cm.error(z, reference.z)
    s = controller.sliding_variables(e, zd - reference.zd)
    nb = plant.base.nv
    base_pose = np.zeros((len(t), 3))
    if nb:
        base_pose[:] = z[:, :3]
    shared = described if described is not None else describe_plant(plant, actuators)
    meta = {
        "robot": shared["robot"],
        "controller": controller.describe(),
        "actuators": shared["actuators"],
        "joint_limits": shared["joint_limits"],
        "simulation": asdict(config),
        "angular": cm.angular.tolist(),
        "versions": {"pinocchio": pin.__version__, "numpy": np.__version__},
    }
    meta.update(metadata or {})
    return SimulationResult(
        t=t,
        q=Q,
        v=V,
        z=z,
        zd=zd,
        z_ref=np.asarray(reference.z),
        zd_ref=np.asarray(reference.zd),
        zdd_ref=np.asarray(reference.zdd),
        tau_cmd=TAU,
        tau_applied=applied,
        tau_limit=limit,
        s=s,
        ee_pos=plant.frame_positions(Q),
        ee_ref=np.asarray(reference.ee.p),
        base_pose=base_pose,
        base_ref=np.asarray(reference.base.p),
        coordinate_names=plant.coordinate_names,
        # the joints driven by actuators: the arm, and a diff-drive base's wheels (so their
        # torques, angles and limits appear in the figures and metrics like the arm's)
        arm_index=plant.actuated_v_index if plant.rolling is not None else plant.arm_v_index,
        metadata=meta,
    )
