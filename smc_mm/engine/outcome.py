r"""What a single run and a batch share around the engine: checks, runaway errors, results.

- :func:`check_reference`: the reference is sampled on the control grid;
- :class:`Runaway`: the runaway thresholds and the error naming the first offending sample;
- :func:`torque_error`: the error for a non-finite commanded torque;
- :func:`assemble`: the :class:`~smc_mm.result.SimulationResult` of a run from its histories.
"""

from __future__ import annotations

import math
from dataclasses import asdict

import numpy as np
import pinocchio as pin

from ..actuators import ActuatorLimits
from ..errors import ConfigError, SimulationDivergedError
from ..result import SimulationResult
from ..robot import RobotModel

__all__ = [
    "Runaway",
    "assemble",
    "check_reference",
    "describe_plant",
    "run_metadata",
    "torque_error",
]


def check_reference(reference, t, nv, config) -> None:
    """ConfigError unless the reference is sampled on the control grid t with width nv."""
    n = len(t)
    if reference.z.shape != (n, nv) or not np.allclose(reference.t, t, atol=1e-9):
        raise ConfigError(
            f"reference has {len(reference.t)} samples of width {reference.z.shape[1:]} ; "
            f"the control grid needs {n} samples of width ({nv},) at {config.control_rate} Hz"
        )


class Runaway:
    """The runaway thresholds of a run: max_speed on |v|, a multiple of each URDF speed limit."""

    def __init__(self, plant: RobotModel, config) -> None:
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


def torque_error(t, TAU) -> SimulationDivergedError | None:
    """The error for the first control instant whose commanded torque is not finite, if any."""
    finite = np.all(np.isfinite(TAU), axis=1)
    if finite.all():
        return None
    bad = int(np.argmax(~finite))
    return SimulationDivergedError(f"controller returned a non-finite torque at t = {t[bad]:.4f} s")


def run_metadata(disturbance, noise, metadata) -> dict:
    """A run's robustness inputs (described) followed by the caller's metadata."""
    return {
        "disturbance": None if disturbance is None else disturbance.describe(),
        "noise": None if noise is None else noise.describe(),
        **(metadata or {}),
    }


def assemble(
    plant, described_law, reference, actuators, config, t, Q, V, TAU, S, X, metadata,
    described=None,
):  # fmt: skip
    """The SimulationResult of a run.

    Args:
        plant: The simulated robot.
        described_law: The controller's description (``describe()``).
        reference: The joint reference.
        actuators: The actuator limits.
        config: The :class:`~smc_mm.simulator.SimulationConfig`.
        t: The control instants (n,) [s].
        Q: The configuration history (n, nq).
        V: The velocity history (n, nv).
        TAU: The commanded forces (n, nv).
        S: The sliding variables the law computed at each step (n, nv).
        X: The controller state histories by name, each (n, nv).
        metadata: The run's own metadata (robustness inputs, the caller's data).
        described: The plant-side descriptions (:func:`describe_plant`) if already computed:
            a batch shares them between its cases.
    """
    cm = plant.coords
    z = cm.coordinates(Q)
    zd = cm.rates(Q, V)
    limit = actuators.envelope(V)
    applied = actuators.apply(TAU, V)
    nb = plant.base.nv
    base_pose = np.zeros((len(t), 3))
    if nb:
        base_pose[:] = z[:, :3]
    shared = described if described is not None else describe_plant(plant, actuators)
    meta = {
        "robot": shared["robot"],
        "controller": described_law,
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
        s=S,
        ee_pos=plant.frame_positions(Q),
        ee_ref=np.asarray(reference.ee.p),
        base_pose=base_pose,
        base_ref=np.asarray(reference.base.p),
        coordinate_names=plant.coordinate_names,
        # the joints driven by actuators: the arm, and a diff-drive base's wheels (so their
        # torques, angles and limits appear in the figures and metrics like the arm's)
        arm_index=plant.actuated_v_index if plant.rolling is not None else plant.arm_v_index,
        metadata=meta,
        controller_state=dict(X),
    )
