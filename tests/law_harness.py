r"""A perturbed double integrator to test the laws of :mod:`smc_mm.laws` against their theory.

Each of the ``nv`` coordinates of each of the ``N`` lanes is a unit mass with a matched
perturbation, :math:`\ddot z = u + \delta(t, z, \dot z, u)`: exactly the error dynamics the
law engine leaves after the nominal inverse dynamics (``delta`` is the acceleration-level
mismatch).  The law's kernel runs on the control grid :math:`t_k = k h`; its output is held
over :math:`[t_k, t_{k+1})` (zero-order hold) while the plant is integrated with classical
Runge-Kutta on ``substeps`` sub-steps (exact for a constant ``delta``: the state is then a
quadratic in time).

Independent of the engine (no robot, no Pinocchio): the truth here is the double integrator.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Run:
    """Histories on the control grid: t (n,), z, zd, u, s (n, N, nv), X (n, N, n_state, nv)."""

    t: np.ndarray
    e: np.ndarray
    ed: np.ndarray
    u: np.ndarray
    s: np.ndarray
    X: np.ndarray


def zero_reference(t):
    """z_d = 0."""
    return 0.0, 0.0, 0.0


def run(
    law,
    gains,
    *,
    T: float,
    h: float,
    e0,
    ed0=0.0,
    delta=None,
    reference=zero_reference,
    N: int = 1,
    nv: int = 1,
    substeps: int = 1,
    P=None,
) -> Run:
    """Step ``law`` on the perturbed double integrator (see module docs).

    Args:
        law: A :class:`~smc_mm.laws.base.Law` subclass.
        gains: Its gains (one lane's), or ``None`` with ``P`` given.
        T: Duration [s]; h: control step [s].
        e0, ed0: Initial error and rate (numbers or arrays broadcast to (N, nv)).
        delta: ``delta(t, z, zdot, u) -> array`` the matched perturbation (default 0).
        reference: ``reference(t) -> (z_d, zdot_d, zddot_d)``, numbers or (nv,) arrays.
        N, nv: Lanes and coordinates.
        substeps: Runge-Kutta sub-steps per control step.
        P: The parameter block (N, n_params, nv) instead of ``gains``.
    """
    if P is None:
        P = law.lanes([gains] * N, nv)
    n = int(round(T / h))
    zd, zdd, _ = reference(0.0)
    z = np.broadcast_to(np.asarray(zd, float) + np.asarray(e0, float), (N, nv)).copy()
    v = np.broadcast_to(np.asarray(zdd, float) + np.asarray(ed0, float), (N, nv)).copy()
    cols = np.arange(nv, dtype=np.int64)
    X = law.initial_state(P, z - zd, v - zdd)
    X = np.ascontiguousarray(X, dtype=float)
    u = np.zeros((N, nv))
    s = np.zeros((N, nv))
    out = Run(
        t=np.arange(n + 1) * h,
        e=np.empty((n + 1, N, nv)),
        ed=np.empty((n + 1, N, nv)),
        u=np.empty((n + 1, N, nv)),
        s=np.empty((n + 1, N, nv)),
        X=np.empty((n + 1, *X.shape)),
    )
    dlt = delta if delta is not None else (lambda t, z, v, u: 0.0)
    dt = h / substeps
    for k in range(n + 1):
        t = k * h
        r, rd, rdd = reference(t)
        e = np.ascontiguousarray(z - r)
        ed = np.ascontiguousarray(v - rd)
        zddr = np.ascontiguousarray(np.broadcast_to(np.asarray(rdd, float), (N, nv)))
        out.X[k] = X
        law.step(e, ed, zddr, P, X, h, cols, u, s)
        out.e[k], out.ed[k], out.u[k], out.s[k] = e, ed, u, s
        if k == n:
            break
        uk = u.copy()
        for j in range(substeps):
            ts = t + j * dt

            def f(tt, zz, vv, uk=uk):
                return vv, uk + dlt(tt, zz, vv, uk)

            k1 = f(ts, z, v)
            k2 = f(ts + dt / 2, z + dt / 2 * k1[0], v + dt / 2 * k1[1])
            k3 = f(ts + dt / 2, z + dt / 2 * k2[0], v + dt / 2 * k2[1])
            k4 = f(ts + dt, z + dt * k3[0], v + dt * k3[1])
            z = z + dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            v = v + dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
    return out
