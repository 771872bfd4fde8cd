r"""The engine's compiled per-step numerics, the same code for one lane and for N.

Every kernel loops over lanes (rows of (N, ...) arrays) and, inside a lane, over coordinates;
no operation mixes lanes, so a lane's bits do not depend on N or on its place in the batch.
Buffers are preallocated by :mod:`smc_mm.engine.loop` and reused every step; each kernel takes
few arguments (numba's dispatch costs about 0.1 us per argument).

Packed arguments:

- ``lay`` (int64, (1 + nv + nj, 4)): row 0 ``[nj, planar_q, planar_v, 0]`` (-1 without a
  planar root); rows 1..nv the tracked coordinates ``[kind, a, b, 0]`` (kind 0: :math:`z = q_a`;
  kind 1: :math:`z = \operatorname{atan2}(q_b, q_a)`, wrapped); then one row per joint
  ``[kind, iq, iv, 0]`` (kind 0 vector space, 1 SO(2), 2 planar SE(2)) for :func:`integrate`.
- ``W`` (float64, (10, N, nv)): the work rows :data:`E`, :data:`ED`, :data:`ZDD`, :data:`U`,
  :data:`S`, :data:`A`, :data:`VM`, :data:`TAU`, :data:`APP`, :data:`ACC`.
- ``inp`` (int64, (N, 5)): per lane the row of its q-noise, v-noise and disturbance series in
  ``IN`` (-1: none), its case index, and the runaway flag :func:`advance` sets.
- ``lim`` (float64, (4, nv)): actuator stall, slope, actuated (1/0), runaway speed cap.
- ``cfg`` (float64, (2,)): step h [s], max_speed^2.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import njit

__all__ = [
    "advance",
    "advance_measure",
    "clip",
    "euler",
    "integrate",
    "measure",
    "record",
    "rk4_stage",
    "tangent",
]

E, ED, ZDD, U, S, A, VM, TAU, APP, ACC = range(10)
N_WORK = 10
_SMALL_ANGLE = 1e-14  # Pinocchio's threshold in SE(2)'s exp
_TWO_PI = 2.0 * math.pi


@njit
def _integrate_row(lay, q, d, out):
    """Out = q (+) d for one lane, joint by joint (Pinocchio's Lie-group formulas)."""
    nj = lay[0, 0]
    nv = d.shape[0]
    base = 1 + nv
    for j in range(nj):
        kind = lay[base + j, 0]
        iq = lay[base + j, 1]
        iv = lay[base + j, 2]
        if kind == 0:
            out[iq] = q[iq] + d[iv]
        elif kind == 1:
            c = q[iq]
            s = q[iq + 1]
            w = d[iv]
            cw = math.cos(w)
            sw = math.sin(w)
            oc = cw * c - sw * s
            os_ = sw * c + cw * s
            f = (3.0 - (oc * oc + os_ * os_)) / 2.0
            out[iq] = oc * f
            out[iq + 1] = os_ * f
        else:
            x0 = q[iq]
            y0 = q[iq + 1]
            c0 = q[iq + 2]
            s0 = q[iq + 3]
            ux = d[iv]
            uy = d[iv + 1]
            w = d[iv + 2]
            cv = math.cos(w)
            sv = math.sin(w)
            if abs(w) <= _SMALL_ANGLE:
                tx = ux
                ty = uy
            else:
                tx = (-uy - (-uy * cv - ux * sv)) / w
                ty = (ux - (-uy * sv + ux * cv)) / w
            out[iq] = (c0 * tx - s0 * ty) + x0
            out[iq + 1] = (s0 * tx + c0 * ty) + y0
            out[iq + 2] = c0 * cv - s0 * sv
            out[iq + 3] = s0 * cv + c0 * sv


@njit
def integrate(lay, Q, D, out):
    """Out = Q (+) D row by row on the configuration manifold (``pin.integrate``'s formulas)."""
    for n in range(Q.shape[0]):
        _integrate_row(lay, Q[n], D[n], out[n])


@njit
def measure(k, Q, V, Qm, W, IN, inp, R, lay):
    r"""Measured state and tracking errors of every lane at sample k.

    :math:`q_m = q \oplus \delta q_k`, :math:`v_m = v + \delta v_k` (where the lane has noise),
    then :math:`e = z(q_m) - z_{d,k}` (angles wrapped to :math:`[-\pi, \pi)`),
    :math:`\dot e = \dot z(q_m, v_m) - \dot z_{d,k}` (planar base rates rotated to WORLD) and
    :math:`\ddot z_{d,k}`, into ``Qm``, ``W[VM]``, ``W[E]``, ``W[ED]``, ``W[ZDD]``.
    """
    N, nv = V.shape
    nq = Q.shape[1]
    pq = lay[0, 1]
    pv = lay[0, 2]
    for n in range(N):
        r = inp[n, 0]
        if r >= 0:
            _integrate_row(lay, Q[n], IN[r, k], Qm[n])
        else:
            for i in range(nq):
                Qm[n, i] = Q[n, i]
        r = inp[n, 1]
        for i in range(nv):
            W[VM, n, i] = V[n, i] + IN[r, k, i] if r >= 0 else V[n, i]
        for i in range(nv):
            kind = lay[1 + i, 0]
            a = lay[1 + i, 1]
            if kind == 0:
                W[E, n, i] = Qm[n, a] - R[0, k, i]
            else:
                z = math.atan2(Qm[n, lay[1 + i, 2]], Qm[n, a])
                W[E, n, i] = (z - R[0, k, i] + math.pi) % _TWO_PI - math.pi
            W[ED, n, i] = W[VM, n, i] - R[1, k, i]
            W[ZDD, n, i] = R[2, k, i]
        if pq >= 0:
            c = Qm[n, pq + 2]
            s = Qm[n, pq + 3]
            vx = W[VM, n, pv]
            vy = W[VM, n, pv + 1]
            W[ED, n, pv] = (c * vx - s * vy) - R[1, k, pv]
            W[ED, n, pv + 1] = (s * vx + c * vy) - R[1, k, pv + 1]


@njit
def tangent(Qm, W, lay):
    r"""Pinocchio acceleration ``W[A]`` realising coordinate accelerations ``W[U]``.

    On the planar root :math:`\dot v_{xy} = R(\psi)^T \ddot p_{xy} - \omega J v_{xy}`; other
    entries are copied.
    """
    N, nv = W.shape[1], W.shape[2]
    pq = lay[0, 1]
    pv = lay[0, 2]
    for n in range(N):
        for i in range(nv):
            W[A, n, i] = W[U, n, i]
        if pq >= 0:
            c = Qm[n, pq + 2]
            s = Qm[n, pq + 3]
            ax = W[U, n, pv]
            ay = W[U, n, pv + 1]
            w = W[VM, n, pv + 2]
            W[A, n, pv] = c * ax + s * ay + w * W[VM, n, pv + 1]
            W[A, n, pv + 1] = -s * ax + c * ay - w * W[VM, n, pv]


@njit
def clip(k, T, V, W, lim, IN, inp, Th, Sh):
    r"""The applied force ``W[APP]``: tau clipped to the envelope at v (Eq. 23) plus d_k.

    :math:`\bar\tau_i = \max(0, K_{i1} - K_{i2}|v_i|)`, :math:`\tau_{a,i} = \min(\max(\tau_i,
    -\bar\tau_i), \bar\tau_i)` on actuated coordinates (0 on an unactuated root), plus the
    lane's disturbance sample.  ``Th[k, case]`` and ``Sh[k, case]`` record the command and the
    sliding variables.
    """
    N, nv = V.shape
    for n in range(N):
        c = inp[n, 3]
        r = inp[n, 2]
        for i in range(nv):
            t = T[n, i]
            Th[k, c, i] = t
            Sh[k, c, i] = W[S, n, i]
            if lim[2, i] == 0.0:
                t = 0.0
            else:
                b = max(0.0, lim[0, i] - lim[1, i] * abs(V[n, i]))
                t = min(max(t, -b), b)
            if r >= 0:
                t = t + IN[r, k, i]
            W[APP, n, i] = t


@njit
def _record_row(k, n, Q, V, cfg, lim, inp, Qh, Vh, check):
    """Store lane n's state as sample k; with ``check`` flag a runaway (1) in inp[n, 4].

    The histories are time-major, so one step's writes from every lane are adjacent.
    """
    c = inp[n, 3]
    nv = V.shape[1]
    for i in range(Q.shape[1]):
        Qh[k, c, i] = Q[n, i]
    vv = 0.0
    bad = False
    for i in range(nv):
        x = V[n, i]
        Vh[k, c, i] = x
        vv += x * x
        if not abs(x) < lim[3, i]:
            bad = True
    if check:
        for i in range(Q.shape[1]):
            if not math.isfinite(Q[n, i]):
                bad = True
        if bad or not vv < cfg[1]:
            inp[n, 4] = 1
            return 1
    return 0


@njit
def record(k, Q, V, cfg, lim, inp, Qh, Vh, check):
    """Store every lane's state as sample k (runaway check when ``check``); the runaway count."""
    bad = 0
    for n in range(Q.shape[0]):
        bad += _record_row(k, n, Q, V, cfg, lim, inp, Qh, Vh, check)
    return bad


@njit
def advance(k, Q, V, Acc, cfg, lay, lim, inp, Qh, Vh):
    r"""One semi-implicit Euler step to sample k + 1, recorded and checked.

    :math:`v^+ = v + h a`, :math:`q^+ = q \oplus h v^+` (the NEW velocity) in place; sample k + 1
    is checked for a runaway every 16 steps and at the last sample.  Returns the runaway count.
    """
    N, nv = V.shape
    h = cfg[0]
    last = Qh.shape[0] - 1
    check = (k + 1) % 16 == 0 or k + 1 == last
    d = np.empty(nv)
    qn = np.empty(Q.shape[1])
    bad = 0
    for n in range(N):
        for i in range(nv):
            V[n, i] = V[n, i] + h * Acc[n, i]
            d[i] = h * V[n, i]
        _integrate_row(lay, Q[n], d, qn)
        for i in range(Q.shape[1]):
            Q[n, i] = qn[i]
        bad += _record_row(k + 1, n, Q, V, cfg, lim, inp, Qh, Vh, check)
    return bad


@njit
def euler(Q, V, Acc, dt, lay):
    r"""One semi-implicit Euler substep in place.

    :math:`v^+ = v + h a`, :math:`q^+ = q \oplus h v^+`.
    """
    N, nv = V.shape
    d = np.empty(nv)
    qn = np.empty(Q.shape[1])
    for n in range(N):
        for i in range(nv):
            V[n, i] = V[n, i] + dt * Acc[n, i]
            d[i] = dt * V[n, i]
        _integrate_row(lay, Q[n], d, qn)
        for i in range(Q.shape[1]):
            Q[n, i] = qn[i]


@njit
def _dexpinv_row(lay, th, w, out):
    """Dexp^-1: w + [th, w] / 2 + [th, [th, w]] / 12 on the planar block (w elsewhere)."""
    for i in range(w.shape[0]):
        out[i] = w[i]
    pv = lay[0, 2]
    if pv >= 0:
        ux, uy, a = th[pv], th[pv + 1], th[pv + 2]
        wx, wy, b = w[pv], w[pv + 1], w[pv + 2]
        c1x = -a * wy + b * uy
        c1y = a * wx - b * ux
        c2x = -a * c1y
        c2y = a * c1x
        out[pv] = wx + 0.5 * c1x + c2x / 12.0
        out[pv + 1] = wy + 0.5 * c1y + c2y / 12.0


@njit
def rk4_stage(i, h, Q, V, As, Ks, Qs, Vs, lay):
    r"""Stage i (0..3) of one Munthe-Kaas RK4 step (:mod:`smc_mm.integrators`).

    Called once ``As[i]``, the acceleration at stage i, is known.

    Stages 0-2 write the next stage's state ``Qs``, ``Vs`` (:math:`q \oplus \theta_i`, the
    stage velocity) and algebra velocity ``Ks[i + 1]`` (:math:`\mathrm{dexp}^{-1}_{-\theta}`);
    stage 3 moves ``Q``, ``V`` in place by
    :math:`\theta = \tfrac h6 (k_1 + 2k_2 + 2k_3 + k_4)`,
    :math:`v^+ = v + \tfrac h6 (a_1 + 2a_2 + 2a_3 + a_4)`.
    """
    N, nv = V.shape
    th = np.empty(nv)
    vs = np.empty(nv)
    qn = np.empty(Q.shape[1])
    c = 0.5 * h if i < 2 else h
    for n in range(N):
        if i == 0:
            for j in range(nv):
                Ks[0, n, j] = V[n, j]
        if i < 3:
            for j in range(nv):
                th[j] = c * Ks[i, n, j]
                vs[j] = V[n, j] + c * As[i, n, j]
                Vs[n, j] = vs[j]
            _integrate_row(lay, Q[n], th, Qs[n])
            _dexpinv_row(lay, th, vs, Ks[i + 1, n])
        else:
            h6 = h / 6.0
            for j in range(nv):
                th[j] = h6 * (Ks[0, n, j] + 2.0 * Ks[1, n, j] + 2.0 * Ks[2, n, j] + Ks[3, n, j])
                V[n, j] = V[n, j] + h6 * (
                    As[0, n, j] + 2.0 * As[1, n, j] + 2.0 * As[2, n, j] + As[3, n, j]
                )
            _integrate_row(lay, Q[n], th, qn)
            for j in range(Q.shape[1]):
                Q[n, j] = qn[j]


@njit
def advance_measure(k, Q, V, Acc, cfg, lay, lim, inp, Qh, Vh, Qm, W, IN, R):
    """:func:`advance` to sample k + 1, then :func:`measure` at k + 1 (one call instead of two).

    Returns the runaway count of sample k + 1.
    """
    bad = advance(k, Q, V, Acc, cfg, lay, lim, inp, Qh, Vh)
    if k + 1 < Qh.shape[0]:
        measure(k + 1, Q, V, Qm, W, IN, inp, R, lay)
    return bad
