r"""ABA's backward pass over a block of lanes: articulated inertias carried to the parents.

The structure-of-arrays form (:mod:`.lane_block`) of :mod:`.rigid_body`'s
``_spatial_inertia``, ``_aba_backward_1``, ``_aba_backward``, ``_invert`` and
``_inertia_to_parent``, statement by statement and in their order of operations, so each lane's
bits are theirs.  Where a per-lane loop has a run-time length (a joint's nj) the lane loop is
the innermost one, over a row of partial sums, so it stays a vector loop.
"""

from __future__ import annotations

from .._jit import njit
from .lane_block import L, force_to_parent, row
from .rigid_body import INERTIA_WIDTH

__all__ = ["aba_backward", "aba_backward_1", "inertia_to_parent", "spatial_inertia"]

_S0 = 12


@njit
def spatial_inertia(PT, b, out):
    """Out (36 rows) = body b's 6 x 6 spatial inertia, row-major, every lane."""
    nl = out.shape[0] // 36  # the block's lanes
    o = INERTIA_WIDTH * b
    p = PT[o * L : (o + INERTIA_WIDTH) * L]
    for i in range(36 * L):
        out[i] = 0.0
    for j in range(nl):
        m, cx, cy, cz = p[j], p[L + j], p[2 * L + j], p[3 * L + j]
        out[j] = m
        out[7 * L + j] = m
        out[14 * L + j] = m
        mx, my, mz = m * cx, m * cy, m * cz
        out[4 * L + j] = mz
        out[5 * L + j] = -my
        out[9 * L + j] = -mz
        out[11 * L + j] = mx
        out[15 * L + j] = my
        out[16 * L + j] = -mx
        out[19 * L + j] = -mz
        out[20 * L + j] = my
        out[24 * L + j] = mz
        out[26 * L + j] = -mx
        out[30 * L + j] = -my
        out[31 * L + j] = mx
        out[21 * L + j] = p[4 * L + j] + (my * cy + mz * cz)
        out[28 * L + j] = p[5 * L + j] + (mx * cx + mz * cz)
        out[35 * L + j] = p[6 * L + j] + (mx * cx + my * cy)
        e = p[7 * L + j] - mx * cy
        out[22 * L + j] = e
        out[27 * L + j] = e
        e = p[8 * L + j] - mx * cz
        out[23 * L + j] = e
        out[33 * L + j] = e
        e = p[9 * L + j] - my * cz
        out[29 * L + j] = e
        out[34 * L + j] = e


@njit
def aba_backward_1(ji, G, PT, b, arm, TT, work):
    """ABA's pass 2 at a 1-dof body, every lane (rigid_body._aba_backward_1)."""
    nl = L  # the block's lanes
    X = work[b]
    iv = ji[b, 3]
    ax = ji[b, 5]
    tmp = work[ji.shape[0], 24 * L :]
    D = tmp[0:L]
    tau = row(TT, iv)
    alpha = row(PT, arm + iv)
    u = X[93 * L : 94 * L]
    if ax >= 0:
        for r in range(6):
            src = row(X, 30 + 6 * r + ax)
            for j in range(nl):
                X[(66 + 3 * r) * L + j] = src[j]
        Ua = row(X, 66 + 3 * ax)
        pa = row(X, 24 + ax)
        for j in range(nl):
            D[j] = Ua[j]
            u[j] = tau[j] - pa[j]
    else:
        g0, g1, g2 = G[b, _S0], G[b, _S0 + 3], G[b, _S0 + 6]
        g3, g4, g5 = G[b, _S0 + 9], G[b, _S0 + 12], G[b, _S0 + 15]
        for r in range(6):
            o = (30 + 6 * r) * L
            for j in range(nl):
                s = 0.0
                s += X[o + j] * g0
                s += X[o + L + j] * g1
                s += X[o + 2 * L + j] * g2
                s += X[o + 3 * L + j] * g3
                s += X[o + 4 * L + j] * g4
                s += X[o + 5 * L + j] * g5
                X[(66 + 3 * r) * L + j] = s
        for j in range(nl):
            d = 0.0
            uj = tau[j]
            d += g0 * X[66 * L + j]
            uj -= g0 * X[24 * L + j]
            d += g1 * X[69 * L + j]
            uj -= g1 * X[25 * L + j]
            d += g2 * X[72 * L + j]
            uj -= g2 * X[26 * L + j]
            d += g3 * X[75 * L + j]
            uj -= g3 * X[27 * L + j]
            d += g4 * X[78 * L + j]
            uj -= g4 * X[28 * L + j]
            d += g5 * X[81 * L + j]
            uj -= g5 * X[29 * L + j]
            D[j] = d
            u[j] = uj
    for j in range(nl):
        X[84 * L + j] = 1.0 / (D[j] + alpha[j])
    par = ji[b, 1]
    if par < 0:
        return
    pa = tmp[27 * L : 33 * L]
    ud = tmp[L : 2 * L]
    for j in range(nl):
        ud[j] = X[84 * L + j] * X[93 * L + j]
    for j in range(nl):
        di = X[84 * L + j]
        U0, U1, U2 = X[66 * L + j], X[69 * L + j], X[72 * L + j]
        U3, U4, U5 = X[75 * L + j], X[78 * L + j], X[81 * L + j]
        for r in range(6):
            w = X[(66 + 3 * r) * L + j] * di
            o = (30 + 6 * r) * L + j
            X[o] -= w * U0
            X[o + L] -= w * U1
            X[o + 2 * L] -= w * U2
            X[o + 3 * L] -= w * U3
            X[o + 4 * L] -= w * U4
            X[o + 5 * L] -= w * U5
    for j in range(nl):
        c0, c1, c2 = X[18 * L + j], X[19 * L + j], X[20 * L + j]
        c3, c4, c5 = X[21 * L + j], X[22 * L + j], X[23 * L + j]
        for r in range(6):
            o = (30 + 6 * r) * L + j
            s = X[(24 + r) * L + j]
            s += X[o] * c0
            s += X[o + L] * c1
            s += X[o + 2 * L] * c2
            s += X[o + 3 * L] * c3
            s += X[o + 4 * L] * c4
            s += X[o + 5 * L] * c5
            pa[r * L + j] = s + X[(66 + 3 * r) * L + j] * ud[j]
    force_to_parent(X, pa, work[par, 24 * L : 30 * L])
    inertia_to_parent(X, X[30 * L : 66 * L], work[par, 30 * L : 66 * L], tmp[33 * L : 78 * L])


@njit
def _sum_into(out, A, B, n):
    """Out[j] = 0.0 + A_0[j] B_0[j] + ... + A_(n-1)[j] B_(n-1)[j] (rows of A, B), in order."""
    nl = out.shape[0]  # the block's lanes
    for j in range(nl):
        out[j] = 0.0
    for k in range(n):
        a = row(A, k)
        bk = row(B, k)
        for j in range(nl):
            out[j] += a[j] * bk[j]


@njit
def aba_backward(ji, G, PT, b, arm, TT, work):
    """ABA's pass 2 at a body of nj > 1 dofs, every lane (rigid_body._aba_backward)."""
    nl = L  # the block's lanes
    X = work[b]
    iv = ji[b, 3]
    nj = ji[b, 4]
    tmp = work[ji.shape[0], 24 * L :]
    IA = X[30 * L : 66 * L]
    U = X[66 * L : 84 * L]
    Di = X[84 * L : 93 * L]
    u = X[93 * L : 96 * L]
    D = tmp[: 9 * L]
    for r in range(6):
        for c in range(nj):
            g0, g1, g2 = G[b, _S0 + c], G[b, _S0 + 3 + c], G[b, _S0 + 6 + c]
            g3, g4, g5 = G[b, _S0 + 9 + c], G[b, _S0 + 12 + c], G[b, _S0 + 15 + c]
            o = 6 * r * L
            Uc = row(U, 3 * r + c)
            for j in range(nl):
                s = 0.0
                s += IA[o + j] * g0
                s += IA[o + L + j] * g1
                s += IA[o + 2 * L + j] * g2
                s += IA[o + 3 * L + j] * g3
                s += IA[o + 4 * L + j] * g4
                s += IA[o + 5 * L + j] * g5
                Uc[j] = s
    for c1 in range(nj):
        g0, g1, g2 = G[b, _S0 + c1], G[b, _S0 + 3 + c1], G[b, _S0 + 6 + c1]
        g3, g4, g5 = G[b, _S0 + 9 + c1], G[b, _S0 + 12 + c1], G[b, _S0 + 15 + c1]
        for c2 in range(nj):
            Dc = row(D, 3 * c1 + c2)
            U0, U1, U2 = row(U, c2), row(U, 3 + c2), row(U, 6 + c2)
            U3, U4, U5 = row(U, 9 + c2), row(U, 12 + c2), row(U, 15 + c2)
            for j in range(nl):
                s = 0.0
                s += g0 * U0[j]
                s += g1 * U1[j]
                s += g2 * U2[j]
                s += g3 * U3[j]
                s += g4 * U4[j]
                s += g5 * U5[j]
                Dc[j] = s
        alpha = row(PT, arm + iv + c1)
        tau = row(TT, iv + c1)
        Dd = row(D, 4 * c1)
        uc = row(u, c1)
        for j in range(nl):
            Dd[j] += alpha[j]
            s = 0.0
            s += g0 * X[24 * L + j]
            s += g1 * X[25 * L + j]
            s += g2 * X[26 * L + j]
            s += g3 * X[27 * L + j]
            s += g4 * X[28 * L + j]
            s += g5 * X[29 * L + j]
            uc[j] = tau[j] - s
    _invert(D, nj, Di)
    par = ji[b, 1]
    if par < 0:
        return
    UD = tmp[9 * L : 27 * L]  # U D^-1
    col = tmp[45 * L : 48 * L]  # column c of D^-1
    for r in range(6):
        for c in range(nj):
            for k in range(nj):
                dst = row(col, k)
                src = row(Di, 3 * k + c)
                for j in range(nl):
                    dst[j] = src[j]
            _sum_into(row(UD, 3 * r + c), U[3 * r * L : (3 * r + nj) * L], col, nj)
    part = tmp[48 * L : 49 * L]
    for r in range(6):  # I^a = I^A - U D^-1 U^T, in place
        for k in range(6):
            _sum_into(part, UD[3 * r * L : (3 * r + nj) * L], U[3 * k * L : (3 * k + nj) * L], nj)
            a = row(IA, 6 * r + k)
            for j in range(nl):
                a[j] -= part[j]
    pa = tmp[27 * L : 33 * L]
    for r in range(6):  # p^a = p^A + I^a c + U D^-1 u
        o = 6 * r * L
        for j in range(nl):
            s = X[(24 + r) * L + j]
            s += IA[o + j] * X[18 * L + j]
            s += IA[o + L + j] * X[19 * L + j]
            s += IA[o + 2 * L + j] * X[20 * L + j]
            s += IA[o + 3 * L + j] * X[21 * L + j]
            s += IA[o + 4 * L + j] * X[22 * L + j]
            s += IA[o + 5 * L + j] * X[23 * L + j]
            pa[r * L + j] = s
        pr = row(pa, r)
        for c in range(nj):
            a = row(UD, 3 * r + c)
            uc = row(u, c)
            for j in range(nl):
                pr[j] += a[j] * uc[j]
    force_to_parent(X, pa, work[par, 24 * L : 30 * L])
    inertia_to_parent(X, IA, work[par, 30 * L : 66 * L], tmp[33 * L : 78 * L])


@njit
def _invert(D, nj, out):
    """Out = D^-1 of a symmetric positive definite nj x nj block (nj = 2, 3), every lane."""
    nl = L  # the block's lanes
    if nj == 2:
        for j in range(nl):
            d0, d1, d3, d4 = D[j], D[L + j], D[3 * L + j], D[4 * L + j]
            det = d0 * d4 - d1 * d3
            out[j] = d4 / det
            out[4 * L + j] = d0 / det
            out[L + j] = -d1 / det
            out[3 * L + j] = -d3 / det
        return
    for j in range(nl):
        d0, d1, d2 = D[j], D[L + j], D[2 * L + j]
        d3, d4, d5 = D[3 * L + j], D[4 * L + j], D[5 * L + j]
        d6, d7, d8 = D[6 * L + j], D[7 * L + j], D[8 * L + j]
        c00 = d4 * d8 - d5 * d7
        c01 = d5 * d6 - d3 * d8
        c02 = d3 * d7 - d4 * d6
        det = d0 * c00 + d1 * c01 + d2 * c02
        out[j] = c00 / det
        out[3 * L + j] = c01 / det
        out[6 * L + j] = c02 / det
        out[L + j] = (d2 * d7 - d1 * d8) / det
        out[4 * L + j] = (d0 * d8 - d2 * d6) / det
        out[7 * L + j] = (d1 * d6 - d0 * d7) / det
        out[2 * L + j] = (d1 * d5 - d2 * d4) / det
        out[5 * L + j] = (d2 * d3 - d0 * d5) / det
        out[8 * L + j] = (d0 * d4 - d1 * d3) / det


@njit
def inertia_to_parent(X, I6, out, tmp):
    r"""Out += :math:`X^* I X^{-1}` (rigid_body._inertia_to_parent), every lane.

    ``tmp`` (45 rows): A1 0:9, B1 9:18, C1 18:27, T then F 27:36, E = A1 [p] 36:45.
    """
    nl = out.shape[0] // 36  # the block's lanes
    for blk in range(3):
        r0 = 0 if blk < 2 else 3
        c0 = 0 if blk == 0 else 3
        for j in range(nl):
            for i in range(3):  # T = M R^T
                for jj in range(3):
                    s = 0.0
                    for k in range(3):
                        s += I6[(6 * (r0 + i) + c0 + k) * L + j] * X[(3 * jj + k) * L + j]
                    tmp[(27 + 3 * i + jj) * L + j] = s
            for i in range(3):  # R T
                for jj in range(3):
                    s = 0.0
                    for k in range(3):
                        s += X[(3 * i + k) * L + j] * tmp[(27 + 3 * k + jj) * L + j]
                    tmp[(9 * blk + 3 * i + jj) * L + j] = s
    for j in range(nl):
        px, py, pz = X[9 * L + j], X[10 * L + j], X[11 * L + j]
        for i in range(3):  # E = A1 [p]: row i is (row i of A1) x p
            a0, a1, a2 = tmp[3 * i * L + j], tmp[(3 * i + 1) * L + j], tmp[(3 * i + 2) * L + j]
            tmp[(36 + 3 * i) * L + j] = a1 * pz - a2 * py
            tmp[(37 + 3 * i) * L + j] = a2 * px - a0 * pz
            tmp[(38 + 3 * i) * L + j] = a0 * py - a1 * px
        for i in range(3):
            for jj in range(3):
                out[(6 * i + jj) * L + j] += tmp[(3 * i + jj) * L + j]
                bij = tmp[(9 + 3 * i + jj) * L + j] - tmp[(36 + 3 * i + jj) * L + j]
                out[(6 * i + 3 + jj) * L + j] += bij
                out[(6 * (3 + jj) + i) * L + j] += bij
    for j in range(nl):
        px, py, pz = X[9 * L + j], X[10 * L + j], X[11 * L + j]
        for jj in range(3):  # column jj of [p] B1 and of [p] E
            b0, b1, b2 = tmp[(9 + jj) * L + j], tmp[(12 + jj) * L + j], tmp[(15 + jj) * L + j]
            e0, e1, e2 = tmp[(36 + jj) * L + j], tmp[(39 + jj) * L + j], tmp[(42 + jj) * L + j]
            tmp[(27 + jj) * L + j] = py * b2 - pz * b1
            tmp[(30 + jj) * L + j] = pz * b0 - px * b2
            tmp[(33 + jj) * L + j] = px * b1 - py * b0
            out[(21 + jj) * L + j] += tmp[(18 + jj) * L + j] - (py * e2 - pz * e1)
            out[(27 + jj) * L + j] += tmp[(21 + jj) * L + j] - (pz * e0 - px * e2)
            out[(33 + jj) * L + j] += tmp[(24 + jj) * L + j] - (px * e1 - py * e0)
        for i in range(3):  # + F + F^T
            for jj in range(3):
                f = tmp[(27 + 3 * i + jj) * L + j] + tmp[(27 + 3 * jj + i) * L + j]
                out[(6 * (3 + i) + 3 + jj) * L + j] += f
