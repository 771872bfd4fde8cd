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

:class:`ScalarLanes` is the per-lane path for robots whose law or plant has no vectorised form
here (a base kind other than planar or fixed, e.g. a differential drive): each lane calls its
single-run controller and plant stepper, still in lockstep (same divergence handling, noise,
disturbance and results; no speed-up, but exactly the single run's arithmetic).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .controllers import SmcGains
from .switching import vector_form

__all__ = ["DynamicsGroup", "Lanes", "ScalarLanes"]

_WORLD = pin.Convention.WORLD


@dataclass
class DynamicsGroup:
    """Lanes that share one Pinocchio model, with what their batched calls need.

    Attributes:
        rows: Lane indices: ``slice(None)`` for every lane, an index array for several, an
            int for a lane alone in its group.
        model: The Pinocchio model.
        pool: A ``pin.ModelPool`` of ``threads`` copies (``None`` for a lane alone).
        data: Data for the single-lane calls.
        threads: Threads of the parallel calls.
    """

    rows: slice | np.ndarray | int
    model: object
    pool: object
    data: object
    threads: int

    def rnea(self, Q, V, A, out) -> None:
        """Out[rows] = RNEA(Q, V, A)[rows]."""
        r = self.rows
        if self.pool is None:
            out[r] = pin.rnea(self.model, self.data, Q[r], V[r], A[r])
        elif isinstance(r, slice):
            pin.rneaInParallel(self.threads, self.pool, Q.T, V.T, A.T, out.T)
        else:
            res = np.empty((len(r), A.shape[1]))
            pin.rneaInParallel(self.threads, self.pool, Q[r].T, V[r].T, A[r].T, res.T)
            out[r] = res

    def aba(self, Q, V, T, out) -> None:
        """Out[rows] = ABA(Q, V, T)[rows] in the WORLD convention."""
        r = self.rows
        if self.pool is None:
            out[r] = pin.aba(self.model, self.data, Q[r], V[r], T[r], _WORLD)
        elif isinstance(r, slice):
            pin.abaInParallel(self.threads, self.pool, Q.T, V.T, T.T, out.T)
        else:
            res = np.empty((len(r), T.shape[1]))
            pin.abaInParallel(self.threads, self.pool, Q[r].T, V[r].T, T[r].T, res.T)
            out[r] = res


def _groups(keys: list, models: dict, threads: int) -> list[DynamicsGroup]:
    """One DynamicsGroup per distinct key (model variant), in order of first appearance."""
    order: dict = {}
    for lane, key in enumerate(keys):
        order.setdefault(key, []).append(lane)
    out = []
    for key, lanes in order.items():
        model = models[key]
        if len(lanes) == 1:
            rows, pool = lanes[0], None
        else:
            all_lanes = len(lanes) == len(keys)
            rows = slice(None) if all_lanes else np.asarray(lanes, dtype=np.intp)
            pool = pin.ModelPool(model, threads)
        out.append(DynamicsGroup(rows, model, pool, model.createData(), threads))
    return out


class Lanes:
    """The active cases of a batch and their vectorised law and dynamics.

    Args:
        cases: The :class:`~smc_mm.batch.BatchCase` of each lane.
        controllers: The single-run controller of each lane (its gains, resolved per
            coordinate, are the ones the lanes use).
        coords: The robot's :class:`~smc_mm.robot.CoordinateMap`.
        plants: Pinocchio plant model by ``ModelVariant``.
        nominals: Pinocchio nominal model by ``ModelVariant``.
        actuators: The actuator limits (one set for the whole batch).
        threads: Threads of Pinocchio's parallel calls.
    """

    def __init__(self, cases, controllers, coords, plants, nominals, actuators, threads) -> None:
        self.n = len(cases)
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
            ctrls = [controllers[i] for i in lanes]
            if key[0] == "smc":
                # phi(x) = b f(a x) with a folded into 1/Phi and b into k, as the controller does.
                f, a, b = vector_form(key[1])
                lam = np.array([c.lam for c in ctrls])
                k = b * np.array([c.k for c in ctrls])
                ib = a * (1.0 / np.array([c.boundary for c in ctrls]))
                self.laws.append((rows, "smc", (f, lam, k, ib)))
            else:
                kp = np.array([c.kp for c in ctrls])
                kd = np.array([c.kd for c in ctrls])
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
            getattr(g, name)(Q, V, X, out)


class ScalarLanes:
    """Lanes stepped one by one with the single-run controller and plant stepper.

    Args:
        controllers: The single-run controller of each lane.
        steppers: The plant stepper of each lane
            (:func:`smc_mm.simulator.plant_stepper` of its plant).
    """

    def __init__(self, controllers, steppers) -> None:
        self.n = len(controllers)
        self.controllers = list(controllers)
        self.steppers = list(steppers)

    def command(self, Q, V, z_ref, zd_ref, zdd_ref) -> np.ndarray:
        """Commanded torque (N, nv): each lane's controller at its measured state."""
        rows = z_ref.tolist(), zd_ref.tolist(), zdd_ref.tolist()
        tau = np.empty(V.shape)
        for i, ctrl in enumerate(self.controllers):
            tau[i] = ctrl.compute(Q[i], V[i], *rows)
        return tau

    def acceleration(self, Q, V, tau, disturbance) -> np.ndarray:
        """Plant acceleration (N, nv): each lane's stepper, plus its disturbance."""
        d = None
        if disturbance is not None:
            rows, values = disturbance
            d = [None] * self.n
            for j, i in enumerate(range(self.n)[rows] if isinstance(rows, slice) else rows):
                d[i] = values[j]
        a = np.empty(V.shape)
        for i, stepper in enumerate(self.steppers):
            a[i] = stepper.acceleration(Q[i], V[i], tau[i], None if d is None else d[i])
        return a
