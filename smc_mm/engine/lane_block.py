r"""Spatial algebra over a block of lanes at once: :mod:`.rigid_body` as structure of arrays.

The per-lane kernels of :mod:`.rigid_body` hold one lane's numbers side by side (a lane's
quantities are a row).  Here a block of :data:`LANES` lanes is held component by component:
every quantity is an array ``[component, lane]`` with the lanes contiguous, and each scalar
statement of the per-lane algorithm becomes a loop over the block's lanes.  Branches on the
joint kind sit outside those loops (every lane of a batch has the same structure), so LLVM
turns each lane loop into vector instructions (AVX2: 4 lanes per instruction).

**The same bits.**  Each lane loop performs, for each lane, exactly the floating-point
operations of the per-lane kernel in the same order (``numba`` compiles without ``fastmath``:
no reassociation, no fused multiply-add; a vector add is the scalar add done 4 times), so a
lane's result here equals :mod:`.rigid_body`'s bit for bit, and does not depend on the block,
its place in it or N (tests/test_lane_block.py checks this on the joint zoo).  The sine and
cosine of joint angles are computed in a scalar pass of their own, so a vector math library
could not change them.

Block arrays are flat: component i of lane j is element ``i * LANES + j`` of a 1-D array (a
compile-time stride, so LLVM sees every access of a loop as one base plus constants and needs
only a few run-time overlap checks between arrays; a 2-D ``[i, j]`` with its run-time row
stride defeated the vectoriser in the larger loops).  ``X`` (12 rows) is a body's placement
(R row-major, p) in its parent's frame, motions and forces have 6 rows, the inputs transposed
nq or nv rows and the parameter rows K.  :data:`LANES` is 32: LLVM's vector loop covers 16
lanes per iteration (4 per instruction, 4 interleaved) and shorter loops run scalar code.
"""

from __future__ import annotations

import numpy as np

from .._jit import njit
from .rigid_body import CONTINUOUS, INERTIA_WIDTH, PRISMATIC, REVOLUTE

__all__ = [
    "LANES",
    "cross_force",
    "cross_motion",
    "force_to_parent",
    "gather",
    "inertia_times",
    "joint_motion",
    "motion_in_child",
    "placements",
    "root_motions",
    "row",
    "scatter",
]

LANES = 32
L = LANES  # the row stride of every block array
_S0 = 12  # first column of S in G (see rigid_body)


@njit
def row(A, i):
    """Row i of a block array: A[i L : (i + 1) L] (a run-time row, taken outside lane loops)."""
    return A[i * L : (i + 1) * L]


@njit
def gather(src, n0, count, out):
    """Out[i L + j] = src[n0 + j, i] for j < count, and src[n0, i] beyond (padding lanes)."""
    for j in range(L):
        n = n0 + j if j < count else n0
        for i in range(src.shape[1]):
            out[i * L + j] = src[n, i]


@njit
def scatter(blk, n0, count, dst):
    """Dst[n0 + j, i] = blk[i L + j] for j < count (the block's real lanes)."""
    for j in range(count):
        for i in range(dst.shape[1]):
            dst[n0 + j, i] = blk[i * L + j]


@njit
def placements(ji, G, QT, work, cs):
    """Work[b, 0:12 L] = R (row-major), p of body b's placement in its parent's frame, every lane.

    ``cs`` (2 L) scratch: cos and sin of a revolute angle, computed in a scalar pass.
    """
    nl = cs.shape[0] // 2  # the block's lanes
    for b in range(ji.shape[0]):
        kind = ji[b, 0]
        iq = ji[b, 2]
        Xb = work[b]
        a00, a01, a02 = G[b, 0], G[b, 1], G[b, 2]
        a10, a11, a12 = G[b, 3], G[b, 4], G[b, 5]
        a20, a21, a22 = G[b, 6], G[b, 7], G[b, 8]
        g0, g1, g2 = G[b, 9], G[b, 10], G[b, 11]
        if kind == REVOLUTE or kind == CONTINUOUS:
            if kind == REVOLUTE:
                q = row(QT, iq)
                C, S = cs[:L], cs[L:]
                for j in range(nl):  # scalar libm calls, never a vector library
                    C[j] = np.cos(q[j])
                for j in range(nl):
                    S[j] = np.sin(q[j])
            else:
                C, S = row(QT, iq), row(QT, iq + 1)
            ux = G[b, _S0 + 9]
            uy = G[b, _S0 + 12]
            uz = G[b, _S0 + 15]
            for j in range(nl):
                c = C[j]
                s = S[j]
                t = 1.0 - c
                j00 = c + t * ux * ux
                j11 = c + t * uy * uy
                j22 = c + t * uz * uz
                j01 = t * ux * uy - s * uz
                j10 = t * ux * uy + s * uz
                j02 = t * ux * uz + s * uy
                j20 = t * ux * uz - s * uy
                j12 = t * uy * uz - s * ux
                j21 = t * uy * uz + s * ux
                _rotate(Xb, j, a00, a01, a02, a10, a11, a12, a20, a21, a22,
                        j00, j01, j02, j10, j11, j12, j20, j21, j22)  # fmt: skip
                Xb[9 * L + j] = g0 + (a00 * 0.0 + a01 * 0.0 + a02 * 0.0)
                Xb[10 * L + j] = g1 + (a10 * 0.0 + a11 * 0.0 + a12 * 0.0)
                Xb[11 * L + j] = g2 + (a20 * 0.0 + a21 * 0.0 + a22 * 0.0)
        elif kind == PRISMATIC:
            e0, e1, e2 = G[b, _S0], G[b, _S0 + 3], G[b, _S0 + 6]
            q = row(QT, iq)
            for j in range(nl):
                x = q[j]
                _rotate(Xb, j, a00, a01, a02, a10, a11, a12, a20, a21, a22,
                        1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)  # fmt: skip
                px = e0 * x
                py = e1 * x
                pz = e2 * x
                Xb[9 * L + j] = g0 + (a00 * px + a01 * py + a02 * pz)
                Xb[10 * L + j] = g1 + (a10 * px + a11 * py + a12 * pz)
                Xb[11 * L + j] = g2 + (a20 * px + a21 * py + a22 * pz)
        else:  # planar: x, y, cos, sin
            qx, qy, qc, qs = row(QT, iq), row(QT, iq + 1), row(QT, iq + 2), row(QT, iq + 3)
            for j in range(nl):
                c = qc[j]
                s = qs[j]
                _rotate(Xb, j, a00, a01, a02, a10, a11, a12, a20, a21, a22,
                        c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)  # fmt: skip
                px = qx[j]
                py = qy[j]
                Xb[9 * L + j] = g0 + (a00 * px + a01 * py + a02 * 0.0)
                Xb[10 * L + j] = g1 + (a10 * px + a11 * py + a12 * 0.0)
                Xb[11 * L + j] = g2 + (a20 * px + a21 * py + a22 * 0.0)


@njit
def root_motions(G, nb, zero, gacc):
    """The world's motions seen by root bodies, every lane: zero velocity and a_0 = -g."""
    for r in range(6):
        g = -G[nb, r]
        for j in range(L):
            zero[r * L + j] = 0.0
            gacc[r * L + j] = g


@njit(inline="always")
def _rotate(Xb, j, a00, a01, a02, a10, a11, a12, a20, a21, a22,
            j00, j01, j02, j10, j11, j12, j20, j21, j22):  # fmt: skip
    """Xb[0:9 L] at lane j = A J (row-major), in rigid_body._placements' order of operations."""
    Xb[j] = a00 * j00 + a01 * j10 + a02 * j20
    Xb[L + j] = a00 * j01 + a01 * j11 + a02 * j21
    Xb[2 * L + j] = a00 * j02 + a01 * j12 + a02 * j22
    Xb[3 * L + j] = a10 * j00 + a11 * j10 + a12 * j20
    Xb[4 * L + j] = a10 * j01 + a11 * j11 + a12 * j21
    Xb[5 * L + j] = a10 * j02 + a11 * j12 + a12 * j22
    Xb[6 * L + j] = a20 * j00 + a21 * j10 + a22 * j20
    Xb[7 * L + j] = a20 * j01 + a21 * j11 + a22 * j21
    Xb[8 * L + j] = a20 * j02 + a21 * j12 + a22 * j22


@njit
def motion_in_child(X, m, out):
    """Out = motion m of the parent frame in the child frame (X = R, p), every lane."""
    nl = out.shape[0] // 6  # the block's lanes
    for j in range(nl):
        wx, wy, wz = m[3 * L + j], m[4 * L + j], m[5 * L + j]
        px, py, pz = X[9 * L + j], X[10 * L + j], X[11 * L + j]
        vx = m[j] - (py * wz - pz * wy)
        vy = m[L + j] - (pz * wx - px * wz)
        vz = m[2 * L + j] - (px * wy - py * wx)
        r00, r01, r02 = X[j], X[L + j], X[2 * L + j]
        r10, r11, r12 = X[3 * L + j], X[4 * L + j], X[5 * L + j]
        r20, r21, r22 = X[6 * L + j], X[7 * L + j], X[8 * L + j]
        out[j] = r00 * vx + r10 * vy + r20 * vz
        out[3 * L + j] = r00 * wx + r10 * wy + r20 * wz
        out[L + j] = r01 * vx + r11 * vy + r21 * vz
        out[4 * L + j] = r01 * wx + r11 * wy + r21 * wz
        out[2 * L + j] = r02 * vx + r12 * vy + r22 * vz
        out[5 * L + j] = r02 * wx + r12 * wy + r22 * wz


@njit
def force_to_parent(X, f, out):
    """Out += force f of the child frame expressed in the parent frame, every lane."""
    nl = out.shape[0] // 6  # the block's lanes
    for j in range(nl):
        f0, f1, f2 = f[j], f[L + j], f[2 * L + j]
        f3, f4, f5 = f[3 * L + j], f[4 * L + j], f[5 * L + j]
        fx = X[j] * f0 + X[L + j] * f1 + X[2 * L + j] * f2
        fy = X[3 * L + j] * f0 + X[4 * L + j] * f1 + X[5 * L + j] * f2
        fz = X[6 * L + j] * f0 + X[7 * L + j] * f1 + X[8 * L + j] * f2
        nx = X[j] * f3 + X[L + j] * f4 + X[2 * L + j] * f5
        ny = X[3 * L + j] * f3 + X[4 * L + j] * f4 + X[5 * L + j] * f5
        nz = X[6 * L + j] * f3 + X[7 * L + j] * f4 + X[8 * L + j] * f5
        px, py, pz = X[9 * L + j], X[10 * L + j], X[11 * L + j]
        out[j] += fx
        out[L + j] += fy
        out[2 * L + j] += fz
        out[3 * L + j] += nx + (py * fz - pz * fy)
        out[4 * L + j] += ny + (pz * fx - px * fz)
        out[5 * L + j] += nz + (px * fy - py * fx)


@njit
def inertia_times(PT, b, m, out):
    """Out = I_b m: f = mass (v - c x w), n = I_c w + c x f, every lane (rows of PT)."""
    nl = out.shape[0] // 6  # the block's lanes
    o = INERTIA_WIDTH * b
    p = PT[o * L : (o + INERTIA_WIDTH) * L]
    for j in range(nl):
        mass, cx, cy, cz = p[j], p[L + j], p[2 * L + j], p[3 * L + j]
        ixx, iyy, izz = p[4 * L + j], p[5 * L + j], p[6 * L + j]
        ixy, ixz, iyz = p[7 * L + j], p[8 * L + j], p[9 * L + j]
        wx, wy, wz = m[3 * L + j], m[4 * L + j], m[5 * L + j]
        fx = mass * (m[j] - (cy * wz - cz * wy))
        fy = mass * (m[L + j] - (cz * wx - cx * wz))
        fz = mass * (m[2 * L + j] - (cx * wy - cy * wx))
        out[j] = fx
        out[L + j] = fy
        out[2 * L + j] = fz
        out[3 * L + j] = (ixx * wx + ixy * wy + ixz * wz) + (cy * fz - cz * fy)
        out[4 * L + j] = (ixy * wx + iyy * wy + iyz * wz) + (cz * fx - cx * fz)
        out[5 * L + j] = (ixz * wx + iyz * wy + izz * wz) + (cx * fy - cy * fx)


@njit
def cross_force(v, f, out):
    """Out += v x* f: (w x f, w x n + v x f), every lane."""
    nl = out.shape[0] // 6  # the block's lanes
    for j in range(nl):
        wx, wy, wz = v[3 * L + j], v[4 * L + j], v[5 * L + j]
        f0, f1, f2 = f[j], f[L + j], f[2 * L + j]
        f3, f4, f5 = f[3 * L + j], f[4 * L + j], f[5 * L + j]
        v0, v1, v2 = v[j], v[L + j], v[2 * L + j]
        out[j] += wy * f2 - wz * f1
        out[L + j] += wz * f0 - wx * f2
        out[2 * L + j] += wx * f1 - wy * f0
        out[3 * L + j] += (wy * f5 - wz * f4) + (v1 * f2 - v2 * f1)
        out[4 * L + j] += (wz * f3 - wx * f5) + (v2 * f0 - v0 * f2)
        out[5 * L + j] += (wx * f4 - wy * f3) + (v0 * f1 - v1 * f0)


@njit
def cross_motion(v, m, out):
    """Out += v x m: (w x mv + v x mw, w x mw), every lane."""
    nl = out.shape[0] // 6  # the block's lanes
    for j in range(nl):
        wx, wy, wz = v[3 * L + j], v[4 * L + j], v[5 * L + j]
        m0, m1, m2 = m[j], m[L + j], m[2 * L + j]
        m3, m4, m5 = m[3 * L + j], m[4 * L + j], m[5 * L + j]
        v0, v1, v2 = v[j], v[L + j], v[2 * L + j]
        out[j] += (wy * m2 - wz * m1) + (v1 * m5 - v2 * m4)
        out[L + j] += (wz * m0 - wx * m2) + (v2 * m3 - v0 * m5)
        out[2 * L + j] += (wx * m1 - wy * m0) + (v0 * m4 - v1 * m3)
        out[3 * L + j] += wy * m5 - wz * m4
        out[4 * L + j] += wz * m3 - wx * m5
        out[5 * L + j] += wx * m4 - wy * m3


@njit
def joint_motion(G, b, nj, XT, iv, out):
    """Out = S_b XT[iv : iv + nj] (a joint velocity or acceleration), every lane."""
    nl = out.shape[0] // 6  # the block's lanes
    for r in range(6):
        o = row(out, r)
        for j in range(nl):
            o[j] = 0.0
        for c in range(nj):
            g = G[b, _S0 + 3 * r + c]
            x = row(XT, iv + c)
            for j in range(nl):
                o[j] += g * x[j]
