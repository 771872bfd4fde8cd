"""joint_reference reproduces the end-effector target through Pinocchio's forward kinematics."""

from __future__ import annotations

import numpy as np
import pytest
from paths import TurningBase

from smc_mm.errors import ConfigError, UnreachableError
from smc_mm.reference import JointReference, joint_reference, two_link_geometry
from smc_mm.robot import RobotModel
from smc_mm.trajectories import CirclePath, StraightLinePath

# The spec's scenario: base along x at 0.1 m/s, circle r = 0.15 m, T = 5 s, centre 0.6 m ahead
# of joint 1 (at x = 0.25 in the base frame), moving with the base, at the joint height 0.3 m.
LINE = StraightLinePath(speed=0.1)
CIRCLE = CirclePath(center=(0.85, 0.0, 0.3), radius=0.15, period=5.0)

VERTICAL_ARM_URDF = """<?xml version="1.0"?>
<robot name="vertical_2r">
  <link name="base_link">
    <inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
  </link>
  <link name="link_1">
    <inertial><origin xyz="0.2 0 0"/><mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="link_2">
    <inertial><origin xyz="0.2 0 0"/><mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="ee"/>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/><child link="link_1"/>
    <origin xyz="0 0 0.5" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" effort="10" velocity="3"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/><child link="link_2"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" effort="10" velocity="3"/>
  </joint>
  <joint name="ee_fixed" type="fixed">
    <parent link="link_2"/><child link="ee"/><origin xyz="0.4 0 0"/>
  </joint>
</robot>
"""


@pytest.fixture(scope="module")
def robot() -> RobotModel:
    return RobotModel()


@pytest.fixture(scope="module")
def fixed_robot() -> RobotModel:
    return RobotModel(base="fixed")


def forward(robot: RobotModel, ref, stride: int = 1) -> tuple[np.ndarray, ...]:
    """Pinocchio's ee position, velocity and acceleration along the reference, and the targets."""
    idx = np.arange(0, ref.n, stride)
    p, v, a = (np.empty((idx.size, 3)) for _ in range(3))
    for i, k in enumerate(idx):
        q = robot.coords.configuration(ref.z[k])
        vel = robot.coords.velocity(ref.z[k], ref.zd[k])
        acc = robot.coords.tangent_acceleration(q, vel, ref.zdd[k])
        p[i] = robot.frame_position(q)
        v[i] = robot.frame_velocity(q, vel)
        a[i] = robot.frame_acceleration(q, vel, acc)
    return p, v, a, ref.ee.p[idx], ref.ee.v[idx], ref.ee.a[idx]


def assert_reproduces_target(robot: RobotModel, ref, stride: int = 1, atol: float = 1e-9) -> None:
    p, v, a, pt, vt, at = forward(robot, ref, stride)
    np.testing.assert_allclose(p, pt, atol=atol, rtol=0)
    np.testing.assert_allclose(v, vt, atol=atol, rtol=0)
    np.testing.assert_allclose(a, at, atol=atol, rtol=0)


def test_geometry_of_mm2link_matches_the_spec(robot):
    """The 2R geometry read off the model is robot_spec.md's: B = 0.25, L1 = L2 = 0.5, h = 0.3."""
    geom = two_link_geometry(robot)
    assert geom.joint1 == "joint_1"
    np.testing.assert_allclose(geom.origin, [0.25, 0.0, 0.3])
    assert (geom.l1, geom.l2, geom.height, geom.offsets) == (0.5, 0.5, 0.3, (0.0, 0.0))


def test_paper_scenario_reproduces_target_through_pinocchio(robot):
    """On the spec's scenario at 1 kHz for 10 s, FK of the reference is the ee target."""
    t = np.linspace(0.0, 10.0, 10001)
    ref = joint_reference(robot, t, LINE, CIRCLE)
    assert ref.ik == "analytic"
    assert ref.z.shape == ref.zd.shape == ref.zdd.shape == (10001, 5)
    base = LINE.evaluate(t)
    np.testing.assert_array_equal(ref.z[:, :3], base.p)
    np.testing.assert_array_equal(ref.zd[:, :3], base.v)
    np.testing.assert_array_equal(ref.zdd[:, :3], base.a)
    centre = np.column_stack([0.85 + 0.1 * t, np.zeros_like(t), np.full_like(t, 0.3)])
    np.testing.assert_allclose(np.linalg.norm(ref.ee.p - centre, axis=1), 0.15)
    assert_reproduces_target(robot, ref, stride=10)
    assert np.all(ref.z[:, 4] > 0)  # elbow up


@pytest.mark.parametrize("elbow", ["up", "down"])
def test_turning_base_reproduces_target_through_pinocchio(robot, elbow):
    """With a base that moves and turns (yaw = 0.3 sin t) the reference stays exact."""
    t = np.linspace(0.0, 8.0, 401)
    ref = joint_reference(robot, t, TurningBase(), CIRCLE, elbow=elbow)
    assert_reproduces_target(robot, ref)
    assert np.all(np.sign(ref.z[:, 4]) == (1 if elbow == "up" else -1))


def test_reference_rates_match_finite_differences(robot):
    """zd and zdd equal central differences of z and zd (turning base)."""
    t = np.linspace(0.0, 8.0, 81)
    h = 1e-5
    ref = lambda x: joint_reference(robot, x, TurningBase(), CIRCLE)  # noqa: E731
    r, rp, rm = ref(t), ref(t + h), ref(t - h)
    np.testing.assert_allclose(r.zd, (rp.z - rm.z) / (2 * h), atol=1e-8)
    np.testing.assert_allclose(r.zdd, (rp.zd - rm.zd) / (2 * h), atol=1e-8)


@pytest.mark.parametrize("elbow", ["up", "down"])
def test_pinocchio_ik_agrees_with_analytic_reference(robot, elbow):
    """ik='pinocchio' and ik='analytic' give the same reference on mm2link (turning base)."""
    t = np.linspace(0.0, 5.0, 251)
    a = joint_reference(robot, t, TurningBase(), CIRCLE, ik="analytic", elbow=elbow)
    p = joint_reference(robot, t, TurningBase(), CIRCLE, ik="pinocchio", elbow=elbow)
    assert (a.ik, p.ik) == ("analytic", "pinocchio")
    np.testing.assert_allclose(p.z, a.z, atol=1e-9)
    np.testing.assert_allclose(p.zd, a.zd, atol=1e-8)
    np.testing.assert_allclose(p.zdd, a.zdd, atol=1e-8)


@pytest.mark.parametrize("moves_with_base", [False, True])
def test_fixed_base_reproduces_target(fixed_robot, moves_with_base):
    """A fixed base has zero base pose, only arm coordinates, and FK reproduces the target."""
    t = np.linspace(0.0, 5.0, 101)
    circle = CirclePath((0.85, 0.0, 0.3), 0.15, 5.0, moves_with_base=moves_with_base)
    ref = joint_reference(fixed_robot, t, None, circle)
    assert ref.z.shape == (101, 2)
    for arr in ref.base:
        np.testing.assert_array_equal(arr, 0.0)
    assert_reproduces_target(fixed_robot, ref)


def test_fixed_base_rejects_a_base_path(fixed_robot):
    """A fixed-base robot with a base path is a configuration error."""
    with pytest.raises(ConfigError, match="fixed base: base_path must be None"):
        joint_reference(fixed_robot, np.zeros(3), LINE, CIRCLE)


def test_planar_base_needs_a_base_path(robot):
    """A planar-base robot without a base path is a configuration error."""
    with pytest.raises(ConfigError, match="planar base: give a base_path"):
        joint_reference(robot, np.zeros(3), None, CIRCLE)


def test_unreachable_target_names_time_and_distance(robot):
    """A circle out of the arm's reach raises UnreachableError with time and distance."""
    t = np.linspace(0.0, 5.0, 11)
    # Centre 0.9 m from joint 1, start 0.75 m away; at t = 2 s (angle 1.8 pi) the distance is
    # sqrt(0.9^2 + 0.15^2 + 2 0.9 0.15 cos(0.2 pi)) = 1.02515 m > 1 m, the first sample beyond.
    far = CirclePath((1.15, 0.0, 0.3), 0.15, 5.0, phase=np.pi)
    with pytest.raises(UnreachableError) as info:
        joint_reference(robot, t, StraightLinePath(speed=0.0), far)
    assert str(info.value) == (
        "end-effector target out of reach at t = 2.000 s: distance 1.0252 m from joint_1, "
        "reachable 0.0000..1.0000 m"
    )


def test_target_off_the_arm_plane_is_unreachable(robot):
    """A circle above the arm's plane raises UnreachableError naming the height."""
    high = CirclePath((0.85, 0.0, 0.4), 0.15, 5.0)
    with pytest.raises(UnreachableError, match=r"t = 0\.000 s: it is \+0\.1000 m off the arm"):
        joint_reference(robot, np.linspace(0, 1, 3), LINE, high)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"ik": "numeric"}, "unknown ik 'numeric'; valid: analytic, auto, pinocchio"),
        ({"elbow": "sideways"}, "unknown elbow 'sideways'; valid: down, up"),
    ],
)
def test_bad_choices_raise_config_error(robot, kwargs, message):
    """Unknown ik or elbow choices raise ConfigError listing the valid ones."""
    with pytest.raises(ConfigError) as info:
        joint_reference(robot, np.zeros(2), LINE, CIRCLE, **kwargs)
    assert str(info.value) == message


def test_analytic_ik_on_an_unfit_frame_is_a_config_error():
    """ik='analytic' with the ee frame on joint 2's axis (zero link 2) is refused."""
    robot = RobotModel(ee_frame="link_2")
    with pytest.raises(ConfigError, match="ik='analytic' does not fit this robot: a link has zero"):
        joint_reference(robot, np.zeros(2), LINE, CIRCLE, ik="analytic")


def test_auto_picks_pinocchio_for_a_vertical_arm(tmp_path):
    """A 2R arm in a vertical plane is not analytic-fit; 'auto' solves it with Pinocchio."""
    urdf = tmp_path / "vertical_2r.urdf"
    urdf.write_text(VERTICAL_ARM_URDF)
    robot = RobotModel(urdf, base="fixed")
    circle = CirclePath((0.5, 0.0, 0.6), 0.15, 4.0, plane="xz", moves_with_base=False)
    t = np.linspace(0.0, 4.0, 81)
    with pytest.raises(ConfigError, match="tilts the z axis"):
        joint_reference(robot, t, None, circle, ik="analytic")
    ref = joint_reference(robot, t, None, circle)
    assert ref.ik == "pinocchio"
    assert_reproduces_target(robot, ref)


def test_joint_reference_checks_its_shapes(robot):
    """A hand-built JointReference with mismatched shapes raises ConfigError."""
    ok = joint_reference(robot, np.linspace(0, 1, 4), LINE, CIRCLE)
    with pytest.raises(ConfigError, match=r"zdd must have the shape of z \(4, 5\), got \(4, 4\)"):
        JointReference(ok.t, ok.z, ok.zd, ok.zdd[:, :4], ok.ee, ok.base)
