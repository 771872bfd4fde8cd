"""Controllers: gain validation, broadcasting, tau = M_hat u_v + h_hat with the law written out."""

from __future__ import annotations

import math

import numpy as np
import pytest

from smc_mm.controllers import (
    ComputedTorqueController,
    PDGains,
    SlidingModeController,
    SmcGains,
)
from smc_mm.errors import ConfigError
from smc_mm.robot import RobotModel
from smc_mm.switching import SWITCHING_FUNCTIONS

# A planar-base arm whose first joint is continuous (nq = 2: cos, sin): the controller's float
# fast path must handle it (atan2 of the pair, wrapped error) like the planar yaw.
CONTINUOUS_URDF = """<?xml version="1.0"?>
<robot name="cont_arm">
  <link name="base_link">
    <inertial><mass value="20"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="0.8"/>
    </inertial>
  </link>
  <link name="link_1">
    <inertial><origin xyz="0.2 0.01 0"/><mass value="2"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial>
  </link>
  <link name="link_2">
    <inertial><origin xyz="0.15 0 0"/><mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="ee"/>
  <joint name="joint_1" type="continuous">
    <parent link="base_link"/><child link="link_1"/>
    <origin xyz="0.2 0 0.3"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/><child link="link_2"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="3"/>
  </joint>
  <joint name="ee_fixed" type="fixed">
    <parent link="link_2"/><child link="ee"/><origin xyz="0.3 0 0"/>
  </joint>
</robot>
"""


@pytest.fixture(scope="module")
def planar() -> RobotModel:
    return RobotModel()


@pytest.fixture(scope="module")
def fixed() -> RobotModel:
    return RobotModel(base="fixed")


@pytest.fixture(scope="module")
def continuous(tmp_path_factory) -> RobotModel:
    path = tmp_path_factory.mktemp("urdf") / "cont_arm.urdf"
    path.write_text(CONTINUOUS_URDF)
    return RobotModel(path)


@pytest.fixture(scope="module")
def continuous_fixed(tmp_path_factory) -> RobotModel:
    path = tmp_path_factory.mktemp("urdf") / "cont_arm.urdf"
    path.write_text(CONTINUOUS_URDF)
    return RobotModel(path, base="fixed")


@pytest.fixture(scope="module")
def tiago_wheels() -> RobotModel:
    """TIAGo's base, torso and arm plus its two wheels, continuous joints after the arm."""
    joints = ["torso_lift_joint", *(f"arm_{i}_joint" for i in range(1, 8))]
    return RobotModel.from_name("tiago", joints=[*joints, "wheel_left_joint", "wheel_right_joint"])


# -- the law, written out independently of smc_mm's coordinate map -------------------------
def _layout(robot: RobotModel) -> list[tuple[str, int, int]]:
    """(kind, q index, v index) per joint in model order: 'planar', 'angle' (cos/sin) or 'lin'."""
    out = []
    for jid in range(1, robot.model.njoints):
        j = robot.model.joints[jid]
        kind = "planar" if "Planar" in j.shortname() else ("angle" if j.nq == 2 else "lin")
        out.append((kind, j.idx_q, j.idx_v))
    return out


def _coords(robot, q, v):
    """Tracked z and zdot: planar -> world (x, y, yaw) with R(yaw) v_xy; cos/sin -> atan2."""
    z, zd = np.zeros(robot.nv), np.zeros(robot.nv)
    for kind, iq, iv in _layout(robot):
        if kind == "planar":
            c, s = q[iq + 2], q[iq + 3]
            z[iv : iv + 3] = q[iq], q[iq + 1], math.atan2(s, c)
            zd[iv : iv + 2] = np.array([[c, -s], [s, c]]) @ v[iv : iv + 2]
            zd[iv + 2] = v[iv + 2]
        elif kind == "angle":
            z[iv], zd[iv] = math.atan2(q[iq + 1], q[iq]), v[iv]
        else:
            z[iv], zd[iv] = q[iq], v[iv]
    return z, zd


def _angular(robot) -> np.ndarray:
    mask = np.zeros(robot.nv, dtype=bool)
    for kind, _, iv in _layout(robot):
        if kind == "planar":
            mask[iv + 2] = True
        elif kind == "angle":
            mask[iv] = True
    return mask


def _dv(robot, q, v, zdd):
    """Pinocchio dv/dt for world accelerations zdd: from p'' = R (vdot + w J v), R^T p'' - w J v."""
    a = np.array(zdd, dtype=float)
    for kind, iq, iv in _layout(robot):
        if kind == "planar":
            c, s = q[iq + 2], q[iq + 3]
            R = np.array([[c, -s], [s, c]])
            w = v[iv + 2]
            Jv = np.array([-v[iv + 1], v[iv]])
            a[iv : iv + 2] = R.T @ zdd[iv : iv + 2] - w * Jv
    return a


def _errors(robot, q, v, z_ref, zd_ref):
    z, zd = _coords(robot, q, v)
    e = z - z_ref
    ang = _angular(robot)
    e[ang] = (e[ang] + np.pi) % (2 * np.pi) - np.pi
    return e, zd - zd_ref


def _expected_tau(robot, q, v, u):
    """M dv(u) + h minus the passive torque the model knows: + b v + F tanh(v / v_s)."""
    p = robot.passive
    known = np.array(p.damping) * v + np.array(p.friction) * np.tanh(v / p.friction_speed)
    return robot.mass_matrix(q) @ _dv(robot, q, v, u) + robot.nonlinear_effects(q, v) + known


def _random_state(robot, rng):
    z = rng.uniform(-np.pi, np.pi, robot.nv)
    zd = rng.normal(0.0, 1.0, robot.nv)
    q = robot.coords.configuration(z)
    v = rng.normal(0.0, 1.0, robot.nv)
    ref = (z + rng.normal(0.0, 0.3, robot.nv), zd, rng.normal(0.0, 2.0, robot.nv))
    return q, v, ref


MODELS = ["planar", "fixed", "continuous", "continuous_fixed"]


# -- tau = M_hat u_v + h_hat ------------------------------------------------------------------
@pytest.mark.parametrize("which", MODELS)
@pytest.mark.parametrize("switching", sorted(SWITCHING_FUNCTIONS))
def test_smc_torque_is_inverse_dynamics_of_the_law(request, which, switching):
    """SMC compute() = M(q) dv(u) + h(q, v), u = zdd_d - lam edot - k phi((edot + lam e)/Phi)."""
    robot = request.getfixturevalue(which)
    rng = np.random.default_rng(11)
    n = robot.nv
    lam = rng.uniform(5.0, 60.0, n)
    k = rng.uniform(0.0, 50.0, n)
    phi_b = rng.uniform(0.01, 1.0, n)
    ctrl = SlidingModeController(robot, SmcGains(tuple(lam), tuple(k), tuple(phi_b), switching))
    phi = SWITCHING_FUNCTIONS[switching]
    for _ in range(25):
        q, v, (z_ref, zd_ref, zdd_ref) = _random_state(robot, rng)
        e, ed = _errors(robot, q, v, z_ref, zd_ref)
        s = ed + lam * e
        u = zdd_ref - lam * ed - k * phi(s / phi_b)
        tau = ctrl.compute(q, v, z_ref, zd_ref, zdd_ref)
        expected = _expected_tau(robot, q, v, u)
        np.testing.assert_allclose(tau, expected, rtol=1e-10, atol=1e-9 * np.abs(expected).max())
        np.testing.assert_allclose(ctrl.sliding, s, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("which", MODELS)
def test_computed_torque_is_inverse_dynamics_of_the_pd_law(request, which):
    """Computed torque = M(q) dv(u) + h(q, v) with u = zdd_d - kd edot - kp e (random states)."""
    robot = request.getfixturevalue(which)
    rng = np.random.default_rng(12)
    kp = rng.uniform(10.0, 500.0, robot.nv)
    kd = rng.uniform(0.0, 40.0, robot.nv)
    ctrl = ComputedTorqueController(robot, PDGains(tuple(kp), tuple(kd)))
    for _ in range(25):
        q, v, (z_ref, zd_ref, zdd_ref) = _random_state(robot, rng)
        e, ed = _errors(robot, q, v, z_ref, zd_ref)
        tau = ctrl.compute(q, v, z_ref, zd_ref, zdd_ref)
        expected = _expected_tau(robot, q, v, zdd_ref - kd * ed - kp * e)
        np.testing.assert_allclose(tau, expected, rtol=1e-10, atol=1e-9 * np.abs(expected).max())
    assert np.all(np.isnan(ctrl.sliding_variables(np.ones((3, robot.nv)), np.ones((3, robot.nv)))))


def test_nominal_model_is_the_controllers_own(planar):
    """The torque uses the controller's model: a heavier nominal model gives its own M and h."""
    from smc_mm.robot import ModelVariant

    heavy = planar.with_variant(ModelVariant(mass_scale=1.7, payload_mass=0.8))
    rng = np.random.default_rng(13)
    ctrl = SlidingModeController(heavy, SmcGains(30.0, 5.0, 0.1))
    q, v, (z_ref, zd_ref, zdd_ref) = _random_state(planar, rng)
    e, ed = _errors(planar, q, v, z_ref, zd_ref)
    u = zdd_ref - 30.0 * ed - 5.0 * SWITCHING_FUNCTIONS["arctan"]((ed + 30.0 * e) / 0.1)
    tau = ctrl.compute(q, v, z_ref, zd_ref, zdd_ref)
    np.testing.assert_allclose(tau, _expected_tau(heavy, q, v, u), rtol=1e-10, atol=1e-9)
    assert np.abs(tau - _expected_tau(planar, q, v, u)).max() > 1e-3


@pytest.mark.parametrize("as_list", [True, False])
def test_inverse_dynamics_uses_its_own_state(planar, as_list):
    """inverse_dynamics(qB, vB, u) = M(qB) dv(u) + h(qB, vB), even just after tracking_error(qA)."""
    ctrl = SlidingModeController(planar, SmcGains())
    rng = np.random.default_rng(15)
    qa, va, _ = _random_state(planar, rng)
    qb, vb, _ = _random_state(planar, rng)
    u = rng.normal(size=5)
    ctrl.tracking_error(qa, va, np.zeros(5), np.zeros(5))
    tau = ctrl.inverse_dynamics(qb, vb, u.tolist() if as_list else u)
    np.testing.assert_allclose(tau, _expected_tau(planar, qb, vb, u), rtol=1e-10, atol=1e-9)


def test_sliding_variables_of_histories(planar):
    """sliding_variables(e, ed) = ed + lam e row by row with per-coordinate lambda."""
    lam = (1.0, 2.0, 3.0, 4.0, 5.0)
    ctrl = SlidingModeController(planar, SmcGains(lam, 1.0, 0.1))
    rng = np.random.default_rng(14)
    e, ed = rng.normal(size=(7, 5)), rng.normal(size=(7, 5))
    np.testing.assert_allclose(ctrl.sliding_variables(e, ed), ed + np.array(lam) * e, rtol=1e-15)


# -- angle wrapping ---------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("yaw", "yaw_ref"),
    [
        (math.pi - 0.05, -math.pi + 0.05),  # raw difference 2 pi - 0.1
        (0.2, 0.3 + 10 * 2 * math.pi),  # an unwrapped multi-turn reference
        (-3.0, -3.0 + 0.1 - 2 * math.pi),  # raw difference 2 pi - 0.1 the other way round
    ],
)
def test_yaw_error_is_wrapped(planar, yaw, yaw_ref):
    """A yaw error of 2 pi - 0.1 (or any multiple of 2 pi away) counts as -0.1 rad."""
    ctrl = SlidingModeController(planar, SmcGains(20.0, 3.0, 0.2))
    z = np.array([0.3, -0.2, yaw, 0.4, -0.5])
    q = planar.coords.configuration(z)
    v = np.array([0.1, 0.2, 0.3, 0.4, 0.5])
    z_ref = np.array([0.3, -0.2, yaw_ref, 0.4, -0.5])
    zd_ref = np.zeros(5)
    e = np.asarray(ctrl.tracking_error(q, v, z_ref, zd_ref)[0])
    assert e[2] == pytest.approx(-0.1, abs=1e-12)
    np.testing.assert_allclose(e[[0, 1, 3, 4]], 0.0, atol=1e-15)
    # The torque equals the one for the reference moved by a whole number of turns.
    shifted = z_ref.copy()
    shifted[2] = yaw + 0.1
    zdd = np.ones(5)
    np.testing.assert_allclose(
        ctrl.compute(q, v, z_ref, zd_ref, zdd), ctrl.compute(q, v, shifted, zd_ref, zdd), atol=1e-9
    )


@pytest.mark.parametrize("which", ["continuous", "continuous_fixed", "tiago_wheels"])
def test_continuous_joints_torque_is_the_laws(request, which):
    """With continuous joints (angles from (cos, sin) pairs) the torque is the law's (random)."""
    robot = request.getfixturevalue(which)
    ctrl = SlidingModeController(robot, SmcGains(30.0, 8.0, 0.1, "tanh"))
    rng = np.random.default_rng(5)
    for _ in range(5):
        q, v, (z_ref, zd_ref, zdd_ref) = _random_state(robot, rng)
        e, ed = _errors(robot, q, v, z_ref, zd_ref)
        u = zdd_ref - 30.0 * ed - 8.0 * np.tanh((ed + 30.0 * e) / 0.1)
        tau = ctrl.compute(q, v, z_ref, zd_ref, zdd_ref)
        expected = _expected_tau(robot, q, v, u)
        np.testing.assert_allclose(tau, expected, rtol=1e-10, atol=1e-9 * np.abs(expected).max())


def test_continuous_joint_error_is_wrapped(continuous):
    """Yaw and a continuous joint both wrap 2 pi - 0.1 to -0.1."""
    ctrl = ComputedTorqueController(continuous, PDGains(100.0, 20.0))
    z = np.array([0.0, 0.0, math.pi - 0.05, math.pi - 0.05, 0.3])
    z_ref = np.array([0.0, 0.0, -math.pi + 0.05, -math.pi + 0.05, 0.3])
    q = continuous.coords.configuration(z)
    e, _ = ctrl.tracking_error(q, np.zeros(continuous.nv), z_ref, np.zeros(continuous.nv))
    np.testing.assert_allclose(e, [0.0, 0.0, -0.1, -0.1, 0.0], atol=1e-12)


# -- gains ------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"lam": 0.0}, "lambda must be > 0, got 0.0"),
        ({"lam": -5.0}, "lambda must be > 0, got -5.0"),
        ({"lam": (1.0, -1.0, 1.0)}, "lambda must be > 0"),
        ({"lam": float("nan")}, "lambda must be finite"),
        ({"k": -0.1}, "k must be >= 0, got -0.1"),
        ({"k": float("inf")}, "k must be finite"),
        ({"boundary": 0.0}, r"boundary \(Phi\) must be > 0, got 0.0"),
        ({"boundary": -0.01}, r"boundary \(Phi\) must be > 0"),
        ({"switching": "atan"}, "unknown switching function 'atan'; valid: arctan, sat"),
    ],
)
def test_smc_gains_validation(kwargs, fragment):
    """Lambda <= 0, k < 0, Phi <= 0, non-finite or a bad switching name: one-line ConfigError."""
    with pytest.raises(ConfigError, match=fragment) as info:
        SmcGains(**kwargs)
    assert "\n" not in str(info.value)


def test_smc_gains_allow_zero_k():
    """K = 0 (no switching term) is a valid gain."""
    assert SmcGains(k=0.0).k == 0.0


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"kp": 0.0}, "kp must be > 0, got 0.0"),
        ({"kp": -1.0}, "kp must be > 0"),
        ({"kd": -2.0}, "kd must be >= 0, got -2.0"),
        ({"kp": float("nan")}, r"kp must be (finite|> 0), got nan"),
    ],
)
def test_pd_gains_validation(kwargs, fragment):
    """kp <= 0, kd < 0 or non-finite raise ConfigError naming the gain and the value."""
    with pytest.raises(ConfigError, match=fragment):
        PDGains(**kwargs)


def test_critically_damped_gains():
    """critically_damped(w) = (w^2, 2w), and w <= 0 is a ConfigError."""
    g = PDGains.critically_damped(7.0)
    assert (g.kp, g.kd) == (49.0, 14.0)
    with pytest.raises(ConfigError, match="omega must be > 0"):
        PDGains.critically_damped(0.0)


def test_per_coordinate_gains_broadcast(planar, fixed):
    """A number applies to every coordinate; a list gives one gain per coordinate."""
    ctrl = SlidingModeController(planar, SmcGains(50.0, [1, 2, 3, 4, 5], 0.05))
    np.testing.assert_array_equal(ctrl.lam, np.full(5, 50.0))
    np.testing.assert_array_equal(ctrl.k, [1.0, 2.0, 3.0, 4.0, 5.0])
    np.testing.assert_array_equal(ctrl.boundary, np.full(5, 0.05))
    assert ctrl.describe()["k"] == [1.0, 2.0, 3.0, 4.0, 5.0]
    pd = ComputedTorqueController(fixed, PDGains((10.0, 20.0), 3.0))
    np.testing.assert_array_equal(pd.kp, [10.0, 20.0])
    np.testing.assert_array_equal(pd.kd, [3.0, 3.0])


def test_wrong_number_of_gains_is_a_config_error(planar, fixed):
    """Three lambdas for five coordinates (or five kp for two) raise, naming the count."""
    with pytest.raises(ConfigError, match="lambda must be a number or a list of 5 numbers"):
        SlidingModeController(planar, SmcGains((1.0, 2.0, 3.0)))
    with pytest.raises(ConfigError, match="kp must be a number or a list of 2 numbers"):
        ComputedTorqueController(fixed, PDGains((1.0, 2.0, 3.0, 4.0, 5.0)))


def test_gains_of_the_wrong_type_are_rejected(planar):
    """An SMC with PDGains (or the reverse) raises ConfigError naming the type."""
    with pytest.raises(ConfigError, match="gains must be SmcGains, got PDGains"):
        SlidingModeController(planar, PDGains())
    with pytest.raises(ConfigError, match="gains must be PDGains, got SmcGains"):
        ComputedTorqueController(planar, SmcGains())
