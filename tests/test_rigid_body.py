"""The compiled RNEA, ABA and CRBA against Pinocchio's, and the engine's use of them per lane.

Truths: Pinocchio's own ``rnea``, ``aba`` and ``crba`` (an independent implementation) on seeded
random states of every kind of model the engine runs, the identities ABA(q, v, RNEA(q, v, a)) = a
and RNEA(q, v, a) - RNEA(q, v, 0) = M(q) a, and the lockstep promise: a lane's numbers do not
depend on how many lanes run beside it or on their model variants (bit for bit).
"""

from __future__ import annotations

import types

import numpy as np
import pinocchio as pin
import pytest

from smc_mm.engine import rigid_body as rb
from smc_mm.engine.compiled_dynamics import LaneDynamics, lane_dynamics
from smc_mm.engine.dynamics import DynamicsGroup, groups
from smc_mm.resources import example_robot_data_dir
from smc_mm.robot import ModelVariant, RobotModel

RTOL = 1e-10


def _pr2() -> RobotModel:
    urdf = example_robot_data_dir() / "robots" / "pr2_description" / "urdf" / "pr2.urdf"
    return RobotModel(urdf, base="planar", ee_frame="r_gripper_tool_frame",
                      chain=("torso_lift_link", "r_gripper_tool_frame"))  # fmt: skip


def _zoo(root) -> pin.Model:
    """A seeded random tree (branches, depth first) of every supported joint kind, odd gravity."""
    rng = np.random.default_rng(7)
    m = pin.Model()
    m.gravity = pin.Motion(np.array([0.7, -1.9, -9.4]), np.zeros(3))

    def axis():
        u = rng.normal(size=3)
        return u / np.linalg.norm(u)

    unbounded = pin.JointModelRevoluteUnboundedUnaligned()
    unbounded.axis = axis()

    kinds = [
        pin.JointModelRX(), pin.JointModelRevoluteUnaligned(*axis()), pin.JointModelPY(),
        pin.JointModelPrismaticUnaligned(*axis()), pin.JointModelRUBZ(),
        unbounded, pin.JointModelRY(),
        pin.JointModelPZ(), pin.JointModelRZ(), pin.JointModelRUBX(),
    ]  # fmt: skip
    if root is not None:
        kinds.insert(0, root)
    chain = [0]  # the last joint and its ancestors: joints come in depth-first order
    for i, joint in enumerate(kinds):
        at = 0 if i == 0 else int(rng.integers(1 if root is not None else 0, len(chain)))
        place = pin.SE3(pin.exp3(rng.normal(size=3)), 0.3 * rng.normal(size=3))
        jid = m.addJoint(chain[at], joint, place, f"j{i}")
        chain = chain[: at + 1] + [jid]
        L = rng.normal(size=(3, 3))
        inertia = pin.Inertia(rng.uniform(0.5, 3.0), 0.2 * rng.normal(size=3), L @ L.T + np.eye(3))
        m.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
    m.armature[:] = rng.uniform(0.0, 0.2, size=m.nv)
    return m


MODELS = {
    "paper (planar base)": lambda: RobotModel().model,
    "paper arm, fixed base": lambda: RobotModel(base="fixed").model,
    "tiago reduced": lambda: RobotModel.from_name("tiago").model,
    "pr2 reduced": lambda: _pr2().model,
    "ur5 mounted": lambda: RobotModel.from_name("ur5").model,
    "kinova (continuous joints)": lambda: RobotModel.from_name("kinova").model,
    "paper, variant": lambda: RobotModel(variant=ModelVariant(
        mass_scale=1.4, payload_mass=2.5, payload_radius=0.05, armature={"joint_1": 0.3})).model,
    "joint zoo, fixed": lambda: _zoo(None),
    "joint zoo, planar root": lambda: _zoo(pin.JointModelPlanar()),
}  # fmt: skip


@pytest.fixture(scope="module", params=list(MODELS))
def model(request):
    return MODELS[request.param]()


def _states(model, count=8, seed=3):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        q = pin.integrate(model, pin.neutral(model), rng.normal(size=model.nv))
        yield (
            q,
            2.0 * rng.normal(size=model.nv),
            rng.normal(size=model.nv),
            rng.normal(size=model.nv),
        )


def _close(x, truth, what):
    scale = max(1.0, float(np.abs(truth).max()))
    err = float(np.abs(x - truth).max()) / scale
    assert err <= RTOL, f"{what}: relative error {err:.2e}"


def test_rnea_aba_crba_equal_pinocchios(model):
    """RNEA, ABA and CRBA equal Pinocchio's (its own algorithms) to 1e-10 relative."""
    ji, G = rb.extract(model)
    P = rb.lane_row(model)
    work = rb.scratch(ji)
    data = model.createData()
    nv = model.nv
    for q, v, a, tau in _states(model):
        out = np.empty(nv)
        rb.rnea_lane(ji, G, P, q, v, a, out, work)
        _close(out, pin.rnea(model, data, q, v, a), "rnea")
        rb.aba_lane(ji, G, P, q, v, tau, out, work)
        _close(out, pin.aba(model, data, q, v, tau), "aba")
        M = np.empty((nv, nv))
        rb.crba_lane(ji, G, P, q, M, work)
        Mp = pin.crba(model, data, q)
        _close(M, np.triu(Mp) + np.triu(Mp, 1).T, "crba")


def test_identities_between_the_algorithms(model):
    """ABA(q, v, RNEA(q, v, a)) = a and RNEA(q, v, a) - RNEA(q, v, 0) = M(q) a."""
    ji, G = rb.extract(model)
    P = rb.lane_row(model)
    work = rb.scratch(ji)
    nv = model.nv
    tau, h, back, M = np.empty(nv), np.empty(nv), np.empty(nv), np.empty((nv, nv))
    for q, v, a, _ in _states(model, seed=11):
        rb.rnea_lane(ji, G, P, q, v, a, tau, work)
        rb.aba_lane(ji, G, P, q, v, tau, back, work)
        _close(back, a, "aba(rnea(a))")
        rb.rnea_lane(ji, G, P, q, v, np.zeros(nv), h, work)
        rb.crba_lane(ji, G, P, q, M, work)
        _close(tau - h, M @ a, "rnea - h = M a")


def test_gravity_and_armature_enter():
    """Each of gravity and armature changes the result (the kernels read them)."""
    m = _zoo(None)
    q, v, a, _ = next(_states(m))
    ji, G = rb.extract(m)
    P = rb.lane_row(m)
    work = rb.scratch(ji)
    base = np.empty(m.nv)
    rb.rnea_lane(ji, G, P, q, v, a, base, work)
    for change in ("gravity", "armature"):
        m2 = m.copy()
        if change == "gravity":
            m2.gravity = pin.Motion(np.array([0.0, 0.0, -9.81]), np.zeros(3))
        else:
            m2.armature[:] = 0.0
        ji2, G2 = rb.extract(m2)
        other = np.empty(m.nv)
        rb.rnea_lane(ji2, G2, rb.lane_row(m2), q, v, a, other, work)
        assert np.abs(other - base).max() > 1e-3, change
        _close(other, pin.rnea(m2, m2.createData(), q, v, a), change)


def _lanes(robot, n, seed):
    """N variants of a robot (mass scales), their states and applied forces."""
    rng = np.random.default_rng(seed)
    scales = rng.uniform(0.7, 1.3, size=n)
    models = {
        i: robot.with_variant(ModelVariant(mass_scale=float(s))) for i, s in enumerate(scales)
    }
    states = list(_states(robot.model, n, seed))
    Q, V, A, T = (np.ascontiguousarray(np.array([s[j] for s in states])) for j in range(4))
    return models, Q, V, A, T


@pytest.mark.parametrize("name", ["paper", "pr2"])
def test_a_lane_does_not_depend_on_its_neighbours(name):
    """A lane gives the same bits alone and among N lanes of other variants (passive included)."""
    robot = RobotModel() if name == "paper" else _pr2()
    models, Q, V, A, T = _lanes(robot, 7, seed=5)
    keys = list(models)
    h = 1e-3
    nom = lane_dynamics(keys, models)
    plant = lane_dynamics(keys, models, implicit_h=h)
    assert nom is not None and plant is not None
    tau_all, acc_all = np.empty_like(V), np.empty_like(V)
    nom.rnea(Q, V, A, tau_all)
    plant.aba(Q, V, T, acc_all)
    for i in (0, 3, 6):
        one = lambda X: np.ascontiguousarray(X[i : i + 1])  # noqa: E731
        tau, acc = np.empty((1, robot.nv)), np.empty((1, robot.nv))
        lane_dynamics([keys[i]], models).rnea(one(Q), one(V), one(A), tau)
        lane_dynamics([keys[i]], models, implicit_h=h).aba(one(Q), one(V), one(T), acc)
        assert np.array_equal(tau[0], tau_all[i]) and np.array_equal(acc[0], acc_all[i])
        # and the lane's variant is its own: Pinocchio on that lane's model
        m = models[keys[i]]
        known = 0.0 if m.passive.is_zero else m.passive.torque(V[i])
        truth = pin.rnea(m.model, m.model.createData(), Q[i], V[i], A[i])
        _close(tau[0] + known, truth, "variant rnea")


def test_passive_terms_of_the_lane_kernels():
    """Nominal = RNEA - tau_p; plant = (M + hC)^-1 M ABA(tau + tau_p) (PR2's URDF damping)."""
    robot = _pr2()
    p = robot.passive
    assert not p.is_zero
    models, Q, V, A, T = _lanes(robot, 3, seed=9)
    keys = list(models)
    h = 1e-3
    tau, acc, acc0 = np.empty_like(V), np.empty_like(V), np.empty_like(V)
    lane_dynamics(keys, models).rnea(Q, V, A, tau)
    lane_dynamics(keys, models, implicit_h=h).aba(Q, V, T, acc)
    lane_dynamics(keys, models, implicit_h=0.0).aba(Q, V, T, acc0)
    for i, key in enumerate(keys):
        m = models[key].model
        d = m.createData()
        _close(tau[i], pin.rnea(m, d, Q[i], V[i], A[i]) - p.torque(V[i]), "nominal")
        explicit = pin.aba(m, d, Q[i], V[i], T[i] + p.torque(V[i]))
        _close(acc0[i], explicit, "explicit plant")
        M = pin.crba(m, d, Q[i])
        M = np.triu(M) + np.triu(M, 1).T
        K = M + h * np.diag(p.slope(V[i])[0])
        _close(acc[i], np.linalg.solve(K, M @ explicit), "implicit plant")


def _helical():
    m = pin.Model()
    jid = m.addJoint(
        0,
        pin.JointModelHelicalUnaligned(np.array([0.0, 0.0, 1.0]), 0.1),
        pin.SE3.Identity(),
        "screw",
    )
    m.appendBodyToJoint(jid, pin.Inertia.FromBox(1.0, 0.1, 0.2, 0.3), pin.SE3.Identity())
    return m


def test_an_unsupported_model_falls_back_to_pinocchio():
    """A helical joint, or models of different structure, keep Pinocchio's per-variant groups."""
    helical = types.SimpleNamespace(model=_helical(), passive=None)
    assert "helical" in rb.unsupported(helical.model).lower()
    with pytest.raises(ValueError, match="cannot run"):
        rb.extract(helical.model)
    assert lane_dynamics(["h"], {"h": helical}) is None
    out = groups(["h"], {"h": helical}, threads=1)
    assert len(out) == 1 and isinstance(out[0], DynamicsGroup)
    q, v, tau = np.array([[0.3]]), np.array([[0.5]]), np.array([[0.2]])
    acc = np.empty((1, 1))
    out[0].aba(q, v, tau, acc)
    m = helical.model
    _close(acc[0], pin.aba(m, m.createData(), q[0], v[0], tau[0]), "fallback aba")
    paper, fixed = RobotModel(), RobotModel(base="fixed")
    assert lane_dynamics(["a", "b"], {"a": paper, "b": fixed}) is None
    both = groups(["a", "a"], {"a": paper}, threads=1)
    assert len(both) == 1 and isinstance(both[0], LaneDynamics)
