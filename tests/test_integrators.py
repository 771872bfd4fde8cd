"""Plant integrators: invariants of free motion, se(2) bracket, dexp^-1, one Euler step by hand."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from smc_mm.actuators import PAPER_ARM_LIMITS, ActuatorLimits
from smc_mm.errors import ConfigError
from smc_mm.integrators import INTEGRATORS, PlantStepper
from smc_mm.robot import RobotModel

NAMES = ("base_x", "base_y", "base_yaw", "joint_1", "joint_2")


@pytest.fixture(scope="module")
def robot() -> RobotModel:
    return RobotModel()


def _unlimited(robot, integrator):
    return PlantStepper(
        robot.model,
        np.full(robot.nv, np.inf),
        np.zeros(robot.nv),
        integrator,
        0 if robot.coords.planar is not None else None,
    )


def _invariants(robot, data, q, v):
    """Kinetic energy 1/2 v^T M v, planar linear momentum (x, y) and angular momentum about z."""
    energy = 0.5 * v @ robot.mass_matrix(q) @ v
    hg = pin.computeCentroidalMomentum(robot.model, data, q, v)
    return np.array([energy, hg.linear[0], hg.linear[1], hg.angular[2]])


def _hat(x):
    """Se(2) matrix of a planar twist (vx, vy, wz)."""
    vx, vy, w = x
    return np.array([[0.0, -w, vx], [w, 0.0, vy], [0.0, 0.0, 0.0]])


def test_integrators_listed():
    """The two documented integrators are offered."""
    assert set(INTEGRATORS) == {"rk4", "semi_implicit_euler"}


def test_unknown_integrator_is_a_config_error(robot):
    """An unknown integrator name raises ConfigError listing the valid ones."""
    msg = "unknown integrator 'rk45'; valid: rk4, semi_implicit_euler"
    with pytest.raises(ConfigError, match=msg):
        PlantStepper(robot.model, np.full(5, np.inf), np.zeros(5), "rk45", 0)


@pytest.mark.parametrize(("integrator", "order"), [("rk4", 4.0), ("semi_implicit_euler", 1.0)])
def test_free_motion_conserves_energy_and_momentum_at_the_integrators_order(
    robot, integrator, order
):
    """Torque-free spinning robot: energy, planar momentum and yaw momentum drift like h^order."""
    stepper = _unlimited(robot, integrator)
    data = robot.model.createData()
    q0 = robot.coords.configuration(np.array([0.1, -0.2, 0.3, 0.5, -0.7]))
    v0 = np.array([0.3, -0.2, 2.0, 1.5, -2.0])  # the base turns 2 rad in the 1 s run
    inv0 = _invariants(robot, data, q0, v0)
    zero = np.zeros(robot.nv)
    drift = []
    for h in (0.02, 0.01, 0.005):
        q, v, worst = q0, v0, np.zeros(4)
        for _ in range(int(round(1.0 / h))):
            q, v = stepper.step(q, v, zero, h)
            worst = np.maximum(worst, np.abs(_invariants(robot, data, q, v) - inv0))
        drift.append(worst)
    drift = np.array(drift)
    observed = np.log2(drift[:-1] / drift[1:])
    assert np.all(np.abs(observed - order) < 0.5), observed
    if integrator == "rk4":
        assert np.all(drift[-1] < 1e-6 * np.maximum(1.0, np.abs(inv0)))


def test_bracket_is_the_se2_commutator(robot):
    """bracket(x, y) on the planar block = vee(hat(x) hat(y) - hat(y) hat(x)); joints commute."""
    stepper = _unlimited(robot, "rk4")
    rng = np.random.default_rng(3)
    for _ in range(20):
        x, y = rng.normal(size=5), rng.normal(size=5)
        c = _hat(x[:3]) @ _hat(y[:3]) - _hat(y[:3]) @ _hat(x[:3])
        expected = np.array([c[0, 2], c[1, 2], c[1, 0], 0.0, 0.0])
        np.testing.assert_allclose(stepper.bracket(x, y), expected, atol=1e-14)


def test_dexpinv_series_gives_the_body_velocity_on_the_manifold(robot):
    """With thetadot = v + [theta, v]/2 + [theta, [theta, v]]/12, q0 (+) theta moves at body v.

    Checked by a central difference of pin.difference (to the series' O(|theta|^4) remainder);
    stepping theta at v itself (the naive choice) is off by O(|theta| |v|).
    """
    stepper = _unlimited(robot, "rk4")
    br = stepper.bracket
    model = robot.model
    rng = np.random.default_rng(4)
    eps = 1e-6
    for _ in range(10):
        q0 = robot.coords.configuration(rng.uniform(-1.0, 1.0, 5))
        theta, v = rng.normal(0.0, 0.1, 5), rng.normal(0.0, 1.0, 5)
        q = pin.integrate(model, q0, theta)

        def body_velocity(thd, q0=q0, theta=theta, q=q):
            ahead = pin.difference(model, q, pin.integrate(model, q0, theta + eps * thd))
            behind = pin.difference(model, q, pin.integrate(model, q0, theta - eps * thd))
            return (ahead - behind) / (2 * eps)

        thd = v + 0.5 * br(theta, v) + br(theta, br(theta, v)) / 12.0
        # The series' next term is -ad^4 / 720: bounded by |theta|^4 |v| / 100 with margin.
        bound = 1e-8 + np.linalg.norm(theta[:3]) ** 4 * np.linalg.norm(v) / 100.0
        np.testing.assert_allclose(body_velocity(thd), v, rtol=0, atol=bound)
        assert np.abs(body_velocity(v) - v).max() > 1e-3


def test_semi_implicit_euler_step_by_hand(robot):
    """One step: v+ = v + h ABA(q, v, clip(tau, env(v))), q+ = q (+) h v+ (paper limits)."""
    lim = ActuatorLimits.from_mapping(
        NAMES, {"joint_1": PAPER_ARM_LIMITS[0], "joint_2": PAPER_ARM_LIMITS[1]}
    )
    stepper = PlantStepper(robot.model, lim.stall, lim.slope, "semi_implicit_euler", 0)
    data = robot.model.createData()
    rng = np.random.default_rng(5)
    h = 1e-3
    for _ in range(10):
        q = robot.coords.configuration(rng.uniform(-1.0, 1.0, 5))
        v = rng.normal(0.0, 1.0, 5)
        tau = rng.normal(0.0, 40.0, 5)
        applied = lim.apply(tau, v)
        np.testing.assert_array_equal(stepper.applied(tau, v), applied)
        v1 = v + h * pin.aba(robot.model, data, q, v, applied)
        q1 = pin.integrate(robot.model, q, h * v1)
        q_s, v_s = stepper.step(q, v, tau, h)
        np.testing.assert_allclose(v_s, v1, rtol=1e-14, atol=1e-14)
        np.testing.assert_allclose(q_s, q1, rtol=1e-14, atol=1e-14)


def test_unlimited_applied_torque_is_the_command(robot):
    """Without limits the plant receives the commanded torque unchanged."""
    stepper = _unlimited(robot, "rk4")
    tau = np.array([1e6, -1e6, 3.0, 4.0, -5.0])
    np.testing.assert_array_equal(stepper.applied(tau, np.full(5, 100.0)), tau)


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_substeps_are_repeated_small_steps(robot, integrator):
    """step(q, v, tau, h, n) equals n calls of step(q, v, tau, h / n)."""
    stepper = _unlimited(robot, integrator)
    q = robot.coords.configuration(np.array([0.0, 0.1, 0.4, 0.2, -0.3]))
    v = np.array([0.2, 0.1, 1.5, -1.0, 0.5])
    tau = np.array([5.0, -3.0, 1.0, 2.0, 0.5])
    qa, va = stepper.step(q, v, tau, 0.01, substeps=4)
    qb, vb = q, v
    for _ in range(4):
        qb, vb = stepper.step(qb, vb, tau, 0.0025)
    np.testing.assert_allclose(qa, qb, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(va, vb, rtol=1e-14, atol=1e-15)


def test_rk4_is_fourth_order_on_a_fixed_base_with_held_torque():
    """Fixed-base arm, torque held for 0.5 s: RK4 error against h/64 falls ~16x per halving."""
    fixed = RobotModel(base="fixed")
    stepper = _unlimited(fixed, "rk4")
    q0, v0, tau = np.array([0.3, -0.4]), np.array([2.0, -1.5]), np.array([3.0, -1.0])

    def run(n):
        q, v = q0, v0
        for _ in range(n):
            q, v = stepper.step(q, v, tau, 0.5 / n)
        return q

    truth = run(50 * 64)
    err = np.array([np.abs(run(50 * m) - truth).max() for m in (1, 2, 4)])
    order = np.log2(err[:-1] / err[1:])
    assert np.all((order > 3.5) & (order < 4.5)), order
