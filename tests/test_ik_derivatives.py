"""The pieces of the fast constrained IK against independent truths.

- The closed-form curvature d(J^T L)/dx (and the base-turn term) against central differences
  of Pinocchio's frame Jacobian on the manifold (``pin.integrate``), on arms with prismatic
  (TIAGo's torso) and continuous (PR2's rolls) joints.
- The quintic Hermite interpolant is exact on quintic polynomials (uneven nodes).
- The batched log3 agrees with ``pin.log3``.
- A PR2 arm with continuous joints: no RuntimeWarning, FK = target, rates = derivatives.
- The all-samples Newton lands on the solution the sample-by-sample solver follows.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from smc_mm.ik import ConstrainedIK, IKOptions
from smc_mm.ik.curvature import chain_kinds, curvature
from smc_mm.ik.sample_newton import hermite, log3_batch
from smc_mm.reference import joint_reference
from smc_mm.robot import RobotModel
from smc_mm.trajectories import CirclePath, StraightLinePath

ERD = Path(pin.__file__).parents[4] / "share" / "example-robot-data" / "robots"
PR2 = ERD / "pr2_description" / "urdf" / "pr2.urdf"
LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def _pr2() -> RobotModel:
    return RobotModel(
        PR2,
        base="planar",
        ee_frame="r_gripper_tool_frame",
        chain=("torso_lift_link", "r_gripper_tool_frame"),
    )


def _robot(name: str) -> RobotModel:
    return _pr2() if name == "pr2" else RobotModel.from_name(name)


def _jacobian(robot, q):
    data = robot.model.createData()
    return pin.computeFrameJacobian(robot.model, data, q, robot.ee_frame_id, LWA)


@pytest.mark.parametrize("name", ["tiago", "ur5", "panda", "pr2"])
def test_curvature_is_the_derivative_of_the_jacobian_on_the_manifold(name):
    """M[:, a, b] = d(J_a . L)/dv_b and T_z = d(J^T L)/d(yaw), central differences, 1e-7."""
    robot = _robot(name)
    arm = robot.arm_v_index
    revolute = chain_kinds(robot, arm)
    rng = np.random.default_rng(7)
    h = 1e-6
    for _ in range(3):
        q = pin.integrate(robot.model, robot.neutral(), rng.uniform(-1.0, 1.0, robot.nv))
        L = rng.normal(size=6)
        M, T = curvature(_jacobian(robot, q)[None][:, :, arm], L[None], revolute)
        for j, iv in enumerate([*arm, 2]):  # the arm coordinates, then the base yaw
            dv = np.zeros(robot.nv)
            dv[iv] = h
            plus = _jacobian(robot, pin.integrate(robot.model, q, dv))[:, arm].T @ L
            minus = _jacobian(robot, pin.integrate(robot.model, q, -dv))[:, arm].T @ L
            expected = (plus - minus) / (2 * h)
            got = M[0, :, j] if j < arm.size else T[0, 2]
            np.testing.assert_allclose(got, expected, atol=1e-7)


def test_chain_kinds_marks_the_prismatic_torso():
    """TIAGo's torso lift is prismatic, its arm joints revolute (read off the model)."""
    robot = RobotModel.from_name("tiago")
    kinds = chain_kinds(robot, robot.arm_v_index)
    names = robot.arm_joint_names
    assert not kinds[names.index("torso_lift_joint")]
    assert kinds.sum() == len(names) - 1


def test_hermite_is_exact_on_quintics():
    """A degree-5 polynomial and its two derivatives at uneven nodes are reproduced exactly."""
    rng = np.random.default_rng(3)
    c = rng.normal(size=(6, 2))  # two columns
    powers = np.arange(6)

    def poly(t, d):
        k = powers[d:]
        coef = c[d:] * np.array([np.prod(np.arange(i - d + 1, i + 1)) for i in k])[:, None]
        return np.power.outer(t, k - d) @ coef

    nodes = np.array([0.0, 0.013, 0.021, 0.05])
    t = np.linspace(0.0, 0.05, 37)
    got = hermite(nodes, poly(nodes, 0), poly(nodes, 1), poly(nodes, 2), t)
    np.testing.assert_allclose(got, poly(t, 0), rtol=0, atol=1e-13)


def test_log3_batch_matches_pinocchio():
    """Rotation vectors of seeded random rotations (1e-9 .. 0.9 rad) equal pin.log3."""
    rng = np.random.default_rng(5)
    vecs = rng.normal(size=(40, 3))
    vecs *= (np.geomspace(1e-9, 0.9, 40) / np.linalg.norm(vecs, axis=1))[:, None]
    E = np.array([pin.exp3(w) for w in vecs])
    got, ok = log3_batch(E)
    assert np.all(ok)
    np.testing.assert_allclose(got, np.array([pin.log3(R) for R in E]), atol=1e-14)


def test_pr2_arm_with_continuous_joints_warns_nothing_and_is_exact():
    """PR2's right arm (forearm and wrist rolls continuous): no warning, FK = target, z' = dz."""
    robot = _pr2()
    t = np.arange(0.0, 0.4 + 5e-4, 1e-3)
    circle = CirclePath((0.6, -0.2, 0.8), 0.08, 3.0, plane="yz")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ref = joint_reference(robot, t, StraightLinePath(speed=0.1), circle, ik="pinocchio")
    fk = robot.frame_positions(robot.coords.configuration(ref.z))
    assert np.max(np.linalg.norm(fk - ref.ee.p, axis=1)) < 1e-12
    for x, xd in ((ref.z, ref.zd), (ref.zd, ref.zdd)):
        cd = (x[2:] - x[:-2]) / 2e-3
        assert np.max(np.abs(cd - xd[1:-1])) / np.max(np.abs(xd)) < 1e-5


def test_all_samples_newton_lands_on_the_followed_solution():
    """The coarse-then-batched solver and the sample-by-sample one agree to 1e-10 rad."""
    robot = RobotModel.from_name("tiago")
    t = np.arange(0.0, 0.3 + 5e-4, 1e-3)
    base = StraightLinePath(speed=0.1).evaluate(t)
    ee = CirclePath((0.65, 0.0, 0.85), 0.08, 4.0, normal=(1.0, 0.0, 0.0)).evaluate(t, base)
    ik = ConstrainedIK(robot, IKOptions(), q_arm_init=np.full(robot.arm_v_index.size, 0.5))
    fast = ik.solve(ee, base, t)
    ik._set_rows(np.arange(3), None)
    zb = [np.asarray(a)[:, :3] for a in base]
    slow, _ = ik._positions(ee, zb, t)
    np.testing.assert_allclose(fast.p, slow, atol=1e-10)
