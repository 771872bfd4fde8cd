"""The scenario's [robot] section: presets, joint selection, locks, postures, mounts, bad keys."""

from __future__ import annotations

import copy
import sys

import numpy as np
import pytest

from smc_mm.errors import ConfigError
from smc_mm.paper import paper_scenario_path
from smc_mm.robot import Mount, RobotModel
from smc_mm.runner import prepare, run_case
from smc_mm.scenario import scenario_from_dict

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


@pytest.fixture(scope="module")
def paper() -> dict:
    data = tomllib.loads(paper_scenario_path().read_text(encoding="utf-8"))
    data.pop("cases")
    data["simulation"]["duration"] = 0.1
    data["metrics"]["transient"] = 0.05
    return data


def _with_robot(paper: dict, robot: dict, **sections) -> dict:
    data = copy.deepcopy(paper)
    data["robot"] = robot
    data.update(sections)
    return data


def test_a_preset_name_fills_urdf_frame_joints_and_mount(paper):
    """[robot] name = "ur5" builds the mounted UR5 with its preset frame, joints and posture."""
    sc = scenario_from_dict(_with_robot(paper, {"name": "ur5"}))
    assert sc.robot.name == "ur5" and sc.ee_frame == "tool0" and sc.base == "planar"
    assert sc.robot.mount == Mount()
    robot = sc.robot_spec().model()
    expected = RobotModel.from_name("ur5")
    assert robot.coordinate_names == expected.coordinate_names
    np.testing.assert_array_equal(robot.posture, expected.posture)


def test_keys_override_the_preset(paper):
    """joints/chain, locked, posture and [robot.mount] keys replace the preset's values."""
    robot = {
        "name": "tiago",
        "chain": ["torso_lift_link", "arm_tool_link"],
        "ee_frame": "arm_tool_link",
        "locked": {"torso_lift_joint": 0.3, "head_1_joint": -0.2},
        "posture": {"arm_4_joint": 1.0},
    }
    spec = scenario_from_dict(_with_robot(paper, robot)).robot
    model = spec.model()
    assert model.controlled_joints == tuple(f"arm_{i}_joint" for i in range(1, 8))
    assert model.locked_joints["torso_lift_joint"] == 0.3
    assert model.locked_joints["head_1_joint"] == -0.2
    assert model.coords.coordinates(model.posture)[3 + 3] == 1.0  # arm_4_joint
    mounted = scenario_from_dict(
        _with_robot(paper, {"name": "panda", "mount": {"mass": 55, "pose": [0.1, 0, 0.3]}})
    ).robot
    assert mounted.mount == Mount(mass=55.0, pose=(0.1, 0.0, 0.3))
    unmounted = scenario_from_dict(_with_robot(paper, {"name": "panda", "mount": False})).robot
    assert unmounted.mount is None
    no_base_path = _with_robot(paper, {"name": "panda", "base": "fixed"})
    no_base_path.pop("base_path")
    fixed = scenario_from_dict(no_base_path).robot
    assert fixed.mount is None and fixed.model().nv == 7


def test_an_urdf_with_joints_and_posture_runs(paper, tmp_path):
    """A scenario with a URDF, a joint list (any order) and a posture runs; its result rebuilds."""
    robot = {
        "urdf": "package://smc_mm/urdf/mm2link.urdf",
        "joints": ["joint_2", "joint_1"],
        "posture": "zero",
    }
    sc = scenario_from_dict(_with_robot(paper, robot))
    prepared = prepare(sc)
    assert prepared.plant.coordinate_names == RobotModel().coordinate_names
    result = run_case(sc, sc.case_list()[0], prepared)
    assert result.metadata["robot"]["joints"] == ["joint_1", "joint_2"]
    assert result.rebuild_robot().coordinate_names == prepared.plant.coordinate_names


def test_a_mounted_preset_runs_and_its_result_rebuilds_the_robot(paper):
    """UR5 on a 25 kg base, a small vertical circle: prepare, run, rebuild from the result."""
    ee_path = dict(paper["ee_path"], center=[0.45, 0.1, 0.7], radius=0.05, plane="xz")
    data = _with_robot(
        paper,
        {"name": "ur5", "mount": {"mass": 25.0}},
        ee_path=ee_path,
        actuators={},
        initial={"offset": {"elbow_joint": 0.05}},
    )
    sc = scenario_from_dict(data)
    prepared = prepare(sc)
    assert prepared.plant.nv == 9 and prepared.nominal.mount.mass == 25.0
    result = run_case(sc, sc.case_list()[0], prepared)
    again = result.rebuild_robot()
    assert again.urdf_path == prepared.plant.urdf_path
    np.testing.assert_array_equal(
        again.mass_matrix(result.q[-1]), prepared.plant.mass_matrix(result.q[-1])
    )


@pytest.mark.parametrize(
    ("robot", "message"),
    [
        ({"name": "pr3"}, r"robot.name: unknown robot 'pr3'; known robots: kinova, panda"),
        ({"joints": "joint_1"}, "robot.joints must be a list, got 'joint_1'"),
        ({"joints": ["joint_1", 2]}, r"robot.joints must be a list of joint names"),
        ({"chain": ["base_link"]}, r"robot.chain must be a list of 2 names"),
        ({"joints": ["joint_1"], "chain": ["a", "b"]}, "give joints or chain, not both"),
        ({"locked": {"joint_1": "up"}}, r"robot.locked.joint_1 must be a number \[rad or m\]"),
        ({"posture": 3}, "robot.posture must be a string or a table, got 3"),
        ({"mount": {"mass": 0}}, r"\[robot.mount\] mount mass must be a positive number"),
        ({"mount": {"height": 1.0}}, "unknown key 'robot.mount.height'; valid keys here"),
        ({"arm": "left"}, "unknown key 'robot.arm'; valid keys here: base, chain, ee_frame"),
    ],
)
def test_bad_robot_sections_are_one_line(paper, robot, message):
    """Unknown preset or key, wrong types, joints and chain together: one line naming the key."""
    with pytest.raises(ConfigError, match=message) as info:
        scenario_from_dict(_with_robot(paper, robot), source="s.toml")
    assert "\n" not in str(info.value)


def test_bad_joint_names_surface_when_the_robot_is_built(paper):
    """A joint the URDF lacks is reported by prepare() with the list of movable joints."""
    sc = scenario_from_dict(_with_robot(paper, {"joints": ["joint_1", "elbow"]}))
    with pytest.raises(ConfigError, match="unknown joint 'elbow'; movable joints: joint_1"):
        prepare(sc)
