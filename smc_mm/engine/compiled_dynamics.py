r"""The engine's dynamics for every lane in one compiled call: nominal RNEA and plant ABA.

:class:`LaneDynamics` replaces the per-variant Pinocchio groups of :mod:`.dynamics` when every
model of a run is one the compiled kernels (:mod:`.rigid_body`) support and all share one
structure (the same joints and placements; variants differ only in inertias, armature and
passive dynamics).  Each lane carries its own parameter row, so a batch of mass-scale or
payload variants is still ONE call per step, and a single run (N = 1) calls the same kernels:
a case's bits are the same alone, in a batch, or anywhere in one.

Per lane, with its row's passive dynamics :math:`\tau_p(v) = -b v - F\tanh(v / v_s)`
(:mod:`smc_mm.robot.passive`, the same compiled formula):

- nominal: :math:`\tau = \mathrm{RNEA}(q, v, a) - \tau_p(v)` (the known damping and friction);
- plant: :math:`\dot v = \mathrm{ABA}(q, v, \tau + \tau_p(v))`, and under the semi-implicit
  Euler step (``implicit_h`` = h > 0) the linearly implicit passive term
  :math:`\dot v \leftarrow (M + hC(v))^{-1} M \dot v` with M from CRBA (see
  :mod:`.dynamics`).

A lane without passive dynamics skips both terms (its row's flag is 0).

From :data:`BLOCK_MIN` lanes on, RNEA and ABA run over blocks of
:data:`~.lane_block.LANES` lanes (:mod:`.block_rnea`, :mod:`.block_aba`: the lanes innermost,
so the arithmetic vectorises over them), a short block padded with copies of its first lane;
fewer lanes (a single run, a short tail) run the per-lane kernels.  Both perform the same
operations per lane in the same order, so a lane's bits do not depend on which one ran it.
CRBA and the implicit passive solve stay per lane.
"""

from __future__ import annotations

import numpy as np

from .._jit import njit
from ..robot.passive import accumulate_passive, implicit_passive
from .block_aba import aba_block
from .block_rnea import RNEA_ROWS, rnea_block
from .lane_block import LANES, gather, scatter
from .rigid_body import WORK_WIDTH, aba_lane, crba_lane, extract, lane_row, rnea_lane, unsupported

__all__ = [
    "BLOCK_MIN",
    "LaneDynamics",
    "lane_dynamics",
    "nominal_lanes",
    "passive_plant_lanes",
    "plant_lanes",
]


BLOCK_MIN = 16  # the fewest lanes worth a block of LANES (fewer: one lane at a time)


@njit
def _offsets(ji, P):
    """(start of the passive columns, nv) of a parameter array P."""
    nv = (P.shape[1] - 10 * ji.shape[0] - 2) // 3
    return 10 * ji.shape[0] + nv, nv


@njit
def nominal_lanes(ji, G, P, Q, V, A, out):
    """Out[n] = RNEA(Q[n], V[n], A[n]) - tau_p(V[n]) for every lane n (see module docs).

    Whole blocks of lanes go through the vectorised :func:`~.block_rnea.rnea_block`, the
    rest (a single run, a short tail) through :func:`~.rigid_body.rnea_lane`: the same bits.
    """
    N = Q.shape[0]
    n0 = 0
    if N >= BLOCK_MIN:
        work = np.zeros((ji.shape[0] + 1, RNEA_ROWS * LANES))
        PT, QT = np.empty(P.shape[1] * LANES), np.empty(Q.shape[1] * LANES)
        VT, AT, TT = (np.empty(V.shape[1] * LANES), np.empty(V.shape[1] * LANES),
                      np.empty(V.shape[1] * LANES))  # fmt: skip
        while N - n0 >= BLOCK_MIN:
            count = min(LANES, N - n0)
            gather(P, n0, count, PT)
            gather(Q, n0, count, QT)
            gather(V, n0, count, VT)
            gather(A, n0, count, AT)
            rnea_block(ji, G, PT, QT, VT, AT, TT, work)
            scatter(TT, n0, count, out)
            n0 += count
    work = np.empty((ji.shape[0] + 1, WORK_WIDTH))
    for n in range(n0, N):
        rnea_lane(ji, G, P[n], Q[n], V[n], A[n], out[n], work)
    base, nv = _offsets(ji, P)
    for n in range(N):
        p = P[n]
        if p[base + 2 * nv + 1] != 0.0:
            accumulate_passive(
                V[n : n + 1], p[base : base + nv], p[base + nv : base + 2 * nv],
                p[base + 2 * nv], -1.0, out[n : n + 1],
            )  # fmt: skip


@njit
def plant_lanes(ji, G, P, h, Q, V, T, out):
    """Out[n] = ABA(Q[n], V[n], T[n]) for every lane n: lanes without passive dynamics.

    Whole blocks of lanes go through the vectorised :func:`~.block_aba.aba_block`, the rest
    through :func:`~.rigid_body.aba_lane`: the same bits.
    """
    N = Q.shape[0]
    n0 = 0
    if N >= BLOCK_MIN:
        work = np.zeros((ji.shape[0] + 1, WORK_WIDTH * LANES))
        PT, QT = np.empty(P.shape[1] * LANES), np.empty(Q.shape[1] * LANES)
        VT, TT, DT = (np.empty(V.shape[1] * LANES), np.empty(V.shape[1] * LANES),
                      np.empty(V.shape[1] * LANES))  # fmt: skip
        while N - n0 >= BLOCK_MIN:
            count = min(LANES, N - n0)
            gather(P, n0, count, PT)
            gather(Q, n0, count, QT)
            gather(V, n0, count, VT)
            gather(T, n0, count, TT)
            aba_block(ji, G, PT, QT, VT, TT, DT, work)
            scatter(DT, n0, count, out)
            n0 += count
    work = np.empty((ji.shape[0] + 1, WORK_WIDTH))
    for n in range(n0, N):
        aba_lane(ji, G, P[n], Q[n], V[n], T[n], out[n], work)


@njit
def passive_plant_lanes(ji, G, P, h, Q, V, T, out):
    """Out[n] = the plant's acceleration under applied forces T[n], every lane (module docs).

    A kernel of its own (with CRBA and the implicit solve) so that a run whose lanes have no
    passive dynamics never compiles it.  The forces with the passive torque added go through
    :func:`plant_lanes` (blocks of lanes where N allows); CRBA and the implicit solve run per
    lane.
    """
    base, nv = _offsets(ji, P)
    N = Q.shape[0]
    f = np.empty((N, nv))
    for n in range(N):
        p = P[n]
        for i in range(nv):
            f[n, i] = T[n, i]
        if p[base + 2 * nv + 1] != 0.0:
            b = p[base : base + nv]
            F = p[base + nv : base + 2 * nv]
            accumulate_passive(V[n : n + 1], b, F, p[base + 2 * nv], 1.0, f[n : n + 1])
    plant_lanes(ji, G, P, h, Q, V, f, out)
    if h <= 0.0:
        return
    work = np.empty((ji.shape[0] + 1, WORK_WIDTH))
    M = np.empty((nv, nv))
    for n in range(N):
        p = P[n]
        if p[base + 2 * nv + 1] != 0.0:
            b = p[base : base + nv]
            F = p[base + nv : base + 2 * nv]
            crba_lane(ji, G, p, Q[n], M, work)
            implicit_passive(M, out[n], V[n], b, F, p[base + 2 * nv], h, out[n])


def _row(robot) -> np.ndarray:
    """A model's parameter row: inertias, armature, damping, friction, v_s, passive flag."""
    passive = getattr(robot, "passive", None)
    nv = robot.model.nv
    tail = np.zeros(2 * nv + 2)
    tail[2 * nv] = 1.0
    if passive is not None and not passive.is_zero:
        tail[:nv] = passive.damping
        tail[nv : 2 * nv] = passive.friction
        tail[2 * nv] = passive.friction_speed
        tail[2 * nv + 1] = 1.0
    return np.concatenate([lane_row(robot.model), tail])


class LaneDynamics:
    """Every lane's nominal RNEA or plant ABA in one compiled call (see module docs).

    Args:
        ji, G: The shared structure (:func:`~.rigid_body.extract`).
        P: Parameter rows, one per lane (N, K).
        implicit_h: Plant step h [s] of the linearly implicit passive term (0: explicit).

    Attributes:
        rows: ``slice(None)``: the object covers every lane.
        passive: ``None`` (the passive terms are inside the kernels).
        plant_kernel: :func:`plant_lanes`, or :func:`passive_plant_lanes` when a lane has
            passive dynamics.
    """

    rows = slice(None)
    passive = None

    def __init__(self, ji, G, P, implicit_h: float = 0.0) -> None:
        self.ji, self.G, self.P = ji, G, np.ascontiguousarray(P)
        self.implicit_h = float(implicit_h)
        base = self.P.shape[1] - 1  # the passive flag, last column
        passive = bool(np.any(self.P[:, base] != 0.0))
        self.plant_kernel = passive_plant_lanes if passive else plant_lanes

    def rnea(self, Q, V, A, out) -> None:
        """Out = RNEA(Q, V, A) - tau_p(V), every lane."""
        nominal_lanes(self.ji, self.G, self.P, Q, V, A, out)

    def aba(self, Q, V, T, out) -> None:
        """Out = the plant's acceleration ABA(Q, V, T + tau_p(V)) (implicit passive), every lane."""
        self.plant_kernel(self.ji, self.G, self.P, self.implicit_h, Q, V, T, out)


def lane_dynamics(keys: list, models: dict, implicit_h: float = 0.0) -> LaneDynamics | None:
    """The :class:`LaneDynamics` of lanes with variant keys ``keys``, or None when unsupported.

    None (the engine then uses Pinocchio's calls) when a model has a joint or feature the
    kernels do not support (:func:`~.rigid_body.unsupported`) or the models' structures differ.

    Args:
        keys: Each lane's variant key.
        models: Key -> :class:`~smc_mm.robot.RobotModel`.
        implicit_h: Plant step [s] of the linearly implicit passive term (0: explicit).
    """
    rows: dict = {}
    ji = G = None
    for key in keys:
        if key in rows:
            continue
        model = models[key].model
        if unsupported(model) is not None:
            return None
        kji, kG = extract(model)
        if ji is None:
            ji, G = kji, kG
        elif not (np.array_equal(ji, kji) and np.array_equal(G, kG)):
            return None
        rows[key] = _row(models[key])
    return LaneDynamics(ji, G, np.stack([rows[k] for k in keys]), implicit_h)
