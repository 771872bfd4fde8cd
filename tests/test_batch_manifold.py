"""BatchIntegrator: q (+) dq for a batch equals pin.integrate case by case, on every joint kind."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from smc_mm.errors import ConfigError
from smc_mm.robot import RobotModel
from smc_mm.robot.batch_manifold import BatchIntegrator


def _mixed_model(planar: bool) -> pin.Model:
    """Planar root (optional), continuous, revolute, prismatic and another continuous joint."""
    model = pin.Model()
    place = pin.SE3(np.eye(3), np.array([0.1, 0.0, 0.2]))
    parent = 0
    kinds = [pin.JointModelRUBZ(), pin.JointModelRY(), pin.JointModelPX(), pin.JointModelRUBX()]
    if planar:
        kinds.insert(0, pin.JointModelPlanar())
    for i, joint in enumerate(kinds):
        parent = model.addJoint(parent, joint, place, f"j{i}")
        model.appendBodyToJoint(parent, pin.Inertia.Random(), pin.SE3.Identity())
    return model


def _random_configurations(model, rng, n):
    """N valid configurations: unit complexes for the angular pairs, anything elsewhere."""
    Q = rng.uniform(-2.0, 2.0, (n, model.nq))
    for jid in range(1, model.njoints):
        j = model.joints[jid]
        pair = (j.idx_q + 2) if "Planar" in j.shortname() else (j.idx_q if j.nq == 2 else None)
        if pair is not None:
            ang = rng.uniform(-np.pi, np.pi, n)
            Q[:, pair], Q[:, pair + 1] = np.cos(ang), np.sin(ang)
    return Q


@pytest.mark.parametrize("planar", [True, False])
def test_batch_integrate_equals_pin_integrate(planar):
    """Random states, large, tiny (1e-15) and zero turns: every row is pin.integrate's to 1e-15."""
    model = _mixed_model(planar)
    rng = np.random.default_rng(21)
    n = 400
    Q = _random_configurations(model, rng, n)
    D = rng.normal(0.0, 1.0, (n, model.nv)) * rng.choice([1e-3, 0.3, 4.0], (n, 1))
    D[:20, :] *= 1e-15  # below Pinocchio's small-angle threshold of SE(2)'s exp
    D[20:40, 2 if planar else 0] = 0.0
    out = BatchIntegrator(model)(Q, D)
    truth = np.array([pin.integrate(model, q, d) for q, d in zip(Q, D)])
    np.testing.assert_allclose(out, truth, rtol=0, atol=1e-15)


def test_batch_integrate_of_a_row_does_not_depend_on_the_others():
    """A row integrated alone or among 257 others gives the same bits (no cross-row arithmetic)."""
    robot = RobotModel()
    rng = np.random.default_rng(22)
    Q = robot.coords.configuration(rng.uniform(-3.0, 3.0, (257, 5)))
    D = rng.normal(0.0, 0.5, (257, 5))
    integ = BatchIntegrator(robot.model)
    full = integ(Q, D)
    for i in (0, 7, 100, 256):
        assert np.array_equal(integ(Q[i : i + 1], D[i : i + 1])[0], full[i])


def test_unsupported_joint_is_a_config_error():
    """A free-flyer root cannot be integrated in a batch: ConfigError naming the joint."""
    model = pin.Model()
    model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "flyer")
    with pytest.raises(ConfigError, match="joint 'flyer' of type JointModelFreeFlyer cannot be"):
        BatchIntegrator(model)
