"""The IK reference keeps the joints' URDF velocity limits (and a stated acceleration bound).

Truths: the velocity limits read straight off the Pinocchio model (``model.velocityLimit``),
Pinocchio's forward kinematics of the reference, central differences of the reference's own
positions and rates.  Robots and paths whose reference with uniform posture weights breaks a
limit: TIAGo's gripper on a 0.08 m circle at 0.13 m/s low in front of it (the torso, limited
to 0.07 m/s, over its limit), a UR5 figure-eight fast enough that no posture keeps its
shoulder inside.  Every example scenario and preset is checked too.
"""

from __future__ import annotations

import functools
import re
import warnings
from pathlib import Path

import numpy as np
import pytest

from smc_mm.errors import ConfigError, UnreachableError
from smc_mm.ik import IKOptions
from smc_mm.reference import joint_reference
from smc_mm.robot import RobotModel
from smc_mm.runner import prepare
from smc_mm.scenario.core import load_scenario
from smc_mm.trajectories import ArcPath, CirclePath, FigureEightPath, StraightLinePath

DT = 1e-3
EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
PERIOD = 2 * np.pi * 0.08 / 0.13  # [s] 0.08 m circle at 0.13 m/s


def _urdf_velocity(robot: RobotModel) -> np.ndarray:
    """The arm's URDF velocity limits, read off the model by each joint's idx_v."""
    model = robot.model
    return np.array(
        [
            model.velocityLimit[model.joints[model.getJointId(n)].idx_v]
            for n in robot.arm_joint_names
        ]
    )


def _tiago(options: IKOptions, duration: float = 0.8):
    """TIAGo's gripper circle from t = 3.2 s on (where the torso is fastest)."""
    robot = RobotModel.from_name("tiago")
    t = np.arange(3.2, 3.2 + duration + DT / 2, DT)
    base = ArcPath(center=(0.0, 1.5), radius=1.5, speed=0.1, ramp_time=1.0)
    circle = CirclePath((0.75, 0.0, 0.7), 0.08, PERIOD, plane="xz")
    return robot, joint_reference(robot, t, base, circle, ik="pinocchio", options=options)


@functools.cache
def _tiago_limited():
    return _tiago(IKOptions())


def test_tiago_circle_breaks_the_torso_limit_with_uniform_weights():
    """Premise: without the bound (fraction 100) the torso exceeds its 0.07 m/s URDF limit."""
    robot, ref = _tiago(IKOptions(velocity_fraction=100.0))
    arm = ref.zd[:, robot.base.nv :]
    torso = robot.arm_joint_names.index("torso_lift_joint")
    assert np.max(np.abs(arm[:, torso])) > _urdf_velocity(robot)[torso]


def test_tiago_circle_reference_stays_inside_0_9_of_every_limit():
    """With the default fraction 0.9 every arm joint's rate is within 0.9 x its URDF limit."""
    robot, ref = _tiago_limited()
    arm = ref.zd[:, robot.base.nv :]
    assert np.all(np.max(np.abs(arm), axis=0) <= 0.9 * _urdf_velocity(robot))


def test_tiago_limited_reference_is_exact_and_consistent():
    """The limited reference still hits the path (< 1e-12 m) and z', z'' are its derivatives."""
    robot, ref = _tiago_limited()
    fk = robot.frame_positions(robot.coords.configuration(ref.z))
    assert np.max(np.linalg.norm(fk - ref.ee.p, axis=1)) < 1e-12
    for x, xd in ((ref.z, ref.zd), (ref.zd, ref.zdd)):
        cd = (x[2:] - x[:-2]) / (2 * DT)
        assert np.max(np.abs(cd - xd[1:-1])) / np.max(np.abs(xd)) < 1e-5


def test_fast_ur5_figure_eight_that_no_posture_keeps_inside_is_one_message():
    """A 1 s figure-eight: shoulder needs > 0.9 x its limit whatever the posture: one line."""
    robot = RobotModel.from_name("ur5")
    t = np.arange(0.0, 0.8 + DT / 2, DT)
    eight = FigureEightPath((0.5, 0.0, 0.4), 0.15, 0.1, 1.0, normal=(1.0, 1.0, 1.0))
    with pytest.raises(UnreachableError) as info:
        joint_reference(robot, t, StraightLinePath(speed=0.1), eight)
    msg = str(info.value)
    assert "\n" not in msg
    m = re.search(
        r"at t = ([\d.]+) s: (\w+) needs ([\d.]+) rad/s, over 0.9 x its URDF limit "
        r"([\d.]+) rad/s",
        msg,
    )
    assert m, msg
    assert m.group(2) in robot.arm_joint_names
    limit = _urdf_velocity(robot)[robot.arm_joint_names.index(m.group(2))]
    assert float(m.group(4)) == pytest.approx(limit, rel=1e-3)
    assert float(m.group(3)) > 0.9 * limit


def test_acceleration_bound_that_cannot_hold_is_named():
    """max_acceleration = 0.01 rad/s^2 on every joint cannot hold on the circle: its message."""
    with pytest.raises(UnreachableError, match=r"joint acceleration limits at t = .* rad/s\^2"):
        _tiago(IKOptions(max_acceleration={"default": 0.01}), duration=0.1)


def test_acceleration_bound_is_kept_where_it_can_be():
    """A bound of 1.5 x the unbounded peak of the arm joints is met by the reference."""
    robot, free = _tiago(IKOptions(), duration=0.3)
    peak = float(np.max(np.abs(free.zdd[:, robot.base.nv + 1 :])))
    _, ref = _tiago(IKOptions(max_acceleration={"default": 1.5 * peak}), duration=0.3)
    assert np.max(np.abs(ref.zdd[:, robot.base.nv :])) <= 1.5 * peak


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"velocity_fraction": 0.0}, "velocity_fraction must be > 0"),
        ({"max_acceleration": {"default": -1.0}}, "max_acceleration.default must be > 0"),
        ({"max_acceleration": [1.0]}, "max_acceleration must map joint names"),
    ],
)
def test_rate_options_reject_bad_values(kwargs, message):
    """Bad bounds are one ConfigError naming the key and the value."""
    with pytest.raises(ConfigError, match=re.escape(message)):
        IKOptions(**kwargs)


def test_acceleration_bound_of_an_unknown_joint_lists_the_arm_joints():
    """max_acceleration naming a joint the arm does not have lists the arm's joints."""
    with pytest.raises(ConfigError, match=r"unknown joint 'elbow'; arm joints: torso_lift_joint"):
        _tiago(IKOptions(max_acceleration={"elbow": 1.0}), duration=0.05)


@pytest.mark.parametrize("name", sorted(p.name for p in EXAMPLES.glob("*.toml")))
def test_every_example_reference_is_inside_the_velocity_limits_without_warnings(name):
    """Each example's reference: every joint within 0.9 x its URDF limit, no warning raised."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        prepared = prepare(load_scenario(EXAMPLES / name))
    robot, ref = prepared.plant, prepared.reference
    limit = np.asarray(robot.joint_limits.velocity)
    arm = robot.arm_v_index
    assert np.all(np.max(np.abs(ref.zd[:, arm]), axis=0) <= 0.9 * limit[arm] + 1e-12)
