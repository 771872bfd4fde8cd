"""URDF limits: read per coordinate as the URDF text states them, turned into actuator envelopes."""

from __future__ import annotations

import copy
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from erd import erd_urdf

from smc_mm import ActuatorLimits, ConfigError, RobotModel, TorqueSpeedLimit
from smc_mm.actuators import PAPER_ARM_LIMITS, UrdfLimit
from smc_mm.paper import paper_scenario_path
from smc_mm.runner import prepare
from smc_mm.scenario import load_scenario, scenario_from_dict

PANDA = erd_urdf("panda_description/urdf/panda.urdf")

INERTIAL = (
    '<inertial><mass value="1"/>'
    '<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>'
)
URDF = """<?xml version="1.0"?>
<robot name="limits">
  <link name="root">I</link><link name="a">I</link><link name="b">I</link>
  <link name="c">I</link><link name="d">I</link><link name="tip"/>
  <joint name="rev" type="revolute">
    <parent link="root"/><child link="a"/><axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="0.5" effort="20" velocity="2"/>
  </joint>
  <joint name="cont" type="continuous">
    <parent link="a"/><child link="b"/><origin xyz="0.3 0 0"/><axis xyz="0 0 1"/>
    <limit effort="5" velocity="4"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="b"/><child link="c"/><origin xyz="0.3 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.2" effort="100" velocity="0.5"/>
  </joint>
  <joint name="bare" type="revolute">
    <parent link="c"/><child link="d"/><origin xyz="0.3 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="0" velocity="0"/>
  </joint>
  <joint name="tip_fixed" type="fixed"><parent link="d"/><child link="tip"/></joint>
</robot>
""".replace(">I<", f">{INERTIAL}<")


@pytest.fixture(scope="module")
def small(tmp_path_factory) -> RobotModel:
    path = tmp_path_factory.mktemp("urdf") / "limits.urdf"
    path.write_text(URDF, encoding="utf-8")
    return RobotModel(path, base="planar", ee_frame="tip")


def test_limits_are_the_urdf_numbers_in_coordinate_order(small):
    """Base and continuous joint unbounded; effort/velocity 0 read as none; others as written."""
    lim = small.joint_limits
    inf = np.inf
    assert lim.names == small.coordinate_names
    assert lim.names == ("base_x", "base_y", "base_yaw", "rev", "cont", "slide", "bare")
    np.testing.assert_array_equal(lim.lower, [-inf, -inf, -inf, -1.5, -inf, 0.0, -2.0])
    np.testing.assert_array_equal(lim.upper, [inf, inf, inf, 0.5, inf, 0.2, 2.0])
    np.testing.assert_array_equal(lim.velocity, [inf, inf, inf, 2.0, 4.0, 0.5, inf])
    np.testing.assert_array_equal(lim.effort, [inf, inf, inf, 20.0, 5.0, 100.0, inf])
    with pytest.raises(ValueError):
        lim.lower[3] = 0.0  # frozen data: the arrays are read-only too
    assert lim.describe()["bare"] == {
        "lower": -2.0,
        "upper": 2.0,
        "velocity": None,
        "effort": None,
        "unit": "rad",
    }
    units = [lim.describe()[n]["unit"] for n in lim.names]
    assert units == ["m", "m", "rad", "rad", "rad", "m", "rad"]  # "slide" is prismatic


def test_panda_limits_match_its_urdf_text():
    """Each Panda joint's limits equal its <limit> attributes, parsed here from the XML."""
    robot = RobotModel(PANDA, base="planar", ee_frame="panda_hand")
    lim = robot.joint_limits
    joints = {j.get("name"): j for j in ET.parse(PANDA).getroot().iter("joint")}
    for i, name in enumerate(lim.names[3:], start=3):
        tag = joints[name].find("limit")
        assert lim.lower[i] == float(tag.get("lower"))
        assert lim.upper[i] == float(tag.get("upper"))
        assert lim.velocity[i] == float(tag.get("velocity"))
        assert lim.effort[i] == float(tag.get("effort"))


def test_urdf_envelopes_constant_and_dc_motor(small):
    """Constant: |tau| <= effort at any speed; dc_motor: effort (1 - |v| / velocity), >= 0."""
    speed = np.array([0.0, 0.0, 0.0, 1.0, -1.0, 0.25, 3.0])
    const = ActuatorLimits.from_urdf(small)
    np.testing.assert_array_equal(
        const.envelope(speed), [np.inf, np.inf, np.inf, 20.0, 5.0, 100.0, np.inf]
    )
    dc = ActuatorLimits.from_urdf(small, model="dc_motor")
    expected = [np.inf, np.inf, np.inf, 20 * (1 - 1 / 2), 5 * (1 - 1 / 4), 100 * (1 - 0.25 / 0.5)]
    np.testing.assert_allclose(dc.envelope(speed)[:6], expected, rtol=1e-14)
    assert dc.envelope(speed)[6] == np.inf  # no URDF effort: unlimited
    assert dc.envelope(np.full(7, 10.0))[3] == 0.0  # beyond the zero-torque speed


def test_paper_urdf_dc_motor_is_eq_23():
    """mm2link.urdf stores Eq. 23's K_i1 as effort and K_i1/K_i2 as velocity: dc_motor is Eq. 23."""
    dc = ActuatorLimits.from_urdf(RobotModel(), model="dc_motor")
    for lim, paper in zip(dc.limits[3:], PAPER_ARM_LIMITS):
        assert lim.stall == paper.stall
        assert lim.slope == pytest.approx(paper.slope, rel=1e-4)  # URDF velocity has 4 digits


def test_overrides_and_bad_names(small):
    """A named override replaces the URDF's; an unknown name or model lists the valid ones."""
    lim = ActuatorLimits.from_urdf(small, overrides={"rev": TorqueSpeedLimit.unlimited()})
    assert lim.limits[3].kind == "unlimited" and lim.limits[4].stall == 5.0
    with pytest.raises(ConfigError, match="unknown coordinate.*coordinates: base_x"):
        ActuatorLimits.from_urdf(small, overrides={"nope": TorqueSpeedLimit.unlimited()})
    with pytest.raises(ConfigError, match="unknown actuator model 'servo'; valid: constant"):
        UrdfLimit("servo")


def _paper_dict() -> dict:
    data = copy.deepcopy(dict(load_scenario(paper_scenario_path()).raw))
    data["simulation"]["duration"] = 0.05
    data["metrics"]["transient"] = 0.0
    data.pop("cases")
    return data


@pytest.mark.parametrize(
    ("actuators", "joint_1", "base"),
    [
        ({}, TorqueSpeedLimit.constant(34.67), "unlimited"),
        ({"default": {"kind": "unlimited"}}, TorqueSpeedLimit.unlimited(), "unlimited"),
        (
            {"default": {"kind": "urdf", "model": "dc_motor"}},
            TorqueSpeedLimit(34.67, 34.67 / 2.8395),
            "unlimited",
        ),
        (
            {"joint_1": {"kind": "constant", "max": 3.0}, "base_x": {"kind": "constant", "max": 9}},
            TorqueSpeedLimit.constant(3.0),
            "constant",
        ),
    ],
)
def test_scenario_defaults_to_the_urdf_limits(actuators, joint_1, base):
    """Joints not named in [actuators] get the URDF effort; the base is unlimited unless named."""
    data = _paper_dict()
    data["actuators"] = actuators
    prepared = prepare(scenario_from_dict(data, base_dir=paper_scenario_path().parent))
    lim = dict(zip(prepared.actuators.names, prepared.actuators.limits))
    assert lim["joint_1"] == joint_1
    assert lim["base_x"].kind == base
    assert lim["base_y"].kind == "unlimited"
    if "joint_1" in actuators:  # joint_2 not named: its URDF effort
        assert lim["joint_2"] == TorqueSpeedLimit.constant(6.45)


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        ({"kind": "servo"}, "valid: constant, torque_speed, unlimited, urdf"),
        ({"kind": "urdf", "model": "linear"}, "model 'linear' unknown; valid: constant, dc_motor"),
    ],
)
def test_scenario_bad_actuator_kind(entry, message):
    """An unknown actuator kind or URDF model is one error listing the valid ones."""
    data = _paper_dict()
    data["actuators"] = {"joint_1": entry}
    with pytest.raises(ConfigError, match=message):
        scenario_from_dict(data)


@pytest.mark.parametrize(
    ("actuators", "how"),
    [
        ({}, "the default"),
        ({"default": {"kind": "urdf"}}, "the default"),
        ({"default": {"kind": "urdf", "model": "dc_motor"}}, "the default"),
        ({"default": {"kind": "unlimited"}, "bare": {"kind": "urdf"}}, "named"),
    ],
)
def test_urdf_kind_on_a_joint_without_a_urdf_effort_is_refused(small, actuators, how):
    """kind = "urdf" where the URDF gives effort 0: refused naming the joint and the URDF.

    Unlimited must be asked for; a URDF limit of 0 would otherwise make it silently.
    """
    from smc_mm.scenario.plant import read_actuators
    from smc_mm.scenario.plant import resolve_actuators as resolve
    from smc_mm.scenario.table import Table

    spec = read_actuators(Table(copy.deepcopy(actuators), "actuators", "s.toml"))
    with pytest.raises(ConfigError) as info:
        resolve(small, spec, "s.toml")
    msg = str(info.value)
    assert msg.startswith(f"s.toml: actuators of kind 'urdf' ({how}) on joints whose URDF")
    assert f"no effort limit (0 or missing) in {small.source_urdf}: bare;" in msg
    assert 'default = { kind = "unlimited" }' in msg and "\n" not in msg


def test_urdf_kind_on_joints_without_a_limit_tag_names_them_all(tmp_path):
    """A joint with no <limit> at all and one with effort 0: both named, in coordinate order."""
    text = URDF.replace('<limit effort="5" velocity="4"/>', "")
    path = tmp_path / "bare.urdf"
    path.write_text(text, encoding="utf-8")
    robot = RobotModel(path, base="planar", ee_frame="tip")
    from smc_mm.scenario.plant import resolve_actuators as resolve

    with pytest.raises(ConfigError, match=r": cont, bare; give them a limit"):
        resolve(robot, {}, "s.toml")


@pytest.mark.parametrize(
    "actuators",
    [
        {"default": {"kind": "unlimited"}},
        {"bare": {"kind": "unlimited"}},
        {"bare": {"kind": "constant", "max": 4.0}},
    ],
)
def test_asking_for_unlimited_or_a_limit_is_accepted(small, actuators):
    """Unlimited asked for, or a limit given, on the effortless joint: accepted."""
    from smc_mm.scenario.plant import read_actuators
    from smc_mm.scenario.plant import resolve_actuators as resolve
    from smc_mm.scenario.table import Table

    lim = resolve(small, read_actuators(Table(copy.deepcopy(actuators), "actuators", "s.toml")))
    bare = dict(zip(lim.names, lim.limits))["bare"]
    assert bare.stall == actuators.get("bare", {}).get("max", np.inf)
