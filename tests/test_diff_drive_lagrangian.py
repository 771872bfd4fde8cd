"""The reduced differential-drive model of the paper robot against an independent derivation.

The derivation uses only robot_spec.md's numbers (never the URDF or Pinocchio): base 50 kg with
yaw inertia 1 about its COM (the axle midpoint), two wheels (1 kg, yaw inertia 0.01 about their
centres, spin inertia Jw = 0.02, radius R = 0.1) at (0, +-b), b = 0.3, joint 1 at B = 0.25 ahead,
link 1 (5 kg, COM at 0.25 of L1 = 0.5, COM inertia 0.1035), link 2 (3 kg, COM at 0.25, COM
inertia 0.0625), all in the horizontal plane.

Lagrange-d'Alembert in the reduced speeds nu = (wr, wl, th1d, th2d) (Kane's form): with the
unicycle speeds V = R (wr + wl) / 2, W = R (wr - wl) / (2 b) (rolling without slip: no lateral
velocity at the axle), every COM velocity is p_dot = G(theta, q) nu and its acceleration
p_ddot = G nu_dot + beta(theta, q, nu), both written out below from the world positions; every
angular velocity is g . nu with a constant g.  The constraint forces do no virtual work along
the admissible motions, so projecting Newton-Euler on the partial velocities gives

    P(q) nu_dot + C(q, nu) = tau,   P = sum m G^T G + sum I g g^T + Jw E_w,
                                    C = sum m G^T beta,

with tau = (tau_r, tau_l, tau_1, tau_2).  The wheels' spin adds only Jw on its own rate (its
gyroscopic moment is about the base x axis, which no admissible motion turns).  Pinocchio's
side is S^T M S and S^T h(q, S nu) of smc_mm.bases.diff_drive (S constant, Sdot = 0).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from smc_mm.resources import packaged_urdf
from smc_mm.robot import RobotModel

R, HALF, JW, MW, IW = 0.1, 0.3, 0.02, 1.0, 0.01
MB, IB, B = 50.0, 1.0, 0.25
L1, M1, C1, I1 = 0.5, 5.0, 0.25, 0.1035
M2, C2, I2 = 3.0, 0.25, 0.0625
N_STATES = 100

G_V = np.array([R / 2, R / 2, 0.0, 0.0])  # dV/dnu
G_W = np.array([R / (2 * HALF), -R / (2 * HALF), 0.0, 0.0])  # dW/dnu
G_A1 = G_W + np.array([0.0, 0.0, 1.0, 0.0])  # d(theta + q1)/dt / dnu
G_A2 = G_W + np.array([0.0, 0.0, 1.0, 1.0])


def _e(a):
    return np.array([np.cos(a), np.sin(a)])


def _n(a):
    return np.array([-np.sin(a), np.cos(a)])


def reduced_model(theta, q1, q2, nu):
    """(P, C) of the module docstring, by hand."""
    V, W = G_V @ nu, G_W @ nu
    a1, a2 = theta + q1, theta + q1 + q2
    d1, d2 = G_A1 @ nu, G_A2 @ nu
    e, n = _e(theta), _n(theta)
    bodies = []  # (mass, G (2x4), beta (2,))
    bodies.append((MB, np.outer(e, G_V), V * W * n))
    for py in (HALF, -HALF):  # wheels at (0, py) in the base frame
        G = np.outer(e, G_V) - py * np.outer(e, G_W)
        bodies.append((MW, G, V * W * n - W * W * py * n))
    G_j1 = np.outer(e, G_V) + B * np.outer(n, G_W)  # joint 1 at (B, 0)
    b_j1 = V * W * n - W * W * B * e
    bodies.append((M1, G_j1 + C1 * np.outer(_n(a1), G_A1), b_j1 - C1 * d1 * d1 * _e(a1)))
    G_j2 = G_j1 + L1 * np.outer(_n(a1), G_A1)
    b_j2 = b_j1 - L1 * d1 * d1 * _e(a1)
    bodies.append((M2, G_j2 + C2 * np.outer(_n(a2), G_A2), b_j2 - C2 * d2 * d2 * _e(a2)))
    P = sum(m * G.T @ G for m, G, _ in bodies)
    C = sum(m * G.T @ beta for m, G, beta in bodies)
    for inertia, g in ((IB, G_W), (IW, G_W), (IW, G_W), (I1, G_A1), (I2, G_A2)):
        P = P + inertia * np.outer(g, g)
    P[0, 0] += JW
    P[1, 1] += JW
    return P, C


@pytest.fixture(scope="module")
def robot():
    return RobotModel(packaged_urdf("mm2link_diffdrive.urdf"), "diff_drive")


def _perm(robot):
    """Columns of Pinocchio's nu (v[3:]) in the test's order (wr, wl, th1d, th2d)."""
    names = ("wheel_right_joint", "wheel_left_joint", "joint_1", "joint_2")
    return np.array([robot.joint_v_index(n) - 3 for n in names])


def _states(robot, seed=0):
    rng = np.random.default_rng(seed)
    for _ in range(N_STATES):
        z = rng.uniform(-np.pi, np.pi, robot.nv)
        z[:2] = rng.uniform(-2.0, 2.0, 2)
        nu_test = rng.normal(0.0, 3.0, 4)
        yield z, nu_test


def test_reduced_inertia_matches_lagrangian(robot):
    """S^T M S from Pinocchio equals the hand-derived reduced inertia P(q) at random states."""
    perm = _perm(robot)
    data = robot.model.createData()
    worst = 0.0
    for z, nu_t in _states(robot):
        q = robot.coords.configuration(z)
        nu = np.empty(4)
        nu[perm] = nu_t
        v = robot.rolling.velocity(nu)
        P_pin, _ = robot.rolling.reduced_dynamics(robot.model, data, q, v)
        P, _ = reduced_model(
            z[2], z[robot.joint_v_index("joint_1")], z[robot.joint_v_index("joint_2")], nu_t
        )
        worst = max(worst, np.abs(P_pin[np.ix_(perm, perm)] - P).max())
    assert worst < 1e-12


def test_reduced_bias_matches_lagrangian(robot):
    """S^T h(q, S nu) from Pinocchio (with Sdot = 0) equals the hand-derived C(q, nu)."""
    perm = _perm(robot)
    data = robot.model.createData()
    worst = 0.0
    for z, nu_t in _states(robot, seed=1):
        q = robot.coords.configuration(z)
        nu = np.empty(4)
        nu[perm] = nu_t
        _, c_pin = robot.rolling.reduced_dynamics(robot.model, data, q, robot.rolling.velocity(nu))
        _, C = reduced_model(
            z[2], z[robot.joint_v_index("joint_1")], z[robot.joint_v_index("joint_2")], nu_t
        )
        worst = max(worst, np.abs(c_pin[perm] - C).max() / (1.0 + np.abs(C).max()))
    assert worst < 1e-12


def test_plant_acceleration_solves_the_lagrangian_model(robot):
    """The plant's constrained acceleration is S nu_dot with P nu_dot + C = tau (hand model)."""
    perm = _perm(robot)
    data = robot.model.createData()
    rng = np.random.default_rng(2)
    for z, nu_t in list(_states(robot, seed=3))[:30]:
        q = robot.coords.configuration(z)
        nu = np.empty(4)
        nu[perm] = nu_t
        v = robot.rolling.velocity(nu)
        tau = np.zeros(robot.nv)
        tau[3:] = rng.normal(0.0, 5.0, 4)
        a = robot.rolling.acceleration(robot.model, data, q, v, tau)
        P, C = reduced_model(
            z[2], z[robot.joint_v_index("joint_1")], z[robot.joint_v_index("joint_2")], nu_t
        )
        nud = np.linalg.solve(P, tau[3:][perm] - C)
        assert np.allclose(a[3:][perm], nud, rtol=1e-10, atol=1e-10)
        assert np.allclose(a, robot.rolling.S @ a[3:], atol=1e-12)  # in the range of S


def test_world_frame_sdot_is_accounted_for(robot):
    """With zero reduced acceleration the base's world acceleration is V W n (Sdot != 0 there)."""
    data = robot.model.createData()
    z = np.zeros(robot.nv)
    z[2] = 0.7
    q = robot.coords.configuration(z)
    nu = np.zeros(4)
    perm = _perm(robot)
    nu[perm] = (4.0, 2.0, 0.0, 0.0)
    v = robot.rolling.velocity(nu)
    a = robot.rolling.S @ np.zeros(4)
    pin.forwardKinematics(robot.model, data, q, v, a)
    fid = robot.model.getFrameId("base_link")
    acc = pin.getFrameClassicalAcceleration(robot.model, data, fid, pin.LOCAL_WORLD_ALIGNED)
    V, W = G_V @ nu[perm], G_W @ nu[perm]
    assert np.allclose(acc.linear[:2], V * W * _n(0.7), atol=1e-12)


def test_controller_torque_is_the_hand_derived_reduced_model(robot):
    """RollingFeedback's tau on (wheels, arm) is P(q) u + C(q, nu) of the hand derivation.

    The controller's inverse dynamics tau = S^T RNEA(q, v, S u) must realise the reduced model
    exactly (Q = S^T B = I), every term included: a wheel's spin inertia Jw u_w, the base and
    wheel masses moved by the wheels, the arm's coupling; the root entries are 0.
    """
    from smc_mm.controllers.rolling import RollingFeedback

    perm = _perm(robot)
    fb = RollingFeedback(robot, robot.model, robot.model.createData())
    rng = np.random.default_rng(4)
    worst = 0.0
    for z, nu_t in list(_states(robot, seed=5))[:40]:
        q = robot.coords.configuration(z)
        nu = np.empty(4)
        nu[perm] = nu_t
        v = robot.rolling.velocity(nu)
        u_t = rng.normal(0.0, 4.0, 4)  # desired reduced accelerations (wr, wl, th1dd, th2dd)
        u = np.zeros(robot.nv)
        u[3:][perm] = u_t
        tau = fb.inverse_dynamics(q, v, u)
        P, C = reduced_model(
            z[2], z[robot.joint_v_index("joint_1")], z[robot.joint_v_index("joint_2")], nu_t
        )
        expected = P @ u_t + C
        assert np.array_equal(tau[:3], np.zeros(3))
        worst = max(worst, np.abs(tau[3:][perm] - expected).max() / (1.0 + np.abs(expected).max()))
    assert worst < 1e-12
