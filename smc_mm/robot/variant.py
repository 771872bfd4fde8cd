"""Model variants: the controller's nominal model versus the true plant.

Both are built from the same URDF; a variant scales link inertias, may hang a payload
at the end-effector frame, says whether the URDF's joint damping and friction act (the plant)
or are known (the nominal model; see :mod:`smc_mm.robot.passive`) and adds rotor armature.
A robustness study simulates a plant built with one variant under a controller that uses
another.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from .._validate import check_real, check_str, describe_value
from ..errors import ArgumentTypeError, ConfigError
from .passive import DEFAULT_FRICTION_SPEED, PASSIVE_MODES

__all__ = ["ModelVariant"]


@dataclass(frozen=True)
class ModelVariant:
    """How a model differs from its URDF.

    Attributes:
        mass_scale: Factor [-] on the mass and rotational inertia of every body moved by an
            actuated arm joint (the base is left alone unless ``joint_mass_scale`` names
            ``"root_joint"``).
        joint_mass_scale: Per-joint factors [-] that override ``mass_scale`` for the bodies
            lumped on that joint (Pinocchio joint names, e.g. ``{"joint_2": 1.3}``).
        payload_mass: Point mass [kg] rigidly attached at the end-effector frame.
        payload_radius: Radius [m] of the payload, modelled as a solid sphere (0: point mass).
        passive: ``"urdf"``: the URDF's ``<dynamics damping friction>`` act on the plant (or
            are known to the nominal model); ``"none"``: neither.
        friction_speed: Regularisation speed v_s of Coulomb friction [rad/s or m/s], > 0.
        armature: Rotor inertia added to the diagonal of M(q) per 1-dof joint name
            [kg m^2 or kg] (Pinocchio's ``model.armature``), >= 0.
    """

    mass_scale: float = 1.0
    joint_mass_scale: Mapping[str, float] = field(default_factory=dict, hash=False)
    payload_mass: float = 0.0
    payload_radius: float = 0.0
    passive: str = "urdf"
    friction_speed: float = DEFAULT_FRICTION_SPEED
    armature: Mapping[str, float] = field(default_factory=dict, hash=False)

    def __post_init__(self) -> None:
        for name in ("mass_scale", "payload_mass", "payload_radius"):
            object.__setattr__(self, name, check_real(name, getattr(self, name)))
        if not isinstance(self.joint_mass_scale, Mapping):
            raise ArgumentTypeError(
                "joint_mass_scale must be a mapping of joint name to factor, got "
                f"{describe_value(self.joint_mass_scale)}"
            )
        for name, scale in self.joint_mass_scale.items():
            check_str("joint_mass_scale key", name)
            check_real(f"joint_mass_scale[{name!r}]", scale)
        if not (np.isfinite(self.mass_scale) and self.mass_scale > 0):
            raise ConfigError(f"mass_scale must be a positive number, got {self.mass_scale!r}")
        for name, scale in self.joint_mass_scale.items():
            if not (np.isfinite(scale) and scale > 0):
                raise ConfigError(
                    f"joint_mass_scale[{name!r}] must be a positive number, got {scale!r}"
                )
        if not (np.isfinite(self.payload_mass) and self.payload_mass >= 0):
            raise ConfigError(f"payload_mass must be >= 0 kg, got {self.payload_mass!r}")
        if not (np.isfinite(self.payload_radius) and self.payload_radius >= 0):
            raise ConfigError(f"payload_radius must be >= 0 m, got {self.payload_radius!r}")
        object.__setattr__(self, "joint_mass_scale", dict(self.joint_mass_scale))
        check_str("passive", self.passive, PASSIVE_MODES)
        vs = check_real("friction_speed", self.friction_speed, unit="rad/s or m/s")
        if not (np.isfinite(vs) and vs > 0):
            raise ConfigError(f"friction_speed must be a number > 0 [rad/s or m/s], got {vs!r}")
        object.__setattr__(self, "friction_speed", vs)
        if not isinstance(self.armature, Mapping):
            raise ArgumentTypeError(
                "armature must be a mapping of joint name to rotor inertia, got "
                f"{describe_value(self.armature)}"
            )
        for name, x in self.armature.items():
            check_str("armature key", name)
            x = check_real(f"armature[{name!r}]", x)
            if not (np.isfinite(x) and x >= 0):
                raise ConfigError(f"armature[{name!r}] must be >= 0 kg m^2 (or kg), got {x!r}")
        object.__setattr__(self, "armature", {k: float(x) for k, x in self.armature.items()})

    @property
    def is_identity(self) -> bool:
        """True when the variant leaves the URDF model unchanged."""
        return (
            self.mass_scale == 1.0
            and all(s == 1.0 for s in self.joint_mass_scale.values())
            and self.payload_mass == 0.0
            and all(a == 0.0 for a in self.armature.values())
        )
