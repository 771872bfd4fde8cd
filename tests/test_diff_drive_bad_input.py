"""Bad differential-drive input: one ConfigError line naming the joint, the value or the time."""

from __future__ import annotations

import numpy as np
import pytest
from paths import TurningBase

from smc_mm import (
    CirclePath,
    RobotModel,
    SimulationConfig,
    SlidingModeController,
    SmcGains,
    joint_reference,
    simulate,
)
from smc_mm.bases import DiffDriveBase, KanayamaLaw
from smc_mm.errors import ConfigError
from smc_mm.resources import packaged_urdf
from smc_mm.trajectories import PathSample, StraightLinePath

DD_URDF = packaged_urdf("mm2link_diffdrive.urdf")
EE = CirclePath(center=(0.85, 0.0, 0.3), radius=0.15, period=5.0)


def _variant(tmp_path, *pairs):
    text = DD_URDF.read_text()
    for old, new in pairs:
        assert old in text
        text = text.replace(old, new)
    path = tmp_path / "variant.urdf"
    path.write_text(text)
    return path


LEFT = '<joint name="wheel_left_joint" type="continuous">'
LEFT_AXIS = """    <origin xyz="0 0.3 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>"""


def _one_line(exc) -> str:
    text = str(exc.value)
    assert "\n" not in text
    return text


def test_prismatic_wheel_is_refused_naming_the_joint(tmp_path):
    """A wheel on a prismatic joint: names the joint and the valid kinds."""
    path = _variant(tmp_path, (LEFT, '<joint name="wheel_left_joint" type="prismatic">'))
    with pytest.raises(ConfigError) as info:
        RobotModel(path, "diff_drive")
    text = _one_line(info)
    assert "wheel joint 'wheel_left_joint' is a JointModelPY" in text
    assert "continuous" in text and "revolute" in text


def test_wheels_with_crossed_axes_are_refused(tmp_path):
    """Wheel axes that are not parallel: names both joints and their axes."""
    path = _variant(tmp_path, (LEFT_AXIS, LEFT_AXIS.replace("0 1 0", "1 0 0")))
    with pytest.raises(ConfigError, match="wheel axes are not parallel") as info:
        RobotModel(path, "diff_drive")
    assert "'wheel_right_joint' turns about [0.0, 1.0, 0.0]" in _one_line(info)
    assert "'wheel_left_joint' about [1.0, 0.0, 0.0]" in _one_line(info)


@pytest.mark.parametrize("joint_type", ["continuous", "revolute"])
def test_a_wheel_axis_along_minus_y_is_the_frame_flipped_wheel(tmp_path, joint_type):
    """``<axis xyz="0 -1 0"/>`` (an unaligned joint in Pinocchio) is read, not a crash.

    Independent truth: turning the wheel's frame by pi about z maps its axis +y to -y, so that
    URDF describes the same wheel; both must give roll sign -1 and the same S and A.
    """
    limit = '<limit effort="20.0" velocity="20.0"/>'
    parents = '\n    <parent link="base_link"/>\n    <child link="wheel_left"/>\n'
    block = f"{LEFT}{parents}{LEFT_AXIS}\n    {limit}"
    assert block in DD_URDF.read_text()

    def urdf(name, rpy, axis):
        text = block.replace('rpy="0 0 0"', f'rpy="{rpy}"').replace("0 1 0", axis)
        if joint_type == "revolute":
            text = text.replace("continuous", "revolute").replace(
                limit, '<limit lower="-1e6" upper="1e6" effort="20.0" velocity="20.0"/>'
            )
        path = tmp_path / name
        path.write_text(DD_URDF.read_text().replace(block, text))
        return RobotModel(path, "diff_drive").rolling

    a = urdf("axis.urdf", "0 0 0", "0 -1 0")
    b = urdf("flipped.urdf", "0 0 3.141592653589793", "0 1 0")
    assert a.signs == b.signs == (1.0, -1.0)
    np.testing.assert_allclose(a.S, b.S, atol=1e-12)
    np.testing.assert_allclose(a.A, b.A, atol=1e-12)


def test_vertical_wheel_axes_are_refused(tmp_path):
    """Parallel but vertical axes (wheels lying flat) are not a differential drive."""
    path = _variant(
        tmp_path,
        (LEFT_AXIS, LEFT_AXIS.replace("0 1 0", "0 0 1")),
        (
            '<origin xyz="0 -0.3 0" rpy="0 0 0"/>\n    <axis xyz="0 1 0"/>',
            '<origin xyz="0 -0.3 0" rpy="0 0 0"/>\n    <axis xyz="0 0 1"/>',
        ),
    )
    with pytest.raises(ConfigError, match="wheel axis of 'wheel_right_joint' is not horizontal"):
        RobotModel(path, "diff_drive")


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"radius": 0.0}, "wheel radius must be > 0 m, got 0.0"),
        ({"radius": -0.1}, "wheel radius must be > 0 m, got -0.1"),
        ({"half_track": 0}, "half_track must be > 0 m, got 0"),
        ({"radius": float("nan")}, "wheel radius must be > 0 m, got nan"),
        ({"radius": "0.1"}, "wheel radius must be a number"),
    ],
)
def test_zero_radius_or_track_is_refused(kwargs, match):
    """A given radius or half-track of 0 (or negative, NaN, text) is refused at construction."""
    with pytest.raises(ConfigError, match=match):
        DiffDriveBase(**kwargs)


def test_zero_radius_read_from_the_urdf_is_refused(tmp_path):
    """A wheel cylinder of radius 0 in the URDF: names the joint and the value."""
    path = _variant(
        tmp_path, ('<cylinder radius="0.1" length="0.04"/>', '<cylinder radius="0" length="0.04"/>')
    )
    with pytest.raises(ConfigError) as info:
        RobotModel(path, "diff_drive")
    assert "wheel radius of 'wheel_right_joint' read from the URDF is 0.0 m" in _one_line(info)


def test_wheels_at_the_same_place_have_no_track(tmp_path):
    """Both wheels at one point: half-track 0 m, naming both joints."""
    path = _variant(tmp_path, ('xyz="0 0.3 0"', 'xyz="0 -0.3 0"'))
    with pytest.raises(
        ConfigError,
        match="'wheel_right_joint' and 'wheel_left_joint' sit at the same place: half-track 0 m",
    ):
        RobotModel(path, "diff_drive")


def test_unknown_or_misplaced_wheel_joint_is_named():
    """An unknown wheel name lists the joints; a joint on the arm is not on the base body."""
    with pytest.raises(ConfigError, match="unknown wheel joint 'wheel_x' in .* its movable joints"):
        RobotModel(DD_URDF, DiffDriveBase(left_wheel_joint="wheel_x"))
    with pytest.raises(ConfigError, match="wheel joint 'joint_2' is not attached to the base"):
        RobotModel(DD_URDF, DiffDriveBase(left_wheel_joint="joint_2"))


def test_bad_tracking_gain_is_refused():
    """Kanayama gains must be positive numbers, named with their unit."""
    with pytest.raises(ConfigError, match="tracking gain ky must be > 0 1/m\\^2, got 0.0"):
        KanayamaLaw(ky=0.0)


class _Cusp:
    """x = t - t^2 / 2 along x: forward until t = 1 s, then backward (a cusp at t = 1 s)."""

    def evaluate(self, t):
        t = np.asarray(t, dtype=float)
        zero = np.zeros_like(t)
        p = np.column_stack([t - 0.5 * t * t, zero, zero])
        v = np.column_stack([1.0 - t, zero, zero])
        a = np.column_stack([np.full_like(t, -1.0), zero, zero])
        return PathSample(p, v, a)


@pytest.fixture(scope="module")
def dd():
    return RobotModel(DD_URDF, "diff_drive")


def test_base_path_with_a_cusp_names_its_time(dd):
    """A path whose forward speed changes sign at t = 1 s is refused, naming t = 1.0000 s."""
    t = SimulationConfig(duration=2.0).time_grid()
    with pytest.raises(ConfigError) as info:
        joint_reference(dd, t, _Cusp(), EE)
    assert _one_line(info).startswith("base path has a cusp at t = 1.0000 s")


def test_backward_and_sideways_paths_are_refused(dd):
    """Driving backwards or sideways (yaw off the travel) is refused, naming the time."""
    t = SimulationConfig(duration=1.0).time_grid()
    with pytest.raises(ConfigError, match="base path drives backwards at t = 0.0000 s"):
        joint_reference(dd, t, _Backward(), EE)
    with pytest.raises(ConfigError, match="not feasible for a differential drive at t = 0.0000 s"):
        joint_reference(dd, t, TurningBase(), EE)


class _Backward:
    """Reverses along x at 0.1 m/s with yaw 0."""

    def evaluate(self, t):
        t = np.asarray(t, dtype=float)
        zero = np.zeros_like(t)
        return PathSample(
            np.column_stack([-0.1 * t, zero, zero]),
            np.column_stack([np.full_like(t, -0.1), zero, zero]),
            np.column_stack([zero, zero, zero]),
        )


def test_initial_velocity_that_slips_is_refused(dd):
    """simulate() refuses an initial velocity off the rolling constraint, naming the slip."""
    config = SimulationConfig(duration=0.1)
    ref = joint_reference(dd, config.time_grid(), StraightLinePath(speed=0.1), EE)
    q0 = dd.coords.configuration(ref.z[0])
    v0 = np.zeros(dd.nv)
    v0[1] = 0.05  # sideways
    with pytest.raises(ConfigError, match="initial velocity v0 does not roll without slip"):
        simulate(dd, SlidingModeController(dd, SmcGains()), ref, None, config, q0, v0)


def test_a_robot_without_the_default_wheel_names_is_told_they_are_a_default():
    """The paper arm URDF as a diff drive: both default names missing, the key, the file.

    The list is the URDF's movable joints (not the model's internal root_joint).
    """
    urdf = packaged_urdf("mm2link.urdf")
    with pytest.raises(ConfigError) as info:
        RobotModel(urdf, "diff_drive")
    msg = _one_line(info)
    assert msg.startswith(
        f"unknown wheel joints 'wheel_left_joint' and 'wheel_right_joint' in {urdf}; these are "
        "the default wheel names (TIAGo's), set the robot's own with [robot] wheels = [left, "
        "right]; its movable joints: joint_1, joint_2"
    ), msg
    assert "root_joint" not in msg


@pytest.mark.parametrize("joints", [None, ["joint_1", "joint_2"]], ids=["all", "arm-only"])
def test_a_wheel_typo_lists_the_correct_name_and_suggests_it(joints):
    """A misspelt wheel: the URDF's joints (the real wheel too, even when not controlled)."""
    base = DiffDriveBase(right_wheel_joint="wheel_rigth_joint")
    with pytest.raises(ConfigError) as info:
        RobotModel(DD_URDF, base, joints=joints)
    msg = _one_line(info)
    assert "unknown wheel joint 'wheel_rigth_joint' in " in msg
    assert "(given by [robot] wheels)" in msg
    assert "wheel_right_joint, " in msg or msg.endswith("wheel_right_joint")
    assert "did you mean 'wheel_rigth_joint' -> 'wheel_right_joint'?" in msg


def test_a_wheel_without_a_cylinder_names_the_wheel_radius_key(tmp_path):
    """No cylinder on the wheel link (a joint that is no wheel): the key to set is wheel_radius."""
    path = _variant(
        tmp_path, ('<cylinder radius="0.1" length="0.04"/>', '<box size="0.1 0.1 0.1"/>')
    )
    with pytest.raises(ConfigError) as info:
        RobotModel(path, "diff_drive")
    msg = _one_line(info)
    assert "no wheel radius: the link of 'wheel_right_joint' has no cylinder" in msg
    assert "give [robot] wheel_radius [m]" in msg and "give radius" not in msg
