r"""Actuator limits: unlimited, a constant bound, or the torque-speed envelope of Eq. 23.

Every limit is the envelope

.. math:: |\tau_i| \le \bar\tau_i(\dot q_i) = \max(0,\; K_{i1} - K_{i2} |\dot q_i|),

with :math:`K_{i1}` the stall torque [N m] (or force [N]) and :math:`K_{i2}` the slope
[N m s / rad]: unlimited is :math:`K_{i1} = \infty, K_{i2} = 0`, a constant bound is
:math:`K_{i2} = 0`.  The paper's arm (Table I): :math:`K_{11} = 34.67, K_{12} = 12.21,
K_{21} = 6.45, K_{22} = 2.4`; its envelope reaches zero at 2.84 and 2.69 rad/s, above which
no braking torque is left.  The speed :math:`\dot q_i` is the joint's Pinocchio velocity entry.

From a URDF (:meth:`ActuatorLimits.from_urdf`, scenario ``kind = "urdf"``): the ``<limit
effort>`` :math:`E_i` as a constant bound (``model = "constant"``, the default), or the DC-motor
line of Eq. 23's shape through the URDF's numbers (``model = "dc_motor"``),

.. math:: \bar\tau_i(\dot q_i) = \max\bigl(0,\; E_i (1 - |\dot q_i| / V_i)\bigr),

i.e. stall :math:`K_{i1} = E_i` and slope :math:`K_{i2} = E_i / V_i` with :math:`V_i` the
``<limit velocity>``.  A coordinate without a URDF effort (the base, or ``effort="0"``) stays
unlimited; one without a velocity limit gets the constant bound.

Plain numpy.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ._validate import check_instance, check_real, describe_value
from .errors import ArgumentTypeError, ConfigError

__all__ = ["ACTUATOR_MODELS", "ActuatorLimits", "PAPER_ARM_LIMITS", "TorqueSpeedLimit", "UrdfLimit"]

ACTUATOR_MODELS = ("constant", "dc_motor")
"""How a URDF's effort and velocity limits become an envelope (see the module docs)."""


@dataclass(frozen=True)
class TorqueSpeedLimit:
    """One actuator's envelope ``max(0, stall - slope * |speed|)``.

    Attributes:
        stall: K_i1, the bound at zero speed [N m or N]; ``inf`` for unlimited.
        slope: K_i2, loss of available torque per unit speed [N m s / rad]; 0 for a constant bound.
    """

    stall: float = float("inf")
    slope: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "stall", check_real("stall", self.stall, unit="N m or N"))
        object.__setattr__(self, "slope", check_real("slope", self.slope, unit="N m s/rad"))
        if not (self.stall > 0) or np.isnan(self.stall):
            raise ConfigError(f"actuator stall torque must be > 0 (or inf), got {self.stall!r}")
        if not (np.isfinite(self.slope) and self.slope >= 0):
            raise ConfigError(f"actuator torque-speed slope must be >= 0, got {self.slope!r}")
        if np.isinf(self.stall) and self.slope != 0:
            raise ConfigError("an unlimited actuator (stall = inf) cannot have a slope")

    @classmethod
    def unlimited(cls) -> TorqueSpeedLimit:
        """No limit."""
        return cls()

    @classmethod
    def constant(cls, tau_max: float) -> TorqueSpeedLimit:
        """A constant bound ``|tau| <= tau_max``."""
        return cls(check_real("tau_max", tau_max), 0.0)

    @property
    def kind(self) -> str:
        """``"unlimited"``, ``"constant"`` or ``"torque_speed"``."""
        if np.isinf(self.stall):
            return "unlimited"
        return "constant" if self.slope == 0 else "torque_speed"

    @property
    def zero_torque_speed(self) -> float:
        """Speed [rad/s] at which the envelope reaches zero (inf if it never does)."""
        return self.stall / self.slope if self.slope > 0 else float("inf")

    def describe(self) -> dict:
        """Plain data (JSON-friendly: ``None`` stands for an infinite stall torque)."""
        stall = None if np.isinf(self.stall) else self.stall
        return {"kind": self.kind, "stall": stall, "slope": self.slope}


@dataclass(frozen=True)
class UrdfLimit:
    """A limit to be read from the URDF once the robot is built (scenario ``kind = "urdf"``).

    Attributes:
        model: ``"constant"`` (``|tau| <= effort``) or ``"dc_motor"``
            (``effort (1 - |v| / velocity)``).
    """

    model: str = "constant"

    def __post_init__(self) -> None:
        if self.model not in ACTUATOR_MODELS:
            raise ConfigError(
                f"unknown actuator model {self.model!r}; valid: {', '.join(ACTUATOR_MODELS)}"
            )

    def resolve(self, effort: float, velocity: float) -> TorqueSpeedLimit:
        """The envelope from a URDF effort [N m or N] and velocity [rad/s or m/s] limit."""
        if not (np.isfinite(effort) and effort > 0):
            return TorqueSpeedLimit()
        if self.model == "dc_motor" and np.isfinite(velocity) and velocity > 0:
            return TorqueSpeedLimit(float(effort), float(effort) / float(velocity))
        return TorqueSpeedLimit.constant(effort)


def _limit_tuple(name: str, limits) -> tuple[TorqueSpeedLimit, ...]:
    """``limits`` as a tuple of TorqueSpeedLimit (ArgumentTypeError naming a wrong entry)."""
    if isinstance(limits, (str, bytes, Mapping)) or not isinstance(limits, Sequence):
        raise ArgumentTypeError(
            f"{name} must be a sequence of TorqueSpeedLimit, got {describe_value(limits)}"
        )
    for i, lim in enumerate(limits):
        check_instance(f"{name}[{i}]", lim, TorqueSpeedLimit)
    return tuple(limits)


def _name_tuple(name: str, names) -> tuple[str, ...]:
    """``names`` as a tuple of distinct strings (ArgumentTypeError or ConfigError)."""
    if isinstance(names, (str, bytes, Mapping)) or not isinstance(names, Sequence):
        raise ArgumentTypeError(
            f"{name} must be a sequence of coordinate names, got {describe_value(names)}"
        )
    for i, n in enumerate(names):
        if not isinstance(n, str):
            raise ArgumentTypeError(f"{name}[{i}] must be a string, got {describe_value(n)}")
    if len(set(names)) != len(names):
        dup = next(n for n in names if list(names).count(n) > 1)
        raise ConfigError(f"{name} repeats the coordinate {dup!r}")
    return tuple(names)


PAPER_ARM_LIMITS = (TorqueSpeedLimit(34.67, 12.21), TorqueSpeedLimit(6.45, 2.4))
"""Eq. 23 with Table I's coefficients, for the arm's joints 1 and 2."""


class ActuatorLimits:
    """The limits of all nv actuated coordinates, applied in the plant.

    Args:
        limits: One :class:`TorqueSpeedLimit` per velocity coordinate.
        names: Coordinate names (for messages and metadata).
    """

    def __init__(self, limits: Sequence[TorqueSpeedLimit], names: Sequence[str] | None = None):
        self.limits = _limit_tuple("limits", limits)
        self.names = (
            _name_tuple("names", names)
            if names is not None
            else tuple(f"q{i}" for i in range(len(self.limits)))
        )
        if len(self.names) != len(self.limits):
            raise ConfigError(f"{len(self.limits)} limits for {len(self.names)} coordinates")
        self.stall = np.array([lim.stall for lim in self.limits], dtype=float)
        self.slope = np.array([lim.slope for lim in self.limits], dtype=float)
        self.limited = np.isfinite(self.stall)

    @classmethod
    def from_mapping(
        cls, names: Sequence[str], limits: Mapping[str, TorqueSpeedLimit]
    ) -> ActuatorLimits:
        """Limits by coordinate name; coordinates not named are unlimited.

        Raises:
            ArgumentTypeError: names not strings, limits not a mapping of TorqueSpeedLimit.
            ConfigError: a name that is not a coordinate (the message lists them).
        """
        names = _name_tuple("names", names)
        if not isinstance(limits, Mapping):
            raise ArgumentTypeError(
                f"limits must be a mapping of coordinate name to TorqueSpeedLimit, got "
                f"{describe_value(limits)}"
            )
        for key, lim in limits.items():
            check_instance(f"limits[{key!r}]", lim, TorqueSpeedLimit)
        unknown = sorted(set(limits) - set(names))
        if unknown:
            raise ConfigError(
                f"actuator limit for unknown coordinate(s) {unknown}; "
                f"coordinates: {', '.join(names)}"
            )
        return cls([limits.get(n, TorqueSpeedLimit()) for n in names], names)

    @classmethod
    def from_urdf(
        cls,
        robot,
        model: str = "constant",
        overrides: Mapping[str, TorqueSpeedLimit | UrdfLimit] | None = None,
    ) -> ActuatorLimits:
        """Limits from a robot's URDF (``robot.joint_limits``), optionally overridden by name.

        Args:
            robot: A :class:`~smc_mm.robot.RobotModel` (or a
                :class:`~smc_mm.robot.JointLimits`).
            model: ``"constant"`` or ``"dc_motor"`` (see the module docs).
            overrides: Limits by coordinate name that replace the URDF's.

        Raises:
            ConfigError: unknown model or coordinate name (the message lists the valid ones).
        """
        urdf = getattr(robot, "joint_limits", robot)
        names = tuple(urdf.names)
        default = UrdfLimit(model)
        overrides = dict(overrides or {})
        unknown = sorted(set(overrides) - set(names))
        if unknown:
            raise ConfigError(
                f"actuator limit for unknown coordinate(s) {unknown}; "
                f"coordinates: {', '.join(names)}"
            )
        out = []
        for i, n in enumerate(names):
            lim = overrides.get(n, default)
            if isinstance(lim, UrdfLimit):
                lim = lim.resolve(float(urdf.effort[i]), float(urdf.velocity[i]))
            out.append(lim)
        return cls(out, names)

    @classmethod
    def unlimited(cls, names: Sequence[str]) -> ActuatorLimits:
        """No limit on any coordinate."""
        names = _name_tuple("names", names)
        return cls([TorqueSpeedLimit()] * len(names), names)

    def envelope(self, speed: np.ndarray) -> np.ndarray:
        """Available torque ``max(0, K1 - K2 |speed|)``, any leading shape (inf where unlimited)."""
        return np.maximum(0.0, self.stall - self.slope * np.abs(speed))

    def apply(self, tau: np.ndarray, speed: np.ndarray) -> np.ndarray:
        """Clip commanded torque to the envelope at the given speed."""
        return self.clip(tau, self.envelope(speed))

    @staticmethod
    def clip(tau: np.ndarray, bound: np.ndarray) -> np.ndarray:
        """Torque clipped to a given envelope ``bound`` (from :meth:`envelope`): -bound..bound."""
        return np.minimum(np.maximum(tau, -bound), bound)

    def describe(self) -> dict:
        """Plain data per coordinate."""
        return {n: lim.describe() for n, lim in zip(self.names, self.limits)}

    def __repr__(self) -> str:
        inner = ", ".join(f"{n}={lim.kind}" for n, lim in zip(self.names, self.limits))
        return f"ActuatorLimits({inner})"
