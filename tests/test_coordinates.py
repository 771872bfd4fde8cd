"""CoordinateMap: Pinocchio's (q, v, dv/dt) versus the tracked world coordinates z of mm2link.

Truths used: the world placement of the base and link frames (yaw read off rotation
matrices), finite differences along trajectories on the manifold, and the base frame's
classical world acceleration.  For a constant tangent acceleration a,
q(t) = integrate(q, t v + t^2/2 a) up to a t^3 term that cancels in symmetric differences.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from smc_mm.errors import ConfigError
from smc_mm.resources import packaged_urdf
from smc_mm.robot import CoordinateMap, RobotModel, wrap_angle

TWO_PI = 2.0 * np.pi


def _wrap(a):
    """Reference wrap through the unit circle (independent of wrap_angle)."""
    return np.angle(np.exp(1j * np.asarray(a)))


def _states(robot: RobotModel, seed: int, n: int):
    """Seeded (q, v, a): q = integrate(neutral, dq) on the manifold, random v and a."""
    rng = np.random.default_rng(seed)
    for _ in range(n):
        dq = rng.uniform([-3, -3, -np.pi, -np.pi, -np.pi], [3, 3, np.pi, np.pi, np.pi])
        q = pin.integrate(robot.model, robot.neutral(), dq)
        yield q, rng.uniform(-2.0, 2.0, 5), rng.uniform(-3.0, 3.0, 5)


def _yaw(rotation: np.ndarray) -> float:
    return float(np.arctan2(rotation[1, 0], rotation[0, 0]))


@pytest.fixture(scope="module")
def robot() -> RobotModel:
    return RobotModel(packaged_urdf())


def test_angular_mask_marks_only_the_base_yaw(robot):
    """Only the base yaw is compared modulo 2 pi (the arm joints are bounded revolutes)."""
    np.testing.assert_array_equal(robot.coords.angular, [False, False, True, False, False])
    assert robot.coords.planar == (0, 0)


def test_coordinates_are_world_base_pose_and_joint_angles(robot):
    """coordinates(q) = (x, y, yaw) of base_link in the world, then the link-to-link yaw angles."""
    data = robot.model.createData()
    for q, _, _ in _states(robot, 1, 30):
        pin.framesForwardKinematics(robot.model, data, q)
        base, l1, l2 = (data.oMf[robot.frame_id(n)] for n in ("base_link", "link_1", "link_2"))
        expected = [
            base.translation[0],
            base.translation[1],
            _yaw(base.rotation),
            _wrap(_yaw(l1.rotation) - _yaw(base.rotation)),
            _wrap(_yaw(l2.rotation) - _yaw(l1.rotation)),
        ]
        np.testing.assert_allclose(robot.coords.coordinates(q), expected, atol=1e-12)


def test_configuration_coordinates_round_trip(robot):
    """configuration(coordinates(q)) == q and coordinates(configuration(z)) == z."""
    for q, _, _ in _states(robot, 2, 30):
        z = robot.coords.coordinates(q)
        np.testing.assert_allclose(robot.coords.configuration(z), q, atol=1e-12)
        np.testing.assert_allclose(
            robot.coords.coordinates(robot.coords.configuration(z)), z, atol=1e-12
        )


def test_rates_velocity_round_trip(robot):
    """velocity(z, rates(q, v)) == v and rates(q, velocity(z, zdot)) == zdot."""
    for q, v, a in _states(robot, 3, 30):
        z = robot.coords.coordinates(q)
        np.testing.assert_allclose(
            robot.coords.velocity(z, robot.coords.rates(q, v)), v, atol=1e-12
        )
        np.testing.assert_allclose(
            robot.coords.rates(q, robot.coords.velocity(z, a)), a, atol=1e-12
        )


def test_rates_are_time_derivative_of_coordinates_on_manifold(robot):
    """rates(q, v) == d/dt coordinates(integrate(q, t v)) (central difference, yaw unwrapped)."""
    h = 1e-6
    for q, v, _ in _states(robot, 4, 30):
        zp = robot.coords.coordinates(pin.integrate(robot.model, q, h * v))
        zm = robot.coords.coordinates(pin.integrate(robot.model, q, -h * v))
        dz = zp - zm
        dz[2] = _wrap(dz[2])
        np.testing.assert_allclose(robot.coords.rates(q, v), dz / (2 * h), atol=1e-8)
        base_vel = robot.frame_velocity(q, v, "base_link")
        np.testing.assert_allclose(robot.coords.rates(q, v)[:2], base_vel[:2], atol=1e-12)


def test_acceleration_maps_are_inverse(robot):
    """tangent_acceleration and coordinate_accelerations invert each other at fixed (q, v)."""
    for q, v, a in _states(robot, 5, 30):
        zdd = robot.coords.coordinate_accelerations(q, v, a)
        np.testing.assert_allclose(robot.coords.tangent_acceleration(q, v, zdd), a, atol=1e-12)
        a_z = robot.coords.tangent_acceleration(q, v, a)  # a read as coordinate accelerations
        np.testing.assert_allclose(robot.coords.coordinate_accelerations(q, v, a_z), a, atol=1e-12)


def test_coordinate_accelerations_equal_base_world_acceleration(robot):
    """coordinate_accelerations(q, v, a) = (base_link classical world accel., a_yaw, a_arm)."""
    for q, v, a in _states(robot, 6, 30):
        zdd = robot.coords.coordinate_accelerations(q, v, a)
        base_acc = robot.frame_acceleration(q, v, a, "base_link")
        np.testing.assert_allclose(zdd[:2], base_acc[:2], atol=1e-12)
        np.testing.assert_allclose(zdd[2:], a[2:], atol=1e-15)
        a_back = robot.coords.tangent_acceleration(q, v, zdd)
        np.testing.assert_allclose(
            robot.frame_acceleration(q, v, a_back, "base_link")[:2], zdd[:2], atol=1e-12
        )


def test_coordinate_accelerations_are_second_difference_along_trajectory(robot):
    """coordinate_accelerations equals the second difference of z along constant tangent a."""
    h = 2e-4
    turning = (np.array([0.5, -0.2, 1.8, 0.3, -0.6]), np.array([0.4, 0.9, -0.7, 1.1, 0.2]))
    cases = [(q, v, a) for q, v, a in _states(robot, 7, 20)]
    cases.append((robot.coords.configuration(np.array([1.0, 2.0, 3.0, 0.5, -0.5])), *turning))
    for q, v, a in cases:
        z0 = robot.coords.coordinates(q)
        zp = robot.coords.coordinates(pin.integrate(robot.model, q, h * v + 0.5 * h * h * a))
        zm = robot.coords.coordinates(pin.integrate(robot.model, q, -h * v + 0.5 * h * h * a))
        d2 = zp - 2 * z0 + zm
        d2[2] = _wrap(zp[2] - z0[2]) - _wrap(z0[2] - zm[2])
        expected = robot.coords.coordinate_accelerations(q, v, a)
        np.testing.assert_allclose(expected, d2 / (h * h), atol=2e-6)


def test_batch_calls_equal_row_by_row(robot):
    """Every map on a (N, .) batch equals the same map applied row by row."""
    qs, vs, as_ = (np.array(x) for x in zip(*_states(robot, 8, 6)))
    c = robot.coords
    for fn, args in (
        (c.coordinates, (qs,)),
        (c.rates, (qs, vs)),
        (c.tangent_acceleration, (qs, vs, as_)),
        (c.coordinate_accelerations, (qs, vs, as_)),
        (c.configuration, (as_,)),
        (c.velocity, (as_, vs)),
        (c.error, (vs, as_)),
    ):
        rows = np.array([fn(*(arg[i] for arg in args)) for i in range(len(qs))])
        np.testing.assert_allclose(fn(*args), rows, atol=1e-15, err_msg=fn.__name__)


def test_wrap_angle_range_and_equivalence():
    """wrap_angle(a) lies in [-pi, pi), differs from a by a multiple of 2 pi, fixes [-pi, pi)."""
    rng = np.random.default_rng(9)
    a = np.r_[rng.uniform(-50.0, 50.0, 1000), np.arange(-7, 8) * np.pi]
    w = wrap_angle(a)
    assert np.all(w >= -np.pi) and np.all(w < np.pi)
    turns = (a - w) / TWO_PI
    np.testing.assert_allclose(turns, np.round(turns), atol=1e-12)
    inside = rng.uniform(-np.pi, np.pi, 100)
    np.testing.assert_allclose(wrap_angle(inside), inside, atol=1e-15)
    assert wrap_angle(np.pi) == pytest.approx(-np.pi)
    assert wrap_angle(-np.pi) == pytest.approx(-np.pi)
    np.testing.assert_allclose(wrap_angle(a + 6 * np.pi), w, atol=1e-12)


def test_error_wraps_yaw_only(robot):
    """error(z, z_ref) wraps the yaw difference to [-pi, pi) and leaves x, y and joints alone."""
    z = np.array([7.0, -1.0, 3.1, 2.5, -2.5])
    z_ref = np.array([0.0, 1.0, -3.1, -2.5, 2.5])
    e = robot.coords.error(z, z_ref)
    np.testing.assert_allclose(e, [7.0, -2.0, 6.2 - TWO_PI, 5.0, -5.0], atol=1e-12)
    assert robot.coords.error(z_ref, z)[2] == pytest.approx(TWO_PI - 6.2, abs=1e-12)


def test_fixed_base_map_is_identity(robot):
    """With a fixed base, z = q, zdot = v and zddot = dv/dt, nothing is angular."""
    fixed = RobotModel(packaged_urdf(), base="fixed")
    q, v, a = np.array([0.3, -1.2]), np.array([0.5, 2.0]), np.array([-1.0, 0.7])
    c = fixed.coords
    assert c.planar is None and not c.angular.any()
    np.testing.assert_array_equal(c.coordinates(q), q)
    np.testing.assert_array_equal(c.rates(q, v), v)
    np.testing.assert_array_equal(c.coordinate_accelerations(q, v, a), a)
    np.testing.assert_array_equal(c.tangent_acceleration(q, v, a), a)


_CONTINUOUS_URDF = """<?xml version="1.0"?>
<robot name="wheel">
  <link name="root"/>
  <link name="disc">
    <inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="spin" type="continuous">
    <parent link="root"/><child link="disc"/><axis xyz="0 0 1"/>
  </joint>
</robot>
"""


def test_continuous_joint_is_an_angle_from_cos_sin(tmp_path):
    """A continuous joint (q = cos, sin) maps to z = atan2(sin, cos), angular, and back."""
    path = tmp_path / "wheel.urdf"
    path.write_text(_CONTINUOUS_URDF)
    model = pin.buildModelFromUrdf(str(path))
    c = CoordinateMap.from_model(model)
    assert (c.nq, c.nv) == (2, 1) and c.angular.tolist() == [True]
    q = pin.integrate(model, pin.neutral(model), np.array([2.0]))
    np.testing.assert_allclose(c.coordinates(q), [2.0], atol=1e-12)
    np.testing.assert_allclose(c.configuration(np.array([2.0])), q, atol=1e-12)
    np.testing.assert_allclose(c.error(np.array([3.0]), np.array([-3.0])), [6.0 - TWO_PI])


def test_free_flyer_root_is_rejected():
    """A free-flyer root raises ConfigError naming the joint and the supported kinds."""
    model = pin.buildModelFromUrdf(str(packaged_urdf()), pin.JointModelFreeFlyer())
    pattern = (
        r"joint 'root_joint' of type \w*FreeFlyer\w* is not supported; "
        r"supported: revolute, prismatic, continuous, planar root"
    )
    with pytest.raises(ConfigError, match=pattern):
        CoordinateMap.from_model(model)
