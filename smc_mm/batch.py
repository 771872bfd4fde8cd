r"""Batched lockstep simulation: N cases of one robot stepped together.

:func:`simulate_batch` runs the loop of :func:`smc_mm.simulator.simulate` for many cases at once:
the same sampled controller with a zero-order hold, the same plant, the same integrator
(:mod:`smc_mm.integrators`' schemes, called on (N, nv) arrays), the same robustness inputs.
Cases may differ in their law and gains (sliding mode with any switching function, computed
torque), initial offsets, plant and nominal model variants (mass scale, payload), disturbance
and measurement noise; they share the robot, the reference, the actuator limits and the timing.

Per control step: the measured states of all lanes go through the vectorised law
(:mod:`smc_mm.batch_lanes`), the nominal RNEA and the plant's ABA run as Pinocchio's batched
calls per model variant, and :class:`~smc_mm.robot.batch_manifold.BatchIntegrator` moves every
configuration on the manifold.  A case whose state turns non-finite, exceeds ``max_speed`` or
runs a joint past ``velocity_limit_factor`` times its URDF speed limit is dropped from the
lockstep at that sample (with the error ``simulate`` raises for it); the others go on.

Agreement with :func:`~smc_mm.simulator.simulate`: the float operations of a case are those of
the single run in the same order, except that numpy's ``arctan``/``arctan2``/``sin``/``cos``
may round differently from ``math``'s and the batched ABA runs in Pinocchio's WORLD
convention; how the last bits differ depends on the machine.  Smooth (unsaturated) cases
contract and agree to about 1e-13; saturated, chattering cases amplify the difference (the
paper's (50, 100) case 1.7e-8 in v, its chaotic (100, 100) case 1e-2 in q over 10 s on one
machine) and agree only in their statistics (chattering index, ee RMS), see the README.  No
operation mixes cases, so a case re-run alone (N = 1) reproduces its batched result bit for bit.
"""

from __future__ import annotations

import copy
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .actuators import ActuatorLimits
from .batch_lanes import Lanes, ScalarLanes
from .controllers import ComputedTorqueController, PDGains, SlidingModeController, SmcGains
from .errors import ConfigError, SimulationDivergedError
from .integrators import advance, semi_implicit_euler
from .robot import ModelVariant, RobotModel
from .robot.batch_manifold import BatchIntegrator
from .robustness import Disturbance, MeasurementNoise
from .simulator import (
    SimulationConfig,
    _assemble,
    _check_reference,
    _run_metadata,
    _Runaway,
    _torque_error,
    describe_plant,
    initial_state,
    plant_stepper,
)

if TYPE_CHECKING:
    from .reference import JointReference

__all__ = ["BATCH_LAWS", "BatchCase", "simulate_batch"]

BATCH_LAWS = ("computed_torque", "smc")


def _offset(name: str, value) -> tuple[float, ...] | None:
    if value is None:
        return None
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    if arr.ndim != 1 or not np.all(np.isfinite(arr)):
        raise ConfigError(f"{name} must be a list of finite numbers, got {value!r}")
    return tuple(arr.tolist())


@dataclass(frozen=True)
class BatchCase:
    """One case of a batch.

    Attributes:
        law: ``"smc"`` or ``"computed_torque"``.
        gains: :class:`~smc_mm.controllers.SmcGains` (smc) or
            :class:`~smc_mm.controllers.PDGains` (computed_torque); default: the law's defaults.
        plant: Variant of the simulated plant (mass scale, payload).
        nominal: Variant of the controller's model.
        z_offset: Initial offset from the reference in tracked coordinates (nv,) [m, rad];
            ``None``: start on the reference.
        zd_offset: Initial rate offset (nv,) [m/s, rad/s].
        disturbance: Matched disturbance torque, or ``None``.
        noise: Measurement noise, or ``None``.
        label: Free text kept in the result's metadata.
    """

    law: str = "smc"
    gains: SmcGains | PDGains | None = None
    plant: ModelVariant = field(default_factory=ModelVariant)
    nominal: ModelVariant = field(default_factory=ModelVariant)
    z_offset: tuple[float, ...] | None = None
    zd_offset: tuple[float, ...] | None = None
    disturbance: Disturbance | None = None
    noise: MeasurementNoise | None = None
    label: str = ""

    def __post_init__(self) -> None:
        if self.law not in BATCH_LAWS:
            raise ConfigError(f"unknown control law {self.law!r}; valid: {', '.join(BATCH_LAWS)}")
        kind = SmcGains if self.law == "smc" else PDGains
        if self.gains is None:
            object.__setattr__(self, "gains", kind())
        elif not isinstance(self.gains, kind):
            raise ConfigError(
                f"law {self.law!r} needs {kind.__name__}, got {type(self.gains).__name__}"
            )
        for name in ("plant", "nominal"):
            if not isinstance(getattr(self, name), ModelVariant):
                raise ConfigError(f"{name} must be a ModelVariant, got {getattr(self, name)!r}")
        object.__setattr__(self, "z_offset", _offset("z_offset", self.z_offset))
        object.__setattr__(self, "zd_offset", _offset("zd_offset", self.zd_offset))
        if self.disturbance is not None and not isinstance(self.disturbance, Disturbance):
            raise ConfigError(f"disturbance must be a Disturbance, got {self.disturbance!r}")
        if self.noise is not None and not isinstance(self.noise, MeasurementNoise):
            raise ConfigError(f"noise must be a MeasurementNoise, got {self.noise!r}")

    def controller(self, nominal: RobotModel):
        """The single-run controller of this case on a nominal model."""
        if self.law == "smc":
            return SlidingModeController(nominal, self.gains)
        return ComputedTorqueController(nominal, self.gains)

    def describe(self) -> dict:
        """Plain data: label, law, gains, variants and offsets (for result metadata)."""
        return {
            "label": self.label,
            "law": self.law,
            **asdict(self.gains),
            "plant": asdict(self.plant),
            "nominal": asdict(self.nominal),
            "z_offset": None if self.z_offset is None else list(self.z_offset),
            "zd_offset": None if self.zd_offset is None else list(self.zd_offset),
        }


def _vectorised(robot: RobotModel) -> bool:
    """True when the lanes have a vectorised law and plant (planar or fixed base)."""
    return robot.base.kind in ("planar", "fixed")


def _variant_models(robot: RobotModel, variants) -> dict[ModelVariant, RobotModel]:
    out: dict[ModelVariant, RobotModel] = {}
    for v in variants:
        if v not in out:
            out[v] = robot if v == robot.variant else robot.with_variant(v)
    return out


def _stack_rows(lanes: Sequence[int], per_case: list):
    """(rows, (n, len(rows), nv) array) of the lanes whose per-case series is not None."""
    rows = [i for i, lane in enumerate(lanes) if per_case[lane] is not None]
    if not rows:
        return None
    data = np.stack([per_case[lanes[i]] for i in rows], axis=1)
    return (slice(None) if len(rows) == len(lanes) else np.asarray(rows, dtype=np.intp)), data


def simulate_batch(
    robot: RobotModel,
    reference: JointReference,
    actuators: ActuatorLimits | None,
    config: SimulationConfig | None,
    cases: Sequence[BatchCase],
    *,
    num_threads: int = 1,
    metadata: dict | None = None,
    collect: Callable[[int, Any], Any] | None = None,
) -> list:
    """Simulate many cases of one robot in lockstep.

    Args:
        robot: The robot (its URDF, base and frame; each case's variants are applied to it).
        reference: Joint reference sampled on ``config.time_grid()``.
        actuators: Limits applied in every case's plant (default: unlimited).
        config: Timing and integrator (default: 10 s at 1 kHz, semi-implicit Euler).
        cases: The :class:`BatchCase` list (at least one).
        num_threads: Threads of Pinocchio's parallel RNEA/ABA calls, >= 1.
        metadata: Extra plain data stored in every result (each also gets ``"case"``).
        collect: Called as ``collect(index, outcome)`` for each case as soon as its outcome is
            assembled; the returned list then holds what it returns (e.g. metrics only, so a
            large batch does not keep every time series).

    Returns:
        Per case, in order: the :class:`~smc_mm.result.SimulationResult` that
        :func:`~smc_mm.simulator.simulate` returns for it, or the
        :class:`~smc_mm.errors.SimulationDivergedError` that stopped it (naming the time).

    Raises:
        ConfigError: no cases, a bad argument, or a reference off the control grid.
    """
    config = config if config is not None else SimulationConfig()
    cases = list(cases)
    if not cases or not all(isinstance(c, BatchCase) for c in cases):
        raise ConfigError("cases must be a non-empty list of BatchCase")
    if isinstance(num_threads, bool) or not isinstance(num_threads, int) or num_threads < 1:
        raise ConfigError(f"num_threads must be an integer >= 1, got {num_threads!r}")
    nv, nq = robot.nv, robot.nq
    if actuators is None:
        actuators = ActuatorLimits.unlimited(robot.coordinate_names)
    if len(actuators.limits) != nv:
        raise ConfigError(f"{len(actuators.limits)} actuator limits for nv={nv} coordinates")
    t = config.time_grid()
    _check_reference(reference, t, nv, config)
    n, N = len(t), len(cases)
    names = robot.coordinate_names
    plants = _variant_models(robot, [c.plant for c in cases])
    nominals = _variant_models(robot, [c.nominal for c in cases])
    controllers = [c.controller(nominals[c.nominal]) for c in cases]
    q0 = np.empty((N, nq))
    v0 = np.empty((N, nv))
    for i, c in enumerate(cases):
        for name, off in (("z_offset", c.z_offset), ("zd_offset", c.zd_offset)):
            if off is not None and len(off) != nv:
                raise ConfigError(f"case {i}: {name} has {len(off)} entries, the robot nv={nv}")
        q0[i], v0[i] = initial_state(plants[c.plant], reference, c.z_offset, c.zd_offset)
    dist = [None if c.disturbance is None else c.disturbance.sample(t, names) for c in cases]
    noise = [(None, None) if c.noise is None else c.noise.sample(n, names) for c in cases]

    Qh = np.empty((N, n, nq))  # case-major: each case's history is one contiguous block
    Vh = np.empty((N, n, nv))
    Th = np.empty((N, n, nv))
    stopped: dict[int, int] = {}  # case -> the sample at which its runaway was seen
    wall = time.perf_counter()
    with np.errstate(invalid="ignore", over="ignore"):  # runaway lanes may overflow first
        _lockstep(
            robot, reference, actuators, config, cases, controllers, plants, nominals,
            num_threads, q0, v0, dist, noise, Qh, Vh, Th, stopped,
        )  # fmt: skip
    loop_s = time.perf_counter() - wall

    out: list = []
    runaway = _Runaway(robot, config)
    described = {v: describe_plant(m, actuators) for v, m in plants.items()}
    for i, c in enumerate(cases):
        Q, V, TAU = Qh[i].copy(), Vh[i].copy(), Th[i].copy()  # no view pins the batch
        outcome: Any
        if i in stopped:
            k = stopped[i]
            try:
                runaway.raise_at(t[: k + 1], Q[: k + 1], V[: k + 1])
            except SimulationDivergedError as exc:
                outcome = exc
        elif (error := _torque_error(t, TAU)) is not None:
            outcome = error
        else:
            meta = {**_run_metadata(c.disturbance, c.noise, metadata), "case": c.describe()}
            outcome = _assemble(
                plants[c.plant],
                controllers[i],
                reference,
                actuators,
                config,
                t,
                Q,
                V,
                TAU,
                meta,
                copy.deepcopy(described[c.plant]),  # no dict shared between results
            )
            outcome.metadata["timing"] = {
                "loop_s": loop_s / N,
                "total_s": time.perf_counter() - wall,
                "steps": n,
                "batch_size": N,
                "batch_loop_s": loop_s,
            }
        out.append(collect(i, outcome) if collect is not None else outcome)
    return out


def _lockstep(
    robot, reference, actuators, config, cases, controllers, plants, nominals, threads,
    q0, v0, dist, noise, Qh, Vh, Th, stopped,
) -> None:  # fmt: skip
    """The control loop over every active lane; fills the histories and ``stopped``."""
    n = Qh.shape[1]
    integrate = BatchIntegrator(robot.model)
    planar_v = None if robot.coords.planar is None else robot.coords.planar[1]
    pin_plants = {k: m.model for k, m in plants.items()}
    pin_nominals = {k: m.model for k, m in nominals.items()}
    z_ref = np.asarray(reference.z, dtype=float)
    zd_ref = np.asarray(reference.zd, dtype=float)
    zdd_ref = np.asarray(reference.zdd, dtype=float)
    h = config.dt
    vmax2 = config.max_speed**2
    runaway = _Runaway(robot, config)
    cap = runaway.cap if runaway.capped else None
    euler = config.integrator == "semi_implicit_euler"
    active = list(range(len(cases)))
    q, v = q0, v0

    vector = _vectorised(robot)
    steppers = {} if vector else {k: plant_stepper(m, actuators, config) for k, m in plants.items()}

    def build(active):
        sel = slice(None) if len(active) == len(cases) else np.asarray(active, dtype=np.intp)
        if vector:
            lanes = Lanes(
                [cases[i] for i in active],
                [controllers[i] for i in active],
                robot.coords,
                pin_plants,
                pin_nominals,
                actuators,
                threads,
            )
        else:
            lanes = ScalarLanes(
                [controllers[i] for i in active], [steppers[cases[i].plant] for i in active]
            )
        return (
            sel,
            lanes,
            _stack_rows(active, dist),
            _stack_rows(active, [x[0] for x in noise]),
            _stack_rows(active, [x[1] for x in noise]),
        )

    sel, lanes, d_lanes, dq_lanes, dv_lanes = build(active)
    for k in range(n):
        Qh[sel, k] = q
        Vh[sel, k] = v
        # Runaway check every 16 steps and at the end, as in simulate(); the first offending
        # sample is found in the case's record.  A runaway lane runs on for at most 15 steps
        # (no operation mixes lanes, so its NaNs cannot reach the others).
        if not k & 15 or k == n - 1:
            bad = ~(np.einsum("ij,ij->i", v, v) < vmax2)
            if cap is not None:
                bad |= ~(np.abs(v) < cap).all(axis=1)
            if bad.any():  # drop the runaway lanes from the lockstep
                keep = ~bad
                for lane in np.flatnonzero(bad).tolist():
                    stopped[active[lane]] = k
                active = [c for c, ok in zip(active, keep.tolist()) if ok]
                if not active:
                    return
                q, v = q[keep], v[keep]
                sel, lanes, d_lanes, dq_lanes, dv_lanes = build(active)
        qm, vm = q, v
        if dq_lanes is not None:  # the controller reads q (+) dq, v + dv
            rows, dq = dq_lanes
            if isinstance(rows, slice):
                qm = integrate(q, dq[k])
            else:
                qm = q.copy()
                qm[rows] = integrate(q[rows], dq[k])
        if dv_lanes is not None:
            rows, dv = dv_lanes
            if isinstance(rows, slice):
                vm = v + dv[k]
            else:
                vm = v.copy()
                vm[rows] += dv[k]
        tau = lanes.command(qm, vm, z_ref[k], zd_ref[k], zdd_ref[k])
        Th[sel, k] = tau
        if k == n - 1:
            break
        d = None if d_lanes is None else (d_lanes[0], d_lanes[1][k])
        if euler and config.substeps == 1:
            q, v = semi_implicit_euler(q, v, lanes.acceleration(q, v, tau, d), h, integrate)
        else:

            def acc(q, v, tau=tau, d=d):
                return lanes.acceleration(q, v, tau, d)

            q, v = advance(config.integrator, q, v, h, config.substeps, acc, integrate, planar_v)
