"""Robots by name: every preset's FK, Jacobian, posture and description against ground truths."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from smc_mm.errors import ConfigError
from smc_mm.resources import example_robot_data_dir
from smc_mm.robot import PRESETS, RobotModel
from smc_mm.robot.reduction import read_urdf_joints

NAMES = sorted(PRESETS)


@pytest.fixture(scope="module")
def robots() -> dict[str, RobotModel]:
    return {name: RobotModel.from_name(name) for name in NAMES}


def _preset_posture(preset, model) -> dict[str, float]:
    """The preset's posture values by joint name, read straight from its table or SRDF."""
    if isinstance(preset.posture, str):
        assert preset.posture.startswith("srdf:")
        work = model.copy()
        pin.loadReferenceConfigurations(work, str(example_robot_data_dir() / preset.srdf), False)
        ref = work.referenceConfigurations[preset.posture[5:]]
        return {model.names[j]: float(ref[model.joints[j].idx_q]) for j in range(1, model.njoints)}
    return dict(preset.posture)


def _independent_full_q(preset) -> tuple[pin.Model, np.ndarray]:
    """The unreduced URDF model (the arm alone, fixed, when mounted) at the preset's posture:
    posture values, else zero clipped into the limits; mimic joints at their rule."""
    urdf = example_robot_data_dir() / preset.urdf
    model = (
        pin.buildModelFromUrdf(str(urdf))
        if preset.mount is not None
        else pin.buildModelFromUrdf(str(urdf), pin.JointModelPlanar())
    )
    values = _preset_posture(preset, model)
    q = pin.neutral(model)
    for j in range(1, model.njoints):
        joint, name = model.joints[j], model.names[j]
        if joint.nq == 1 and name != "root_joint":
            lo, hi = model.lowerPositionLimit[joint.idx_q], model.upperPositionLimit[joint.idx_q]
            q[joint.idx_q] = values.get(name, min(max(0.0, lo), hi))
        elif joint.nq == 2:
            a = values.get(name, 0.0)
            q[joint.idx_q : joint.idx_q + 2] = np.cos(a), np.sin(a)
    for name, info in read_urdf_joints(urdf).items():
        if info.mimic is not None:
            leader, mult, offset = info.mimic
            q[model.joints[model.getJointId(name)].idx_q] = (
                mult * q[model.joints[model.getJointId(leader)].idx_q] + offset
            )
    return model, q


def test_tiago_has_base_torso_and_seven_arm_joints(robots):
    """TIAGo's reduced model: 3 base + torso + 7 arm coordinates; hand, head, wheels locked."""
    tiago = robots["tiago"]
    assert tiago.nv == 3 + 8 and tiago.nq == 4 + 8
    assert tiago.coordinate_names == (
        "base_x", "base_y", "base_yaw", "torso_lift_joint",
        *(f"arm_{i}_joint" for i in range(1, 8)),
    )  # fmt: skip
    assert {"head_1_joint", "head_2_joint", "wheel_left_joint", "wheel_right_joint"} <= set(
        tiago.locked_joints
    )
    assert len(tiago.locked_joints) == 48 - 8
    assert tiago.full_model.nv == 3 + 48


@pytest.mark.parametrize("name", NAMES)
def test_fk_at_the_posture_equals_the_full_model(robots, name):
    """The ee frame at the posture equals FK of the unreduced URDF model (times the mount pose)."""
    robot, preset = robots[name], PRESETS[name]
    model, q = _independent_full_q(preset)
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    expected = data.oMf[model.getFrameId(preset.ee_frame)]
    if preset.mount is not None:
        x, y, z, r, p, yaw = preset.mount.arm_pose
        expected = pin.SE3(pin.rpy.rpyToMatrix(r, p, yaw), np.array([x, y, z])) * expected
    pin.framesForwardKinematics(robot.model, robot.data, robot.posture)
    got = robot.data.oMf[robot.ee_frame_id]
    np.testing.assert_allclose(got.homogeneous, expected.homogeneous, atol=1e-12)


@pytest.mark.parametrize("name", NAMES)
def test_jacobian_equals_finite_differences_on_the_manifold(robots, name):
    """Each ee Jacobian column (linear; angular) is a central difference along pin.integrate."""
    robot = robots[name]
    rng = np.random.default_rng(4)
    q = robot.integrate(robot.posture, rng.normal(0.0, 0.1, robot.nv))
    J = robot.frame_jacobian(q)
    h = 1e-6
    for i in range(robot.nv):
        dv = np.zeros(robot.nv)
        dv[i] = h
        plus, minus = robot.integrate(q, dv), robot.integrate(q, -dv)
        pin.framesForwardKinematics(robot.model, robot.data, plus)
        Tp = robot.data.oMf[robot.ee_frame_id].copy()
        pin.framesForwardKinematics(robot.model, robot.data, minus)
        Tm = robot.data.oMf[robot.ee_frame_id].copy()
        lin = (Tp.translation - Tm.translation) / (2 * h)
        ang = pin.log3(Tp.rotation @ Tm.rotation.T) / (2 * h)
        np.testing.assert_allclose(J[:3, i], lin, atol=1e-7)
        np.testing.assert_allclose(J[3:, i], ang, atol=1e-7)


@pytest.mark.parametrize("name", NAMES)
def test_posture_and_locked_values_are_inside_the_limits(robots, name):
    """Controlled joints' posture and every locked value lie inside the URDF position limits."""
    robot = robots[name]
    for model, q in ((robot.model, robot.posture), (robot.full_model, robot.reduction.q_full)):
        for j in range(1, model.njoints):
            joint = model.joints[j]
            if joint.nq == 1:
                i = joint.idx_q
                assert model.lowerPositionLimit[i] <= q[i] <= model.upperPositionLimit[i]


@pytest.mark.parametrize("name", NAMES)
def test_descriptions_rebuild_the_preset(robots, name):
    """describe() through JSON rebuilds the same coordinates, posture and ee placement."""
    robot = robots[name]
    desc = json.loads(json.dumps(robot.describe()))
    assert desc["name"] == name
    assert desc["urdf"].startswith("package://example-robot-data/robots/")
    again = RobotModel.from_description(desc)
    assert again.coordinate_names == robot.coordinate_names
    np.testing.assert_array_equal(again.posture, robot.posture)
    np.testing.assert_allclose(
        again.frame_position(robot.posture), robot.frame_position(robot.posture), atol=1e-15
    )


def test_mimic_fingers_of_the_panda_follow_their_leader(robots):
    """Panda: finger 2 mimics finger 1, both locked at the SRDF's 0.001 m."""
    panda = robots["panda"]
    assert panda.locked_joints == {"panda_finger_joint1": 0.001, "panda_finger_joint2": 0.001}
    assert panda.reduction.mimic == {"panda_finger_joint2": "panda_finger_joint1"}


def test_kinova_keeps_its_continuous_joints(robots):
    """Kinova: joints 1, 4 and 6 stay continuous (cos, sin) coordinates of the reduced model."""
    kinova = robots["kinova"]
    assert (kinova.nq, kinova.nv) == (4 + 9, 3 + 6)
    np.testing.assert_allclose(kinova.coords.coordinates(kinova.posture)[[3, 6, 8]],
                               [1.5707, 3.1415, 0.0])  # fmt: skip


def test_overrides_replace_the_preset():
    """from_name keywords replace the preset's ee frame, joints and locks."""
    robot = RobotModel.from_name(
        "tiago", ee_frame="arm_tool_link", chain=("torso_lift_link", "arm_tool_link"),
        locked={"torso_lift_joint": 0.3},
    )  # fmt: skip
    assert robot.controlled_joints == tuple(f"arm_{i}_joint" for i in range(1, 8))
    assert robot.locked_joints["torso_lift_joint"] == 0.3
    assert robot.ee_frame == "arm_tool_link"


def test_unknown_name_and_keyword_list_the_valid_ones():
    """An unknown robot lists the known names; an unknown keyword lists the valid keywords."""
    with pytest.raises(
        ConfigError, match="unknown robot 'pr3'; known robots: kinova, panda, tiago"
    ):
        RobotModel.from_name("pr3")
    with pytest.raises(ConfigError, match=r"unknown keyword\(s\) \['arm'\] for robot 'ur5'"):
        RobotModel.from_name("ur5", arm="left")


def test_readme_real_robots_example_prints_its_sizes(tmp_path):
    """The README's "Real robots" block runs and prints the sizes its comment states."""
    text = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    (code,) = re.findall(r"```py\n(.*?)```", text, flags=re.S)
    proc = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.split() == ["11", "10", "8"]


def test_a_diff_drive_base_controls_tiagos_wheels():
    """TIAGo on a diff_drive base: its wheel joints join the controlled joints, continuous."""
    from smc_mm.bases import base_from_kind

    base = base_from_kind(
        "diff_drive",
        {"left_wheel_joint": "wheel_left_joint", "right_wheel_joint": "wheel_right_joint"},
    )
    robot = RobotModel.from_name("tiago", base=base)
    assert robot.controlled_joints[-2:] == ("wheel_left_joint", "wheel_right_joint")
    assert (robot.nq, robot.nv) == (4 + 8 + 4, 3 + 8 + 2)
    assert robot.rolling is not None
