r"""Robot model: a URDF, a base kind and an end-effector frame, on top of Pinocchio.

This is the only layer besides the viewer that touches Pinocchio.  It gives the coupled
base-arm dynamics

.. math:: M(q)\,\dot v + h(q, v) = \tau,

with :math:`M` from CRBA, :math:`h` (Coriolis, centrifugal, gravity) from RNEA
(``nonLinearEffects``) and forward dynamics from ABA, plus the kinematics of one frame.

The model holds the base's coordinates and the *controlled* joints only: every other joint is
locked (see :mod:`smc_mm.robot.reduction`), and a fixed-base arm can be mounted on a planar
base body first (:mod:`smc_mm.robot.mount`).  Robots of example-robot-data come by name
(:meth:`RobotModel.from_name`, presets in :mod:`smc_mm.robot.presets`).
"""

from __future__ import annotations

import contextlib
import functools
import os
import sys
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..bases import Base, base_from_kind
from ..errors import ConfigError, FrameError, UrdfError
from ..resources import packaged_reference, packaged_urdf, resolve_packaged
from .batch_kinematics import batch_frame_positions
from .checks import check_model_physics, check_robot_arguments, check_urdf_file, guard_arguments
from .coordinates import CoordinateMap
from .limits import JointLimits, joint_limits
from .mount import Mount, mounted_urdf
from .passive import PassiveDynamics
from .reduction import read_urdf_joints, reduce_model, shorten
from .variant import ModelVariant

__all__ = ["RobotModel"]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@contextlib.contextmanager
def _captured_stderr_fd() -> Iterator[list[str]]:
    """Capture what C++ code (urdfdom) writes to file descriptor 2 during the block.

    urdfdom reports parse errors on stderr itself before Pinocchio raises; the library turns
    them into the text of one :class:`UrdfError` instead of letting them reach the terminal.
    """
    lines: list[str] = []
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile(mode="w+b") as sink:
        os.dup2(sink.fileno(), 2)
        try:
            yield lines
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            text = sink.read().decode("utf-8", "replace")
            lines.extend(ln.strip() for ln in text.splitlines() if ln.strip())


def _load_pinocchio_model(urdf_path: Path, base: Base):
    check_urdf_file(urdf_path)  # a file, a tree, physical masses, inertias and axes
    root = base.root_joint()
    with _captured_stderr_fd() as parser_output:
        try:
            if root is None:
                model = pin.buildModelFromUrdf(str(urdf_path))
            else:
                model = pin.buildModelFromUrdf(str(urdf_path), root)
            error = None
        except Exception as exc:  # Pinocchio raises ValueError/RuntimeError with long text
            error = exc
    if error is None:
        check_model_physics(model, urdf_path)  # lumped bodies, a positive definite M(q)
        return model
    text = str(error).strip()
    first = text.splitlines()[0] if text else type(error).__name__
    detail = next((ln for ln in parser_output if "error" in ln.lower()), None)
    reason = f"{first} ({detail})" if detail and detail not in first else first
    raise UrdfError(f"cannot parse URDF {urdf_path}: {reason}")


def _apply_variant(model, variant: ModelVariant, ee_frame_id: int) -> None:
    unknown = set(variant.joint_mass_scale) - set(model.names[1:])
    if unknown:
        raise ConfigError(
            f"joint_mass_scale names unknown joint(s) {sorted(unknown)}; "
            f"joints: {', '.join(model.names[1:])}"
        )
    unknown = set(variant.armature) - set(model.names[1:])
    if unknown:
        raise ConfigError(
            f"armature names unknown joint(s) {sorted(unknown)}; joints: {shorten(model.names[1:])}"
        )
    for name, value in variant.armature.items():
        joint = model.joints[model.getJointId(name)]
        if joint.nv != 1:
            raise ConfigError(
                f"armature names {name!r}, a joint with {joint.nv} velocities; it needs 1"
            )
        model.armature[joint.idx_v] = value
    for jid in range(1, model.njoints):
        name = model.names[jid]
        default = 1.0 if name == "root_joint" else variant.mass_scale
        scale = variant.joint_mass_scale.get(name, default)
        if scale != 1.0:
            inertia = model.inertias[jid]
            model.inertias[jid] = pin.Inertia(
                inertia.mass * scale, inertia.lever.copy(), inertia.inertia * scale
            )
    if variant.payload_mass > 0.0:
        frame = model.frames[ee_frame_id]
        r = variant.payload_radius
        payload = pin.Inertia(
            variant.payload_mass, np.zeros(3), np.eye(3) * 0.4 * variant.payload_mass * r * r
        )
        parent = frame.parentJoint
        model.inertias[parent] = model.inertias[parent] + frame.placement.act(payload)


@guard_arguments  # bad arguments to the methods raise our errors, never Boost's
class RobotModel:
    """A mobile manipulator (or fixed arm) built from a URDF.

    Args:
        urdf: Path of the URDF file (default: the paper's ``mm2link.urdf``); with ``mount``, the
            fixed-base arm to mount.
        base: Base kind (``"planar"`` or ``"fixed"``) or a :class:`smc_mm.bases.Base`.
        ee_frame: Name of the end-effector frame.
        variant: Mass scaling and payload (the true plant versus a nominal model), applied to
            the full model before the locked joints are welded.
        joints: Controlled joint names (their order in the model is the URDF's, not the list's).
        chain: ``(from_link, to_frame)``: control the movable joints between the two frames.
        locked: Joint name -> locked value [rad or m] (overrides the posture).
        posture: Where the other joints are locked: ``"zero"`` (URDF zero clipped into the
            limits; default), ``"srdf:<state>"`` or a mapping joint name -> value [rad or m].
        srdf: SRDF file for ``"srdf:<state>"`` postures.
        mount: A :class:`smc_mm.robot.Mount` (or its mapping): mount the arm ``urdf`` on a
            box-shaped base body first.
        name: Preset name this robot was built from (informative; see :meth:`from_name`).

    Without ``joints``/``chain`` every movable joint is controlled except mimic joints and the
    joints they follow (locked) and the joints named in ``locked``.  The wheel joints of a
    ``diff_drive`` base are always controlled.

    Attributes:
        model: The (reduced) Pinocchio model: base root joint plus controlled joints.
        full_model: The Pinocchio model of the whole URDF (variant applied), nothing locked.
        data: Its preallocated data, reused by every call (not thread-safe; build one
            ``RobotModel`` per worker).
        coords: Maps between (q, v) and the tracked coordinates (see
            :mod:`smc_mm.robot.coordinates`).
        coordinate_names: One name per velocity entry (base coordinates, then joint names).
        controlled_joints: Controlled joint names in model order.
        locked_joints: Locked joint -> value [rad or m] (mimic followers included).
        ee_frame_id: Pinocchio index of the end-effector frame.
        passive: The joints' :class:`~smc_mm.robot.passive.PassiveDynamics` (the URDF's
            damping and friction with ``variant.passive == "urdf"``, none otherwise).
        urdf_path: The URDF loaded (the generated one for a mounted arm).
        source_urdf: The URDF given (the arm's for a mounted arm).

    Raises:
        UrdfError: the URDF is missing or malformed.
        FrameError: ``ee_frame`` or a chain end is not a frame (the message lists frames).
        ConfigError: unknown base kind, unsupported, unknown, fixed or mimic joint, a value
            outside the limits, an invalid variant or mount.
    """

    def __init__(
        self,
        urdf: str | Path | None = None,
        base: str | Base = "planar",
        ee_frame: str = "ee",
        variant: ModelVariant | None = None,
        *,
        joints: Sequence[str] | None = None,
        chain: Sequence[str] | None = None,
        locked: Mapping[str, float] | None = None,
        posture: str | Mapping[str, float] | None = None,
        srdf: str | Path | None = None,
        mount: Mount | Mapping | None = None,
        name: str | None = None,
    ) -> None:
        check_robot_arguments(urdf, base, ee_frame, variant)
        self.source_urdf = Path(urdf) if urdf is not None else packaged_urdf()
        self.base = base_from_kind(base) if isinstance(base, str) else base
        self.variant = variant if variant is not None else ModelVariant()
        if mount is not None and not isinstance(mount, Mount):
            if not isinstance(mount, Mapping):
                raise ConfigError(f"mount must be a Mount or a table, got {mount!r}")
            mount = Mount.from_description(mount)
        self.mount: Mount | None = mount
        self.name = name
        self.srdf = None if srdf is None else Path(srdf)
        self._options = dict(
            joints=joints,
            chain=chain,
            locked=locked,
            posture=posture,
            srdf=srdf,
            mount=mount,
            name=name,
        )
        self.urdf_path = (
            mounted_urdf(self.source_urdf, mount) if mount is not None else self.source_urdf
        )
        full = _load_pinocchio_model(self.urdf_path, self.base)
        self.ee_frame = ee_frame
        if not full.existFrame(ee_frame):
            names = [f.name for f in full.frames if f.name != "universe"]
            raise FrameError(f"unknown frame {ee_frame!r}; frames: {shorten(names)}")
        _apply_variant(full, self.variant, full.getFrameId(ee_frame))
        self.full_model = full
        reduction = reduce_model(
            full,
            read_urdf_joints(self.urdf_path),
            joints=joints,
            chain=chain,
            locked=locked,
            posture=posture,
            srdf=srdf,
            also=[v for k, v in self.base.options().items() if k.endswith("_wheel_joint")],
        )
        self.reduction = reduction
        self.model = reduction.model
        self.controlled_joints: tuple[str, ...] = reduction.controlled
        self.locked_joints: dict[str, float] = dict(reduction.locked)
        self.ee_frame_id = self.model.getFrameId(ee_frame)
        self.data = self.model.createData()
        # Non-holonomic bases (diff_drive) bind their rolling constraint to the model here.
        self.rolling = self.base.bind(self.model, self.urdf_path)
        self.coords = CoordinateMap.from_model(self.model)
        names: list[str] = []
        for jid in range(1, self.model.njoints):
            j = self.model.joints[jid]
            if self.model.names[jid] == "root_joint" and j.nv == self.base.nv:
                names += list(self.base.coordinate_names)
            elif j.nv == 1:
                names.append(self.model.names[jid])
            else:
                names += [f"{self.model.names[jid]}_{i}" for i in range(j.nv)]
        self.coordinate_names: tuple[str, ...] = tuple(names)
        self.passive = PassiveDynamics.from_model(
            self.model, names, self.variant.passive, self.variant.friction_speed
        )

    # -- construction helpers ----------------------------------------------------------
    @classmethod
    def from_name(cls, name: str, **overrides) -> RobotModel:
        """A robot of example-robot-data by preset name (``"tiago"``, ``"ur5"``, ``"panda"``...).

        Args:
            name: One of :data:`smc_mm.robot.presets.PRESETS`.
            **overrides: Constructor keywords that replace the preset's (``base``,
                ``ee_frame``, ``joints``, ``chain``, ``locked``, ``posture``, ``mount``, ...).

        Raises:
            ConfigError: unknown name (the message lists the known ones) or keyword.
        """
        from .presets import preset

        return cls(**preset(name).kwargs(**overrides))

    def with_variant(self, variant: ModelVariant) -> RobotModel:
        """The same robot (URDF, base, frame, joints, locks) with another mass variant."""
        return RobotModel(self.source_urdf, self.base, self.ee_frame, variant, **self._options)

    @property
    def posture(self) -> np.ndarray:
        """Reference configuration (nq,): base neutral, controlled joints at the posture."""
        return self.reduction.posture.copy()

    def full_configuration(self, q: np.ndarray) -> np.ndarray:
        """The full model's configuration for q (nq,): locked joints at their values."""
        full, red = self.full_model, self.model
        out = self.reduction.q_full.copy()
        for jid in range(1, red.njoints):
            j = red.joints[jid]
            jf = full.joints[full.getJointId(red.names[jid])]
            out[jf.idx_q : jf.idx_q + jf.nq] = q[j.idx_q : j.idx_q + j.nq]
        return out

    def describe(self) -> dict:
        """Plain data that rebuilds this model (stored in result files).

        Keys: ``urdf`` (``package://`` reference or path; the arm's for a mounted arm),
        ``base``, ``ee_frame``, ``variant``, ``joints`` (controlled, model order), ``locked``
        (every locked joint but mimic followers -> value), ``posture`` (controlled joint ->
        posture value), ``mount`` (:meth:`Mount.describe` or ``None``), ``name`` (preset or
        ``None``), ``base_options`` (for a base kind with options).
        """
        mimic = self.reduction.mimic
        z = self.coords.coordinates(self.reduction.posture)
        posture = {n: float(z[self.joint_v_index(n)]) for n in self.controlled_joints}
        out = {
            "urdf": packaged_reference(self.source_urdf),
            "base": self.base.kind,
            "ee_frame": self.ee_frame,
            "variant": {
                "mass_scale": self.variant.mass_scale,
                "joint_mass_scale": dict(self.variant.joint_mass_scale),
                "payload_mass": self.variant.payload_mass,
                "payload_radius": self.variant.payload_radius,
                "passive": self.variant.passive,
                "friction_speed": self.variant.friction_speed,
                "armature": dict(self.variant.armature),
            },
            "joints": list(self.controlled_joints),
            "locked": {k: v for k, v in self.locked_joints.items() if k not in mimic},
            "posture": posture,
            "mount": None if self.mount is None else self.mount.describe(),
            "name": self.name,
        }
        if self.base.options():
            out["base_options"] = self.base.options()
        return out

    @classmethod
    def from_description(cls, desc: dict) -> RobotModel:
        """Inverse of :meth:`describe` (``package://`` URDFs resolve in this install).

        Descriptions written before joints could be locked (no ``joints`` key) rebuild the
        robot with every joint controlled, as it was.
        """
        urdf = resolve_packaged(desc["urdf"])
        base = base_from_kind(desc["base"], desc.get("base_options"))
        return cls(
            urdf,
            base,
            desc["ee_frame"],
            ModelVariant(**desc["variant"]),
            joints=desc.get("joints"),
            locked=desc.get("locked") or None,
            posture=desc.get("posture") or None,
            mount=desc.get("mount"),
            name=desc.get("name"),
        )

    # -- sizes and index maps ----------------------------------------------------------
    @property
    def nq(self) -> int:
        """Configuration size."""
        return self.model.nq

    @property
    def nv(self) -> int:
        """Velocity size (number of tracked and actuated coordinates)."""
        return self.model.nv

    @functools.cached_property
    def joint_limits(self) -> JointLimits:
        """URDF position, velocity and effort limits per coordinate (see :mod:`.limits`)."""
        return joint_limits(self.model, self.coordinate_names)

    @property
    def frame_names(self) -> tuple[str, ...]:
        """Names of all frames of the model."""
        return tuple(f.name for f in self.model.frames)

    @property
    def arm_joint_names(self) -> tuple[str, ...]:
        """Names of the non-root joints (the arm's; a diff-drive base's wheels are not)."""
        wheels = self.base.wheel_joints
        return tuple(n for n in self.model.names[1:] if n != "root_joint" and n not in wheels)

    @property
    def base_v_index(self) -> np.ndarray:
        """V indices of the base coordinates (empty for a fixed base)."""
        return np.arange(self.base.nv, dtype=np.intp)

    @property
    def arm_v_index(self) -> np.ndarray:
        """V indices of the arm joints (without a diff-drive base's wheels)."""
        if self.rolling is not None:
            wheels = set(self.rolling.wheel_v)
            return np.array([i for i in range(self.base.nv, self.nv) if i not in wheels], np.intp)
        return np.arange(self.base.nv, self.nv, dtype=np.intp)

    @property
    def wheel_v_index(self) -> np.ndarray:
        """V indices of the (right, left) wheels of a diff-drive base (empty otherwise)."""
        return np.array(self.rolling.wheel_v if self.rolling is not None else (), np.intp)

    def joint_q_index(self, name: str) -> int:
        """First q index of a joint."""
        return self.model.joints[self._joint_id(name)].idx_q

    def joint_v_index(self, name: str) -> int:
        """First v index of a joint."""
        return self.model.joints[self._joint_id(name)].idx_v

    @property
    def actuated_v_index(self) -> np.ndarray:
        """Indices into v driven by actuators.

        All of them for a holonomic or fixed base; the wheels and the arm for a diff-drive
        base, whose planar root is unactuated.
        """
        if self.rolling is not None:
            return self.rolling.reduced_index.copy()
        return np.arange(self.nv, dtype=np.intp)

    def index_map(self) -> dict[str, tuple[slice, slice]]:
        """Joint name -> (slice of q, slice of v): Pinocchio's q-index versus v-index layout.

        The planar root takes 4 q entries (x, y, cos, sin) and 3 v entries (vx, vy, wz);
        revolute joints 1 and 1, continuous joints 2 (cos, sin) and 1.
        """
        out = {}
        for jid in range(1, self.model.njoints):
            j = self.model.joints[jid]
            out[self.model.names[jid]] = (
                slice(j.idx_q, j.idx_q + j.nq),
                slice(j.idx_v, j.idx_v + j.nv),
            )
        return out

    def _joint_id(self, name: str) -> int:
        if not self.model.existJointName(name):
            known = shorten(self.model.names[1:])
            if name in self.locked_joints:
                raise ConfigError(f"joint {name!r} is locked; joints: {known}")
            raise ConfigError(f"unknown joint {name!r}; joints: {known}")
        return self.model.getJointId(name)

    def frame_id(self, name: str) -> int:
        """Index of a frame by name (FrameError listing the frames if unknown)."""
        if not self.model.existFrame(name):
            names = [f.name for f in self.model.frames if f.name != "universe"]
            raise FrameError(f"unknown frame {name!r}; frames: {shorten(names)}")
        return self.model.getFrameId(name)

    # -- manifold ------------------------------------------------------------------------
    def neutral(self) -> np.ndarray:
        """Neutral configuration."""
        return pin.neutral(self.model)

    def integrate(self, q: np.ndarray, dv: np.ndarray) -> np.ndarray:
        """Q (+) dv on the configuration manifold (``pin.integrate``)."""
        return pin.integrate(self.model, q, dv)

    def difference(self, q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
        """Tangent vector dv with q0 (+) dv = q1 (``pin.difference``)."""
        return pin.difference(self.model, q0, q1)

    # -- dynamics ----------------------------------------------------------------------
    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Joint-space inertia matrix M(q) [kg, kg m, kg m^2] (CRBA, symmetrised copy)."""
        pin.crba(self.model, self.data, q)
        M = self.data.M
        return np.triu(M) + np.triu(M, 1).T

    def nonlinear_effects(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Bias forces h(q, v) = C(q, v) v + g(q) [N or N m] (RNEA with zero acceleration)."""
        return pin.nonLinearEffects(self.model, self.data, q, v).copy()

    def inverse_dynamics(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        """Tau = M(q) a + h(q, v) (RNEA)."""
        return pin.rnea(self.model, self.data, q, v, a).copy()

    def forward_dynamics(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """dv/dt = M(q)^-1 (tau - h(q, v)) (ABA)."""
        return pin.aba(self.model, self.data, q, v, tau).copy()

    # -- end-effector kinematics ---------------------------------------------------------
    def frame_position(self, q: np.ndarray, frame: str | None = None) -> np.ndarray:
        """World position [m] of a frame (default: the end effector)."""
        fid = self.ee_frame_id if frame is None else self.frame_id(frame)
        pin.forwardKinematics(self.model, self.data, q)
        return pin.updateFramePlacement(self.model, self.data, fid).translation.copy()

    def frame_positions(self, qs: np.ndarray, frame: str | None = None) -> np.ndarray:
        """World positions [m], shape (N, 3), of a frame along configurations qs (N, nq)."""
        fid = self.ee_frame_id if frame is None else self.frame_id(frame)
        fast = batch_frame_positions(self.model, fid, qs)
        if fast is not None:
            return fast
        out = np.empty((len(qs), 3))
        for i, q in enumerate(qs):
            pin.forwardKinematics(self.model, self.data, q)
            out[i] = pin.updateFramePlacement(self.model, self.data, fid).translation
        return out

    def frame_rotations(self, qs: np.ndarray, frame: str | None = None) -> np.ndarray:
        """World rotation matrices, shape (N, 3, 3), of a frame along configurations qs (N, nq)."""
        fid = self.ee_frame_id if frame is None else self.frame_id(frame)
        qs = np.asarray(qs, dtype=float)
        out = np.empty((len(qs), 3, 3))
        for i, q in enumerate(qs):
            pin.forwardKinematics(self.model, self.data, q)
            out[i] = pin.updateFramePlacement(self.model, self.data, fid).rotation
        return out

    def frame_velocity(self, q: np.ndarray, v: np.ndarray, frame: str | None = None) -> np.ndarray:
        """World-aligned linear velocity [m/s] of a frame's origin."""
        fid = self.ee_frame_id if frame is None else self.frame_id(frame)
        pin.forwardKinematics(self.model, self.data, q, v)
        return pin.getFrameVelocity(self.model, self.data, fid, _LWA).linear.copy()

    def frame_acceleration(
        self, q: np.ndarray, v: np.ndarray, a: np.ndarray, frame: str | None = None
    ) -> np.ndarray:
        """World-aligned classical linear acceleration [m/s^2] of a frame's origin."""
        fid = self.ee_frame_id if frame is None else self.frame_id(frame)
        pin.forwardKinematics(self.model, self.data, q, v, a)
        return pin.getFrameClassicalAcceleration(self.model, self.data, fid, _LWA).linear.copy()

    def frame_jacobian(self, q: np.ndarray, frame: str | None = None) -> np.ndarray:
        """6 x nv world-aligned Jacobian of a frame (rows: linear, then angular)."""
        fid = self.ee_frame_id if frame is None else self.frame_id(frame)
        return pin.computeFrameJacobian(self.model, self.data, q, fid, _LWA).copy()

    def frame_jacobian_dot(
        self, q: np.ndarray, v: np.ndarray, frame: str | None = None
    ) -> np.ndarray:
        """Time derivative dJ/dt (6 x nv) of :meth:`frame_jacobian` along velocity v."""
        fid = self.ee_frame_id if frame is None else self.frame_id(frame)
        pin.computeJointJacobiansTimeVariation(self.model, self.data, q, v)
        pin.updateFramePlacements(self.model, self.data)
        return pin.getFrameJacobianTimeVariation(self.model, self.data, fid, _LWA).copy()

    def __repr__(self) -> str:
        return (
            f"RobotModel(urdf={str(self.source_urdf)!r}, base={self.base.kind!r}, "
            f"ee_frame={self.ee_frame!r}, nq={self.nq}, nv={self.nv})"
        )
