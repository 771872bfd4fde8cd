r"""RNEA over a block of lanes (structure of arrays, vectorised over lanes).

:func:`rnea_block` is :func:`~.rigid_body.rnea_lane` for :data:`~.lane_block.LANES` lanes at
once, statement by statement (see :mod:`.lane_block`): forward
:math:`v_b = X_b v_\lambda + S\dot q`, :math:`a_b = X_b a_\lambda + S\ddot q + v_b \times
S\dot q` (:math:`a_0 = -g`), :math:`f_b = I_b a_b + v_b \times^* I_b v_b`; backward
:math:`\tau_b = S^T f_b + \alpha\ddot q`, :math:`f_\lambda \mathrel{+}= X_b^* f_b`.  Each
lane's bits are :func:`~.rigid_body.rnea_lane`'s.
"""

from __future__ import annotations

import numpy as np

from .._jit import njit
from .lane_block import (
    LANES,
    L,
    cross_force,
    cross_motion,
    force_to_parent,
    inertia_times,
    joint_motion,
    motion_in_child,
    placements,
    root_motions,
    row,
)
from .rigid_body import INERTIA_WIDTH

__all__ = ["RNEA_ROWS", "rnea_block", "rnea_scratch"]

RNEA_ROWS = 30  # per body: X 0:12, v 12:18, a 18:24, f 24:30 (rows of LANES)


def rnea_scratch(nb: int) -> np.ndarray:
    """The scratch of :func:`rnea_block` for nb bodies: (nb + 1, RNEA_ROWS * LANES)."""
    return np.zeros((nb + 1, RNEA_ROWS * LANES))


@njit
def rnea_block(ji, G, PT, QT, VT, AT, TT, work):
    """TT[i L + j] = (M(q_j) a_j + h(q_j, v_j))_i for the block's lanes j (see module docs).

    ``work`` (nb + 1, RNEA_ROWS L) scratch; its last body row holds the root's zero
    velocity, -g and two joint motions.
    """
    nl = L  # the block's lanes
    nb = ji.shape[0]
    t = work[nb]
    zero = t[0 : 6 * L]
    gacc = t[6 * L : 12 * L]
    vj = t[12 * L : 18 * L]
    aj = t[18 * L : 24 * L]
    placements(ji, G, QT, work, t[24 * L : 26 * L])
    root_motions(G, nb, zero, gacc)
    for b in range(nb):
        iv = ji[b, 3]
        nj = ji[b, 4]
        par = ji[b, 1]
        Xb = work[b]
        vel = Xb[12 * L : 18 * L]
        acc = Xb[18 * L : 24 * L]
        frc = Xb[24 * L : 30 * L]
        joint_motion(G, b, nj, VT, iv, vj)
        joint_motion(G, b, nj, AT, iv, aj)
        motion_in_child(Xb, zero if par < 0 else work[par, 12 * L : 18 * L], vel)
        motion_in_child(Xb, gacc if par < 0 else work[par, 18 * L : 24 * L], acc)
        for i in range(6 * L):
            vel[i] += vj[i]
            acc[i] += aj[i]
        cross_motion(vel, vj, acc)
        inertia_times(PT, b, acc, frc)
        inertia_times(PT, b, vel, aj)
        cross_force(vel, aj, frc)
    arm = INERTIA_WIDTH * nb
    for b in range(nb - 1, -1, -1):
        iv = ji[b, 3]
        frc = work[b, 24 * L : 30 * L]
        for c in range(ji[b, 4]):
            out = row(TT, iv + c)
            alpha = row(PT, arm + iv + c)
            a = row(AT, iv + c)
            g0, g1, g2 = G[b, 12 + c], G[b, 15 + c], G[b, 18 + c]
            g3, g4, g5 = G[b, 21 + c], G[b, 24 + c], G[b, 27 + c]
            for j in range(nl):
                s = 0.0
                s += g0 * frc[j]
                s += g1 * frc[L + j]
                s += g2 * frc[2 * L + j]
                s += g3 * frc[3 * L + j]
                s += g4 * frc[4 * L + j]
                s += g5 * frc[5 * L + j]
                out[j] = s + alpha[j] * a[j]
        par = ji[b, 1]
        if par >= 0:
            force_to_parent(work[b], frc, work[par, 24 * L : 30 * L])
