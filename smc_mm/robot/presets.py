"""Robots by name: presets for the example-robot-data robots a user would put on a base.

A preset says which URDF of the ``example-robot-data`` wheel to load (found under its installed
``cmeel.prefix/share/example-robot-data``), the end-effector frame, the controlled joints, the
posture the other joints are locked at, and the default base kind; arms with a fixed base are
mounted on a planar base body (:class:`smc_mm.robot.Mount`).  Every field can be overridden:
``RobotModel.from_name("panda", ee_frame="panda_link8")`` or in a scenario's ``[robot]``.

======  ==============================================  ===================  ==================
name    controlled joints                               posture              base
======  ==============================================  ===================  ==================
tiago   torso_lift_joint, arm_1..7_joint (hand, head,   PAL's "home" (arm    its own (planar,
        wheels locked)                                  tucked), torso 0.15  holonomic for now)
ur5     the 6 arm joints                                elbow up, tool down  mounted, planar
ur10    the 6 arm joints                                elbow up, tool down  mounted, planar
panda   panda_joint1..7 (fingers locked, 1 mm open)     SRDF "default"       mounted, planar
kinova  j2s6s200_joint_1..6 (1, 4, 6 continuous)        SRDF "arm_up" (*)    mounted, planar
======  ==============================================  ===================  ==================

(*) The Kinova SRDF's "arm_up" puts joint 3 at -pi/2, outside its URDF limits [0.33, 5.95] rad;
the preset uses the same angle plus 2 pi.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from ..errors import ConfigError
from ..resources import example_robot_data_dir
from .mount import Mount

__all__ = ["PRESETS", "RobotPreset", "preset"]

_KEYWORDS = (
    "urdf",
    "base",
    "ee_frame",
    "variant",
    "joints",
    "chain",
    "locked",
    "posture",
    "srdf",
    "mount",
)

_HALF_PI = 1.5707963267948966
_UR_READY = {
    "shoulder_pan_joint": 0.0,
    "shoulder_lift_joint": -_HALF_PI,
    "elbow_joint": _HALF_PI,
    "wrist_1_joint": -_HALF_PI,
    "wrist_2_joint": -_HALF_PI,
    "wrist_3_joint": 0.0,
}
_UR_JOINTS = tuple(_UR_READY)


@dataclass(frozen=True)
class RobotPreset:
    """How to build one example-robot-data robot.

    Attributes:
        name: Preset name.
        urdf: URDF path relative to example-robot-data's share folder.
        ee_frame: End-effector frame.
        joints: Controlled joints.
        posture: ``"srdf:<state>"``, ``"zero"`` or a table joint -> value [rad or m].
        srdf: SRDF path relative to the share folder, or ``None``.
        base: Default base kind.
        mount: Base body for a fixed-base arm, or ``None`` (the robot has its own base).
        summary: One line for listings.
    """

    name: str
    urdf: str
    ee_frame: str
    joints: tuple[str, ...]
    posture: str | Mapping[str, float] = "zero"
    srdf: str | None = None
    base: str = "planar"
    mount: Mount | None = None
    summary: str = ""
    locked: Mapping[str, float] = field(default_factory=dict, hash=False)

    def kwargs(self, **overrides) -> dict:
        """:class:`~smc_mm.robot.RobotModel` keywords, the preset's replaced by ``overrides``.

        Raises:
            ConfigError: an override is not a constructor keyword.
        """
        unknown = sorted(set(overrides) - set(_KEYWORDS))
        if unknown:
            raise ConfigError(
                f"unknown keyword(s) {unknown} for robot {self.name!r}; "
                f"valid: {', '.join(_KEYWORDS)}"
            )
        share = example_robot_data_dir()
        out = {
            "urdf": share / self.urdf,
            "base": self.base,
            "ee_frame": self.ee_frame,
            "joints": list(self.joints),
            "posture": self.posture if isinstance(self.posture, str) else dict(self.posture),
            "srdf": None if self.srdf is None else share / self.srdf,
            "mount": self.mount,
            "locked": dict(self.locked) or None,
            "name": self.name,
        }
        if "chain" in overrides:
            out.pop("joints")
        out.update(overrides)
        return out


PRESETS: dict[str, RobotPreset] = {
    p.name: p
    for p in (
        RobotPreset(
            name="tiago",
            urdf="robots/tiago_description/robots/tiago.urdf",
            ee_frame="hand_grasping_frame",
            joints=("torso_lift_joint", *(f"arm_{i}_joint" for i in range(1, 8))),
            posture={
                "torso_lift_joint": 0.15,
                "arm_1_joint": 0.20,
                "arm_2_joint": -1.34,
                "arm_3_joint": -0.20,
                "arm_4_joint": 1.94,
                "arm_5_joint": -1.57,
                "arm_6_joint": 1.37,
                "arm_7_joint": 0.0,
            },
            summary="PAL TIAGo (hey5 hand): torso + 7-joint arm on its own base",
        ),
        RobotPreset(
            name="ur5",
            urdf="robots/ur_description/urdf/ur5_robot.urdf",
            ee_frame="tool0",
            joints=_UR_JOINTS,
            posture=dict(_UR_READY),
            mount=Mount(),
            summary="Universal Robots UR5 on a planar base",
        ),
        RobotPreset(
            name="ur10",
            urdf="robots/ur_description/urdf/ur10_robot.urdf",
            ee_frame="tool0",
            joints=_UR_JOINTS,
            posture=dict(_UR_READY),
            mount=Mount(mass=50.0, size=(0.8, 0.6, 0.3)),
            summary="Universal Robots UR10 on a planar base",
        ),
        RobotPreset(
            name="panda",
            urdf="robots/panda_description/urdf/panda.urdf",
            ee_frame="panda_hand_tcp",
            joints=tuple(f"panda_joint{i}" for i in range(1, 8)),
            posture="srdf:default",
            srdf="robots/panda_description/srdf/panda.srdf",
            mount=Mount(),
            summary="Franka Emika Panda (hand, fingers locked) on a planar base",
        ),
        RobotPreset(
            name="kinova",
            urdf="robots/kinova_description/robots/kinova.urdf",
            ee_frame="j2s6s200_end_effector",
            joints=tuple(f"j2s6s200_joint_{i}" for i in range(1, 7)),
            # the SRDF's "arm_up", with joint 3's -pi/2 moved by 2 pi into its limits [0.33, 5.95]
            posture={
                "j2s6s200_joint_1": 1.5707,
                "j2s6s200_joint_2": 2.618,
                "j2s6s200_joint_3": 4.7125,
                "j2s6s200_joint_4": 3.1415,
                "j2s6s200_joint_5": 2.618,
                "j2s6s200_joint_6": 0.0,
            },
            mount=Mount(mass=20.0, size=(0.5, 0.4, 0.3)),
            summary="Kinova Jaco2 j2s6s200 (joints 1, 4, 6 continuous) on a planar base",
        ),
    )
}


def preset(name: str) -> RobotPreset:
    """The preset called ``name``.

    Raises:
        ConfigError: unknown name (the message lists the known ones).
    """
    if name not in PRESETS:
        raise ConfigError(f"unknown robot {name!r}; known robots: {', '.join(sorted(PRESETS))}")
    return PRESETS[name]
