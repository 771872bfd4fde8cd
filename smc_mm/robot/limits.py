r"""Joint limits as the URDF states them, one entry per velocity coordinate.

Pinocchio reads each ``<limit lower upper velocity effort>`` into the model:
``model.lowerPositionLimit`` / ``upperPositionLimit`` by configuration index ``idx_q``,
``model.velocityLimit`` / ``effortLimit`` by velocity index ``idx_v``.  :class:`JointLimits`
lays them out in ``robot.coordinate_names`` order (one entry per velocity coordinate) with one
convention for "no limit":

- position limits are :math:`\mp\infty` for the base coordinates, for continuous joints (their
  configuration is :math:`(\cos\theta, \sin\theta)`, nq = 2, nv = 1) and for any joint whose
  configuration is not one number per velocity;
- a velocity or effort limit the URDF leaves out (Pinocchio then stores 0 or the largest double)
  or gives as 0 is :math:`\infty`;
- the root joint (the mobile base) has no limit at all.

Pinocchio only; no simulation code.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError

__all__ = ["JointLimits", "joint_limits"]

_PRISMATIC = ("JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned")
_HUGE = 1.0e300  # Pinocchio's "no limit" is numeric_limits<double>::max()


@dataclass(frozen=True)
class JointLimits:
    """URDF limits per velocity coordinate (arrays of length nv, in ``names`` order).

    Attributes:
        names: Coordinate names (``robot.coordinate_names``).
        lower: Lower position limit [rad or m]; ``-inf`` where there is none.
        upper: Upper position limit [rad or m]; ``+inf`` where there is none.
        velocity: Speed limit [rad/s or m/s]; ``inf`` where there is none.
        effort: Torque or force limit [N m or N]; ``inf`` where there is none.
        linear: True for a coordinate in metres (a prismatic joint, a planar base's x and y),
            False for one in radians (revolute, continuous, the base's yaw); default all False.
    """

    names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray
    linear: np.ndarray | None = None

    def __post_init__(self) -> None:
        linear = np.zeros(len(self.names), bool) if self.linear is None else self.linear
        linear = np.array(linear, dtype=bool)
        linear.setflags(write=False)
        object.__setattr__(self, "linear", linear)
        for field in ("lower", "upper", "velocity", "effort"):
            arr = np.array(getattr(self, field), dtype=float)
            arr.setflags(write=False)
            object.__setattr__(self, field, arr)
        object.__setattr__(self, "names", tuple(self.names))

    def __len__(self) -> int:
        return len(self.names)

    def index(self, name: str) -> int:
        """Position of a coordinate in these arrays.

        Raises:
            ConfigError: unknown coordinate (the message lists them).
        """
        if name not in self.names:
            raise ConfigError(f"unknown coordinate {name!r}; coordinates: {', '.join(self.names)}")
        return self.names.index(name)

    def describe(self) -> dict:
        """Plain data by coordinate name (JSON-friendly: ``None`` stands for no limit)."""

        def num(x: float):
            return float(x) if np.isfinite(x) else None

        return {
            n: {
                "lower": num(lo),
                "upper": num(up),
                "velocity": num(vel),
                "effort": num(eff),
                "unit": "m" if lin else "rad",
            }
            for n, lo, up, vel, eff, lin in zip(
                self.names, self.lower, self.upper, self.velocity, self.effort, self.linear
            )
        }


def _no_limit_to_inf(x: float) -> float:
    x = float(x)
    return float("inf") if not np.isfinite(x) or x <= 0.0 or x >= _HUGE else x


def joint_limits(model, names: Sequence[str], root_name: str = "root_joint") -> JointLimits:
    """Read a Pinocchio model's limits into a :class:`JointLimits`.

    Args:
        model: A ``pinocchio.Model`` built from a URDF.
        names: One name per velocity coordinate (``robot.coordinate_names``).
        root_name: The base's root joint (no limits), if the model has one.

    Raises:
        ValueError: ``names`` does not have ``model.nv`` entries.
    """
    nv = model.nv
    if len(names) != nv:
        raise ValueError(f"{len(names)} coordinate names for a model with nv = {nv}")
    lower = np.full(nv, -np.inf)
    upper = np.full(nv, np.inf)
    velocity = np.full(nv, np.inf)
    effort = np.full(nv, np.inf)
    linear = np.zeros(nv, dtype=bool)
    lo_q = np.asarray(model.lowerPositionLimit, dtype=float)
    up_q = np.asarray(model.upperPositionLimit, dtype=float)
    vel_v = np.asarray(model.velocityLimit, dtype=float)
    eff_v = np.asarray(model.effortLimit, dtype=float)
    for jid in range(1, model.njoints):
        joint = model.joints[jid]
        jnv, jnq, iv, iq = joint.nv, joint.nq, joint.idx_v, joint.idx_q
        if joint.shortname() == "JointModelPlanar":
            linear[iv : iv + 2] = True  # x, y [m]; yaw [rad]
        if jnv <= 0 or iv < 0 or model.names[jid] == root_name:
            continue
        linear[iv : iv + jnv] = joint.shortname() in _PRISMATIC
        for i in range(jnv):
            velocity[iv + i] = _no_limit_to_inf(vel_v[iv + i])
            effort[iv + i] = _no_limit_to_inf(eff_v[iv + i])
        if jnq == jnv:  # one configuration number per velocity: revolute, prismatic
            for i in range(jnv):
                lo, up = float(lo_q[iq + i]), float(up_q[iq + i])
                if not lo < up:  # no <limit lower upper> (both read as 0): unbounded
                    continue
                lower[iv + i] = lo if np.isfinite(lo) and abs(lo) < _HUGE else -np.inf
                upper[iv + i] = up if np.isfinite(up) and abs(up) < _HUGE else np.inf
    return JointLimits(tuple(names), lower, upper, velocity, effort, linear)
