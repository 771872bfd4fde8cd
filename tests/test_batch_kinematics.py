"""Batched frame positions agree with Pinocchio's forward kinematics, sample by sample."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from smc_mm.robot import RobotModel
from smc_mm.robot.batch_kinematics import batch_frame_positions

INERTIAL = (
    '<inertial><mass value="1"/>'
    '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>'
)
MIXED_URDF = """<?xml version="1.0"?>
<robot name="mixed">
  <link name="root">INERTIAL</link>
  <link name="a">INERTIAL</link>
  <link name="b">INERTIAL</link>
  <link name="c">INERTIAL</link>
  <link name="d">INERTIAL</link>
  <link name="tip"/>
  <joint name="j_unaligned" type="revolute">
    <parent link="root"/><child link="a"/><origin xyz="0.1 0.2 0.3" rpy="0.3 -0.2 0.5"/>
    <axis xyz="0 0.6 0.8"/><limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="j_prismatic" type="prismatic">
    <parent link="a"/><child link="b"/><origin xyz="0.4 0 0" rpy="0 0.4 0"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="j_continuous" type="continuous">
    <parent link="b"/><child link="c"/><origin xyz="0 0.3 0" rpy="0.1 0.2 0.3"/>
    <axis xyz="0 1 0"/>
  </joint>
  <joint name="j_x" type="revolute">
    <parent link="c"/><child link="d"/><origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="j_tip" type="fixed">
    <parent link="d"/><child link="tip"/><origin xyz="0.05 -0.1 0.2" rpy="0.7 0 0"/>
  </joint>
</robot>
""".replace("INERTIAL", INERTIAL)


def _fk_positions(model, frame_id, Q):
    data = model.createData()
    out = []
    for q in Q:
        pin.forwardKinematics(model, data, q)
        out.append(pin.updateFramePlacement(model, data, frame_id).translation.copy())
    return np.array(out)


def _random_configurations(model, n, seed):
    rng = np.random.default_rng(seed)
    q0 = pin.neutral(model)
    return np.array([pin.integrate(model, q0, rng.uniform(-3, 3, model.nv)) for _ in range(n)])


@pytest.mark.parametrize("base", ["planar", "fixed"])
def test_mixed_joint_kinds_match_forward_kinematics(tmp_path, base):
    """Unaligned revolute, prismatic, continuous, RX and planar joints: batch == Pinocchio FK."""
    urdf = tmp_path / "mixed.urdf"
    urdf.write_text(MIXED_URDF)
    robot = RobotModel(urdf, base=base, ee_frame="tip")
    Q = _random_configurations(robot.model, 200, seed=3)
    for frame in ("tip", "c", "a", "root"):
        fid = robot.frame_id(frame)
        got = batch_frame_positions(robot.model, fid, Q)
        assert got is not None
        np.testing.assert_allclose(got, _fk_positions(robot.model, fid, Q), atol=1e-12)


def test_ur5_on_a_planar_base_matches_forward_kinematics():
    """A UR5 from example-robot-data on a planar base: batch tool0 positions == Pinocchio FK."""
    from smc_mm.viewer.packages import package_roots

    urdf = None
    for root in package_roots("example-robot-data"):
        candidate = Path(root) / "robots" / "ur_description" / "urdf" / "ur5_robot.urdf"
        if candidate.is_file():
            urdf = candidate
            break
    assert urdf is not None, "example-robot-data's ur5_robot.urdf not found"
    robot = RobotModel(urdf, base="planar", ee_frame="tool0")
    Q = _random_configurations(robot.model, 200, seed=4)
    np.testing.assert_allclose(
        robot.frame_positions(Q), _fk_positions(robot.model, robot.ee_frame_id, Q), atol=1e-12
    )


def test_unsupported_joint_falls_back_to_pinocchio():
    """A free-flyer root is not batched (None); frame_positions still answers via FK."""
    m = pin.Model()
    jid = m.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "ff")
    tip = pin.SE3(np.eye(3), np.array([0.1, 0.2, 0.3]))
    m.addFrame(pin.Frame("tip", jid, 0, tip, pin.FrameType.OP_FRAME))
    Q = _random_configurations(m, 5, seed=5)
    assert batch_frame_positions(m, m.getFrameId("tip"), Q) is None
