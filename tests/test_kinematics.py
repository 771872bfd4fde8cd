"""Frame kinematics of mm2link against analytic FK and finite differences on the manifold.

Configurations move on Pinocchio's manifold: perturbations and trajectories use
``pin.integrate`` (never ``q + dq``).  Along q(t) = integrate(q, t v) the tangent velocity is
constantly v, so d/dt J(q(t)) at t = 0 is the Jacobian time variation along v.  For a constant
tangent acceleration a, q(t) = integrate(q, t v + t^2/2 a) + O(t^3) (Magnus), which is enough
for central differences of the velocity.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from smc_mm.resources import packaged_urdf
from smc_mm.robot import RobotModel

B, L1, L2, H = 0.25, 0.5, 0.5, 0.3
FRAMES = ("ee", "link_1", "link_2", "base_link")


def _config(z: np.ndarray) -> np.ndarray:
    """Pinocchio q = (x, y, cos psi, sin psi, th1, th2) of world coordinates z."""
    return np.array([z[0], z[1], np.cos(z[2]), np.sin(z[2]), z[3], z[4]])


def _rot(psi: float) -> np.ndarray:
    return np.array([[np.cos(psi), -np.sin(psi)], [np.sin(psi), np.cos(psi)]])


def analytic_ee(z: np.ndarray) -> np.ndarray:
    """World end-effector position of the 2-link arm on the base (robot_spec.md)."""
    x, y, psi, t1, t2 = z
    arm = np.array([B, 0.0]) + L1 * np.array([np.cos(t1), np.sin(t1)])
    arm += L2 * np.array([np.cos(t1 + t2), np.sin(t1 + t2)])
    return np.r_[np.array([x, y]) + _rot(psi) @ arm, H]


def _states(seed: int, n: int):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        z = rng.uniform([-3, -3, -np.pi, -np.pi, -np.pi], [3, 3, np.pi, np.pi, np.pi])
        v = rng.uniform(-2.0, 2.0, 5)
        a = rng.uniform(-3.0, 3.0, 5)
        yield z, v, a


def _spinning_states():
    """Random states plus base-turning cases (yaw rate != 0, with and without translation)."""
    yield from _states(11, 10)
    z = np.array([0.3, -0.7, 2.2, 0.4, -1.1])
    yield z, np.array([0.0, 0.0, 1.5, 0.0, 0.0]), np.zeros(5)
    yield z, np.array([0.8, -0.3, -2.0, 0.5, 1.0]), np.array([0.2, 0.1, 0.7, -0.4, 0.3])


def _placement(robot: RobotModel, q: np.ndarray, frame: str) -> pin.SE3:
    """World placement of a frame, computed on a private Pinocchio data."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    return data.oMf[robot.frame_id(frame)].copy()


@pytest.fixture(scope="module")
def robot() -> RobotModel:
    return RobotModel(packaged_urdf())


def test_ee_position_matches_analytic_forward_kinematics(robot):
    """frame_position(q) is (x, y) + R(psi) [(B, 0) + L1 e(th1) + L2 e(th1 + th2)], at z = 0.3."""
    for z, _, _ in _states(1, 100):
        np.testing.assert_allclose(robot.frame_position(_config(z)), analytic_ee(z), atol=1e-12)


def test_base_link_frame_sits_at_base_pose(robot):
    """The base_link frame is at (x, y, 0) with yaw psi."""
    for z, _, _ in _states(2, 20):
        q = _config(z)
        pos = robot.frame_position(q, "base_link")
        np.testing.assert_allclose(pos, [z[0], z[1], 0.0], atol=1e-12)
        rot = _placement(robot, q, "base_link").rotation
        assert np.arctan2(rot[1, 0], rot[0, 0]) == pytest.approx(z[2], abs=1e-12)


def test_frame_positions_batch_equals_single_calls(robot):
    """frame_positions(qs) stacks frame_position(q) for each row (to round-off)."""
    qs = np.array([_config(z) for z, _, _ in _states(3, 7)])
    expected = np.array([robot.frame_position(q, "link_2") for q in qs])
    np.testing.assert_allclose(robot.frame_positions(qs, "link_2"), expected, rtol=0, atol=1e-14)


@pytest.mark.parametrize("frame", FRAMES)
def test_jacobian_matches_central_differences_on_manifold(robot, frame):
    """J columns are central differences of position and world rotation on integrate(q, eps e_i)."""
    eps = 1e-6
    for z, _, _ in _states(4, 10):
        q = _config(z)
        J = robot.frame_jacobian(q, frame)
        for i in range(robot.nv):
            dq = np.zeros(robot.nv)
            dq[i] = eps
            plus = _placement(robot, pin.integrate(robot.model, q, dq), frame)
            minus = _placement(robot, pin.integrate(robot.model, q, -dq), frame)
            lin = (plus.translation - minus.translation) / (2 * eps)
            ang = pin.log3(plus.rotation @ minus.rotation.T) / (2 * eps)
            np.testing.assert_allclose(J[:3, i], lin, atol=1e-8)
            np.testing.assert_allclose(J[3:, i], ang, atol=1e-8)


def test_frame_velocity_is_jacobian_times_v(robot):
    """frame_velocity(q, v) == J(q)[:3] v and d/dt of the position along integrate(q, t v)."""
    h = 1e-6
    for z, v, _ in _spinning_states():
        q = _config(z)
        vel = robot.frame_velocity(q, v)
        np.testing.assert_allclose(vel, robot.frame_jacobian(q)[:3] @ v, atol=1e-12)
        fd = robot.frame_position(pin.integrate(robot.model, q, h * v))
        fd = (fd - robot.frame_position(pin.integrate(robot.model, q, -h * v))) / (2 * h)
        np.testing.assert_allclose(vel, fd, atol=1e-8)


@pytest.mark.parametrize("frame", ["ee", "link_1"])
def test_jacobian_dot_matches_differences_along_geodesic(robot, frame):
    """frame_jacobian_dot(q, v) == (J(integrate(q, h v)) - J(integrate(q, -h v))) / 2h."""
    h = 1e-6
    for z, v, _ in _spinning_states():
        q = _config(z)
        jdot = robot.frame_jacobian_dot(q, v, frame)
        jp = robot.frame_jacobian(pin.integrate(robot.model, q, h * v), frame)
        jm = robot.frame_jacobian(pin.integrate(robot.model, q, -h * v), frame)
        np.testing.assert_allclose(jdot, (jp - jm) / (2 * h), atol=1e-8)


def test_frame_acceleration_is_j_a_plus_jdot_v(robot):
    """frame_acceleration(q, v, a) == J a + Jdot v (linear rows, classical acceleration)."""
    for z, v, a in _spinning_states():
        q = _config(z)
        expected = robot.frame_jacobian(q)[:3] @ a + robot.frame_jacobian_dot(q, v)[:3] @ v
        np.testing.assert_allclose(robot.frame_acceleration(q, v, a), expected, atol=1e-10)


@pytest.mark.parametrize("frame", ["ee", "base_link"])
def test_frame_acceleration_matches_difference_of_velocity(robot, frame):
    """frame_acceleration equals d/dt frame_velocity along q(t) = integrate(q, t v + t^2/2 a)."""
    h = 1e-5
    for z, v, a in _spinning_states():
        q = _config(z)
        qp = pin.integrate(robot.model, q, h * v + 0.5 * h * h * a)
        qm = pin.integrate(robot.model, q, -h * v + 0.5 * h * h * a)
        fd = robot.frame_velocity(qp, v + h * a, frame) - robot.frame_velocity(qm, v - h * a, frame)
        acc = robot.frame_acceleration(q, v, a, frame)
        np.testing.assert_allclose(acc, fd / (2 * h), atol=1e-7)


def test_turning_base_gives_closed_form_ee_acceleration(robot):
    """With v = (vx, vy, w, 0, 0), a = 0 the ee accelerates by w Jz R v_xy - w^2 (p_ee - p_base)."""
    z = np.array([0.3, -0.7, 2.2, 0.4, -1.1])
    q = _config(z)
    for v_local in ([0.0, 0.0], [0.8, -0.3]):
        w = 1.7
        v = np.array([*v_local, w, 0.0, 0.0])
        base_vel = _rot(z[2]) @ np.array(v_local)
        r = analytic_ee(z)[:2] - z[:2]
        expected = w * np.array([-base_vel[1], base_vel[0]]) - w * w * r
        acc = robot.frame_acceleration(q, v, np.zeros(5))
        np.testing.assert_allclose(acc, [*expected, 0.0], atol=1e-12)
        vel = robot.frame_velocity(q, v)
        np.testing.assert_allclose(vel[:2], base_vel + w * np.array([-r[1], r[0]]), atol=1e-12)
