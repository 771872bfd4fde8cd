"""An arm on a base: mass, COM and mount pose of the composed model, a closed form, bad input."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest

from smc_mm.errors import ConfigError, UrdfError
from smc_mm.resources import example_robot_data_dir
from smc_mm.robot import Mount, RobotModel
from smc_mm.robot.mount import MOUNT_LINK, mounted_urdf

# One revolute link about z: mass m at distance r from the axis, inertia I_c about its COM.
M_LINK, R_LINK, I_LINK = 2.0, 0.3, 0.05
ONE_LINK_URDF = f"""<?xml version="1.0"?>
<robot name="one_link">
  <link name="arm_base">
    <visual><geometry><cylinder radius="0.05" length="0.1"/></geometry></visual>
  </link>
  <link name="link">
    <inertial><origin xyz="{R_LINK} 0 0"/><mass value="{M_LINK}"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="{I_LINK}"/></inertial>
    <visual><origin xyz="0.15 0 0"/><geometry><box size="0.3 0.04 0.04"/></geometry></visual>
  </link>
  <link name="tip"/>
  <joint name="theta" type="revolute">
    <parent link="arm_base"/><child link="link"/><origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="3"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="link"/><child link="tip"/><origin xyz="0.6 0 0"/>
  </joint>
</robot>
"""


def _pose(x, y, z, roll, pitch, yaw) -> pin.SE3:
    return pin.SE3(pin.rpy.rpyToMatrix(roll, pitch, yaw), np.array([x, y, z]))


@pytest.fixture(scope="module")
def one_link(tmp_path_factory):
    path = tmp_path_factory.mktemp("one_link") / "one_link.urdf"
    path.write_text(ONE_LINK_URDF)
    return path


@pytest.fixture(scope="module")
def ur5_arm():
    return example_robot_data_dir() / "robots/ur_description/urdf/ur5_robot.urdf"


def test_one_link_on_a_planar_base_has_the_closed_form_mass_matrix(one_link):
    """M of a 1-link arm at mount point (p_x, p_y) on a planar base, from its kinetic energy.

    COM of the link in the base frame: p + r (cos t, sin t); its velocity in base axes:
    (v_x - w p_y - (w + t') r sin t, v_y + w p_x + (w + t') r cos t).  Then
    T = m_b/2 |v|^2 + I_b/2 w^2 + m/2 |v_c|^2 + I_c/2 (w + t')^2 gives M in (v_x, v_y, w, t').
    """
    mb, izz, px, py = 12.0, 0.7, 0.15, -0.05
    mount = Mount(mass=mb, size=(0.4, 0.3, 0.2), inertia=(0.5, 0.6, izz), pose=(px, py, 0.2))
    robot = RobotModel(one_link, ee_frame="tip", mount=mount)
    assert robot.coordinate_names == ("base_x", "base_y", "base_yaw", "theta")
    for t in (-1.3, 0.0, 0.4, 2.2):
        q = robot.coords.configuration(np.array([0.3, -0.2, 0.7, t]))
        c, s = np.cos(t), np.sin(t)
        ax, ay = px + R_LINK * c, py + R_LINK * s  # COM lever arm of the link from the base origin
        m = M_LINK
        M = np.zeros((4, 4))
        M[0, 0] = M[1, 1] = mb + m
        M[0, 2] = M[2, 0] = -m * ay
        M[1, 2] = M[2, 1] = m * ax
        M[0, 3] = M[3, 0] = -m * R_LINK * s
        M[1, 3] = M[3, 1] = m * R_LINK * c
        M[2, 2] = izz + I_LINK + m * (ax * ax + ay * ay)
        M[2, 3] = M[3, 2] = I_LINK + m * R_LINK * (R_LINK + px * c + py * s)
        M[3, 3] = I_LINK + m * R_LINK**2
        np.testing.assert_allclose(robot.mass_matrix(q), M, atol=1e-12)


def _urdf_inertials(path) -> list[tuple[str, float, np.ndarray]]:
    """(link, mass, COM in the link frame) of every link with an inertial."""
    out = []
    for link in ET.parse(str(path)).getroot().iter("link"):
        inertial = link.find("inertial")
        if inertial is None:
            continue
        origin = inertial.find("origin")
        xyz = [0.0] * 3 if origin is None else [float(v) for v in origin.get("xyz").split()]
        out.append((link.get("name"), float(inertial.find("mass").get("value")), np.array(xyz)))
    return out


def test_mounted_ur5_mass_and_com_are_base_plus_arm(ur5_arm):
    """Total mass = base + URDF link masses; COM = base box centre and each link's URDF COM
    placed by the arm's own fixed-base FK moved by the mount pose, mass-weighted."""
    mount = Mount(mass=40.0, size=(0.7, 0.5, 0.25), pose=(0.1, -0.05, 0.25, 0.0, 0.0, 0.4))
    robot = RobotModel(ur5_arm, ee_frame="tool0", mount=mount)
    inertials = _urdf_inertials(ur5_arm)
    arm_mass = sum(m for _, m, _ in inertials)
    assert pin.computeTotalMass(robot.model) == pytest.approx(40.0 + arm_mass, rel=1e-12)
    arm = pin.buildModelFromUrdf(str(ur5_arm))
    arm_data = arm.createData()
    rng = np.random.default_rng(1)
    q_arm = rng.uniform(-2.0, 2.0, arm.nq)
    pin.framesForwardKinematics(arm, arm_data, q_arm)
    mount_pose = _pose(*mount.arm_pose)
    weighted = 40.0 * np.array([0.0, 0.0, 0.125])  # the box centre
    for link, mass, com in inertials:
        placement = arm_data.oMf[arm.getFrameId(link, pin.BODY)]
        weighted += mass * mount_pose.act(placement.act(com))
    q = robot.coords.configuration(np.concatenate([[0.0, 0.0, 0.0], q_arm]))
    com = pin.centerOfMass(robot.model, robot.data, q)
    np.testing.assert_allclose(com, weighted / (40.0 + arm_mass), atol=1e-12)


def test_arm_root_sits_at_the_mount_pose_on_a_moving_base(one_link):
    """World pose of the arm's root link = base pose (x, y, yaw) composed with the mount pose."""
    pose = (0.05, 0.1, 0.3, 0.1, -0.2, 0.5)
    robot = RobotModel(one_link, ee_frame="tip", mount=Mount(pose=pose))
    x, y, yaw = 1.2, -0.4, 2.0
    q = robot.coords.configuration(np.array([x, y, yaw, 0.3]))
    pin.framesForwardKinematics(robot.model, robot.data, q)
    got = robot.data.oMf[robot.model.getFrameId("arm_base")]
    base = pin.SE3(pin.rpy.rpyToMatrix(0, 0, yaw), np.array([x, y, 0.0]))
    np.testing.assert_allclose(got.homogeneous, (base * _pose(*pose)).homogeneous, atol=1e-12)
    # default pose: centred on the top face of the box
    default = RobotModel(one_link, ee_frame="tip", mount=Mount(size=(0.5, 0.4, 0.35)))
    pin.framesForwardKinematics(default.model, default.data, default.neutral())
    placement = default.data.oMf[default.model.getFrameId("arm_base")]
    np.testing.assert_allclose(placement.translation, [0.0, 0.0, 0.35], atol=1e-15)


def test_mounted_file_keeps_the_visuals_and_adds_the_box(one_link, ur5_arm):
    """The written URDF draws the base box of the mount's size and keeps the arm's meshes."""
    pytest.importorskip("meshcat")
    from smc_mm.viewer.geometry import urdf_visual_shapes

    robot = RobotModel(one_link, ee_frame="tip", mount=Mount(size=(0.5, 0.4, 0.35)))
    shapes = urdf_visual_shapes(robot.urdf_path)
    links = [sh.link for sh in shapes]
    assert links == [MOUNT_LINK, "arm_base", "link"]
    assert shapes[0].geometry.lower(None)["width"] == 0.5
    np.testing.assert_allclose(shapes[0].offset[:3, 3], [0.0, 0.0, 0.175])
    ur5 = RobotModel(ur5_arm, ee_frame="tool0", mount=Mount())
    ur5_meshes = {m.get("filename") for m in ET.parse(str(ur5_arm)).getroot().iter("mesh")}
    ours = {m.get("filename") for m in ET.parse(str(ur5.urdf_path)).getroot().iter("mesh")}
    assert ours == ur5_meshes and all(n.startswith("package://") for n in ours)


def test_mount_round_trips_and_the_cache_file_is_stable(one_link, tmp_path):
    """describe() -> from_description() rebuilds the same file and dynamics; the path is a hash."""
    robot = RobotModel(one_link, ee_frame="tip", mount={"mass": 9.0, "pose": [0.1, 0, 0.3]})
    desc = json.loads(json.dumps(robot.describe()))
    assert desc["mount"] == {
        "mass": 9.0,
        "size": [0.6, 0.5, 0.3],
        "inertia": None,
        "pose": [0.1, 0.0, 0.3, 0.0, 0.0, 0.0],
    }
    again = RobotModel.from_description(desc)
    assert again.urdf_path == robot.urdf_path
    q = robot.coords.configuration(np.array([0.1, 0.2, 0.3, 0.4]))
    np.testing.assert_array_equal(again.mass_matrix(q), robot.mass_matrix(q))
    other = mounted_urdf(one_link, Mount(mass=9.5), tmp_path)
    assert other.parent == tmp_path and other != robot.urdf_path
    assert mounted_urdf(one_link, Mount(mass=9.5), tmp_path) == other


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"mass": 0.0}, "mount mass must be a positive number"),
        ({"mass": float("nan")}, "mount mass must be a positive number"),
        ({"size": (0.5, 0.4)}, r"mount size \[m\] must be 3 finite numbers"),
        ({"size": (0.5, -0.4, 0.3)}, "mount size must be 3 positive lengths"),
        ({"inertia": (1.0, 0.0, 1.0)}, "mount inertia must be 3 positive moments"),
        ({"pose": (0.0, 0.0)}, r"mount pose \(x, y, z\[, roll, pitch, yaw\]\) must be 6"),
    ],
)
def test_bad_mount_is_one_line(kwargs, message):
    """A non-positive mass, size or inertia, or a pose of the wrong length: one line."""
    with pytest.raises(ConfigError, match=message):
        Mount(**kwargs)


def test_mount_refuses_unknown_keys_and_two_root_links(one_link, tmp_path):
    """An unknown mount key, or an arm URDF with two root links, is one line."""
    with pytest.raises(ConfigError, match=r"mount: unknown key\(s\) \['height'\]"):
        RobotModel(one_link, ee_frame="tip", mount={"height": 1.0})
    two = tmp_path / "two.urdf"
    two.write_text('<robot name="two"><link name="a"/><link name="b"/></robot>')
    with pytest.raises(UrdfError, match=r"it has 2 root links \['a', 'b'\]"):
        RobotModel(two, ee_frame="a", mount=Mount())


def test_mounted_box_inertia_is_the_solid_box_formula(one_link):
    """The base body's inertia about its COM is m/12 diag(ly^2 + lz^2, lx^2 + lz^2, lx^2 + ly^2).

    Three different sides, so a swapped or repeated side changes the tensor; read from the
    composed Pinocchio model (the arm's root link has no inertial, so the root body is the box).
    """
    m, (lx, ly, lz) = 12.0, (0.6, 0.4, 0.2)
    robot = RobotModel(one_link, ee_frame="tip", mount=Mount(mass=m, size=(lx, ly, lz)))
    body = robot.model.inertias[robot.model.getJointId("root_joint")]
    expected = m / 12.0 * np.diag([ly**2 + lz**2, lx**2 + lz**2, lx**2 + ly**2])
    assert body.mass == pytest.approx(m, rel=1e-15)
    np.testing.assert_allclose(body.lever, [0.0, 0.0, lz / 2], atol=1e-15)
    np.testing.assert_allclose(body.inertia, expected, rtol=1e-12, atol=1e-15)
    assert len({round(x, 12) for x in np.diag(expected)}) == 3
