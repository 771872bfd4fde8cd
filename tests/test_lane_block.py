"""The vectorised block kernels (structure of arrays) against Pinocchio and the per-lane kernels.

Truths: Pinocchio's ``rnea`` and ``aba`` on each lane's own model (to 1e-10 relative), and the
lockstep promise: a lane's numbers through a block of LANES lanes are the per-lane kernels'
bit for bit (np.array_equal), whatever N, the lane's place in its block, the padding of a
short block or the parameter rows of its neighbours.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from test_rigid_body import _zoo

from smc_mm.engine import rigid_body as rb
from smc_mm.engine.block_aba import aba_block, aba_scratch
from smc_mm.engine.block_rnea import rnea_block, rnea_scratch
from smc_mm.engine.compiled_dynamics import (
    BLOCK_MIN,
    nominal_lanes,
    passive_plant_lanes,
    plant_lanes,
)
from smc_mm.engine.lane_block import LANES, gather
from smc_mm.robot import RobotModel
from smc_mm.robot.passive import accumulate_passive, implicit_passive


def _planar_inside() -> pin.Model:
    """A planar joint below a revolute one (ABA's nj = 3 body with a parent), then two more."""
    rng = np.random.default_rng(4)
    m = pin.Model()
    parent = 0
    for joint in (pin.JointModelRY(), pin.JointModelPlanar(), pin.JointModelRX(),
                  pin.JointModelPrismaticUnaligned(0.6, 0.0, 0.8)):  # fmt: skip
        place = pin.SE3(pin.exp3(rng.normal(size=3)), 0.3 * rng.normal(size=3))
        parent = m.addJoint(parent, joint, place, f"j{parent}")
        L = rng.normal(size=(3, 3))
        inertia = pin.Inertia(rng.uniform(0.5, 3.0), 0.2 * rng.normal(size=3), L @ L.T + np.eye(3))
        m.appendBodyToJoint(parent, inertia, pin.SE3.Identity())
    m.armature[:] = rng.uniform(0.0, 0.2, size=m.nv)
    return m


MODELS = {
    "joint zoo, fixed": lambda: _zoo(None),
    "joint zoo, planar root": lambda: _zoo(pin.JointModelPlanar()),
    "planar joint inside the tree": _planar_inside,
    "paper (planar base)": lambda: RobotModel().model,
}


def _variants(model, n, seed):
    """N lanes: each its own inertias and armature (a model per lane), state and inputs."""
    rng = np.random.default_rng(seed)
    models, Q = [], []
    for _ in range(n):
        m = model.copy()
        for b in range(1, m.njoints):
            body = m.inertias[b]
            mass = body.mass * rng.uniform(0.6, 1.4)
            m.inertias[b] = pin.Inertia(mass, body.lever + 0.05 * rng.normal(size=3), body.inertia)
        m.armature[:] = rng.uniform(0.0, 0.3, size=m.nv)
        models.append(m)
        Q.append(pin.integrate(m, pin.neutral(m), rng.normal(size=m.nv)))
    P = np.stack([np.concatenate([rb.lane_row(m), np.zeros(2 * m.nv + 2)]) for m in models])
    V = 2.0 * rng.normal(size=(n, model.nv))
    A, T = rng.normal(size=(n, model.nv)), rng.normal(size=(n, model.nv))
    return models, P, np.stack(Q), V, A, T


@pytest.fixture(scope="module", params=list(MODELS))
def model(request):
    return MODELS[request.param]()


def test_a_block_equals_pinocchio_on_each_lane(model):
    """rnea_block and aba_block give each lane's own Pinocchio RNEA and ABA (padding ignored)."""
    count = LANES - 5  # a short block: its last 5 columns are padding
    models, P, Q, V, A, T = _variants(model, count, seed=1)
    ji, G = rb.extract(model)
    PT, QT = np.empty(P.shape[1] * LANES), np.empty(Q.shape[1] * LANES)
    VT, AT, TT, DT = (np.empty(model.nv * LANES) for _ in range(4))
    for src, blk in ((P, PT), (Q, QT), (V, VT), (A, AT), (T, TT)):
        gather(src, 0, count, blk)
    nb = ji.shape[0]
    rnea_block(ji, G, PT, QT, VT, AT, AT.copy(), rnea_scratch(nb))  # scratch from an odd call
    tau = np.empty_like(AT)
    rnea_block(ji, G, PT, QT, VT, AT, tau, rnea_scratch(nb))
    aba_block(ji, G, PT, QT, VT, TT, DT, aba_scratch(nb))
    for j, m in enumerate(models):
        d = m.createData()
        truth = pin.rnea(m, d, Q[j], V[j], A[j])
        assert np.abs(tau.reshape(-1, LANES)[:, j] - truth).max() <= 1e-10 * max(
            1.0, np.abs(truth).max()
        )
        truth = pin.aba(m, d, Q[j], V[j], T[j])
        assert np.abs(DT.reshape(-1, LANES)[:, j] - truth).max() <= 1e-10 * max(
            1.0, np.abs(truth).max()
        )


@pytest.mark.parametrize("n", [1, BLOCK_MIN - 1, BLOCK_MIN, LANES, LANES + BLOCK_MIN - 1, 77])
def test_blocks_give_the_lane_kernels_bits(model, n):
    """nominal_lanes and plant_lanes (blocks where N allows) equal rnea_lane, aba_lane per lane."""
    _, P, Q, V, A, T = _variants(model, n, seed=n)
    ji, G = rb.extract(model)
    work = rb.scratch(ji)
    tau, acc = np.empty_like(V), np.empty_like(V)
    nominal_lanes(ji, G, P, Q, V, A, tau)
    plant_lanes(ji, G, P, 0.0, Q, V, T, acc)
    one = np.empty(model.nv)
    for i in range(n):
        rb.rnea_lane(ji, G, P[i], Q[i], V[i], A[i], one, work)
        assert np.array_equal(one, tau[i]), (i, one - tau[i])
        rb.aba_lane(ji, G, P[i], Q[i], V[i], T[i], one, work)
        assert np.array_equal(one, acc[i]), (i, one - acc[i])


def test_a_lane_keeps_its_bits_at_any_place_in_any_batch():
    """Lane 0's numbers alone equal those at every place of a 77-lane batch of other lanes."""
    model = _zoo(pin.JointModelPlanar())
    _, P, Q, V, A, T = _variants(model, 77, seed=8)
    ji, G = rb.extract(model)
    alone_tau, alone_acc = np.empty((1, model.nv)), np.empty((1, model.nv))
    nominal_lanes(ji, G, P[:1], Q[:1], V[:1], A[:1], alone_tau)
    plant_lanes(ji, G, P[:1], 0.0, Q[:1], V[:1], T[:1], alone_acc)
    tau, acc = np.empty_like(V), np.empty_like(V)
    for place in (0, 5, LANES - 1, LANES, 76):
        X = [x.copy() for x in (P, Q, V, A, T)]
        for x in X:
            x[place] = x[0]
        nominal_lanes(ji, G, X[0], X[1], X[2], X[3], tau)
        plant_lanes(ji, G, X[0], 0.0, X[1], X[2], X[4], acc)
        assert np.array_equal(tau[place], alone_tau[0]), place
        assert np.array_equal(acc[place], alone_acc[0]), place


def test_passive_lanes_through_blocks_keep_the_lane_bits():
    """With damping and friction on some lanes (N = 40: a block and a tail), the nominal and the
    implicit plant equal the per-lane composition: RNEA - tau_p; (M + hC)^-1 M ABA(tau + tau_p)."""
    model = _zoo(pin.JointModelPlanar())
    n, nv, h = 40, model.nv, 1e-3
    _, P, Q, V, A, T = _variants(model, n, seed=12)
    rng = np.random.default_rng(13)
    base = P.shape[1] - 2 * nv - 2
    for i in range(0, n, 3):  # every third lane has passive dynamics of its own
        P[i, base : base + 2 * nv] = rng.uniform(0.0, 2.0, size=2 * nv)
        P[i, base + 2 * nv :] = (0.05, 1.0)
    ji, G = rb.extract(model)
    tau, acc = np.empty_like(V), np.empty_like(V)
    nominal_lanes(ji, G, P, Q, V, A, tau)
    passive_plant_lanes(ji, G, P, h, Q, V, T, acc)
    work, M = rb.scratch(ji), np.empty((nv, nv))
    for i in range(n):
        p = P[i]
        b, F, vs = p[base : base + nv], p[base + nv : base + 2 * nv], p[base + 2 * nv]
        one, f = np.empty((1, nv)), T[i : i + 1].copy()
        rb.rnea_lane(ji, G, p, Q[i], V[i], A[i], one[0], work)
        if p[-1]:
            accumulate_passive(V[i : i + 1], b, F, vs, -1.0, one)
            accumulate_passive(V[i : i + 1], b, F, vs, 1.0, f)
        assert np.array_equal(one[0], tau[i]), i
        rb.aba_lane(ji, G, p, Q[i], V[i], f[0], one[0], work)
        if p[-1]:
            rb.crba_lane(ji, G, p, Q[i], M, work)
            implicit_passive(M, one[0], V[i], b, F, vs, h, one[0])
        assert np.array_equal(one[0], acc[i]), i
