"""Frame Jacobians of real arms (UR5, Panda; planar and fixed base) against manifold differences.

As in ``test_kinematics.py``: perturbations move on Pinocchio's manifold with
``pin.integrate``; the Jacobian's linear rows are central differences of the frame position,
its angular rows central differences of the world rotation (``log3``), and the Jacobian time
variation is the central difference of J along the geodesic ``integrate(q, t v)``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from smc_mm.robot import RobotModel

ERD = Path(pin.__file__).parents[4] / "share" / "example-robot-data" / "robots"
ROBOTS = {
    "ur5_planar": (ERD / "ur_description" / "urdf" / "ur5_robot.urdf", "planar", "tool0"),
    "panda_planar": (ERD / "panda_description" / "urdf" / "panda.urdf", "planar", "panda_hand_tcp"),
    "panda_fixed": (ERD / "panda_description" / "urdf" / "panda.urdf", "fixed", "panda_hand_tcp"),
}


@pytest.fixture(scope="module", params=sorted(ROBOTS))
def robot(request) -> RobotModel:
    urdf, base, ee = ROBOTS[request.param]
    return RobotModel(urdf, base=base, ee_frame=ee)


def _states(robot: RobotModel, seed: int, n: int):
    rng = np.random.default_rng(seed)
    q0 = robot.neutral()
    for _ in range(n):
        yield (
            pin.integrate(robot.model, q0, rng.uniform(-1.5, 1.5, robot.nv)),
            rng.uniform(-1.0, 1.0, robot.nv),
        )


def _placement(robot: RobotModel, q: np.ndarray) -> pin.SE3:
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    return data.oMf[robot.ee_frame_id].copy()


def test_jacobian_matches_central_differences_on_manifold(robot):
    """J columns are central differences of position and world rotation on integrate(q, eps e_i)."""
    eps = 1e-6
    for q, _ in _states(robot, 21, 5):
        J = robot.frame_jacobian(q)
        for i in range(robot.nv):
            dq = np.zeros(robot.nv)
            dq[i] = eps
            plus = _placement(robot, pin.integrate(robot.model, q, dq))
            minus = _placement(robot, pin.integrate(robot.model, q, -dq))
            lin = (plus.translation - minus.translation) / (2 * eps)
            ang = pin.log3(plus.rotation @ minus.rotation.T) / (2 * eps)
            np.testing.assert_allclose(J[:3, i], lin, atol=1e-8)
            np.testing.assert_allclose(J[3:, i], ang, atol=1e-8)


def test_jacobian_dot_matches_differences_along_geodesic(robot):
    """frame_jacobian_dot(q, v) == (J(integrate(q, h v)) - J(integrate(q, -h v))) / 2h."""
    h = 1e-6
    for q, v in _states(robot, 22, 5):
        jdot = robot.frame_jacobian_dot(q, v)
        jp = robot.frame_jacobian(pin.integrate(robot.model, q, h * v))
        jm = robot.frame_jacobian(pin.integrate(robot.model, q, -h * v))
        np.testing.assert_allclose(jdot, (jp - jm) / (2 * h), atol=1e-8)


def test_frame_acceleration_matches_difference_of_velocity(robot):
    """The classical ee acceleration is the derivative of J(q) v along q(t), v(t) = v + t a."""
    h = 1e-5
    rng = np.random.default_rng(23)
    for q, v in _states(robot, 24, 5):
        a = rng.uniform(-1.0, 1.0, robot.nv)
        acc = robot.frame_acceleration(q, v, a)

        def vel(s):
            qs = pin.integrate(robot.model, q, s * v + 0.5 * s * s * a)
            return robot.frame_jacobian(qs)[:3] @ (v + s * a)

        np.testing.assert_allclose(acc, (vel(h) - vel(-h)) / (2 * h), atol=1e-7)
