r"""Batched lockstep simulation: N cases of one robot stepped together on the law engine.

:func:`simulate_batch` runs the engine of :func:`smc_mm.simulator.simulate`
(:mod:`smc_mm.engine`) for many cases at once: the same sampled controller with a zero-order
hold, the same plant, the same integrator, the same robustness inputs, the same compiled
kernels.  Cases may differ in their law (any of :data:`smc_mm.laws.LAWS`) and gains, initial
offsets, plant and nominal model variants (mass scale, payload), disturbance and measurement
noise; they share the robot, the reference, the actuator limits and the timing.

A case whose state turns non-finite, exceeds ``max_speed`` or runs a joint past
``velocity_limit_factor`` times its URDF speed limit is dropped from the lockstep at that sample
(with the error ``simulate`` raises for it); the others go on.

Agreement with :func:`~smc_mm.simulator.simulate`: bit for bit.  No operation mixes cases and
every case runs the same compiled code whatever N, so a case gives the same bits alone, in any
batch and at any place in it, on every base kind (planar, fixed, differential drive).
"""

from __future__ import annotations

import copy
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .actuators import ActuatorLimits
from .controllers import ComputedTorqueController, LawController, SlidingModeController
from .engine import run
from .engine.outcome import (
    Runaway,
    assemble,
    check_reference,
    describe_plant,
    run_metadata,
    torque_error,
)
from .errors import ConfigError, SimulationDivergedError
from .laws import LAWS
from .robot import ModelVariant, RobotModel
from .robustness import Disturbance, MeasurementNoise
from .simulator import SimulationConfig, check_passive_step, engine_lane, initial_state

if TYPE_CHECKING:
    from .reference import JointReference

__all__ = ["BATCH_LAWS", "BatchCase", "simulate_batch"]

BATCH_LAWS = tuple(sorted(LAWS))
"""The laws a case may run: every registered law (:data:`smc_mm.laws.LAWS`)."""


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
        law: The name of a registered law (:data:`smc_mm.laws.LAWS`: ``"smc"``,
            ``"computed_torque"``, ...).
        gains: That law's gains dataclass (``LAWS[law].gains_type``: ``SmcGains`` for smc,
            ``PDGains`` for computed_torque, ...); default: the law's defaults.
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
    gains: Any = None
    plant: ModelVariant = field(default_factory=ModelVariant)
    nominal: ModelVariant = field(default_factory=ModelVariant)
    z_offset: tuple[float, ...] | None = None
    zd_offset: tuple[float, ...] | None = None
    disturbance: Disturbance | None = None
    noise: MeasurementNoise | None = None
    label: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.law, str) or self.law not in LAWS:
            raise ConfigError(f"unknown control law {self.law!r}; valid: {', '.join(sorted(LAWS))}")
        kind = LAWS[self.law].gains_type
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

    def controller(self, nominal: RobotModel) -> LawController:
        """The single-run controller of this case on a nominal model."""
        law = LAWS[self.law]
        known = {"smc": SlidingModeController, "computed_torque": ComputedTorqueController}
        cls = known.get(self.law) or type(
            f"{law.__name__}Controller", (LawController,), {"law": law, "name": law.name}
        )
        return cls(nominal, self.gains)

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


def _variant_models(robot: RobotModel, variants) -> dict[ModelVariant, RobotModel]:
    out: dict[ModelVariant, RobotModel] = {}
    for v in variants:
        if v not in out:
            out[v] = robot if v == robot.variant else robot.with_variant(v)
    return out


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
    wall = time.perf_counter()
    br = run_batch(robot, reference, actuators, config, cases, num_threads=num_threads)
    res, t, n, N = br.run, br.t, len(br.t), len(br.cases)
    loop_s = res.loop_s
    out: list = []
    described = {v: describe_plant(m, br.actuators) for v, m in br.plants.items()}
    for i, c in enumerate(br.cases):
        outcome: Any
        if i in br.failed:
            outcome = br.failed[i]
        else:
            Q, V, TAU, S = res.lane(i)  # fresh arrays: no view pins the batch
            meta = {**run_metadata(c.disturbance, c.noise, metadata), "case": c.describe()}
            outcome = assemble(
                br.plants[c.plant],
                br.controllers[i].describe(),
                reference,
                br.actuators,
                br.config,
                t,
                Q,
                V,
                TAU,
                S,
                {k: x.copy() for k, x in res.X[i].items()},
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


@dataclass
class BatchRun:
    """A batch stepped by the engine, before any result is assembled.

    Attributes:
        run: The engine's histories (:class:`~smc_mm.engine.EngineRun`).
        cases: The batch cases; ``controllers`` their controllers.
        plants: Plant models by variant; ``actuators``, ``config``, ``t`` as run.
        failed: Case index -> the :class:`~smc_mm.errors.SimulationDivergedError` that stopped
            it (a runaway, or a non-finite commanded torque).
    """

    run: Any
    cases: list
    controllers: list
    plants: dict
    actuators: ActuatorLimits
    config: SimulationConfig
    t: np.ndarray
    failed: dict


def run_batch(robot, reference, actuators, config, cases, *, num_threads: int = 1) -> BatchRun:
    """Step the cases in lockstep and find the failed ones (arguments of :func:`simulate_batch`).

    The lanes that did not fail hold in ``run``'s histories exactly what
    :func:`simulate_batch` assembles into their results.
    """
    config = config if config is not None else SimulationConfig()
    cases = list(cases)
    if not cases or not all(isinstance(c, BatchCase) for c in cases):
        raise ConfigError("cases must be a non-empty list of BatchCase")
    if isinstance(num_threads, bool) or not isinstance(num_threads, int) or num_threads < 1:
        raise ConfigError(f"num_threads must be an integer >= 1, got {num_threads!r}")
    nv = robot.nv
    if actuators is None:
        actuators = ActuatorLimits.unlimited(robot.coordinate_names)
    if len(actuators.limits) != nv:
        raise ConfigError(f"{len(actuators.limits)} actuator limits for nv={nv} coordinates")
    t = config.time_grid()
    check_reference(reference, t, nv, config)
    n = len(t)
    names = robot.coordinate_names
    plants = _variant_models(robot, [c.plant for c in cases])
    nominals = _variant_models(robot, [c.nominal for c in cases])
    controllers = [c.controller(nominals[c.nominal]) for c in cases]
    lanes = []
    for i, c in enumerate(cases):
        for name, off in (("z_offset", c.z_offset), ("zd_offset", c.zd_offset)):
            if off is not None and len(off) != nv:
                raise ConfigError(f"case {i}: {name} has {len(off)} entries, the robot nv={nv}")
        q0, v0 = initial_state(plants[c.plant], reference, c.z_offset, c.zd_offset)
        check_passive_step(plants[c.plant], q0, config)
        d = None if c.disturbance is None else c.disturbance.sample(t, names)
        dq, dv = (None, None) if c.noise is None else c.noise.sample(n, names)
        lane = engine_lane(controllers[i], c.nominal, q0, v0, dq, dv, d)
        lane.plant = c.plant
        lanes.append(lane)

    with np.errstate(invalid="ignore", over="ignore"):  # runaway lanes may overflow first
        res = run(robot, lanes, reference, actuators, config, plants, nominals, num_threads)
    failed: dict = {}
    runaway = Runaway(robot, config)
    for i, k in res.stopped.items():
        Q, V = (np.ascontiguousarray(x[: k + 1, i]) for x in (res.Q, res.V))
        try:
            runaway.raise_at(t[: k + 1], Q, V)
        except SimulationDivergedError as exc:
            failed[i] = exc
    finite = np.isfinite(res.TAU).all(axis=(0, 2))
    for i in np.flatnonzero(~finite).tolist():
        if i not in failed:
            failed[i] = torque_error(t, np.ascontiguousarray(res.TAU[:, i]))
    return BatchRun(res, cases, controllers, plants, actuators, config, t, failed)
