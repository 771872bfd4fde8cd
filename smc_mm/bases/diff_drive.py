r"""Differential-drive base: a planar root constrained by two wheels rolling without slip.

The Pinocchio model keeps the planar root joint (local :math:`v_x, v_y, \omega_z`) and the two
wheels as continuous (or revolute) joints, so its velocity is :math:`v \in \mathbb{R}^{3+2+n}`.
Rolling without slip leaves :math:`2 + n` free velocities, the reduced velocity
:math:`\nu` = every non-root entry of :math:`v` in Pinocchio's order (the wheel rates
:math:`\eta = (\omega_r, \omega_l)` of the paper's Eq. 9 and the arm rates :math:`\dot q_r`):

.. math::  v = S\,\nu, \qquad
    S = \begin{bmatrix} S_b \\ I_{2+n} \end{bmatrix}, \qquad
    S_b \nu = \begin{bmatrix} V f_x + \Omega\, c_y \\ V f_y - \Omega\, c_x \\ \Omega \end{bmatrix},

with the wheel radius :math:`R`, half-track :math:`b`, axle midpoint :math:`c` and forward
direction :math:`f` (the axle direction turned by -90 deg) in the base frame, the roll signs
:math:`\sigma_i = \pm 1` (+1 when a positive wheel rate rolls forward),

.. math:: V = \tfrac{R}{2}(\sigma_r \omega_r + \sigma_l \omega_l), \qquad
          \Omega = \tfrac{R}{2b}(\sigma_r \omega_r - \sigma_l \omega_l).

:math:`S` is CONSTANT: Pinocchio's planar velocity is expressed in the base frame, where the
rolling constraints do not depend on the configuration, so :math:`\dot S = 0` and
:math:`\dot v = S \dot\nu`.  (In world coordinates :math:`S(\psi)` turns with the yaw and
:math:`\dot S \ne 0`; ``tests/test_diff_drive_lagrangian.py`` derives the reduced model that way,
from the Lagrangian, and matches this one.)  With :math:`M, h` from Pinocchio (CRBA, RNEA; the
wheels' spin inertia and any axle-to-COM offset included) and the input map :math:`B` (wheel
torques on the wheel joints, arm torques on the arm joints, the root unactuated), projecting
:math:`M \dot v + h = B\tau + A^T\lambda` (:math:`A S = 0`) onto :math:`S` removes the
constraint forces:

.. math::  S^T M S\, \dot\nu + S^T (M \dot S \nu + h) = S^T B\, \tau,
    \qquad S^T B = I, \quad \dot S = 0.

In the paper's Eqs. 10-11 this is :math:`P \dot\nu = \xi + Q\tau` with
:math:`P = S^T M S`, :math:`\xi = -S^T h`, :math:`Q = S^T B = I`; Eq. 12's feedback
:math:`\tau = Q^{-1}(P u - \xi) = S^T\,\mathrm{RNEA}(q, S\nu, S u)` is one RNEA call
(:mod:`smc_mm.controllers.rolling`).  ``docs/paper_state_space.md`` maps every symbol.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..errors import ConfigError
from .base import Base
from .kanayama import KanayamaLaw

__all__ = ["DiffDriveBase", "DiffDriveProjection"]

_AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}
_WHEEL_KINDS = ("continuous (JointModelRUB*)", "revolute (JointModelR*)")


def _positive(name: str, value, unit: str) -> float | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{name} must be a number [{unit}], got {value!r}")
    if not (math.isfinite(value) and value > 0):
        raise ConfigError(f"{name} must be > 0 {unit}, got {value!r}")
    return float(value)


def _joint_axis(model, jid: int) -> np.ndarray:
    """Unit rotation axis of a 1-dof revolute/continuous joint in its parent joint's frame."""
    joint = model.joints[jid]
    kind = joint.shortname()
    name = model.names[jid]
    if kind.startswith("JointModelRUB") and kind[-1] in _AXES:
        local = np.array(_AXES[kind[-1]])
    elif kind.startswith("JointModelR") and kind[-1] in _AXES and len(kind) == 12:
        local = np.array(_AXES[kind[-1]])
    elif kind in ("JointModelRevoluteUnaligned", "JointModelRevoluteUnboundedUnaligned"):
        # the angular part of the motion subspace S: the unbounded joint's binding has no .axis
        import pinocchio as pin

        data = joint.createData()
        joint.calc(data, pin.neutral(model))
        local = np.asarray(data.S, dtype=float).reshape(6, -1)[3:6, 0]
    else:
        raise ConfigError(
            f"wheel joint {name!r} is a {kind}; a wheel must be {' or '.join(_WHEEL_KINDS)}"
        )
    axis = model.jointPlacements[jid].rotation @ local
    return axis / np.linalg.norm(axis)


DEFAULT_WHEELS = ("wheel_left_joint", "wheel_right_joint")
"""(left, right) wheel joint names when none are given: TIAGo's (and the paper robot's)."""


def _urdf_movable_joints(urdf_path: Path | None) -> list[str] | None:
    """Names of the URDF's non-fixed joints, in file order (None when it cannot be read)."""
    if urdf_path is None:
        return None
    try:
        root = ET.parse(str(urdf_path)).getroot()
    except (OSError, ET.ParseError):
        return None
    return [j.get("name") for j in root.iter("joint") if j.get("type") not in (None, "fixed")]


def _check_wheel_names(model, names, urdf_path: Path | None, defaults: bool) -> None:
    """ConfigError naming every wheel joint the model lacks, the URDF and its joints.

    The list is the URDF's own movable joints (not the model's, which holds only the
    controlled ones and the internal ``root_joint``), with the closest name to each typo.
    """
    import difflib

    missing = [n for n in names if not model.existJointName(n)]
    if not missing:
        return
    joints = _urdf_movable_joints(urdf_path)
    if joints is None:
        joints = [n for n in model.names[1:] if n != "root_joint"]
    where = f" in {urdf_path}" if urdf_path is not None else ""
    quoted = " and ".join(repr(n) for n in missing)
    if defaults:
        origin = (
            "; these are the default wheel names (TIAGo's), set the robot's own with "
            "[robot] wheels = [left, right]"
        )
    else:
        origin = " (given by [robot] wheels)"
    hints = [
        f"{n!r} -> {close[0]!r}"
        for n in missing
        if (close := difflib.get_close_matches(n, joints, n=1)) and close[0] != n
    ]
    hint = f"; did you mean {', '.join(hints)}?" if hints else ""
    plural = "s" if len(missing) > 1 else ""
    raise ConfigError(
        f"unknown wheel joint{plural} {quoted}{where}{origin}; its movable joints: "
        f"{', '.join(joints) or 'none'}{hint}"
    )


def _urdf_wheel_radius(urdf_path: Path, joint: str) -> float | None:
    """Radius [m] of the first cylinder (collision, then visual) on the wheel joint's child link."""
    try:
        root = ET.parse(str(urdf_path)).getroot()
    except (OSError, ET.ParseError):
        return None
    child = None
    for j in root.iter("joint"):
        if j.get("name") == joint and j.find("child") is not None:
            child = j.find("child").get("link")
    for link in root.iter("link"):
        if link.get("name") != child:
            continue
        for tag in ("collision", "visual"):
            for elem in link.iter(tag):
                cyl = elem.find("geometry/cylinder")
                if cyl is not None and cyl.get("radius") is not None:
                    try:
                        return float(cyl.get("radius"))
                    except ValueError:
                        return None
    return None


class DiffDriveProjection:
    r"""The rolling constraint of one differential-drive model: geometry, S and the projection.

    Built by :meth:`DiffDriveBase.bind`.  All lengths in the base (root joint) frame.

    Attributes:
        radius: Wheel radius R [m].
        half_track: Half the distance between the wheel centres b [m].
        axle: Axle midpoint c (x, y) [m].
        forward: Unit forward direction f (x, y) of the base (axle direction turned -90 deg).
        signs: Roll signs (sigma_r, sigma_l).
        wheel_v: v indices of the (right, left) wheel joints.
        reduced_index: v indices of the reduced velocity nu (every non-root entry).
        S: The constant (nv, nv - 3) map v = S nu.
        A: The constant (3, nv) constraint Jacobian, A v = 0 (A S = 0): lateral velocity at the
            axle, then the rolling of the right and left wheel.
        law: The kinematic tracking law of the base.
    """

    def __init__(self, model, right: str, left: str, radius, half_track, law: KanayamaLaw):
        _check_wheel_names(model, (left, right), None, (left, right) == DEFAULT_WHEELS)
        jids = [model.getJointId(name) for name in (right, left)]
        if jids[0] == jids[1]:
            raise ConfigError(f"the two wheel joints are the same joint {right!r}")
        root = model.getJointId("root_joint") if model.existJointName("root_joint") else 0
        planar = root != 0 and "Planar" in model.joints[root].shortname()
        if not planar or model.joints[root].idx_v != 0:
            raise ConfigError("a diff_drive base needs the planar root joint first in the model")
        axes, centres = [], []
        for name, jid in zip((right, left), jids):
            if model.parents[jid] != root:
                raise ConfigError(
                    f"wheel joint {name!r} is not attached to the base body (its parent joint is "
                    f"{model.names[model.parents[jid]]!r}, need 'root_joint')"
                )
            axes.append(_joint_axis(model, jid))
            centres.append(np.array(model.jointPlacements[jid].translation, dtype=float))
        a_r, a_l = axes
        if np.linalg.norm(np.cross(a_r, a_l)) > 1e-6:
            raise ConfigError(
                f"wheel axes are not parallel: {right!r} turns about {np.round(a_r, 4).tolist()}, "
                f"{left!r} about {np.round(a_l, 4).tolist()} (base frame)"
            )
        if abs(a_r[2]) > 1e-6:
            raise ConfigError(
                f"wheel axis of {right!r} is not horizontal: {np.round(a_r, 4).tolist()} in the "
                "base frame; a wheel must turn about an axis in the base's x-y plane"
            )
        d = centres[1][:2] - centres[0][:2]
        b = 0.5 * float(np.hypot(d[0], d[1]))
        if b > 0:
            n = d / (2.0 * b)
            if abs(abs(float(n @ a_r[:2])) - 1.0) > 1e-6:
                raise ConfigError(
                    f"wheel axes {np.round(a_r, 4).tolist()} do not point along the line from "
                    f"{right!r} to {left!r} ({np.round(n, 4).tolist()}); not a differential drive"
                )
        else:
            n = a_r[:2] / np.linalg.norm(a_r[:2])
        if half_track is None:
            if not b > 0:
                raise ConfigError(
                    f"wheels {right!r} and {left!r} sit at the same place: half-track 0 m; "
                    "a differential drive needs wheels apart (or give half_track > 0 m)"
                )
            half_track = b
        if radius is None:
            raise ConfigError("internal: wheel radius not resolved")
        self.radius = float(radius)
        self.half_track = float(half_track)
        self.axle = 0.5 * (centres[0][:2] + centres[1][:2])
        self.forward = np.array([n[1], -n[0]])
        self.signs = (float(np.sign(a_r[:2] @ n)), float(np.sign(a_l[:2] @ n)))
        self.wheel_names = (right, left)
        self.wheel_v = (int(model.joints[jids[0]].idx_v), int(model.joints[jids[1]].idx_v))
        self.reduced_index = np.arange(3, model.nv, dtype=np.intp)
        self.law = law
        R, hb = self.radius, self.half_track
        (fx, fy), (cx, cy) = self.forward, self.axle
        S = np.zeros((model.nv, model.nv - 3))
        S[3:, :] = np.eye(model.nv - 3)
        for k, sigma, turn in ((0, self.signs[0], 1.0), (1, self.signs[1], -1.0)):
            col = self.wheel_v[k] - 3
            dV, dW = 0.5 * R * sigma, turn * 0.5 * R * sigma / hb
            S[0, col] = dV * fx + dW * cy
            S[1, col] = dV * fy - dW * cx
            S[2, col] = dW
        self.S = S
        A = np.zeros((3, model.nv))
        A[0, :3] = (n[0], n[1], n[0] * -cy + n[1] * cx)  # n . (v_o + w Jz c)
        for row, (k, pc) in enumerate(zip((0, 1), centres), start=1):
            A[row, :3] = (fx, fy, fx * -pc[1] + fy * pc[0])  # f . (v_o + w Jz p_i)
            A[row, self.wheel_v[k]] = -self.signs[k] * R
        self.A = A
        # float tables for the per-step code
        self._sb = [S[i, [self.wheel_v[0] - 3, self.wheel_v[1] - 3]].tolist() for i in range(3)]
        self._beta = math.atan2(fy, fx)

    # -- kinematics ------------------------------------------------------------------------
    def velocity(self, nu) -> np.ndarray:
        """Pinocchio velocity v = S nu for reduced velocities nu (..., nv - 3)."""
        return np.asarray(nu, dtype=float) @ self.S.T

    def wheel_rates(self, V, W):
        """Wheel rates (omega_r, omega_l) [rad/s] for forward speed V [m/s], yaw rate W [rad/s]."""
        (sr, sl), R, b = self.signs, self.radius, self.half_track
        return (V + b * W) / (sr * R), (V - b * W) / (sl * R)

    def lateral_velocity(self, v) -> np.ndarray:
        """Lateral velocity [m/s] of the axle midpoint for Pinocchio velocities v (..., nv)."""
        return np.asarray(v, dtype=float) @ self.A[0]

    # -- dynamics --------------------------------------------------------------------------
    def reduced_dynamics(self, model, data, q, v) -> tuple[np.ndarray, np.ndarray]:
        """(P, S^T h): the reduced inertia S^T M S and the reduced bias S^T h(q, v)."""
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        h = pin.nonLinearEffects(model, data, q, v)
        return self.S.T @ M @ self.S, self.S.T @ h

    def acceleration(self, model, data, q, v, tau) -> np.ndarray:
        r"""Pinocchio acceleration :math:`\dot v = S \dot\nu` under wheel and arm torques tau.

        Solves the reduced dynamics :math:`S^T M S \dot\nu = S^T (B\tau - h)` through
        Pinocchio's KKT solver on :math:`M \dot v + h = B\tau + A^T\lambda`, :math:`A\dot v = 0`
        (one C++ call: CRBA, RNEA and a Cholesky of the reduced system; the root entries of tau
        are ignored, the root is unactuated).

        Args:
            model: The Pinocchio model this projection was bound to.
            data: Its data (overwritten).
            q: Configuration (nq,).
            v: Velocity (nv,), in the range of S.
            tau: Generalized forces (nv,) [N m]; only the wheel and arm entries act.
        """
        tau = np.array(tau, dtype=float)
        tau[:3] = 0.0
        return pin.forwardDynamics(model, data, q, v, tau, self.A, _ZERO3, 0.0)

    def describe(self) -> dict:
        """Plain data of the geometry."""
        return {
            "radius": self.radius,
            "half_track": self.half_track,
            "axle": self.axle.tolist(),
            "forward": self.forward.tolist(),
            "signs": list(self.signs),
        }


_ZERO3 = np.zeros(3)


class DiffDriveBase(Base):
    r"""A differential-drive base: planar root, two driven wheels, rolling without slip.

    Args:
        left_wheel_joint: Name of the left wheel's joint (continuous or revolute).
        right_wheel_joint: Name of the right wheel's joint.
        radius: Wheel radius R [m] (default: the first cylinder on the wheel link in the URDF,
            collision before visual).
        half_track: Half the wheel separation b [m] (default: from the wheel joint origins).
        tracking: The kinematic path-tracking law (default :class:`KanayamaLaw`).

    The base coordinates the controller reports are the planar root's world (x, y, yaw),
    as for the omni base; the wheels are ordinary joints of the model (their angles are states
    and turn in the replay).

    Raises:
        ConfigError: a radius or half-track that is not > 0 (and, on :meth:`bind`, a wheel
            joint that is missing, not revolute/continuous, not on the base, or wheels whose
            axes are not parallel).
    """

    kind = "diff_drive"
    coordinate_names = ("base_x", "base_y", "base_yaw")

    def __init__(
        self,
        left_wheel_joint: str = DEFAULT_WHEELS[0],
        right_wheel_joint: str = DEFAULT_WHEELS[1],
        radius: float | None = None,
        half_track: float | None = None,
        tracking: KanayamaLaw | None = None,
    ) -> None:
        for what, name in (("left_wheel_joint", left_wheel_joint), ("right", right_wheel_joint)):
            if not isinstance(name, str) or not name:
                raise ConfigError(f"{what} must be a joint name, got {name!r}")
        self.left_wheel_joint = left_wheel_joint
        self.right_wheel_joint = right_wheel_joint
        self.radius = _positive("wheel radius", radius, "m")
        self.half_track = _positive("half_track", half_track, "m")
        if tracking is not None and not isinstance(tracking, KanayamaLaw):
            raise ConfigError(f"tracking must be a KanayamaLaw, got {type(tracking).__name__}")
        self.tracking = tracking if tracking is not None else KanayamaLaw()

    @property
    def wheel_joints(self) -> tuple[str, str]:
        """(right, left) wheel joint names."""
        return (self.right_wheel_joint, self.left_wheel_joint)

    def root_joint(self):
        """Pinocchio's planar joint (constrained by the wheels, see the module docs)."""
        return pin.JointModelPlanar()

    def bind(self, model, urdf_path: Path | None = None) -> DiffDriveProjection:
        """The rolling constraint of this base on a loaded Pinocchio model.

        Raises:
            ConfigError: see the class docs; also a radius neither given nor readable.
        """
        radius = self.radius
        pair = (self.left_wheel_joint, self.right_wheel_joint)
        _check_wheel_names(model, pair, urdf_path, pair == DEFAULT_WHEELS)
        if radius is None:
            found = [
                _urdf_wheel_radius(Path(urdf_path), n) if urdf_path else None
                for n in self.wheel_joints
            ]
            if found[0] is None:
                raise ConfigError(
                    f"no wheel radius: the link of {self.right_wheel_joint!r} has no cylinder in "
                    "the URDF (is it a wheel?); give [robot] wheel_radius [m] "
                    "(DiffDriveBase(radius=...) in code)"
                )
            radius = found[0]
            if not radius > 0:
                raise ConfigError(
                    f"wheel radius of {self.right_wheel_joint!r} read from the URDF is "
                    f"{radius!r} m; it must be > 0 (or give [robot] wheel_radius [m])"
                )
        return DiffDriveProjection(
            model,
            self.right_wheel_joint,
            self.left_wheel_joint,
            radius,
            self.half_track,
            self.tracking,
        )

    def options(self) -> dict:
        """Constructor arguments as plain data (stored in result files)."""
        return {
            "left_wheel_joint": self.left_wheel_joint,
            "right_wheel_joint": self.right_wheel_joint,
            "radius": self.radius,
            "half_track": self.half_track,
            "tracking": [self.tracking.kx, self.tracking.ky, self.tracking.ktheta],
        }

    @classmethod
    def from_options(cls, options: dict) -> DiffDriveBase:
        """Inverse of :meth:`options`."""
        opts = dict(options)
        gains = opts.pop("tracking", None)
        law = KanayamaLaw(*gains) if gains is not None else None
        return cls(**opts, tracking=law)

    def __repr__(self) -> str:
        return (
            f"DiffDriveBase({self.left_wheel_joint!r}, {self.right_wheel_joint!r}, "
            f"radius={self.radius!r}, half_track={self.half_track!r})"
        )
