"""Every copy of the step's physics against one independent truth.

The actuator clip exists twice (``ActuatorLimits.apply`` on arrays, ``PlantStepper.applied`` on
floats), the world-to-local acceleration conversion twice (``CoordinateMap.tangent_acceleration``,
the controller's inlined fast path), and the Euler scheme once (``semi_implicit_euler``) but is
driven from three loops (``PlantStepper.step``, ``simulate``, ``simulate_batch``).  Each is
checked here directly: the clip against Eq. 23 worked out by hand, including speeds beyond the
zero-torque speed (where only max(0, .) leaves no torque); the conversion against Pinocchio's
own classical acceleration of the base; the step against v+ = v + h ABA(q, v, clip(tau)),
q+ = q (+) h v+ with the NEW velocity.
"""

from __future__ import annotations

from functools import partial

import numpy as np
import pinocchio as pin
import pytest

from smc_mm.actuators import PAPER_ARM_LIMITS, ActuatorLimits
from smc_mm.batch import BatchCase, simulate_batch
from smc_mm.controllers import SlidingModeController, SmcGains
from smc_mm.integrators import PlantStepper, semi_implicit_euler
from smc_mm.reference import joint_reference
from smc_mm.robot import RobotModel
from smc_mm.robustness import Disturbance
from smc_mm.simulator import SimulationConfig, initial_state, simulate
from smc_mm.trajectories import CirclePath, StraightLinePath

K11, K12, K21, K22 = 34.67, 12.21, 6.45, 2.4
H = 1e-3

# (speed, command) -> delivered torque on joint 1, by hand from max(0, 34.67 - 12.21 |qd|).
JOINT1_TABLE = [
    (0.0, 50.0, 34.67),
    (0.0, -50.0, -34.67),
    (1.0, -30.0, -22.46),  # 34.67 - 12.21
    (1.0, 10.0, 10.0),  # inside the envelope: unchanged
    (-2.0, 12.0, 10.25),  # 34.67 - 24.42
    (3.0, 50.0, 0.0),  # beyond 34.67 / 12.21 = 2.84 rad/s: no torque either way
    (3.0, -50.0, 0.0),
    (-5.0, -1.0, 0.0),
    (-5.0, 0.5, 0.0),
]


@pytest.fixture(scope="module")
def robot():
    return RobotModel()


@pytest.fixture(scope="module")
def limits(robot):
    return ActuatorLimits.from_mapping(
        robot.coordinate_names, dict(zip(robot.arm_joint_names, PAPER_ARM_LIMITS))
    )


def truth_applied(tau, v):
    """Eq. 23 by hand: |tau_i| <= max(0, K_i1 - K_i2 |qd_i|) on the two arm joints."""
    out = [float(x) for x in tau]
    for i, (k1, k2) in ((3, (K11, K12)), (4, (K21, K22))):
        bound = max(0.0, k1 - k2 * abs(float(v[i])))
        out[i] = min(max(out[i], -bound), bound)
    return np.array(out)


@pytest.mark.parametrize(("speed", "command", "expected"), JOINT1_TABLE)
def test_both_clip_copies_deliver_eq23_by_hand(robot, limits, speed, command, expected):
    """ActuatorLimits.apply and PlantStepper.applied give the hand value, beyond w0 too."""
    tau = np.array([1e3, -1e3, 5.0, command, 0.0])
    v = np.array([0.1, 0.2, 0.3, speed, 0.0])
    stepper = PlantStepper(robot.model, limits.stall, limits.slope, "semi_implicit_euler", 0)
    for copy in (limits.apply(tau, v), stepper.applied(tau, v)):
        assert copy[3] == pytest.approx(expected, abs=1e-12)
        np.testing.assert_array_equal(copy[:3], tau[:3])  # unlimited base: unchanged
    batch = limits.apply(np.tile(tau, (3, 1)), np.tile(v, (3, 1)))
    np.testing.assert_allclose(batch[:, 3], expected, atol=1e-12)


def _spinning_start(robot):
    """A state whose arm joints turn faster than their zero-torque speeds (2.84, 2.69 rad/s)."""
    q = robot.coords.configuration(np.array([0.1, -0.2, 0.4, 0.5, -0.7]))
    v = np.array([0.3, -0.1, 0.8, 3.5, -3.2])
    return q, v


def _one_step_reference(robot):
    config = SimulationConfig(duration=H)
    line = StraightLinePath(speed=0.1)
    circle = CirclePath(center=(0.85, 0.0, 0.3), radius=0.15, period=5.0)
    return config, joint_reference(robot, config.time_grid(), line, circle)


def _expected_step(robot, q0, v0, tau, d=0.0):
    """V+ = v + h ABA(q, v, clip(tau, env(v)) + d), q+ = q (+) h v+ (the NEW velocity)."""
    data = robot.model.createData()
    a = pin.aba(robot.model, data, q0, v0, truth_applied(tau, v0) + d)
    v1 = v0 + H * a
    return pin.integrate(robot.model, q0, H * v1), v1, pin.integrate(robot.model, q0, H * v0)


@pytest.mark.parametrize("engine", ["simulate", "simulate_batch"])
@pytest.mark.parametrize("disturbed", [False, True])
def test_one_control_period_is_the_clipped_semi_implicit_euler_step(
    robot, limits, engine, disturbed
):
    """One period of either loop: v+ from ABA of the hand-clipped torque, q+ from the NEW v+.

    The arm spins beyond its zero-torque speeds (the clip must leave 0 N m); integrating q
    with the old velocity would be off by h^2 |a| ~ 1e-4, far beyond the 1e-12 tolerance.
    """
    config, ref = _one_step_reference(robot)
    q0, v0 = _spinning_start(robot)
    dist = Disturbance(constant={"joint_1": 0.7, "base_x": -3.0}) if disturbed else None
    gains = SmcGains(50.0, 10.0)
    if engine == "simulate":
        ctrl = SlidingModeController(robot, gains)
        res = simulate(robot, ctrl, ref, limits, config, q0, v0, disturbance=dist)
    else:
        z_off = robot.coords.error(robot.coords.coordinates(q0), ref.z[0])
        zd_off = robot.coords.rates(q0, v0) - ref.zd[0]
        case = BatchCase("smc", gains, z_offset=z_off, zd_offset=zd_off, disturbance=dist)
        q_start, v_start = initial_state(robot, ref, z_off, zd_off)
        np.testing.assert_allclose(q_start, q0, atol=1e-14)
        np.testing.assert_allclose(v_start, v0, atol=1e-14)
        res = simulate_batch(robot, ref, limits, config, [case])[0]
    tau = res.tau_cmd[0]
    applied = truth_applied(tau, res.v[0])
    assert applied[3] == 0.0 and applied[4] == 0.0 and abs(tau[3]) > 0.0
    # The disturbance by hand, in coordinate order (base_x, base_y, base_yaw, joint_1, joint_2).
    assert robot.coordinate_names == ("base_x", "base_y", "base_yaw", "joint_1", "joint_2")
    d = np.zeros(5) if dist is None else np.array([-3.0, 0.0, 0.0, 0.7, 0.0])
    q1, v1, q1_old_v = _expected_step(robot, res.q[0], res.v[0], tau, d)
    np.testing.assert_allclose(res.v[1], v1, rtol=0, atol=1e-12)
    np.testing.assert_allclose(res.q[1], q1, rtol=0, atol=1e-12)
    assert np.abs(q1 - q1_old_v).max() > 1e-6  # the mutation would be caught
    np.testing.assert_array_equal(res.tau_applied[0], limits.apply(tau, res.v[0]))
    np.testing.assert_allclose(res.tau_applied[0], applied, rtol=0, atol=1e-12)  # Eq. 23 by hand


def test_semi_implicit_euler_integrates_with_the_new_velocity(robot):
    """semi_implicit_euler on one state and on a batch: q+ = q (+) h (v + h a), not q (+) h v."""
    rng = np.random.default_rng(11)
    model = robot.model
    integ = partial(pin.integrate, model)
    Q = robot.coords.configuration(rng.uniform(-1.0, 1.0, (4, 5)))
    V, A = rng.normal(0.0, 1.0, (4, 5)), rng.normal(0.0, 50.0, (4, 5))
    for q, v, a in zip(Q, V, A):
        q1, v1 = semi_implicit_euler(q, v, a, H, integ)
        np.testing.assert_allclose(v1, v + H * a, rtol=0, atol=1e-15)
        np.testing.assert_allclose(q1, pin.integrate(model, q, H * (v + H * a)), atol=1e-15)
        assert np.abs(q1 - pin.integrate(model, q, H * v)).max() > 1e-6


def _base_classical_acceleration(robot, q, v, a):
    """World (x, y) classical acceleration and yaw acceleration of the base, from Pinocchio."""
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, q, v, a)
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    acc = pin.getClassicalAcceleration(robot.model, data, 1, lwa)
    return np.array([acc.linear[0], acc.linear[1], acc.angular[2]])


def test_tangent_acceleration_realises_world_accelerations(robot):
    """CoordinateMap.tangent_acceleration (one state or a batch): Pinocchio's base accel = zdd."""
    rng = np.random.default_rng(12)
    cm = robot.coords
    Q = cm.configuration(rng.uniform(-2.0, 2.0, (6, 5)))
    V, Z = rng.normal(0.0, 1.5, (6, 5)), rng.normal(0.0, 3.0, (6, 5))
    batch = cm.tangent_acceleration(Q, V, Z)
    for q, v, zdd, a_batch in zip(Q, V, Z, batch):
        a = cm.tangent_acceleration(q, v, zdd)
        np.testing.assert_array_equal(a, a_batch)
        np.testing.assert_allclose(
            _base_classical_acceleration(robot, q, v, a), zdd[:3], atol=1e-12
        )
        np.testing.assert_array_equal(a[3:], zdd[3:])


@pytest.mark.parametrize("cached", [False, True])
def test_controller_inline_conversion_realises_world_accelerations(robot, cached):
    """Controller.inverse_dynamics' inlined conversion: ABA of its torque has base accel = zdd.

    With ``cached`` the base rotation and velocity come from a tracking_error call on the same
    state (the fast path's reuse); without, from q and v.
    """
    rng = np.random.default_rng(13)
    ctrl = SlidingModeController(robot, SmcGains())
    data = robot.model.createData()
    for _ in range(6):
        q = robot.coords.configuration(rng.uniform(-2.0, 2.0, 5))
        v, zdd = rng.normal(0.0, 1.5, 5), rng.normal(0.0, 3.0, 5)
        if cached:
            ctrl.tracking_error(q, v, [0.0] * 5, [0.0] * 5)
        tau = ctrl.inverse_dynamics(q, v, zdd.tolist())
        a = pin.aba(robot.model, data, q, v, tau)
        np.testing.assert_allclose(_base_classical_acceleration(robot, q, v, a), zdd[:3], atol=1e-9)
        np.testing.assert_allclose(a[3:], zdd[3:], atol=1e-9)
