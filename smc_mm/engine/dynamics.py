r"""The engine's dynamics: compiled for every lane, or Pinocchio's per model-variant group.

:func:`groups` gives one :class:`~.compiled_dynamics.LaneDynamics` (the compiled RNEA and ABA of
:mod:`.rigid_body`, every lane and variant in one call) whenever the run's models allow it:
joints revolute, continuous, prismatic or planar, no mimic joint, one structure.  A single run
and a batch then call the same kernels.  Otherwise, for that model, in single runs and batches
alike, the Pinocchio path below runs.

A batch's lanes may carry different plant and nominal models (mass scale, payload).  One
:class:`DynamicsGroup` per variant runs ``pin.rneaInParallel`` / ``pin.abaInParallel`` on a
``pin.ModelPool`` for several lanes (a pool holds one model per *thread*, not per lane, so
lanes with different masses cannot share a call), and ``pin.rnea`` / ``pin.aba`` for a lane
alone.  ABA always runs in Pinocchio's WORLD convention (the one its parallel ABA uses), so a
lane's floating-point operations do not depend on the group it lands in; ``pin.rnea`` and the
parallel RNEA run the same algorithm.  A differential drive's plant is the constrained forward
dynamics: compiled over lanes (:mod:`.rolling_kernels`) where the compiled dynamics run its
models, otherwise lane by lane here (:class:`RollingGroup`).

Passive joint dynamics (:mod:`smc_mm.robot.passive`) belong to a model variant too: a group
whose model has them adds :math:`\tau_p(v)` to the applied force before ABA (the plant) and
subtracts it from RNEA (the nominal model's known damping and friction), with the same
compiled kernel for one lane or many.  Under the semi-implicit Euler step (``implicit_h`` =
the plant step h > 0) the plant's passive term is integrated *linearly implicitly*, as
MuJoCo does for joint damping: with :math:`C = \mathrm{diag}(c(v))`, the slope of
:math:`-\tau_p` at the step's velocity, the acceleration solves

.. math:: (M + h C)\,\dot v = \tau + \tau_p(v) - h(q, v)
          \quad(\text{and } A\dot v = 0 \text{ on a differential drive}),

so stiff damping or a small friction speed cannot make the step overshoot (a viscous mode
decays by :math:`1/(1 + h b/m)` a step, backward Euler's factor).  Each lane is solved alone
(CRBA and one dense solve), the same operations in a batch as in a single run.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .compiled_dynamics import lane_dynamics

__all__ = ["DynamicsGroup", "RollingGroup", "groups"]

_WORLD = pin.Convention.WORLD


class DynamicsGroup:
    """Lanes that share one Pinocchio model.

    Args:
        rows: Lane indices: ``slice(None)`` for every lane, an index array for several, an
            int for a lane alone in its group.
        model: The Pinocchio model.
        threads: Threads of the parallel calls.
        passive: The model's :class:`~smc_mm.robot.passive.PassiveDynamics`, or ``None``.
        implicit_h: Plant step h [s] of the linearly implicit passive term (0: explicit).

    Attributes:
        data: Data of the single-lane calls (its ``tau`` and ``ddq`` hold their results).
    """

    def __init__(self, rows, model, threads: int, passive=None, implicit_h=0.0) -> None:
        self.rows = rows
        self.passive = passive
        self.implicit_h = float(implicit_h) if passive is not None else 0.0
        self.model = model
        self.data = model.createData()
        self.threads = threads
        self.pool = None if isinstance(rows, int) else pin.ModelPool(model, threads)

    def rnea(self, Q, V, A, out) -> None:
        """Out[rows] = RNEA(Q, V, A)[rows] - tau_p(V[rows])."""
        r = self.rows
        if self.pool is None:
            out[r] = pin.rnea(self.model, self.data, Q[r], V[r], A[r])
        elif isinstance(r, slice):
            pin.rneaInParallel(self.threads, self.pool, Q.T, V.T, A.T, out.T)
        else:
            res = np.empty((len(r), A.shape[1]))
            pin.rneaInParallel(self.threads, self.pool, Q[r].T, V[r].T, A[r].T, res.T)
            out[r] = res
        if self.passive is not None:
            _add_passive(self.passive, r, V, out, -1.0)

    def aba(self, Q, V, T, out) -> None:
        """Out[rows] = ABA(Q, V, T + tau_p(V))[rows] in the WORLD convention."""
        r = self.rows
        if self.passive is not None:
            T = T.copy()
            _add_passive(self.passive, r, V, T, 1.0)
        if self.pool is None:
            out[r] = pin.aba(self.model, self.data, Q[r], V[r], T[r], _WORLD)
        elif isinstance(r, slice):
            pin.abaInParallel(self.threads, self.pool, Q.T, V.T, T.T, out.T)
        else:
            res = np.empty((len(r), T.shape[1]))
            pin.abaInParallel(self.threads, self.pool, Q[r].T, V[r].T, T[r].T, res.T)
            out[r] = res
        if self.implicit_h > 0.0:  # (M + h C) a = M a_explicit, one compiled solve a lane
            h, m, d, implicit = self.implicit_h, self.model, self.data, self.passive.implicit
            for i in _lanes(r, len(Q)):
                implicit(pin.crba(m, d, Q[i]), out[i], V[i], h, out[i])


def _add_passive(passive, rows, V, X, sign: float) -> None:
    """X[rows] += sign * tau_p(V[rows]) (one compiled call; a copy only for index rows)."""
    if isinstance(rows, int):
        passive.accumulate(V[rows : rows + 1], X[rows : rows + 1], sign)
    elif isinstance(rows, slice):
        passive.accumulate(V, X, sign)
    else:
        part = np.ascontiguousarray(X[rows])
        passive.accumulate(np.ascontiguousarray(V[rows]), part, sign)
        X[rows] = part


def _lanes(rows, n: int) -> list[int]:
    """The lane indices of a group's rows (int, slice or index array)."""
    if isinstance(rows, int):
        return [rows]
    if isinstance(rows, slice):
        return list(range(n))[rows]
    return [int(i) for i in rows]


def _mass_matrix(model, data, q) -> np.ndarray:
    """M(q) (CRBA fills the upper triangle; mirrored here)."""
    M = pin.crba(model, data, q)
    return np.triu(M) + np.triu(M, 1).T


class RollingGroup:
    r"""Lanes of one diff-drive plant variant: :math:`\dot v = S\dot\nu` of the rolling plant.

    ``pin.forwardDynamics`` with the no-slip constraint :math:`A v = 0` per lane (see
    :mod:`smc_mm.rolling_plant`); the applied force's root entries are the disturbance only.
    """

    def __init__(self, rows, model, projection, passive=None, implicit_h=0.0) -> None:
        self.rows = [int(r) for r in np.atleast_1d(rows)]
        self.passive = passive
        self.implicit_h = float(implicit_h) if passive is not None else 0.0
        self.model = model
        self.data = model.createData()
        self.A = np.asarray(projection.A, dtype=float)
        self.zero3 = np.zeros(self.A.shape[0])

    def aba(self, Q, V, T, out) -> None:
        """Out[rows] = the constrained plant's acceleration under applied forces T."""
        m, d, A, z, p = self.model, self.data, self.A, self.zero3, self.passive
        for i in self.rows:
            f = T[i] if p is None else T[i] + p.torque(V[i])
            if self.implicit_h > 0.0:  # (M + h C) a - A^T lambda = f - h, A a = 0
                nv, nc = len(f), A.shape[0]
                K = np.zeros((nv + nc, nv + nc))
                K[:nv, :nv] = _mass_matrix(m, d, Q[i]) + np.diag(self.implicit_h * p.slope(V[i])[0])
                K[:nv, nv:] = A.T
                K[nv:, :nv] = A
                rhs = np.zeros(nv + nc)
                rhs[:nv] = f - pin.nonLinearEffects(m, d, Q[i], V[i])
                out[i] = np.linalg.solve(K, rhs)[:nv]
            else:
                out[i] = pin.forwardDynamics(m, d, Q[i], V[i], f, A, z, 0.0)


def groups(
    keys: list, models: dict, threads: int, rolling: bool = False, implicit_h: float = 0.0
) -> list:
    """The compiled dynamics of every lane, or one Pinocchio group per distinct key.

    :func:`~.compiled_dynamics.lane_dynamics` (one object, every lane, one compiled call)
    wherever it supports the models; otherwise (and for a differential drive's plant) one
    group per model variant, in order of first appearance.

    Args:
        keys: Each lane's variant key.
        models: Key -> :class:`~smc_mm.robot.RobotModel`.
        threads: Threads of the parallel calls.
        rolling: Build :class:`RollingGroup` (a diff-drive plant) instead.
        implicit_h: Plant step [s] of the linearly implicit passive term (0: explicit).
    """
    if not rolling:
        compiled = lane_dynamics(keys, models, implicit_h)
        if compiled is not None:
            return [compiled]
    order: dict = {}
    for lane, key in enumerate(keys):
        order.setdefault(key, []).append(lane)
    out = []
    for key, lanes in order.items():
        robot = models[key]
        passive = getattr(robot, "passive", None)
        passive = None if passive is None or passive.is_zero else passive
        if len(lanes) == 1:
            rows = lanes[0]
        elif len(lanes) == len(keys):
            rows = slice(None)
        else:
            rows = np.asarray(lanes, dtype=np.intp)
        if rolling:
            out.append(RollingGroup(lanes, robot.model, robot.rolling, passive, implicit_h))
        else:
            out.append(DynamicsGroup(rows, robot.model, threads, passive, implicit_h))
    return out
