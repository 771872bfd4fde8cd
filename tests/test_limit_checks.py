"""Runs beyond the URDF limits: stopped when they run away, counted exactly when they only stray."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from erd import erd_urdf

from smc_mm import (
    ActuatorLimits,
    CirclePath,
    RobotModel,
    SimulationConfig,
    SimulationDivergedError,
    SlidingModeController,
    SmcGains,
    StraightLinePath,
    compute_metrics,
    initial_state,
    joint_reference,
    simulate,
)
from smc_mm.resources import packaged_urdf


def _panda_run(factor: float):
    """The issue's Panda: planar base, URDF effort limits, (lambda, k) = (100, 100), 0.1 rad off."""
    robot = RobotModel(erd_urdf("panda_description/urdf/panda.urdf"), ee_frame="panda_hand")
    cfg = SimulationConfig(duration=1.0, velocity_limit_factor=factor)
    circle = CirclePath(center=(0.5, 0.0, 0.5), radius=0.1, period=5.0, plane="yz")
    ref = joint_reference(robot, cfg.time_grid(), StraightLinePath(speed=0.1), circle)
    offset = np.zeros(robot.nv)
    offset[3:10] = 0.1  # the seven arm joints; the fingers start on the reference
    q0, v0 = initial_state(robot, ref, offset)
    ctrl = SlidingModeController(robot, SmcGains(100.0, 100.0, 0.05, "arctan"))
    return robot, simulate(robot, ctrl, ref, ActuatorLimits.from_urdf(robot), cfg, q0, v0)


def test_panda_run_away_is_stopped_naming_joint_speed_limit_and_time():
    """Unchecked, the Panda exceeds 10 x a URDF speed limit; checked, it stops at that sample."""
    robot, free = _panda_run(np.inf)
    vlim = robot.joint_limits.velocity
    ratio = np.abs(free.v) / vlim
    assert ratio.max() > 10.0, "the unchecked run truly runs away"
    k = int(np.argmax(np.any(ratio >= 10.0, axis=1)))
    joint = robot.coordinate_names[int(np.argmax(ratio[k]))]
    with pytest.raises(SimulationDivergedError) as info:
        _panda_run(10.0)
    msg = str(info.value)
    assert "\n" not in msg
    assert f"t = {free.t[k]:.4f} s" in msg
    assert f"{joint} speed " in msg and "10 x its URDF velocity limit" in msg
    speed = float(re.search(r"speed ([0-9.e+]+)", msg).group(1))
    assert speed == pytest.approx(abs(free.v[k, robot.coordinate_names.index(joint)]), rel=5e-3)


@pytest.fixture(scope="module")
def strayed(tmp_path_factory):
    """The paper robot with joint_2's URDF limits tightened inside the paper's reference range."""
    text = packaged_urdf().read_text(encoding="utf-8")
    old = 'lower="-3.141592653589793" upper="3.141592653589793" effort="6.45" velocity="2.6875"'
    assert old in text
    text = text.replace(old, 'lower="1.5" upper="2.1" effort="6.45" velocity="0.3"')
    path = Path(tmp_path_factory.mktemp("urdf")) / "tight.urdf"
    path.write_text(text, encoding="utf-8")
    robot = RobotModel(path)
    cfg = SimulationConfig(duration=5.0)
    ref = joint_reference(
        robot,
        cfg.time_grid(),
        StraightLinePath(speed=0.1),
        CirclePath(center=(0.85, 0.0, 0.3), radius=0.15, period=5.0),
    )
    ctrl = SlidingModeController(robot, SmcGains(50.0, 10.0, 0.05))
    return ref, simulate(robot, ctrl, ref, None, cfg)


def test_position_and_velocity_violations_are_reported_per_joint(strayed):
    """Time above 0.3 rad/s and outside [1.5, 2.1] rad is Tc x the offending samples; j1 clean."""
    ref, result = strayed
    m = compute_metrics(result, transient=1.0)
    j2 = m.joint_names.index("joint_2")
    q2, v2 = result.z[:, 4], np.abs(result.v[:, 4])
    dt = 1e-3
    assert m.time_above_velocity_limit_s[j2] == pytest.approx(dt * np.sum(v2 > 0.3), abs=1e-12)
    outside = (q2 < 1.5) | (q2 > 2.1)
    assert m.time_outside_position_limits_s[j2] == pytest.approx(dt * outside.sum(), abs=1e-12)
    excursion = max(1.5 - q2.min(), q2.max() - 2.1)
    assert m.position_limit_excursion[j2] == pytest.approx(excursion, abs=1e-12)
    assert m.peak_speed_ratio[j2] == pytest.approx(v2.max() / 0.3, rel=1e-12)
    # The run tracks to micrometres, so these are the reference's own violations, +- 2 samples.
    z2 = ref.z[:, 4]
    assert abs(outside.sum() - np.sum((z2 < 1.5) | (z2 > 2.1))) <= 2
    assert m.position_limit_excursion[j2] == pytest.approx(2.2080619754952004 - 2.1, abs=1e-4)
    assert m.time_outside_position_limits_s[j2] > 0.5 and m.time_above_velocity_limit_s[j2] > 1.0
    j1 = m.joint_names.index("joint_1")
    assert m.time_above_velocity_limit_s[j1] == 0.0 and m.time_outside_position_limits_s[j1] == 0.0
    assert (
        m.by_joint["joint_2"]["time_outside_position_limits_s"]
        == (m.time_outside_position_limits_s[j2])
    )
    lines = m.limit_violations()
    assert len(lines) == 2 and all(line.startswith("joint_2 ") for line in lines)
