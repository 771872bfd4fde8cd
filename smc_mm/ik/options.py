r"""Settings of the constrained inverse kinematics, and the joint bounds it keeps to.

Bounds.  For arm coordinate :math:`i` with URDF position limits :math:`[\ell_i, u_i]` (read
from ``model.lowerPositionLimit`` / ``upperPositionLimit`` at the joint's ``idx_q``) and the
margin :math:`m`, the reference keeps to the open interval

.. math:: (\ell_i + m_i,\; u_i - m_i), \qquad m_i = \min(m, (u_i - \ell_i)/4),

so a joint narrower than :math:`4m` (a finger, say) keeps a quarter of its range on each
side.  Continuous joints and joints whose limits are not finite (or beyond
:math:`\pm 10^{10}`) are unbounded.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigError
from ..trajectories.sample import finite_number, finite_vector

__all__ = ["ORIENTATIONS", "IKOptions", "JointBounds", "joint_bounds"]

ORIENTATIONS = ("initial", "none")
_HUGE = 1e10


#: Most Newton iterations per sample a user may ask for: each sample's loop stays bounded.
MAX_ITER = 10_000


@dataclass(frozen=True)
class IKOptions:
    """How the constrained IK resolves redundancy and what it keeps to.

    Attributes:
        margin: Distance kept from every URDF position limit [rad or m] (>= 0; see the module
            docstring for narrow joints).
        orientation: ``"none"`` (position only), ``"initial"`` (hold the world orientation the
            end effector has at the first sample) or a world (roll, pitch, yaw) [rad]
            (:math:`R^* = R_z(y) R_y(p) R_x(r)`).
        posture: Rest posture by joint name [rad or m]; joints left out rest at the robot's
            reference posture (``robot.posture`` where the model has one) or else at the
            initial guess.
        posture_weight: w in the secondary objective [1/rad^2] (> 0).
        limit_weight: beta, the weight of the limit barrier [-] (> 0).
        tol: Newton stops when the task residual is below ``tol`` [m or rad] and the step
            below ``tol`` [rad or m] (> 0).
        max_iter: Newton iterations allowed per sample (1 to :data:`MAX_ITER`).
        velocity_fraction: Every arm joint's rate stays within this fraction of its URDF
            velocity limit (> 0; :mod:`smc_mm.ik.rate_limits`).
        max_acceleration: Acceleration bound by joint name [rad/s^2 or m/s^2] (> 0), with
            ``"default"`` for the joints not named; empty: no bound.

    Raises:
        ConfigError: a value out of range or of the wrong kind.

    """

    margin: float = 0.05
    orientation: str | tuple[float, float, float] = "none"
    posture: Mapping[str, float] = field(default_factory=dict)
    posture_weight: float = 1.0
    limit_weight: float = 1e-3
    tol: float = 1e-12
    max_iter: int = 30
    velocity_fraction: float = 0.9
    max_acceleration: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        margin = finite_number("margin", self.margin, "rad or m")
        if margin < 0:
            raise ConfigError(f"margin must be >= 0, got {self.margin!r}")
        object.__setattr__(self, "margin", margin)
        if isinstance(self.orientation, str):
            if self.orientation not in ORIENTATIONS:
                raise ConfigError(
                    f"unknown orientation {self.orientation!r}; valid: "
                    f"{', '.join(ORIENTATIONS)} or [roll, pitch, yaw]"
                )
        else:
            rpy = finite_vector("orientation", self.orientation, 3, "rad", "(roll, pitch, yaw)")
            object.__setattr__(self, "orientation", rpy)
        if not isinstance(self.posture, Mapping):
            raise ConfigError(f"posture must map joint names to values, got {self.posture!r}")
        object.__setattr__(
            self,
            "posture",
            {str(k): finite_number(f"posture.{k}", v, "rad or m") for k, v in self.posture.items()},
        )
        for name in ("posture_weight", "limit_weight", "tol"):
            value = finite_number(name, getattr(self, name), "-")
            if value <= 0:
                raise ConfigError(f"{name} must be > 0, got {getattr(self, name)!r}")
            object.__setattr__(self, name, value)
        if isinstance(self.max_iter, bool) or int(self.max_iter) != self.max_iter:
            raise ConfigError(f"max_iter must be an integer >= 1, got {self.max_iter!r}")
        if self.max_iter < 1:
            raise ConfigError(f"max_iter must be an integer >= 1, got {self.max_iter!r}")
        if self.max_iter > MAX_ITER:  # every sample's Newton loop stays bounded
            raise ConfigError(f"max_iter must be at most {MAX_ITER}, got {self.max_iter!r}")
        object.__setattr__(self, "max_iter", int(self.max_iter))
        fraction = finite_number("velocity_fraction", self.velocity_fraction, "-")
        if fraction <= 0:
            raise ConfigError(f"velocity_fraction must be > 0, got {self.velocity_fraction!r}")
        object.__setattr__(self, "velocity_fraction", fraction)
        if not isinstance(self.max_acceleration, Mapping):
            raise ConfigError(
                f"max_acceleration must map joint names (or 'default') to bounds, got "
                f"{self.max_acceleration!r}"
            )
        acc = {}
        for k, v in self.max_acceleration.items():
            acc[str(k)] = finite_number(f"max_acceleration.{k}", v, "rad/s^2 or m/s^2")
            if acc[str(k)] <= 0:
                raise ConfigError(f"max_acceleration.{k} must be > 0, got {v!r}")
        object.__setattr__(self, "max_acceleration", acc)

    def describe(self) -> dict:
        """Plain data."""
        o = self.orientation
        return {
            "margin": self.margin,
            "orientation": o if isinstance(o, str) else list(o),
            "posture": dict(self.posture),
            "posture_weight": self.posture_weight,
            "limit_weight": self.limit_weight,
            "tol": self.tol,
            "max_iter": self.max_iter,
            "velocity_fraction": self.velocity_fraction,
            "max_acceleration": dict(self.max_acceleration),
        }


@dataclass(frozen=True)
class JointBounds:
    """Bounds of the arm coordinates (module docstring), in ``robot.arm_v_index`` order.

    Attributes:
        names: Joint name per arm coordinate.
        lower: URDF lower limit [rad or m] (-inf when unbounded).
        upper: URDF upper limit (+inf when unbounded).
        inner_lower: ``lower + m_i`` (the reference stays above it).
        inner_upper: ``upper - m_i``.
        bounded: Mask of the bounded coordinates.

    """

    names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    inner_lower: np.ndarray
    inner_upper: np.ndarray
    bounded: np.ndarray


def joint_bounds(robot, margin: float) -> JointBounds:
    """Read the arm's position limits off the Pinocchio model and apply the margin."""
    model = robot.model
    arm = list(robot.arm_v_index)
    names, lo, hi = [], [], []
    by_v = {}
    for jid in range(1, model.njoints):
        j = model.joints[jid]
        for k in range(j.nv):
            by_v[j.idx_v + k] = (jid, k)
    for iv in arm:
        jid, k = by_v[iv]
        j = model.joints[jid]
        names.append(model.names[jid] if j.nv == 1 else f"{model.names[jid]}_{k}")
        if j.nq == j.nv:
            lo.append(float(model.lowerPositionLimit[j.idx_q + k]))
            hi.append(float(model.upperPositionLimit[j.idx_q + k]))
        else:  # continuous (cos, sin)
            lo.append(-np.inf)
            hi.append(np.inf)
    lower, upper = np.array(lo), np.array(hi)
    bounded = np.isfinite(lower) & np.isfinite(upper) & (lower > -_HUGE) & (upper < _HUGE)
    lower = np.where(bounded, lower, -np.inf)
    upper = np.where(bounded, upper, np.inf)
    m = np.where(bounded, np.minimum(margin, (upper - lower) / 4.0), 0.0)
    return JointBounds(tuple(names), lower, upper, lower + m, upper - m, bounded)
