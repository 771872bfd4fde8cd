r"""ABA's backward pass over a block of lanes: articulated inertias carried to the parents.

The structure-of-arrays form (:mod:`.lane_block`) of :mod:`.rigid_body`'s
``_spatial_inertia``, ``_aba_backward_1``, ``_aba_backward``, ``_invert`` and
``_inertia_to_parent``, statement by statement and in their order of operations, so each lane's
bits are theirs.  Where a per-lane loop has a run-time length (a joint's nj) the lane loop is
the innermost one, over a row of partial sums, so it stays a vector loop.
"""

from __future__ import annotations

from .._jit import njit
from .lane_block import force_to_parent
from .rigid_body import INERTIA_WIDTH

__all__ = ["aba_backward", "aba_backward_1", "inertia_to_parent", "spatial_inertia"]

_S0 = 12


@njit
def spatial_inertia(PT, b, out):
    """Out (36, L) = body b's 6 x 6 spatial inertia, row-major, every lane."""
    nl = out.shape[1]  # the block's lanes
    o = INERTIA_WIDTH * b
    for j in range(nl):
        m, cx, cy, cz = PT[o, j], PT[o + 1, j], PT[o + 2, j], PT[o + 3, j]
        for i in range(36):
            out[i, j] = 0.0
        out[0, j] = m
        out[7, j] = m
        out[14, j] = m
        mx, my, mz = m * cx, m * cy, m * cz
        out[4, j] = mz
        out[5, j] = -my
        out[9, j] = -mz
        out[11, j] = mx
        out[15, j] = my
        out[16, j] = -mx
        out[19, j] = -mz
        out[20, j] = my
        out[24, j] = mz
        out[26, j] = -mx
        out[30, j] = -my
        out[31, j] = mx
        out[21, j] = PT[o + 4, j] + (my * cy + mz * cz)
        out[28, j] = PT[o + 5, j] + (mx * cx + mz * cz)
        out[35, j] = PT[o + 6, j] + (mx * cx + my * cy)
        e = PT[o + 7, j] - mx * cy
        out[22, j] = e
        out[27, j] = e
        e = PT[o + 8, j] - mx * cz
        out[23, j] = e
        out[33, j] = e
        e = PT[o + 9, j] - my * cz
        out[29, j] = e
        out[34, j] = e


@njit
def aba_backward_1(ji, G, PT, b, arm, TT, work):
    """ABA's pass 2 at a 1-dof body, every lane (rigid_body._aba_backward_1)."""
    nl = TT.shape[1]  # the block's lanes
    X = work[b]
    iv = ji[b, 3]
    ax = ji[b, 5]
    tmp = work[ji.shape[0], 24:]
    D = tmp[0]
    tau = TT[iv]
    alpha = PT[arm + iv]
    if ax >= 0:
        for r in range(6):
            for j in range(nl):
                X[66 + 3 * r, j] = X[30 + 6 * r + ax, j]
        for j in range(nl):
            D[j] = X[66 + 3 * ax, j]
            X[93, j] = tau[j] - X[24 + ax, j]
    else:
        g = G[b, _S0 : _S0 + 18 : 3]
        for r in range(6):
            for j in range(nl):
                s = 0.0
                for k in range(6):
                    s += X[30 + 6 * r + k, j] * g[k]
                X[66 + 3 * r, j] = s
        for j in range(nl):
            d = 0.0
            u = tau[j]
            for r in range(6):
                d += g[r] * X[66 + 3 * r, j]
                u -= g[r] * X[24 + r, j]
            D[j] = d
            X[93, j] = u
    for j in range(nl):
        X[84, j] = 1.0 / (D[j] + alpha[j])
    par = ji[b, 1]
    if par < 0:
        return
    pa = tmp[27:33]
    ud = tmp[1]
    for j in range(nl):
        ud[j] = X[84, j] * X[93, j]
    for r in range(6):
        for j in range(nl):
            w = X[66 + 3 * r, j] * X[84, j]
            for k in range(6):
                X[30 + 6 * r + k, j] -= w * X[66 + 3 * k, j]
    for r in range(6):
        for j in range(nl):
            s = X[24 + r, j]
            for k in range(6):
                s += X[30 + 6 * r + k, j] * X[18 + k, j]
            pa[r, j] = s + X[66 + 3 * r, j] * ud[j]
    force_to_parent(X, pa, work[par, 24:30])
    inertia_to_parent(X, X[30:66], work[par, 30:66], tmp[33:78])


@njit
def _sum_into(out, A, B, n):
    """Out[j] = 0.0 + A[0, j] B[0, j] + ... + A[n - 1, j] B[n - 1, j], in that order."""
    nl = out.shape[0]  # the block's lanes
    for j in range(nl):
        out[j] = 0.0
    for k in range(n):
        a = A[k]
        bk = B[k]
        for j in range(nl):
            out[j] += a[j] * bk[j]


@njit
def aba_backward(ji, G, PT, b, arm, TT, work):
    """ABA's pass 2 at a body of nj > 1 dofs, every lane (rigid_body._aba_backward)."""
    nl = TT.shape[1]  # the block's lanes
    X = work[b]
    iv = ji[b, 3]
    nj = ji[b, 4]
    tmp = work[ji.shape[0], 24:]
    IA = X[30:66]
    U = X[66:84]
    Di = X[84:93]
    u = X[93:96]
    D = tmp[:9]
    for r in range(6):
        for c in range(nj):
            g = G[b, _S0 + c : _S0 + 18 : 3]
            for j in range(nl):
                s = 0.0
                for k in range(6):
                    s += IA[6 * r + k, j] * g[k]
                U[3 * r + c, j] = s
    for c1 in range(nj):
        g = G[b, _S0 + c1 : _S0 + 18 : 3]
        for c2 in range(nj):
            for j in range(nl):
                s = 0.0
                for r in range(6):
                    s += g[r] * U[3 * r + c2, j]
                D[3 * c1 + c2, j] = s
        alpha = PT[arm + iv + c1]
        tau = TT[iv + c1]
        for j in range(nl):
            D[4 * c1, j] += alpha[j]
            s = 0.0
            for r in range(6):
                s += g[r] * X[24 + r, j]
            u[c1, j] = tau[j] - s
    _invert(D, nj, Di)
    par = ji[b, 1]
    if par < 0:
        return
    UD = tmp[9:27]  # U D^-1
    col = tmp[45:48]  # column c of D^-1, then row k of U
    for r in range(6):
        for c in range(nj):
            for k in range(nj):
                col[k] = Di[3 * k + c]
            _sum_into(UD[3 * r + c], U[3 * r : 3 * r + nj], col[:nj], nj)
    part = tmp[48]
    for r in range(6):  # I^a = I^A - U D^-1 U^T, in place
        for k in range(6):
            _sum_into(part, UD[3 * r : 3 * r + nj], U[3 * k : 3 * k + nj], nj)
            row = IA[6 * r + k]
            for j in range(nl):
                row[j] -= part[j]
    pa = tmp[27:33]
    for r in range(6):  # p^a = p^A + I^a c + U D^-1 u
        row = pa[r]
        for j in range(nl):
            s = X[24 + r, j]
            for k in range(6):
                s += IA[6 * r + k, j] * X[18 + k, j]
            row[j] = s
        for c in range(nj):
            a = UD[3 * r + c]
            uc = u[c]
            for j in range(nl):
                row[j] += a[j] * uc[j]
    force_to_parent(X, pa, work[par, 24:30])
    inertia_to_parent(X, IA, work[par, 30:66], tmp[33:78])


@njit
def _invert(D, nj, out):
    """Out = D^-1 of a symmetric positive definite nj x nj block (nj = 2, 3), every lane."""
    nl = out.shape[1]  # the block's lanes
    if nj == 2:
        for j in range(nl):
            d0, d1, d3, d4 = D[0, j], D[1, j], D[3, j], D[4, j]
            det = d0 * d4 - d1 * d3
            out[0, j] = d4 / det
            out[4, j] = d0 / det
            out[1, j] = -d1 / det
            out[3, j] = -d3 / det
        return
    for j in range(nl):
        d0, d1, d2 = D[0, j], D[1, j], D[2, j]
        d3, d4, d5 = D[3, j], D[4, j], D[5, j]
        d6, d7, d8 = D[6, j], D[7, j], D[8, j]
        c00 = d4 * d8 - d5 * d7
        c01 = d5 * d6 - d3 * d8
        c02 = d3 * d7 - d4 * d6
        det = d0 * c00 + d1 * c01 + d2 * c02
        out[0, j] = c00 / det
        out[3, j] = c01 / det
        out[6, j] = c02 / det
        out[1, j] = (d2 * d7 - d1 * d8) / det
        out[4, j] = (d0 * d8 - d2 * d6) / det
        out[7, j] = (d1 * d6 - d0 * d7) / det
        out[2, j] = (d1 * d5 - d2 * d4) / det
        out[5, j] = (d2 * d3 - d0 * d5) / det
        out[8, j] = (d0 * d4 - d1 * d3) / det


@njit
def inertia_to_parent(X, I6, out, tmp):
    r"""Out += :math:`X^* I X^{-1}` (rigid_body._inertia_to_parent), every lane.

    ``tmp`` (45, L): A1 0:9, B1 9:18, C1 18:27, T then F 27:36, E = A1 [p] 36:45.
    """
    nl = out.shape[1]  # the block's lanes
    for blk in range(3):
        r0 = 0 if blk < 2 else 3
        c0 = 0 if blk == 0 else 3
        for j in range(nl):
            for i in range(3):  # T = M R^T
                for jj in range(3):
                    s = 0.0
                    for k in range(3):
                        s += I6[6 * (r0 + i) + c0 + k, j] * X[3 * jj + k, j]
                    tmp[27 + 3 * i + jj, j] = s
            for i in range(3):  # R T
                for jj in range(3):
                    s = 0.0
                    for k in range(3):
                        s += X[3 * i + k, j] * tmp[27 + 3 * k + jj, j]
                    tmp[9 * blk + 3 * i + jj, j] = s
    for j in range(nl):
        px, py, pz = X[9, j], X[10, j], X[11, j]
        for i in range(3):  # E = A1 [p]: row i is (row i of A1) x p
            a0, a1, a2 = tmp[3 * i, j], tmp[3 * i + 1, j], tmp[3 * i + 2, j]
            tmp[36 + 3 * i, j] = a1 * pz - a2 * py
            tmp[36 + 3 * i + 1, j] = a2 * px - a0 * pz
            tmp[36 + 3 * i + 2, j] = a0 * py - a1 * px
        for i in range(3):
            for jj in range(3):
                out[6 * i + jj, j] += tmp[3 * i + jj, j]
                bij = tmp[9 + 3 * i + jj, j] - tmp[36 + 3 * i + jj, j]
                out[6 * i + 3 + jj, j] += bij
                out[6 * (3 + jj) + i, j] += bij
    for j in range(nl):
        px, py, pz = X[9, j], X[10, j], X[11, j]
        for jj in range(3):  # column jj of [p] B1 and of [p] E
            b0, b1, b2 = tmp[9 + jj, j], tmp[12 + jj, j], tmp[15 + jj, j]
            e0, e1, e2 = tmp[36 + jj, j], tmp[39 + jj, j], tmp[42 + jj, j]
            tmp[27 + jj, j] = py * b2 - pz * b1
            tmp[30 + jj, j] = pz * b0 - px * b2
            tmp[33 + jj, j] = px * b1 - py * b0
            out[21 + jj, j] += tmp[18 + jj, j] - (py * e2 - pz * e1)
            out[27 + jj, j] += tmp[21 + jj, j] - (pz * e0 - px * e2)
            out[33 + jj, j] += tmp[24 + jj, j] - (px * e1 - py * e0)
        for i in range(3):  # + F + F^T
            for jj in range(3):
                out[6 * (3 + i) + 3 + jj, j] += tmp[27 + 3 * i + jj, j] + tmp[27 + 3 * jj + i, j]
