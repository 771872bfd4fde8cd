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


@pytest.mark.parametrize(
    ("robot", "message"),
    [
        (
            {"name": "ur5", "urdf": "package://smc_mm/urdf/mm2link.urdf"},
            r"^s\.toml: robot\.ee_frame 'tool0' comes from the 'ur5' preset \(robot\.name\) but "
            r".*mm2link\.urdf has no such frame; set \[robot\] ee_frame to one of its frames: "
            r".*\bee\b",
        ),
        (
            {"name": "ur5", "urdf": "package://smc_mm/urdf/mm2link.urdf", "ee_frame": "ee"},
            r"^s\.toml: robot\.joints: unknown joint 'shoulder_pan_joint'; movable joints: "
            r"joint_1, joint_2 \(robot\.joints comes from the 'ur5' preset; set \[robot\] joints",
        ),
    ],
    ids=["ee_frame", "joints"],
)
def test_a_preset_value_that_does_not_fit_the_urdf_says_it_comes_from_the_preset(
    paper, robot, message
):
    """A preset's frame or joints on another URDF: the message names the preset and the key."""
    from smc_mm.errors import FrameError

    sc = scenario_from_dict(_with_robot(paper, robot), source="s.toml")
    with pytest.raises((FrameError, ConfigError), match=message) as info:
        sc.robot_spec().model()
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("key", ["joints"])
def test_an_empty_joint_list_names_the_key_and_the_file(paper, key):
    """joints = [] is refused on reading, naming robot.joints and the scenario file."""
    with pytest.raises(ConfigError, match=r"^s\.toml: robot\.joints is empty; list at least"):
        scenario_from_dict(_with_robot(paper, {key: []}), source="s.toml")


def test_default_wheels_give_one_note(paper):
    """A diff-drive base without [robot] wheels: one note naming both default wheels."""
    robot = {"urdf": "package://smc_mm/urdf/mm2link_diffdrive.urdf", "base": "diff_drive"}
    (note,) = scenario_from_dict(_with_robot(paper, robot), source="s.toml").notes()
    assert note == (
        "s.toml: [robot] wheels not given: the default wheel joints wheel_left_joint, "
        "wheel_right_joint (TIAGo's) drive the base and are controlled besides robot.joints"
    )
    given = {**robot, "wheels": ["wheel_left_joint", "wheel_right_joint"]}
    assert scenario_from_dict(_with_robot(paper, given)).notes() == []
    assert scenario_from_dict(paper).notes() == []


def test_the_cli_prints_the_wheel_note(paper, cli, write_scenario, tmp_path):
    """`smc-mm run` prints the note as one `note:` line before it runs (here: until it fails)."""
    robot = {"urdf": "package://smc_mm/urdf/mm2link_diffdrive.urdf", "base": "diff_drive"}
    data = _with_robot(paper, robot, actuators={"nope": {"kind": "unlimited"}})
    proc = cli("run", write_scenario(data), "--out", tmp_path / "out")
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 1 and len(lines) == 2, proc.stderr
    assert lines[0].startswith("note: ") and "[robot] wheels not given" in lines[0]
    assert lines[1].startswith("error: ")
