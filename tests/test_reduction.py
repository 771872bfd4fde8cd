"""Locked joints: the reduced model against the full one, joint selection, postures, bad input."""

from __future__ import annotations

import json

import numpy as np
import pinocchio as pin
import pytest

from smc_mm.errors import ConfigError, FrameError
from smc_mm.robot import RobotModel
from smc_mm.robot.reduction import shorten

# A mobile arm with every joint kind: a lift (prismatic), a revolute, a continuous joint, a
# second revolute, a head (revolute, off the arm) and a two-finger gripper whose right finger
# mimics the left one (multiplier -1, offset 0.01).  Inertias are off-axis so M is full.
ARM_URDF = """<?xml version="1.0"?>
<robot name="kinds">
  <link name="base_link">
    <inertial><origin xyz="0.05 0 0.2"/><mass value="25"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1.2" iyz="0" izz="0.9"/></inertial>
  </link>
  <link name="lift_link">
    <inertial><origin xyz="0 0.02 0.1"/><mass value="4"/>
      <inertia ixx="0.05" ixy="0.001" ixz="0" iyy="0.04" iyz="0" izz="0.03"/></inertial>
  </link>
  <link name="link_1">
    <inertial><origin xyz="0.15 0.01 0"/><mass value="2"/>
      <inertia ixx="0.01" ixy="0.002" ixz="0.001" iyy="0.02" iyz="0" izz="0.025"/></inertial>
  </link>
  <link name="link_2">
    <inertial><origin xyz="0.2 0 0.02"/><mass value="1.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0.001" iyy="0.015" iyz="0" izz="0.012"/></inertial>
  </link>
  <link name="link_3">
    <inertial><origin xyz="0.1 0.01 0"/><mass value="0.8"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.006"/></inertial>
  </link>
  <link name="finger_l">
    <inertial><origin xyz="0.02 0 0"/><mass value="0.1"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
  </link>
  <link name="finger_r">
    <inertial><origin xyz="0.02 0 0"/><mass value="0.1"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
  </link>
  <link name="head_link">
    <inertial><origin xyz="0.05 0 0.05"/><mass value="1.2"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><origin xyz="0.05 0 0"/><geometry><box size="0.1 0.2 0.1"/></geometry></visual>
  </link>
  <link name="ee"/>
  <joint name="lift" type="prismatic">
    <parent link="base_link"/><child link="lift_link"/><origin xyz="0.1 0 0.3"/>
    <axis xyz="0 0 1"/><limit lower="0" upper="0.4" effort="500" velocity="0.1"/>
  </joint>
  <joint name="j1" type="revolute">
    <parent link="lift_link"/><child link="link_1"/><origin xyz="0 0 0.2"/>
    <axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="40" velocity="2"/>
  </joint>
  <joint name="j2" type="continuous">
    <parent link="link_1"/><child link="link_2"/><origin xyz="0.3 0 0" rpy="0.2 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="link_2"/><child link="link_3"/><origin xyz="0.35 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" effort="10" velocity="3"/>
  </joint>
  <joint name="tool" type="fixed">
    <parent link="link_3"/><child link="ee"/><origin xyz="0.2 0 0"/>
  </joint>
  <joint name="finger_l_joint" type="prismatic">
    <parent link="link_3"/><child link="finger_l"/><origin xyz="0.15 0.02 0"/>
    <axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="20" velocity="0.1"/>
  </joint>
  <joint name="finger_r_joint" type="prismatic">
    <parent link="link_3"/><child link="finger_r"/><origin xyz="0.15 -0.02 0"/>
    <axis xyz="0 1 0"/><limit lower="-0.04" upper="0.01" effort="20" velocity="0.1"/>
    <mimic joint="finger_l_joint" multiplier="-1" offset="0.01"/>
  </joint>
  <joint name="head" type="revolute">
    <parent link="base_link"/><child link="head_link"/><origin xyz="0 0 1.0"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="5" velocity="1"/>
  </joint>
</robot>
"""

SRDF = """<?xml version="1.0"?>
<robot name="kinds">
  <group name="arm"><chain base_link="base_link" tip_link="ee"/></group>
  <group_state name="ready" group="arm">
    <joint name="lift" value="0.2"/><joint name="j1" value="0.5"/><joint name="j2" value="2.5"/>
    <joint name="j3" value="-0.7"/><joint name="head" value="0.3"/>
    <joint name="finger_l_joint" value="0.03"/>
  </group_state>
  <group_state name="bad" group="arm"><joint name="j3" value="2.0"/></group_state>
</robot>
"""


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("kinds")
    (folder / "kinds.urdf").write_text(ARM_URDF)
    (folder / "kinds.srdf").write_text(SRDF)
    return folder / "kinds.urdf", folder / "kinds.srdf"


@pytest.fixture(scope="module")
def arm(files):
    """Lift, j1, j2 (continuous), j3 controlled; head locked at 0.3, gripper at 0.03 (SRDF)."""
    urdf, srdf = files
    return RobotModel(
        urdf, ee_frame="ee", joints=["j1", "lift", "j2", "j3"], posture="srdf:ready", srdf=srdf
    )


def _full_model(urdf, base="planar"):
    root = pin.JointModelPlanar() if base == "planar" else None
    return pin.buildModelFromUrdf(str(urdf), root) if root else pin.buildModelFromUrdf(str(urdf))


def _random_q(robot, rng):
    """A random reduced configuration: base pose anywhere, joints inside their limits."""
    z = robot.coords.coordinates(robot.posture)
    z = z + rng.normal(0.0, 0.4, robot.nv)
    lo, hi = robot.model.lowerPositionLimit, robot.model.upperPositionLimit
    q = robot.coords.configuration(z)
    bounded = np.isfinite(lo) & (np.abs(lo) < 1e10) & (np.abs(hi) < 1e10)
    for j in robot.model.joints[1:]:
        if j.nq == 1:
            i = j.idx_q
            if bounded[i]:
                q[i] = rng.uniform(lo[i], hi[i])
    return q


def _restricted(robot, full, q_red, v_red):
    """Full-model (q, v) and the v indices of the controlled coordinates in the full model."""
    qf = robot.full_configuration(q_red)
    idx = []
    for jid in range(1, robot.model.njoints):
        j = robot.model.joints[jid]
        jf = full.joints[full.getJointId(robot.model.names[jid])]
        idx += list(range(jf.idx_v, jf.idx_v + jf.nv))
        assert jf.nv == j.nv
    idx = np.array(idx)
    vf = np.zeros(full.nv)
    vf[idx] = v_red
    return qf, vf, idx


def test_reduced_dynamics_are_the_full_dynamics_restricted(files, arm):
    """M_r = M_full[c, c] and h_r = h_full[c] at the locked configuration, locked v = 0."""
    full = _full_model(files[0])
    dfull = full.createData()
    rng = np.random.default_rng(7)
    for _ in range(10):
        q = _random_q(arm, rng)
        v = rng.normal(0.0, 1.0, arm.nv)
        qf, vf, idx = _restricted(arm, full, q, v)
        Mf = pin.crba(full, dfull, qf)
        Mf = np.triu(Mf) + np.triu(Mf, 1).T
        hf = pin.nonLinearEffects(full, dfull, qf, vf)
        np.testing.assert_allclose(arm.mass_matrix(q), Mf[np.ix_(idx, idx)], atol=1e-12)
        np.testing.assert_allclose(arm.nonlinear_effects(q, v), hf[idx], atol=1e-11)


def test_tiago_reduced_dynamics_are_the_full_dynamics_restricted():
    """TIAGo (base + torso + arm + continuous wheels, head at 0.2): M and h are the full ones."""
    tiago = RobotModel.from_name("tiago")
    joints = [*tiago.controlled_joints, "wheel_left_joint", "wheel_right_joint"]
    robot = RobotModel.from_name("tiago", joints=joints, locked={"head_1_joint": 0.2})
    assert robot.locked_joints["head_1_joint"] == 0.2
    full = _full_model(robot.urdf_path)
    dfull = full.createData()
    rng = np.random.default_rng(3)
    for _ in range(4):
        q = _random_q(robot, rng)
        v = rng.normal(0.0, 0.5, robot.nv)
        qf, vf, idx = _restricted(robot, full, q, v)
        Mf = pin.crba(full, dfull, qf)
        Mf = np.triu(Mf) + np.triu(Mf, 1).T
        np.testing.assert_allclose(robot.mass_matrix(q), Mf[np.ix_(idx, idx)], atol=1e-11)
        hf = pin.nonLinearEffects(full, dfull, qf, vf)
        np.testing.assert_allclose(robot.nonlinear_effects(q, v), hf[idx], atol=1e-10)


def test_locked_links_sit_where_the_full_model_puts_them(files, arm):
    """Every link frame of the reduced model (head, fingers) is placed as in the full model."""
    full = _full_model(files[0])
    dfull = full.createData()
    rng = np.random.default_rng(5)
    q = _random_q(arm, rng)
    pin.framesForwardKinematics(full, dfull, arm.full_configuration(q))
    pin.framesForwardKinematics(arm.model, arm.data, q)
    for link in ("head_link", "finger_l", "finger_r", "ee", "link_3"):
        a = arm.data.oMf[arm.model.getFrameId(link)]
        b = dfull.oMf[full.getFrameId(link)]
        np.testing.assert_allclose(a.homogeneous, b.homogeneous, atol=1e-12)


def test_replay_draws_locked_joints_at_their_values(files, arm):
    """The viewer's head box is posed at the locked head angle 0.3 rad (about the base z)."""
    pytest.importorskip("meshcat")
    from smc_mm.viewer.geometry import load_robot_visuals
    from smc_mm.viewer.recorder import recording_visualizer

    visuals = load_robot_visuals(recording_visualizer(), arm)
    q = arm.posture
    pose = visuals.placements(q)["head_link"]
    c, s = np.cos(0.3), np.sin(0.3)
    np.testing.assert_allclose(pose[:3, :3], [[c, -s, 0], [s, c, 0], [0, 0, 1]], atol=1e-12)
    np.testing.assert_allclose(pose[:3, 3], [0.0, 0.0, 1.0], atol=1e-12)


def test_selection_order_posture_and_mimic(arm):
    """Controlled joints follow the URDF order; the gripper's mimic finger follows its leader."""
    assert arm.controlled_joints == ("lift", "j1", "j2", "j3")
    assert arm.coordinate_names == ("base_x", "base_y", "base_yaw", "lift", "j1", "j2", "j3")
    assert (arm.nq, arm.nv) == (4 + 3 + 2, 3 + 4)
    assert arm.locked_joints["head"] == pytest.approx(0.3, abs=1e-15)
    assert arm.locked_joints["finger_l_joint"] == pytest.approx(0.03, abs=1e-15)
    assert arm.locked_joints["finger_r_joint"] == pytest.approx(-1 * 0.03 + 0.01, abs=1e-15)
    z = arm.coords.coordinates(arm.posture)
    np.testing.assert_allclose(z, [0, 0, 0, 0.2, 0.5, 2.5, -0.7], atol=1e-12)


def test_default_controls_every_joint_but_mimic_and_zero_is_clipped(files):
    """Default: all movable joints except the gripper pair; locked at zero clipped to limits."""
    robot = RobotModel(files[0], ee_frame="ee")
    assert robot.controlled_joints == ("head", "lift", "j1", "j2", "j3")
    # finger_r's range is [-0.04, 0.01]: its zero is 0 - but it mimics finger_l at 0: -0 + 0.01
    assert robot.locked_joints == {"finger_l_joint": 0.0, "finger_r_joint": 0.01}
    assert set(RobotModel(files[0], locked={"head": -0.5}).controlled_joints) == {
        "lift",
        "j1",
        "j2",
        "j3",
    }


def test_chain_selects_the_path_between_two_frames(files):
    """chain=(base_link, ee) controls lift, j1, j2, j3; (link_1, ee) only j2, j3."""
    robot = RobotModel(files[0], chain=("base_link", "ee"))
    assert robot.controlled_joints == ("lift", "j1", "j2", "j3")
    assert set(robot.locked_joints) == {"head", "finger_l_joint", "finger_r_joint"}
    assert RobotModel(files[0], chain=("link_1", "ee")).controlled_joints == ("j2", "j3")


def test_describe_round_trips_the_reduction(arm):
    """from_description(describe()) rebuilds the same joints, locks, posture and dynamics."""
    desc = json.loads(json.dumps(arm.describe()))
    again = RobotModel.from_description(desc)
    assert again.coordinate_names == arm.coordinate_names
    assert again.locked_joints == pytest.approx(arm.locked_joints)
    np.testing.assert_array_equal(again.posture, arm.posture)
    q = _random_q(arm, np.random.default_rng(2))
    np.testing.assert_array_equal(again.mass_matrix(q), arm.mass_matrix(q))
    assert arm.with_variant(arm.variant).coordinate_names == arm.coordinate_names


def test_old_descriptions_without_joints_control_everything():
    """A description from before locking (no joints/locked keys) controls every joint."""
    desc = RobotModel().describe()
    for key in ("joints", "locked", "posture", "mount", "name"):
        desc.pop(key)
    assert RobotModel.from_description(desc).coordinate_names == RobotModel().coordinate_names


def test_shorten_lists_the_first_names_then_a_count():
    """Long lists show 20 names and '… (N more)'."""
    names = [f"j{i}" for i in range(25)]
    assert shorten(names) == ", ".join(names[:20]) + ", … (5 more)"
    assert shorten(names[:3]) == "j0, j1, j2"


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        (
            {"joints": ["j1", "elbow"]},
            ConfigError,
            "joints: unknown joint 'elbow'; movable joints: head, lift, j1, j2, j3, "
            "finger_l_joint, finger_r_joint$",
        ),
        ({"joints": ["j1", "tool"]}, ConfigError, "joints: joint 'tool' is fixed in the URDF"),
        ({"joints": ["j1", "j1"]}, ConfigError, r"joints: \['j1'\] listed more than once"),
        (
            {"joints": ["j1"], "locked": {"j1": 0.1}},
            ConfigError,
            "locked: joint 'j1' is controlled; it cannot be locked",
        ),
        (
            {"joints": ["finger_r_joint"]},
            ConfigError,
            "joints: joint 'finger_r_joint' is a mimic of 'finger_l_joint'; smc_mm locks mimic",
        ),
        (
            {"joints": ["finger_l_joint"]},
            ConfigError,
            "joints: joint 'finger_l_joint' drives mimic joint 'finger_r_joint'",
        ),
        (
            {"locked": {"head": 1.5}},
            ConfigError,
            r"locked: value 1.5 for joint 'head' is outside its limits \[-1, 1\]",
        ),
        (
            {"posture": {"lift": -0.1}},
            ConfigError,
            r"posture: value -0.1 for joint 'lift' is outside its limits \[0, 0.4\]",
        ),
        (
            {"locked": {"head": "up"}},
            ConfigError,
            "locked: value for joint 'head' must be a number",
        ),
        (
            {"posture": "srdf:bad"},
            ConfigError,
            r"value 2 for joint 'j3' is outside its limits \[-1.5, 1.5\]",
        ),
        (
            {"posture": "srdf:home"},
            ConfigError,
            "posture: SRDF kinds.srdf has no state 'home'; states: ready, bad",
        ),
        ({"posture": "upright"}, ConfigError, "posture 'upright' unknown; valid: 'zero'"),
        (
            {"chain": ("ee", "base_link")},
            ConfigError,
            "chain: 'ee' and 'base_link' are not connected as a chain",
        ),
        (
            {"chain": ("head_link", "ee")},
            ConfigError,
            "chain: 'head_link' and 'ee' are not connected as a chain",
        ),
        ({"chain": ("base_link", "hand")}, FrameError, "chain: unknown frame 'hand'; frames: "),
        (
            {"chain": ("base_link", "ee"), "joints": ["j1"]},
            ConfigError,
            "give joints or chain, not both",
        ),
    ],
)
def test_bad_selection_is_one_line_naming_the_value(files, kwargs, error, message):
    """Unknown, fixed, mimic, locked-and-controlled joints, values outside limits: one line."""
    urdf, srdf = files
    with pytest.raises(error, match=message) as info:
        RobotModel(urdf, srdf=srdf, **kwargs)
    assert "\n" not in str(info.value)


def test_unknown_joint_lists_are_shortened():
    """TIAGo's 48 movable joints are listed as 20 names and '… (28 more)'."""
    with pytest.raises(ConfigError, match=r"unknown joint 'elbow'; movable joints: .*\(28 more\)$"):
        RobotModel.from_name("tiago", joints=["elbow"])
