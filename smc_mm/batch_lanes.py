r"""The lanes of a batched run: N cases' control laws and dynamics as (N, nv) numpy arithmetic.

A *lane* is one case still in the lockstep.  :class:`Lanes` holds, for the active cases, the
per-case gains as (N, nv) arrays, the grouping of cases by switching function and by model
variant, and evaluates for all of them at once

- the control law (:mod:`smc_mm.controllers`: the same formulas and the same order of floating
  point operations as the single-run controllers, with numpy ufuncs instead of ``math``):
  sliding mode :math:`u = \ddot z_d - \lambda \dot e - k\,\varphi(s/\Phi)`,
  :math:`s = \dot e + \lambda e`, or computed torque :math:`u = \ddot z_d - K_d \dot e - K_p e`;
- the nominal inverse dynamics :math:`\tau = \mathrm{RNEA}(\hat q, \hat v, \dot v(u))` with the
  world-to-local conversion of :meth:`smc_mm.robot.CoordinateMap.tangent_acceleration`;
- the plant's acceleration :math:`\mathrm{ABA}(q, v, \mathrm{clip}(\tau, \bar\tau(v)) + d)` with
  :meth:`smc_mm.actuators.ActuatorLimits.apply` as the clip.

Dynamics run per model variant: one ``pin.rneaInParallel`` / ``pin.abaInParallel`` call on a
``pin.ModelPool`` for a group of several cases (a pool holds one model per *thread*, not per
case, so cases with different masses cannot share a call), ``pin.rnea`` / ``pin.aba`` for a case
alone in its group.  ABA always runs in Pinocchio's WORLD convention (the one its parallel ABA
uses) so a case's floating-point operations do not depend on which group it lands in.  No
reduction runs across cases, so a case's numbers do not depend on the batch around it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .controllers import PDGains, SmcGains
from .controllers._gains import per_coordinate
from .switching import vector_form

__all__ = ["DynamicsGroup", "Lanes"]

_WORLD = pin.Convention.WORLD


@dataclass
class DynamicsGroup:
    """Lanes that share one Pinocchio model, with what their batched calls need.

    Attributes:
        rows: Lane indices (a slice when the group is every lane).
        model: The Pinocchio model.
        pool: A ``pin.ModelPool`` of ``threads`` copies (``None`` for a group of one lane).
        data: Data for the single-lane calls.
        threads: Threads of the parallel calls.
    """

    rows: slice | np.ndarray
    model: object
    pool: object
    data: object
    threads: int

    def rnea(self, Q, V, A, out) -> None:
        """Out[rows] = RNEA(Q, V, A)[rows] (Q, V, A already restricted to the group)."""
        if self.pool is None:
            out[self.rows] = pin.rnea(self.model, self.data, Q[0], V[0], A[0])
        elif isinstance(self.rows, slice):
            pin.rneaInParallel(self.threads, self.pool, Q.T, V.T, A.T, out.T)
        else:
            res = np.empty(A.shape)
            pin.rneaInParallel(self.threads, self.pool, Q.T, V.T, A.T, res.T)
            out[self.rows] = res

    def aba(self, Q, V, T, out) -> None:
        """Out[rows] = ABA(Q, V, T)[rows] in the WORLD convention."""
        if self.pool is None:
            out[self.rows] = pin.aba(self.model, self.data, Q[0], V[0], T[0], _WORLD)
        elif isinstance(self.rows, slice):
            pin.abaInParallel(self.threads, self.pool, Q.T, V.T, T.T, out.T)
        else:
            res = np.empty(T.shape)
            pin.abaInParallel(self.threads, self.pool, Q.T, V.T, T.T, res.T)
            out[self.rows] = res


def _groups(keys: list, models: dict, threads: int) -> list[DynamicsGroup]:
    """One DynamicsGroup per distinct key (model variant), in order of first appearance."""
    order: dict = {}
    for lane, key in enumerate(keys):
        order.setdefault(key, []).append(lane)
    out = []
    for key, lanes in order.items():
        model = models[key]
        rows = slice(None) if len(lanes) == len(keys) else np.asarray(lanes, dtype=np.intp)
        pool = pin.ModelPool(model, threads) if len(lanes) > 1 else None
        out.append(DynamicsGroup(rows, model, pool, model.createData(), threads))
    return out


class Lanes:
    """The active cases of a batch and their vectorised law and dynamics.

    Args:
        cases: The :class:`~smc_mm.batch.BatchCase` of each lane.
        coords: The robot's :class:`~smc_mm.robot.CoordinateMap`.
        plants: Pinocchio plant model by ``ModelVariant``.
        nominals: Pinocchio nominal model by ``ModelVariant``.
        actuators: The actuator limits (one set for the whole batch).
        threads: Threads of Pinocchio's parallel calls.
    """

    def __init__(self, cases, coords, plants, nominals, actuators, threads: int) -> None:
        self.n = len(cases)
        nv = coords.nv
        self.coords = coords
        self.actuators = actuators
        self.plant_groups = _groups([c.plant for c in cases], plants, threads)
        self.nominal_groups = _groups([c.nominal for c in cases], nominals, threads)
        # Law groups: (rows, kind, params); SMC cases also grouped by switching function.
        keys = [
            ("smc", c.gains.switching) if isinstance(c.gains, SmcGains) else ("pd", "")
            for c in cases
        ]
        self.laws = []
        for key in dict.fromkeys(keys):
            lanes = [i for i, k in enumerate(keys) if k == key]
            rows = slice(None) if len(lanes) == self.n else np.asarray(lanes, dtype=np.intp)
            gains = [cases[i].gains for i in lanes]
            if key[0] == "smc":
                f, a, b = vector_form(key[1])
                lam = np.array([per_coordinate(g.lam, nv, "lambda", positive=True) for g in gains])
                k = np.array([per_coordinate(g.k, nv, "k", positive=True) for g in gains])
                bnd = np.array(
                    [per_coordinate(g.boundary, nv, "boundary", positive=True) for g in gains]
                )
                self.laws.append((rows, "smc", (f, lam, b * k, a * (1.0 / bnd))))
            else:
                assert all(isinstance(g, PDGains) for g in gains)
                kp = np.array([per_coordinate(g.kp, nv, "kp", positive=True) for g in gains])
                kd = np.array([per_coordinate(g.kd, nv, "kd", positive=True) for g in gains])
                self.laws.append((rows, "pd", (kp, kd)))

    def command(self, Q, V, z_ref, zd_ref, zdd_ref) -> np.ndarray:
        """Commanded torque (N, nv) of every lane at measured states Q (N, nq), V (N, nv)."""
        cm = self.coords
        e = cm.error(cm.coordinates(Q), z_ref)
        ed = cm.rates(Q, V) - zd_ref
        if len(self.laws) == 1:
            u = self._law(self.laws[0], e, ed, zdd_ref)
        else:
            u = np.empty_like(e)
            for law in self.laws:
                rows = law[0]
                u[rows] = self._law(law, e[rows], ed[rows], zdd_ref)
        a = cm.tangent_acceleration(Q, V, u)
        tau = np.empty_like(a)
        self._each(self.nominal_groups, "rnea", Q, V, a, tau)
        return tau

    @staticmethod
    def _law(law, e, ed, zdd_ref):
        _, kind, p = law
        if kind == "smc":
            f, lam, k, ib = p
            s = ed + lam * e
            return zdd_ref - lam * ed - k * f(s * ib)
        kp, kd = p
        return zdd_ref - kd * ed - kp * e

    def acceleration(self, Q, V, tau, disturbance) -> np.ndarray:
        """Plant acceleration (N, nv): ABA(q, v, clip(tau, envelope(v)) + d) per lane."""
        applied = self.actuators.apply(tau, V)
        if disturbance is not None:
            rows, d = disturbance
            if isinstance(rows, slice):
                applied = applied + d
            else:
                applied[rows] += d
        a = np.empty_like(applied)
        self._each(self.plant_groups, "aba", Q, V, applied, a)
        return a

    @staticmethod
    def _each(groups, name, Q, V, X, out) -> None:
        for g in groups:
            if isinstance(g.rows, slice):
                getattr(g, name)(Q, V, X, out)
            else:
                r = g.rows
                getattr(g, name)(Q[r], V[r], X[r], out)
