"""Metrics a roboticist reads: URDF effort flags, orientation error, names beside every list."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from test_metrics import DT, N, make_result

from smc_mm.metrics import compute_metrics, limit_violations, rotation_angle
from smc_mm.robot import RobotModel


def _with_limits(result, efforts):
    """The result with URDF effort limits per arm joint in its metadata (None: no limit)."""
    result.metadata["joint_limits"] = {
        name: {"lower": None, "upper": None, "velocity": None, "effort": e}
        for name, e in zip(("joint_1", "joint_2"), efforts)
    }
    return result


def test_torque_above_urdf_effort_time_and_peak_by_hand():
    """30 N m for 250 samples on a 20 N m joint: 0.25 s above, peak 1.5 x; flagged in a line."""
    tau = np.zeros((N, 5))
    tau[100:350, 3] = 30.0  # 250 samples above
    tau[400, 3] = -20.0  # at the limit, not above
    tau[:, 4] = 5.0  # below its 6 N m limit all along
    result = _with_limits(
        make_result(tau_applied=tau, stalls=(None, None)), (20.0, 6.0)
    )  # the actuators allow it (unlimited), the URDF does not
    m = compute_metrics(result, transient=1.0)
    assert m.effort_limit == [20.0, 6.0]
    assert m.time_above_effort_s == pytest.approx([250 * DT, 0.0], abs=1e-12)
    assert m.peak_effort_ratio == pytest.approx([1.5, 5.0 / 6.0], rel=1e-12)
    lines = limit_violations(m.to_dict())
    assert lines == ["joint_1 above its URDF effort 20 for 0.250 s (peak 1.50 x)"]
    assert m.by_joint["joint_1"]["time_above_effort_s"] == pytest.approx(0.25)


def test_no_effort_limit_counts_as_never_above():
    """A joint without a URDF effort is never flagged, its ratio 0."""
    tau = np.full((N, 5), 1e6)
    m = compute_metrics(_with_limits(make_result(tau_applied=tau), (None, None)), 1.0)
    assert m.effort_limit == [None, None]
    assert m.time_above_effort_s == [0.0, 0.0] and m.peak_effort_ratio == [0.0, 0.0]


def test_every_list_follows_the_names_written_before_it():
    """metrics.json order: joint_names then lists of that length, coordinate_names then theirs."""
    d = compute_metrics(_with_limits(make_result(), (1.0, 1.0)), 1.0).to_dict()
    current = None
    seen = 0
    for key, value in d.items():
        if key in ("joint_names", "coordinate_names"):
            current = value
            continue
        if isinstance(value, list):
            assert current is not None and len(value) == len(current), key
            seen += 1
            if key.startswith("coordinate_"):
                assert current == d["coordinate_names"], key
            else:
                assert current == d["joint_names"], key
    assert seen >= 18
    assert d["joint_names"] == ["joint_1", "joint_2"]
    assert set(d["by_joint"]) == set(d["joint_names"])


def test_rotation_angle_of_known_rotations():
    """Angle of Rx(a)^T Rx(b) is |b - a|; of Rz(pi - 1e-9) it is pi - 1e-9 (atan2 keeps it)."""
    Rx = [pin.utils.rotate("x", a) for a in (0.2, 0.5)]
    assert rotation_angle(Rx[0][None], Rx[1][None])[0] == pytest.approx(0.3, abs=1e-15)
    near_pi = pin.utils.rotate("z", math.pi - 1e-9)
    assert rotation_angle(np.eye(3)[None], near_pi[None])[0] == pytest.approx(
        math.pi - 1e-9, abs=1e-12
    )
    axis = np.array([1.0, 2.0, -2.0]) / 3.0
    R = pin.exp3(0.7 * axis)
    assert rotation_angle(R[None], (R @ pin.exp3(1e-7 * axis))[None])[0] == pytest.approx(
        1e-7, rel=1e-8
    )


def _paper_result(offset_rad: float, orientation):
    """The paper robot's result with joint_2 off its reference by offset_rad from t = 1 s."""
    robot = RobotModel()
    result = make_result()
    z_ref = np.tile(robot.coords.coordinates(robot.posture), (N, 1))
    z_ref[:, 3:] = [0.4, -0.7]
    z = z_ref.copy()
    z[1000:, 4] += offset_rad
    result.z, result.z_ref = z, z_ref
    result.q = robot.coords.configuration(z)
    result.metadata["robot"] = robot.describe()
    result.metadata["scenario"] = {"ik": {"method": "pinocchio", "orientation": orientation}}
    return result


def test_orientation_error_of_a_known_joint_offset():
    """One joint off by d rotates the end effector by exactly |d| (a conjugated axis rotation)."""
    m = compute_metrics(_paper_result(0.05, "initial"), transient=0.5)
    # Window t >= 0.5 s: 500 samples at 0, 1001 at 0.05 rad.
    assert m.orientation_max_error_rad == pytest.approx(0.05, abs=1e-12)
    assert m.orientation_rms_error_rad == pytest.approx(0.05 * math.sqrt(1001 / 1501), abs=1e-12)
    none = compute_metrics(_paper_result(0.05, "none"), transient=0.5)
    assert none.orientation_rms_error_rad is None and none.orientation_max_error_rad is None


def test_orientation_error_against_a_given_roll_pitch_yaw():
    """Held rpy = the reference's own orientation turned by 0.2 rad about x: error 0.2 at rest."""
    robot = RobotModel()
    result = _paper_result(0.0, "initial")
    R0 = robot.frame_rotations(result.q[:1])[0]
    target = R0 @ pin.utils.rotate("x", 0.2)
    result.metadata["scenario"]["ik"]["orientation"] = list(pin.rpy.matrixToRpy(target))
    m = compute_metrics(result, transient=0.5)
    assert m.orientation_max_error_rad == pytest.approx(0.2, abs=1e-12)
    assert m.orientation_rms_error_rad == pytest.approx(0.2, abs=1e-12)
