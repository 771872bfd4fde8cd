"""Inverse kinematics: analytic round trips, Pinocchio forward kinematics, finite differences."""

from __future__ import annotations

import numpy as np
import pytest

from smc_mm.errors import ConfigError, UnreachableError
from smc_mm.ik import PinocchioIK, TwoLinkIK
from smc_mm.robot import RobotModel
from smc_mm.trajectories import PathSample

O1 = np.array([0.25, 0.0, 0.3])  # joint 1 in mm2link's base frame (robot_spec.md)


@pytest.fixture(scope="module")
def fixed_robot() -> RobotModel:
    return RobotModel(base="fixed")


@pytest.fixture(scope="module")
def planar_robot() -> RobotModel:
    return RobotModel(base="planar")


def reachable_targets(l1: float, l2: float, n: int, seed: int) -> np.ndarray:
    """Random targets strictly inside the annulus |l1 - l2| < r < l1 + l2."""
    rng = np.random.default_rng(seed)
    lo, hi = abs(l1 - l2), l1 + l2
    r = rng.uniform(lo + 0.02 * hi, 0.98 * hi, n)
    a = rng.uniform(-np.pi, np.pi, n)
    return np.column_stack([r * np.cos(a), r * np.sin(a)])


def wobble(t: np.ndarray) -> PathSample:
    """A smooth planar target path inside mm2link's workspace, closed form (joint-1 frame)."""
    p = np.column_stack([0.6 + 0.15 * np.cos(1.3 * t), 0.1 + 0.2 * np.sin(0.7 * t)])
    v = np.column_stack([-0.195 * np.sin(1.3 * t), 0.14 * np.cos(0.7 * t)])
    a = np.column_stack([-0.2535 * np.cos(1.3 * t), -0.098 * np.sin(0.7 * t)])
    return PathSample(p, v, a)


def zeros(n: int) -> np.ndarray:
    return np.zeros((n, 2))


@pytest.mark.parametrize("l1, l2", [(0.5, 0.5), (0.7, 0.4)])
@pytest.mark.parametrize("elbow, sign", [("up", 1.0), ("down", -1.0)])
def test_two_link_round_trip_through_forward_kinematics(l1, l2, elbow, sign):
    """Analytic FK of the IK solution returns the target, on the chosen elbow branch."""
    p = reachable_targets(l1, l2, 200, seed=1)
    ik = TwoLinkIK(l1, l2, elbow)
    q = ik.solve(p, zeros(200), zeros(200)).p
    q1, q2 = q[:, 0], q[:, 1]
    fk = np.column_stack(
        [l1 * np.cos(q1) + l2 * np.cos(q1 + q2), l1 * np.sin(q1) + l2 * np.sin(q1 + q2)]
    )
    np.testing.assert_allclose(fk, p, atol=1e-12)
    assert np.all(np.sign(np.sin(q2)) == sign)


@pytest.mark.parametrize("elbow", ["up", "down"])
def test_two_link_round_trip_through_pinocchio(fixed_robot, elbow):
    """Pinocchio's frame_position of the IK solution is the target (mm2link, fixed base)."""
    p = reachable_targets(0.5, 0.5, 50, seed=2)
    q = TwoLinkIK(0.5, 0.5, elbow).solve(p, zeros(50), zeros(50)).p
    for qk, pk in zip(q, p):
        world = fixed_robot.frame_position(fixed_robot.coords.configuration(qk))
        np.testing.assert_allclose(world, O1 + np.r_[pk, 0.0], atol=1e-12)


@pytest.mark.parametrize("elbow", ["up", "down"])
def test_two_link_rates_match_finite_differences_of_positions(elbow):
    """Closed-form joint rates and accelerations equal central differences of the IK angles."""
    ik = TwoLinkIK(0.5, 0.5, elbow)
    t = np.linspace(0.0, 8.0, 81)
    h = 1e-5
    solve = lambda x: ik.solve(*wobble(x), x)  # noqa: E731
    s = solve(t)
    np.testing.assert_allclose(s.v, (solve(t + h).p - solve(t - h).p) / (2 * h), atol=1e-8)
    np.testing.assert_allclose(s.a, (solve(t + h).v - solve(t - h).v) / (2 * h), atol=1e-8)
    hh = 1e-4
    second = (solve(t + hh).p - 2 * s.p + solve(t - hh).p) / hh**2
    np.testing.assert_allclose(s.a, second, atol=1e-5)


def test_two_link_angles_are_continuous_across_pi():
    """A target circling joint 1 gives a continuous theta_1 (no 2 pi jumps)."""
    t = np.linspace(0.0, 10.0, 1001)
    p = 0.7 * np.column_stack([np.cos(t), np.sin(t)])
    q = TwoLinkIK(0.5, 0.5).solve(p, zeros(t.size), zeros(t.size)).p
    assert np.max(np.abs(np.diff(q[:, 0]))) < 0.02


def test_two_link_out_of_reach_names_time_and_distance():
    """A target beyond l1 + l2 raises UnreachableError with the first time and the distance."""
    t = np.array([2.34, 2.35, 2.36])
    p = np.array([[0.6, 0.0], [1.0321, 0.0], [1.2, 0.0]])
    with pytest.raises(UnreachableError) as info:
        TwoLinkIK(0.5, 0.5).solve(p, zeros(3), zeros(3), t)
    assert str(info.value) == (
        "end-effector target out of reach at t = 2.350 s: distance 1.0321 m from joint_1, "
        "reachable 0.0000..1.0000 m"
    )


def test_two_link_inside_inner_radius_names_sample():
    """A target inside |l1 - l2| without times names the sample index."""
    p = np.array([[0.5, 0.0], [0.5, 0.3], [0.0, 0.2]])
    with pytest.raises(UnreachableError) as info:
        TwoLinkIK(0.7, 0.4).solve(p, zeros(3), zeros(3))
    assert str(info.value) == (
        "end-effector target out of reach at sample 2: distance 0.2000 m from joint_1, "
        "reachable 0.3000..1.1000 m"
    )


def test_two_link_singularity_is_an_error():
    """A target on the workspace boundary (stretched arm) raises a singularity error."""
    p = np.array([[0.6, 0.0], [0.0, 1.0]])
    with pytest.raises(UnreachableError, match=r"singular arm configuration at t = 1\.000 s"):
        TwoLinkIK(0.5, 0.5).solve(p, zeros(2), zeros(2), np.array([0.0, 1.0]))


@pytest.mark.parametrize(
    "args, message",
    [
        ((0.0, 0.5), "link length l1 must be > 0 m, got 0.0"),
        ((0.5, -1.0), "link length l2 must be > 0 m, got -1.0"),
        ((0.5, 0.5, "left"), "unknown elbow 'left'; valid: down, up"),
    ],
)
def test_two_link_rejects_bad_parameters(args, message):
    """Bad lengths or elbow raise ConfigError naming the value."""
    with pytest.raises(ConfigError) as info:
        TwoLinkIK(*args)
    assert str(info.value) == message


def test_two_link_rejects_bad_shapes():
    """Targets of mismatched shapes raise ConfigError."""
    with pytest.raises(ConfigError, match=r"pd must have shape \(N, 2\)"):
        TwoLinkIK(0.5, 0.5).solve(np.ones((3, 2)), np.ones((2, 2)), np.ones((3, 2)))


@pytest.mark.parametrize("elbow, init", [("up", 0.5), ("down", -0.5)])
def test_pinocchio_ik_agrees_with_two_link(fixed_robot, elbow, init):
    """PinocchioIK on mm2link (fixed base) gives the analytic angles, rates and accelerations."""
    t = np.linspace(0.0, 8.0, 161)
    rel = wobble(t)
    analytic = TwoLinkIK(0.5, 0.5, elbow).solve(*rel, t)
    world = PathSample(
        O1 + np.column_stack([rel.p, np.zeros(t.size)]),
        np.column_stack([rel.v, np.zeros(t.size)]),
        np.column_stack([rel.a, np.zeros(t.size)]),
    )
    ik = PinocchioIK(fixed_robot, q_arm_init=np.full(2, init))
    numeric = ik.solve(world, None, t)
    np.testing.assert_allclose(numeric.p, analytic.p, atol=1e-9)
    np.testing.assert_allclose(numeric.v, analytic.v, atol=1e-8)
    np.testing.assert_allclose(numeric.a, analytic.a, atol=1e-8)


def test_pinocchio_solve_configuration_on_a_turned_base(planar_robot):
    """With the base at some pose, the solved arm puts the ee frame on the world target."""
    ik = PinocchioIK(planar_robot)
    z_base = np.array([1.2, -0.4, 2.5])
    target = np.array([0.9, 0.1, 0.3])
    z_arm = ik.solve_configuration(target, z_base)
    q = planar_robot.coords.configuration(np.r_[z_base, z_arm])
    np.testing.assert_allclose(planar_robot.frame_position(q), target, atol=1e-10)


def test_pinocchio_ik_unreachable_names_time_and_distance(fixed_robot):
    """A target out of reach raises UnreachableError naming the time and the distance left."""
    t = np.array([0.0, 0.5])
    p = np.array([[0.85, 0.0, 0.3], [2.25, 0.0, 0.3]])
    ee = PathSample(p, np.zeros((2, 3)), np.zeros((2, 3)))
    with pytest.raises(UnreachableError) as info:
        PinocchioIK(fixed_robot, max_iter=50).solve(ee, None, t)
    message = str(info.value)
    assert message.startswith("end-effector target out of reach at t = 0.500 s: IK stopped 1.0")
    assert float(message.split("IK stopped ")[1].split(" m")[0]) == pytest.approx(1.0, abs=0.01)
    assert "after 50 iterations" in message and "target 2.0000 m from joint_1" in message


def test_pinocchio_ik_off_plane_target_is_unreachable(fixed_robot):
    """A target above the arm's plane cannot be reached by a planar arm."""
    with pytest.raises(UnreachableError, match="IK stopped 0.2 m from the target"):
        PinocchioIK(fixed_robot).solve_configuration(np.array([0.85, 0.0, 0.5]))


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"damping": -1.0}, "damping must be >= 0, got -1.0"),
        ({"tol": 0.0}, "tol must be > 0 m, got 0.0"),
        ({"max_iter": 0}, "max_iter must be an integer >= 1, got 0"),
        ({"q_arm_init": [0.1]}, "q_arm_init must be 2 finite arm coordinates"),
    ],
)
def test_pinocchio_ik_rejects_bad_parameters(fixed_robot, kwargs, message):
    """Bad solver parameters raise ConfigError naming the value."""
    with pytest.raises(ConfigError) as info:
        PinocchioIK(fixed_robot, **kwargs)
    assert str(info.value).startswith(message)
