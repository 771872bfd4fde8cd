"""Scenario section ``[robot]``: which robot, which base, which joints are controlled.

Keys (all optional; the same meaning as :class:`smc_mm.robot.RobotModel`'s arguments):

``name``
    An example-robot-data preset (``"tiago"``, ``"ur5"``, ``"ur10"``, ``"panda"``,
    ``"kinova"``); the other keys override its fields.
``urdf``, ``base``, ``ee_frame``
    The URDF (path relative to the scenario file, or ``package://...``), the base kind, the
    end-effector frame (default: the paper robot, ``"planar"``, ``"ee"``).
``joints`` or ``chain``
    The controlled joints (a list of names), or ``[from_link, to_frame]``.
``locked``
    A table joint name -> value [rad or m] for joints that are not controlled.
``posture``
    ``"zero"``, ``"srdf:<state>"`` (with ``srdf``, a path) or a table joint name -> value.
``[robot.mount]``
    Mount the (fixed-base) arm on a planar base body: ``mass`` [kg], ``size`` [m, 3 numbers],
    ``inertia`` [kg m^2, 3 principal moments], ``pose`` [m, rad: x, y, z(, roll, pitch, yaw)].
    With a preset that is mounted, the keys given replace the preset's; ``mount = false`` (or
    ``base = "fixed"``) leaves the arm unmounted.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..bases import base_from_kind
from ..errors import ConfigError, FrameError
from ..resources import resolve_packaged
from ..robot import ModelVariant, Mount, RobotModel
from ..robot.presets import preset
from .table import Table

__all__ = ["RobotSpec", "read_robot", "read_robot_spec"]

_PAPER_URDF = "package://smc_mm/urdf/mm2link.urdf"


@dataclass(frozen=True)
class RobotSpec:
    """The ``[robot]`` section, resolved: everything :class:`RobotModel` needs but the variant.

    Attributes:
        urdf: URDF file (the arm's, when mounted).
        base: Base kind.
        ee_frame: End-effector frame.
        name: Preset name, or ``None``.
        joints: Controlled joints, or ``None`` (chain, or every joint).
        chain: ``(from_link, to_frame)``, or ``None``.
        locked: Joint name -> locked value [rad or m].
        posture: ``"zero"``, ``"srdf:<state>"`` or a table, or ``None`` (zero).
        srdf: SRDF file, or ``None``.
        mount: The base body for a fixed-base arm, or ``None``.
        base_options: Options of the base kind (``diff_drive``: wheels, radius, track, ...).
        source: The scenario file (for messages).
        from_preset: The keys whose values came from the preset ``name``, not the file.
    """

    urdf: Path
    base: str = "planar"
    ee_frame: str = "ee"
    name: str | None = None
    joints: tuple[str, ...] | None = None
    chain: tuple[str, str] | None = None
    locked: Mapping[str, float] = field(default_factory=dict, hash=False)
    posture: str | Mapping[str, float] | None = field(default=None, hash=False)
    srdf: Path | None = None
    mount: Mount | None = None
    base_options: Mapping[str, Any] = field(default_factory=dict, hash=False)
    source: str = field(default="", compare=False)
    from_preset: tuple[str, ...] = field(default=(), compare=False)

    def model(self, variant: ModelVariant | None = None) -> RobotModel:
        """Build the robot (with a plant or nominal mass variant).

        Raises:
            FrameError, ConfigError: an end-effector frame or a joint the URDF lacks; when it
                came from the preset, the message says so and names the ``[robot]`` key.
            ConfigError, UrdfError: see :class:`RobotModel`.
        """
        try:
            return self._build(variant)
        except FrameError as exc:
            if "ee_frame" not in self.from_preset or repr(self.ee_frame) not in str(exc):
                raise
            raise FrameError(
                f"{self.source}: robot.ee_frame {self.ee_frame!r} comes from the {self.name!r} "
                f"preset (robot.name) but {self.urdf} has no such frame; set [robot] ee_frame to "
                f"one of its frames: {str(exc).split('frames: ', 1)[-1]}"
            ) from None
        except ConfigError as exc:
            if "joints" not in self.from_preset or not str(exc).startswith("joints: "):
                raise
            raise ConfigError(
                f"{self.source}: robot.{exc} (robot.joints comes from the {self.name!r} preset; "
                f"set [robot] joints for {self.urdf})"
            ) from None

    def _build(self, variant: ModelVariant | None) -> RobotModel:
        return RobotModel(
            self.urdf,
            base_from_kind(self.base, dict(self.base_options) or None),
            self.ee_frame,
            variant,
            joints=None if self.joints is None else list(self.joints),
            chain=self.chain,
            locked=dict(self.locked) or None,
            posture=self.posture if not isinstance(self.posture, Mapping) else dict(self.posture),
            srdf=self.srdf,
            mount=self.mount,
            name=self.name,
        )


def _names(rob: Table, key: str, n: int | None = None):
    value = rob.get(key, list, None)
    if value is None:
        return None
    if not all(isinstance(x, str) for x in value) or (n is not None and len(value) != n):
        want = f"a list of {n} names" if n else "a list of joint names"
        raise ConfigError(f"{rob.source}: {rob.key(key)} must be {want}, got {value!r}")
    if not value:
        raise ConfigError(
            f"{rob.source}: {rob.key(key)} is empty; list at least one joint to control, or "
            "remove the key to control every movable joint"
        )
    return tuple(value)


def _numbers(rob: Table, key: str) -> dict[str, float] | None:
    value = rob.get(key, dict, None)
    if value is None:
        return None
    for name, x in value.items():
        if isinstance(x, bool) or not isinstance(x, (int, float)):
            raise ConfigError(
                f"{rob.source}: {rob.key(key)}.{name} must be a number [rad or m], got {x!r}"
            )
    return {str(k): float(x) for k, x in value.items()}


def _mount(rob: Table, default: Mount | None, base: str, explicit_base: bool) -> Mount | None:
    raw = rob.data.get("mount", dataclasses.MISSING)
    if raw is False:
        rob.seen.add("mount")
        return None
    if raw is dataclasses.MISSING:
        return None if (explicit_base and base == "fixed") else default
    mt = rob.sub("mount")
    fields = {}
    for key in ("mass",):
        if key in mt.data:
            fields[key] = mt.get(key, float)
    for key in ("size", "inertia", "pose"):
        if key in mt.data:
            fields[key] = mt.floats(key)
    mt.finish()
    try:
        return dataclasses.replace(default or Mount(), **fields)
    except ConfigError as exc:
        raise ConfigError(f"{rob.source}: [{rob.key('mount')}] {exc}") from None


def read_robot_spec(rob: Table, base_dir: Path | None) -> RobotSpec:
    """The ``[robot]`` section as a :class:`RobotSpec` (see the module docs for the keys).

    Raises:
        ConfigError: unknown key or preset name, a value of the wrong type, joints and chain
            both given.
    """
    name = rob.get("name", str, None)
    kw: dict = {}
    if name is not None:
        try:
            kw = preset(name).kwargs()
        except ConfigError as exc:
            raise ConfigError(f"{rob.source}: {rob.key('name')}: {exc}") from None
    urdf = rob.get("urdf", str, None)
    path = resolve_packaged(urdf, base_dir) if urdf is not None else kw.get("urdf")
    base = rob.get("base", str, None)
    explicit_base = base is not None
    base = base if base is not None else kw.get("base", "planar")
    ee_frame = rob.get("ee_frame", str, kw.get("ee_frame", "ee"))
    joints = _names(rob, "joints")
    chain = _names(rob, "chain", 2)
    if joints is not None and chain is not None:
        raise ConfigError(f"{rob.source}: {rob.path}: give joints or chain, not both")
    if joints is None and chain is None and kw.get("joints") is not None:
        joints = tuple(kw["joints"])
    locked = _numbers(rob, "locked")
    posture = rob.get("posture", (str, dict), None)
    if isinstance(posture, dict):
        posture = _numbers(rob, "posture")
    srdf = rob.get("srdf", str, None)
    srdf_path = resolve_packaged(srdf, base_dir) if srdf is not None else kw.get("srdf")
    mount = _mount(rob, kw.get("mount"), base, explicit_base)
    from_preset = tuple(k for k in ("urdf", "ee_frame", "joints") if kw and k not in rob.data)
    rob.finish()
    return RobotSpec(
        urdf=path if path is not None else resolve_packaged(_PAPER_URDF, base_dir),
        base=base,
        ee_frame=ee_frame,
        name=name,
        joints=joints,
        chain=chain,
        locked=locked if locked is not None else dict(kw.get("locked") or {}),
        posture=posture if posture is not None else kw.get("posture"),
        srdf=srdf_path,
        mount=mount,
        source=rob.source,
        from_preset=from_preset,
    )


def read_robot(rob: Table, base_dir: Path | None) -> tuple[Path, str, str]:
    """(URDF path, base kind, end-effector frame) of the ``[robot]`` section."""
    spec = read_robot_spec(rob, base_dir)
    return spec.urdf, spec.base, spec.ee_frame
