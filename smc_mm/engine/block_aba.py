r"""ABA over a block of lanes (structure of arrays, vectorised over lanes).

:func:`aba_block` is :func:`~.rigid_body.aba_lane` for :data:`~.lane_block.LANES` lanes at
once, statement by statement (see :mod:`.lane_block`): pass 1 :math:`v_b`, :math:`c_b = v_b
\times S\dot q`, :math:`I^A_b = I_b`, :math:`p^A_b = v_b \times^* I_b v_b`; pass 2 (leaves to
root) :math:`U = I^A S`, :math:`D = S^T U + \alpha`, :math:`u = \tau - S^T p^A`, the parent
gets :math:`X^*(I^A - UD^{-1}U^T)X^{-1}` and :math:`X^*(p^A + I^a c + U D^{-1} u)`; pass 3
:math:`a_b = X_b a_\lambda + c_b` (:math:`a_0 = -g`), :math:`\ddot q = D^{-1}(u - U^T a_b)`,
:math:`a_b \mathrel{+}= S\ddot q`.  Each lane's bits are :func:`~.rigid_body.aba_lane`'s.

Scratch ``work`` (nb + 1, WORK_WIDTH LANES): rows (of LANES) as :mod:`.rigid_body`'s columns
(X 0:12, v then a 12:18, c 18:24, p^A 24:30, I^A 30:66, U 66:84, D^-1 84:93, u 93:96); body row nb
holds S q-dot 0:6, cos and sin 6:8, the zero motion 12:18, -g 18:24 and temporaries from 24.
"""

from __future__ import annotations

import numpy as np

from .._jit import njit
from .block_inertia import aba_backward, aba_backward_1, spatial_inertia
from .lane_block import (
    LANES,
    L,
    cross_force,
    cross_motion,
    inertia_times,
    joint_motion,
    motion_in_child,
    placements,
    root_motions,
    row,
)
from .rigid_body import INERTIA_WIDTH, WORK_WIDTH

__all__ = ["aba_block", "aba_scratch"]

_S0 = 12


def aba_scratch(nb: int) -> np.ndarray:
    """The scratch of :func:`aba_block` for nb bodies: (nb + 1, WORK_WIDTH * LANES)."""
    return np.zeros((nb + 1, WORK_WIDTH * LANES))


@njit
def aba_block(ji, G, PT, QT, VT, TT, DT, work):
    """DT[i L + j] = (M(q_j)^-1 (tau_j - h(q_j, v_j)))_i, the block's lanes j (module docs)."""
    nb = ji.shape[0]
    t = work[nb]
    vj = t[0 : 6 * L]
    zero = t[12 * L : 18 * L]
    gacc = t[18 * L : 24 * L]
    placements(ji, G, QT, work, t[6 * L : 8 * L])
    root_motions(G, nb, zero, gacc)
    for b in range(nb):
        Xb = work[b]
        par = ji[b, 1]
        vel = Xb[12 * L : 18 * L]
        cb = Xb[18 * L : 24 * L]
        pA = Xb[24 * L : 30 * L]
        joint_motion(G, b, ji[b, 4], VT, ji[b, 3], vj)
        motion_in_child(Xb, zero if par < 0 else work[par, 12 * L : 18 * L], vel)
        for i in range(6 * L):
            vel[i] += vj[i]
            cb[i] = 0.0
        cross_motion(vel, vj, cb)
        spatial_inertia(PT, b, Xb[30 * L : 66 * L])
        inertia_times(PT, b, vel, vj)
        for i in range(6 * L):
            pA[i] = 0.0
        cross_force(vel, vj, pA)
    arm = INERTIA_WIDTH * nb
    for b in range(nb - 1, -1, -1):
        if ji[b, 4] == 1:
            aba_backward_1(ji, G, PT, b, arm, TT, work)
        else:
            aba_backward(ji, G, PT, b, arm, TT, work)
    for b in range(nb):
        _forward(ji, G, b, DT, work)


@njit
def _forward(ji, G, b, DT, work):
    """ABA's pass 3 at body b: its acceleration and its joints' ddq, every lane."""
    nl = L  # the block's lanes
    nb = ji.shape[0]
    Xb = work[b]
    par = ji[b, 1]
    iv = ji[b, 3]
    nj = ji[b, 4]
    ax = ji[b, 5]
    acc = Xb[12 * L : 18 * L]  # the velocity is no longer needed
    motion_in_child(Xb, work[nb, 18 * L : 24 * L] if par < 0 else work[par, 12 * L : 18 * L], acc)
    cb = Xb[18 * L : 24 * L]
    for i in range(6 * L):
        acc[i] += cb[i]
    if nj == 1:
        out = row(DT, iv)
        x = work[nb, 24 * L : 25 * L]
        for j in range(nl):
            s = Xb[93 * L + j]
            s -= Xb[66 * L + j] * acc[j]
            s -= Xb[69 * L + j] * acc[L + j]
            s -= Xb[72 * L + j] * acc[2 * L + j]
            s -= Xb[75 * L + j] * acc[3 * L + j]
            s -= Xb[78 * L + j] * acc[4 * L + j]
            s -= Xb[81 * L + j] * acc[5 * L + j]
            xj = Xb[84 * L + j] * s
            out[j] = xj
            x[j] = xj
        if ax >= 0:
            a = row(acc, ax)
            for j in range(nl):
                a[j] += x[j]
        else:
            for r in range(6):
                g = G[b, _S0 + 3 * r]
                for j in range(nl):
                    acc[r * L + j] += g * x[j]
        return
    w = work[nb, 24 * L : 27 * L]
    for c in range(nj):
        u = row(Xb, 93 + c)
        U0, U1, U2 = row(Xb, 66 + c), row(Xb, 69 + c), row(Xb, 72 + c)
        U3, U4, U5 = row(Xb, 75 + c), row(Xb, 78 + c), row(Xb, 81 + c)
        wc = row(w, c)
        for j in range(nl):
            s = u[j]
            s -= U0[j] * acc[j]
            s -= U1[j] * acc[L + j]
            s -= U2[j] * acc[2 * L + j]
            s -= U3[j] * acc[3 * L + j]
            s -= U4[j] * acc[4 * L + j]
            s -= U5[j] * acc[5 * L + j]
            wc[j] = s
    for c in range(nj):
        out = row(DT, iv + c)
        for j in range(nl):
            out[j] = 0.0
        for k in range(nj):
            d = row(Xb, 84 + 3 * c + k)
            wk = row(w, k)
            for j in range(nl):
                out[j] += d[j] * wk[j]
    s = work[nb, 27 * L : 28 * L]
    for r in range(6):
        for j in range(nl):
            s[j] = 0.0
        for c in range(nj):
            g = G[b, _S0 + 3 * r + c]
            x = row(DT, iv + c)
            for j in range(nl):
                s[j] += g * x[j]
        a = row(acc, r)
        for j in range(nl):
            a[j] += s[j]
