"""The constrained IK on real arms: exact targets, URDF limits, exact time derivatives.

Robots from example-robot-data: a UR5 on a planar base, a Panda on a planar base (holding
its initial hand orientation) and a Panda on a fixed base (hand pointing down).  Every check
compares with an independent truth: Pinocchio's forward kinematics of the reference, the URDF
limits read straight off the model, central differences of the reference's own positions.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from smc_mm.errors import ConfigError, UnreachableError
from smc_mm.ik import ConstrainedIK, IKOptions, joint_bounds
from smc_mm.reference import joint_reference
from smc_mm.robot import RobotModel
from smc_mm.trajectories import (
    ArcPath,
    CirclePath,
    FigureEightPath,
    LineSegmentPath,
    SplinePath,
    StraightLinePath,
)

ERD = Path(pin.__file__).parents[4] / "share" / "example-robot-data" / "robots"
UR5 = ERD / "ur_description" / "urdf" / "ur5_robot.urdf"
PANDA = ERD / "panda_description" / "urdf" / "panda.urdf"
HALF_PI = np.pi / 2
UR_READY = {
    "shoulder_pan_joint": 0.0,
    "shoulder_lift_joint": -HALF_PI,
    "elbow_joint": HALF_PI,
    "wrist_1_joint": -HALF_PI,
    "wrist_2_joint": -HALF_PI,
    "wrist_3_joint": 0.0,
}


def _robot(urdf: Path, base: str, ee: str) -> RobotModel:
    return RobotModel(urdf, base=base, ee_frame=ee)


def _case(name: str):
    """(robot, base path, ee path, options) of a named test case."""
    if name == "ur5_planar":
        return (
            _robot(UR5, "planar", "tool0"),
            StraightLinePath(speed=0.1),
            FigureEightPath((0.5, 0.0, 0.4), 0.15, 0.1, 4.0, normal=(1.0, 1.0, 1.0)),
            IKOptions(posture=UR_READY),
        )
    if name == "panda_planar":
        return (
            _robot(PANDA, "planar", "panda_hand_tcp"),
            ArcPath(radius=2.0, speed=0.2),
            CirclePath((0.55, 0.0, 0.45), 0.15, 2.0, normal=(1.0, 0.0, 1.0)),
            IKOptions(orientation="initial"),
        )
    if name == "panda_fixed":
        points = ((0.5, 0.0, 0.3), (0.4, 0.2, 0.5), (0.3, -0.1, 0.4), (0.5, 0.0, 0.3))
        return (
            _robot(PANDA, "fixed", "panda_hand_tcp"),
            None,
            SplinePath((0.0, 1.2, 2.1, 3.0), points, moves_with_base=False),
            IKOptions(orientation=(np.pi, 0.0, 0.0)),
        )
    raise KeyError(name)


CASES = ("ur5_planar", "panda_planar", "panda_fixed")
DT = 1e-3


@functools.cache
def _solved(name: str):
    """The case's robot, options and its reference over 1 s at 1 kHz (computed once)."""
    robot, base_path, ee_path, options = _case(name)
    t = np.arange(0.0, 1.0 + DT / 2, DT)
    ref = joint_reference(robot, t, base_path, ee_path, ik="pinocchio", options=options)
    return name, robot, options, ref


@pytest.fixture(scope="module", params=CASES)
def solved(request):
    return _solved(request.param)


def test_forward_kinematics_of_the_reference_is_the_target(solved):
    """Pinocchio FK of every reference sample is the target to 1e-8 m (solver tol 1e-12)."""
    _, robot, _, ref = solved
    assert ref.ik == "pinocchio"
    fk = robot.frame_positions(robot.coords.configuration(ref.z))
    assert np.max(np.linalg.norm(fk - ref.ee.p, axis=1)) < 1e-8


@pytest.mark.parametrize("name", ["panda_planar", "panda_fixed"])
def test_held_orientation_is_held(name):
    """With an orientation the hand's world rotation stays R* to 1e-8 rad at every sample."""
    _, robot, options, ref = _solved(name)
    data = robot.model.createData()
    rots = []
    for z in ref.z[::25]:
        pin.framesForwardKinematics(robot.model, data, robot.coords.configuration(z))
        rots.append(data.oMf[robot.ee_frame_id].rotation.copy())
    target = rots[0] if options.orientation == "initial" else pin.rpy.rpyToMatrix(np.pi, 0, 0)
    for R in rots:
        assert np.linalg.norm(pin.log3(target.T @ R)) < 1e-8


def test_reference_stays_inside_the_limits_with_the_margin(solved):
    """Every bounded arm coordinate stays inside [lower + margin, upper - margin] (URDF)."""
    _, robot, options, ref = solved
    model = robot.model
    arm = ref.z[:, robot.base.nv :]
    for i, name in enumerate(robot.arm_joint_names):
        j = model.joints[model.getJointId(name)]
        lo, hi = model.lowerPositionLimit[j.idx_q], model.upperPositionLimit[j.idx_q]
        m = min(options.margin, (hi - lo) / 4)
        assert np.all(arm[:, i] > lo + m) and np.all(arm[:, i] < hi - m), name


def _relative_mismatch(x, xd, h):
    """max |central difference of x - xd| / max |xd| over the interior samples."""
    cd = (x[2:] - x[:-2]) / (2 * h)
    return np.max(np.abs(cd - xd[1:-1])) / np.max(np.abs(xd))


def test_rates_and_accelerations_are_the_derivatives_at_1_ms(solved):
    """Central differences of z (of zd) agree with zd (zdd) to 1e-5 relative at 1 ms."""
    _, _, _, ref = solved
    assert _relative_mismatch(ref.z, ref.zd, DT) < 1e-5
    assert _relative_mismatch(ref.zd, ref.zdd, DT) < 1e-5


def test_reference_is_continuous_sample_to_sample(solved):
    """No jump: |z_k+1 - z_k| <= dt max|zd| + dt^2 max|zdd| for every coordinate."""
    _, _, _, ref = solved
    bound = DT * np.max(np.abs(ref.zd), axis=0) + DT**2 * np.max(np.abs(ref.zdd), axis=0)
    assert np.all(np.abs(np.diff(ref.z, axis=0)) <= bound + 1e-15)


@pytest.mark.parametrize("name", ["ur5_planar", "panda_planar"])
def test_central_differences_converge_at_second_order(name):
    """Halving the step divides the rate (and acceleration) mismatch by 4 (3.5 .. 4.5)."""
    robot, base_path, ee_path, options = _case(name)
    checks = np.array([0.2, 0.4])  # common to every grid below
    errors_v, errors_a = [], []
    for h in (4e-3, 2e-3, 1e-3):
        t = np.arange(0.0, 0.5 + h / 2, h)
        ref = joint_reference(robot, t, base_path, ee_path, ik="pinocchio", options=options)
        k = np.rint(checks / h).astype(int)
        cd = (ref.z[k + 1] - ref.z[k - 1]) / (2 * h)
        ca = (ref.zd[k + 1] - ref.zd[k - 1]) / (2 * h)
        errors_v.append(np.max(np.abs(cd - ref.zd[k])))
        errors_a.append(np.max(np.abs(ca - ref.zdd[k])))
    for errors in (errors_v, errors_a):
        ratios = np.array(errors[:-1]) / np.array(errors[1:])
        assert np.all((ratios > 3.5) & (ratios < 4.5)), ratios


def test_ur5_vertical_circle_is_consistent():
    """Issue 7's UR5 vertical circle (0.2 m, 5 s, base at 0.1 m/s): exact and consistent."""
    robot = _robot(UR5, "planar", "tool0")
    t = np.arange(0.0, 5.0 + DT / 2, DT)
    circle = CirclePath((0.5, 0.1, 0.4), 0.2, 5.0, plane="xz")
    ref = joint_reference(
        robot, t, StraightLinePath(speed=0.1), circle, options=IKOptions(posture=UR_READY)
    )
    fk = robot.frame_positions(robot.coords.configuration(ref.z))
    assert np.max(np.linalg.norm(fk - ref.ee.p, axis=1)) < 1e-8
    assert _relative_mismatch(ref.z, ref.zd, DT) < 1e-5
    assert _relative_mismatch(ref.zd, ref.zdd, DT) < 1e-5


def test_rest_posture_outside_the_band_is_kept_inside():
    """A rest posture beyond panda_joint4's upper limit still gives a reference inside it."""
    robot, base_path, ee_path, _ = _case("panda_planar")
    options = IKOptions(posture={"panda_joint4": 0.5}, margin=0.1)
    t = np.arange(0.0, 0.3, DT)
    ref = joint_reference(robot, t, base_path, ee_path, options=options)
    j4 = ref.z[:, robot.base.nv + 3]
    upper = robot.model.upperPositionLimit[robot.joint_q_index("panda_joint4")]
    assert np.all(j4 < upper - 0.1)


def test_target_beyond_reach_names_time_and_distance():
    """A segment leaving the Panda's workspace raises one error with time and distance."""
    robot = _robot(PANDA, "fixed", "panda_hand")
    segment = LineSegmentPath((0.4, 0.0, 0.5), (1.2, 0.0, 0.5), 2.0, moves_with_base=False)
    with pytest.raises(UnreachableError) as info:
        joint_reference(robot, np.linspace(0, 2, 201), None, segment)
    msg = str(info.value)
    # the reach boundary lies between x = 0.8374 and 0.8436 m on this segment; the septic
    # scaling passes x = 0.8349 at t = 1.04 s and 0.8436 at 1.05 s
    assert msg.startswith("end-effector target out of reach at t = 1.050 s: within its limits")
    assert "gets no closer than 0.00" in msg and "m from panda_joint1" in msg


def test_limit_that_stops_the_arm_is_named():
    """A target the arm could reach without panda_joint4's limit names that joint."""
    robot = _robot(PANDA, "fixed", "panda_hand")
    ik = ConstrainedIK(robot, IKOptions(margin=0.3))
    # the hand just above the shoulder needs the elbow folded past its lower limit
    ee = CirclePath((0.05, 0.0, 0.45), 0.01, 1.0, moves_with_base=False).evaluate(np.zeros(1))
    with pytest.raises(UnreachableError, match=r"panda_joint4 at its lower limit \(-3\.072"):
        ik.solve(ee, None, np.zeros(1))


def test_bounds_come_from_the_urdf(tmp_path):
    """joint_bounds reads the URDF limits by idx_q and shrinks them by the margin."""
    # Fingers controlled: a copy without the mimic rule (smc_mm locks mimic joints and leaders).
    no_mimic = tmp_path / "panda.urdf"
    no_mimic.write_text(PANDA.read_text().replace('<mimic joint="panda_finger_joint1"/>', ""))
    robot = _robot(no_mimic, "fixed", "panda_hand")
    b = joint_bounds(robot, 0.05)
    assert b.names[:7] == tuple(f"panda_joint{i}" for i in range(1, 8))
    assert b.lower[3] == pytest.approx(-3.0718) and b.upper[3] == pytest.approx(-0.0698)
    assert b.inner_upper[3] == pytest.approx(-0.1198)
    assert b.inner_lower[7] == pytest.approx(0.01)  # finger: range 0.04 m, margin 0.04/4
    ur5 = joint_bounds(_robot(UR5, "planar", "tool0"), 0.05)
    assert ur5.upper[2] == pytest.approx(np.pi) and np.all(ur5.bounded)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"margin": -0.1}, "margin must be >= 0, got -0.1"),
        ({"orientation": "down"}, "unknown orientation 'down'; valid: initial, none or [roll"),
        ({"orientation": (0.0, 1.0)}, "orientation must be (roll, pitch, yaw) [rad]"),
        ({"posture_weight": 0.0}, "posture_weight must be > 0, got 0.0"),
        ({"max_iter": 0}, "max_iter must be an integer >= 1, got 0"),
    ],
)
def test_options_reject_bad_values(kwargs, message):
    """Bad IK settings raise ConfigError naming the value."""
    with pytest.raises(ConfigError) as info:
        IKOptions(**kwargs)
    assert str(info.value).startswith(message)


def test_posture_of_an_unknown_joint_lists_the_arm_joints():
    """A rest posture naming a joint the arm does not have lists the arm's joints."""
    robot = _robot(UR5, "planar", "tool0")
    with pytest.raises(ConfigError, match="posture names unknown joint 'knee'; arm joints: shou"):
        ConstrainedIK(robot, IKOptions(posture={"knee": 0.1}))


def test_decreasing_times_are_refused():
    """joint_reference refuses a time grid that goes back, naming the pair."""
    robot = _robot(UR5, "planar", "tool0")
    circle = CirclePath((0.5, 0.1, 0.4), 0.2, 5.0, plane="xz")
    with pytest.raises(ConfigError, match=r"t must not decrease \[s\], got t\[1\] = 0\.2 then"):
        joint_reference(robot, [0.0, 0.2, 0.1], StraightLinePath(), circle)
