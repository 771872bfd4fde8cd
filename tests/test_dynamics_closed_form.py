"""Dynamics of mm2link against a closed-form Lagrangian model and Pinocchio identities.

The closed form uses only the numbers of robot_spec.md (never the URDF or Pinocchio):
planar base (x, y, psi) of mass 52 and yaw inertia 1.2 about its COM, joint 1 at B = 0.25
ahead of the base COM, link 1 (m = 5, COM at 0.25 of L1 = 0.5, COM inertia 0.1035),
link 2 (m = 3, COM at 0.25, COM inertia 0.0625), every axis +z, gravity out of the plane.

World coordinates z = (x, y, psi, th1, th2).  Every COM is

    p = (x, y) + sum_k c_k e(phi_k),   e(a) = (cos a, sin a),   phi_k = s_k . z,

so its Jacobian and the Jacobian's partial derivatives are exact and the kinetic energy
T = 1/2 zdot^T M_w(z) zdot gives M_w = sum m J^T J + I w^T w.  The Coriolis/centrifugal
vector follows from the Christoffel symbols,
h_w,k = sum_ij (dM_kj/dz_i - 1/2 dM_ij/dz_k) zdot_i zdot_j.

Pinocchio's velocity is v = (vx, vy, wz local, th1d, th2d) with zdot = S(psi) v,
S = blockdiag(R(psi), 1, 1, 1); power conjugacy (tau . v = Q . zdot) and
zddot = S vdot + Sdot v give M_pin = S^T M_w S and h_pin = S^T (M_w Sdot v + h_w).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from smc_mm.resources import packaged_urdf
from smc_mm.robot import RobotModel

M_BASE, I_BASE, B = 52.0, 1.2, 0.25
L1, M1, C1, I1 = 0.5, 5.0, 0.25, 0.1035
M2, C2, I2 = 3.0, 0.25, 0.0625
N_STATES = 200

# Angle selectors over z = (x, y, psi, th1, th2): psi, psi + th1, psi + th1 + th2.
_S_PSI = np.array([0.0, 0, 1, 0, 0])
_S_A1 = np.array([0.0, 0, 1, 1, 0])
_S_A2 = np.array([0.0, 0, 1, 1, 1])
# Each body: (mass, COM inertia, angular-velocity selector, [(c_k, s_k), ...] of its COM).
_BODIES = (
    (M_BASE, I_BASE, _S_PSI, ()),
    (M1, I1, _S_A1, ((B, _S_PSI), (C1, _S_A1))),
    (M2, I2, _S_A2, ((B, _S_PSI), (L1, _S_A1), (C2, _S_A2))),
)


def _e(a: float) -> np.ndarray:
    return np.array([np.cos(a), np.sin(a)])


def _n(a: float) -> np.ndarray:
    return np.array([-np.sin(a), np.cos(a)])


def _com_jacobian(z: np.ndarray, terms) -> tuple[np.ndarray, np.ndarray]:
    """COM Jacobian J (2 x 5) and its partials dJ[i] = dJ/dz_i (5 x 2 x 5)."""
    J = np.zeros((2, 5))
    J[:, :2] = np.eye(2)
    dJ = np.zeros((5, 2, 5))
    for c, s in terms:
        phi = s @ z
        J += c * np.outer(_n(phi), s)
        for i in range(5):
            dJ[i] += -c * s[i] * np.outer(_e(phi), s)
    return J, dJ


def closed_form_mass_and_partials(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """M_w(z) (5 x 5) and dM[i] = dM_w/dz_i (5 x 5 x 5), analytic."""
    M = np.zeros((5, 5))
    dM = np.zeros((5, 5, 5))
    for m, inertia, w, terms in _BODIES:
        J, dJ = _com_jacobian(z, terms)
        M += m * J.T @ J + inertia * np.outer(w, w)
        for i in range(5):
            dM[i] += m * (dJ[i].T @ J + J.T @ dJ[i])
    return M, dM


def closed_form_world(z: np.ndarray, zd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """M_w(z) and the Christoffel Coriolis/centrifugal vector h_w(z, zdot) in world coordinates."""
    M, dM = closed_form_mass_and_partials(z)
    mdot = np.einsum("i,ikj->kj", zd, dM)  # dM/dt = sum_i zd_i dM/dz_i
    h = mdot @ zd - 0.5 * np.einsum("kij,i,j->k", dM, zd, zd)
    return M, h


def closed_form_pinocchio(z: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """M and h in Pinocchio's coordinates: S^T M_w S and S^T (M_w Sdot v + h_w)."""
    psi, wz = z[2], v[2]
    c, s = np.cos(psi), np.sin(psi)
    S = np.eye(5)
    S[:2, :2] = [[c, -s], [s, c]]
    Sdot = np.zeros((5, 5))
    Sdot[:2, :2] = wz * np.array([[-s, -c], [c, -s]])
    M_w, h_w = closed_form_world(z, S @ v)
    return S.T @ M_w @ S, S.T @ (M_w @ Sdot @ v + h_w)


def _config(z: np.ndarray) -> np.ndarray:
    """Pinocchio q = (x, y, cos psi, sin psi, th1, th2) of world coordinates z."""
    return np.array([z[0], z[1], np.cos(z[2]), np.sin(z[2]), z[3], z[4]])


def _random_states(seed: int, n: int):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        z = rng.uniform([-3, -3, -np.pi, -np.pi, -np.pi], [3, 3, np.pi, np.pi, np.pi])
        v = rng.uniform(-2.0, 2.0, 5)
        yield z, v, rng


@pytest.fixture(scope="module")
def robot() -> RobotModel:
    return RobotModel(packaged_urdf())


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


def test_closed_form_partials_match_central_differences():
    """The analytic dM_w/dz of the closed form equals central differences of M_w (step 1e-6)."""
    for z, _, _ in _random_states(1, 20):
        _, dM = closed_form_mass_and_partials(z)
        for i in range(5):
            dz = np.zeros(5)
            dz[i] = 1e-6
            plus = closed_form_mass_and_partials(z + dz)[0]
            minus = closed_form_mass_and_partials(z - dz)[0]
            np.testing.assert_allclose(dM[i], (plus - minus) / 2e-6, atol=1e-7)


def test_mass_matrix_matches_closed_form(robot):
    """CRBA M(q) equals S^T M_w S of the closed-form Lagrangian to 1e-9 relative."""
    for z, v, _ in _random_states(2, N_STATES):
        M_ref, _ = closed_form_pinocchio(z, v)
        assert _rel(robot.mass_matrix(_config(z)), M_ref) < 1e-9


def test_nonlinear_effects_match_closed_form(robot):
    """RNEA h(q, v) equals S^T (M_w Sdot v + h_w) of the closed form to 1e-9 relative."""
    for z, v, _ in _random_states(3, N_STATES):
        _, h_ref = closed_form_pinocchio(z, v)
        assert _rel(robot.nonlinear_effects(_config(z), v), h_ref) < 1e-9


def test_pure_yaw_spin_bias_is_centripetal_pull_of_the_arm(robot):
    """Spinning the base at w with the arm straight needs only the radial force -m_arm w^2 r_com."""
    z = np.array([0.4, -0.2, 0.7, 0.0, 0.0])  # arm straight ahead
    w = 1.3
    v = np.array([0.0, 0.0, w, 0.0, 0.0])
    arm_com_ahead = (M1 * (B + C1) + M2 * (B + L1 + C2)) / (M1 + M2)  # along the base's x
    # Centripetal force on the arm is -(m_arm) w^2 r toward the centre; h is the reaction.
    expected_fx = -(M1 + M2) * w**2 * arm_com_ahead
    h = robot.nonlinear_effects(_config(z), v)
    np.testing.assert_allclose(h, [expected_fx, 0.0, 0.0, 0.0, 0.0], atol=1e-12)


def test_total_mass_is_sixty_kg(robot):
    """The planar robot weighs 50 + 2 * 1 + 5 + 3 = 60 kg."""
    assert pin.computeTotalMass(robot.model) == pytest.approx(60.0, abs=1e-12)


def test_base_body_lumps_wheels_into_yaw_inertia(robot):
    """The base-only body has mass 52, COM at the joint origin and yaw inertia 1.2 kg m^2."""
    base = robot.model.inertias[robot.model.getJointId("root_joint")]
    assert base.mass == pytest.approx(M_BASE, abs=1e-12)
    np.testing.assert_allclose(base.lever, 0.0, atol=1e-12)
    assert base.inertia[2, 2] == pytest.approx(I_BASE, abs=1e-12)


def test_aba_inverts_crba_and_rnea(robot):
    """M aba(q, v, tau) + h == tau and aba == solve(M, tau - h) at random states."""
    for z, v, rng in _random_states(4, 50):
        q = _config(z)
        tau = rng.uniform(-20.0, 20.0, 5)
        M, h = robot.mass_matrix(q), robot.nonlinear_effects(q, v)
        a = robot.forward_dynamics(q, v, tau)
        np.testing.assert_allclose(M @ a + h, tau, rtol=0, atol=1e-9)
        np.testing.assert_allclose(a, np.linalg.solve(M, tau - h), rtol=1e-9, atol=1e-10)


def test_inverse_dynamics_is_m_a_plus_h(robot):
    """rnea(q, v, a) == M(q) a + h(q, v) at random states."""
    for z, v, rng in _random_states(5, 50):
        q = _config(z)
        a = rng.uniform(-5.0, 5.0, 5)
        tau = robot.inverse_dynamics(q, v, a)
        expected = robot.mass_matrix(q) @ a + robot.nonlinear_effects(q, v)
        np.testing.assert_allclose(tau, expected, rtol=1e-12, atol=1e-10)


def test_mass_matrix_symmetric_positive_definite(robot):
    """M(q) is symmetric and positive definite at random configurations."""
    for z, _, _ in _random_states(6, 50):
        M = robot.mass_matrix(_config(z))
        np.testing.assert_array_equal(M, M.T)
        assert np.linalg.eigvalsh(M).min() > 1e-3


def test_nonlinear_effects_are_quadratic_in_velocity(robot):
    """h(q, s v) == s^2 h(q, v): no gravity acts in the plane, so h is pure Coriolis/centrifugal."""
    for z, v, _ in _random_states(7, 20):
        q = _config(z)
        np.testing.assert_allclose(robot.nonlinear_effects(q, np.zeros(5)), 0.0, atol=1e-12)
        h = robot.nonlinear_effects(q, v)
        np.testing.assert_allclose(robot.nonlinear_effects(q, 2.5 * v), 6.25 * h, atol=1e-10)
