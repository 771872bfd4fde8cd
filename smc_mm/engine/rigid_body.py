r"""Featherstone's RNEA, ABA and CRBA as compiled kernels over the lanes of a batch.

The same algorithms as Pinocchio's ``rnea``, ``aba`` and ``crba`` (Featherstone, *Rigid Body
Dynamics Algorithms*, 2008, ch. 5-7), in body (LOCAL) frames, for the joints smc_mm's robots
use, without a Python-binding call per lane: one compiled call steps every lane, each with its
own body inertias and armature (a mass-scale or payload variant is a row of parameters, not a
separate call), and a lane's operations depend on its own row only, so its bits do not depend
on N or on the lanes beside it.

**Conventions** (Pinocchio's).  A spatial motion is :math:`(v, \omega)` (linear first), a force
:math:`(f, n)`.  Body :math:`b` is the child frame of joint :math:`b`; its placement in its
parent's frame is :math:`{}^{\lambda}M_b = M_{\mathrm{place}}\,M_J(q) = (R, p)`, motions go to
the child by :math:`\omega_b = R^T\omega_\lambda`, :math:`v_b = R^T(v_\lambda - p\times
\omega_\lambda)` and forces to the parent by :math:`f_\lambda = R f_b`, :math:`n_\lambda =
R n_b + p \times f_\lambda`.  A joint's motion subspace :math:`S` (6 x nj, constant in the child
frame for every supported joint, so its bias :math:`c_J = 0`) gives :math:`v_J = S\dot q_J`.
Gravity enters as the root's acceleration :math:`a_0 = -g` (``model.gravity``).  A body's
inertia is its mass m [kg], its centre of mass c [m] and its rotational inertia about c
:math:`I_c` [kg m^2]: :math:`f = m(v - c\times\omega)`, :math:`n = I_c\omega + c\times f`.
Rotor armature :math:`\alpha` adds :math:`\alpha\,\ddot q` to RNEA's torque and to the diagonal
of M (and to ABA's :math:`D = S^T I^A S`), as in Pinocchio.

Packed arrays (:func:`extract`, :func:`lane_row`):

- ``ji`` (int64, (nb, 6)): per body ``[kind, parent, iq, iv, nj, axis]``; kind :data:`REVOLUTE`
  (angle q), :data:`CONTINUOUS` (:math:`(\cos, \sin)` in q), :data:`PRISMATIC` or
  :data:`PLANAR` (x, y, cos, sin); parent -1 for the world; axis the one nonzero entry of a
  1-dof joint's S when S is a unit coordinate vector (RX, PY, ...: its columns are read, not
  multiplied), else -1.
- ``G`` (float64, (nb + 1, 30)): per body the joint placement's R (row-major) and p, then S
  (6 x 3, row-major, unused columns 0); row nb holds the gravity (linear, angular) in 0..5.
- ``P`` (float64, (N, K)): per lane :data:`INERTIA_WIDTH` numbers per body (m, c, then
  :math:`I_c` as xx, yy, zz, xy, xz, yz), then nv armatures; the engine appends its own
  columns after these (:mod:`smc_mm.engine.compiled_dynamics`).
"""

from __future__ import annotations

import numpy as np

from .._jit import njit

__all__ = [
    "CONTINUOUS",
    "INERTIA_WIDTH",
    "PLANAR",
    "PRISMATIC",
    "REVOLUTE",
    "aba_lane",
    "crba_lane",
    "extract",
    "lane_row",
    "rnea_lane",
    "scratch",
    "unsupported",
]

REVOLUTE, CONTINUOUS, PRISMATIC, PLANAR = range(4)
INERTIA_WIDTH = 10
_KINDS = {
    "JointModelRX": REVOLUTE,
    "JointModelRY": REVOLUTE,
    "JointModelRZ": REVOLUTE,
    "JointModelRevoluteUnaligned": REVOLUTE,
    "JointModelRUBX": CONTINUOUS,
    "JointModelRUBY": CONTINUOUS,
    "JointModelRUBZ": CONTINUOUS,
    "JointModelRevoluteUnboundedUnaligned": CONTINUOUS,
    "JointModelPX": PRISMATIC,
    "JointModelPY": PRISMATIC,
    "JointModelPZ": PRISMATIC,
    "JointModelPrismaticUnaligned": PRISMATIC,
    "JointModelPlanar": PLANAR,
}
_S0 = 12  # first column of S in G
# Scratch ``work`` (nb + 1, WORK_WIDTH): per body X (R, p) 0:12, v 12:18, a or c 18:24, f or
# p^A 24:30, I^A 30:66, U 66:84, D^-1 84:93, u 93:96; row nb holds temporaries (80 from column 24).
WORK_WIDTH = 104
_VJ, _AJ, _ZERO, _GACC, _TMP = 0, 6, 12, 18, 24


def unsupported(model) -> str | None:
    """Why these kernels cannot run a Pinocchio model (a joint kind, mimic joints), or None."""
    if model.nvExtended != model.nv or len(model.mimicking_joints):
        return "mimic joints"
    for jid in range(1, model.njoints):
        name = model.joints[jid].shortname()
        if name not in _KINDS:
            return f"joint {model.names[jid]!r} of type {name}"
    return None


def extract(model) -> tuple[np.ndarray, np.ndarray]:
    """(ji, G) of a supported Pinocchio model (see module docs): its structure, no inertias."""
    why = unsupported(model)
    if why is not None:
        raise ValueError(f"the compiled dynamics cannot run this model: {why}")
    nb = model.njoints - 1
    ji = np.zeros((nb, 6), dtype=np.int64)
    G = np.zeros((nb + 1, 30))
    for b in range(nb):
        joint = model.joints[b + 1]
        kind = _KINDS[joint.shortname()]
        nj = joint.nv
        ji[b, :5] = (kind, model.parents[b + 1] - 1, joint.idx_q, joint.idx_v, nj)
        place = model.jointPlacements[b + 1]
        G[b, :9] = np.asarray(place.rotation).reshape(9)
        G[b, 9:12] = place.translation
        data = joint.createData()
        joint.calc(data, pin_neutral(joint))
        S = np.zeros((6, 3))
        S[:, :nj] = np.asarray(data.S).reshape(6, nj)
        G[b, _S0:] = S.reshape(18)
        unit = nj == 1 and np.count_nonzero(S[:, 0]) == 1 and S[:, 0].max() == 1.0
        ji[b, 5] = int(np.argmax(S[:, 0])) if unit else -1
    G[nb, :3] = model.gravity.linear
    G[nb, 3:6] = model.gravity.angular
    return ji, G


def pin_neutral(joint) -> np.ndarray:
    """A joint's neutral configuration (its motion subspace is the same at every q)."""
    q = np.zeros(joint.nq)
    if joint.nq == 2:
        q[0] = 1.0
    elif joint.nq == 4:
        q[2] = 1.0
    return q


def lane_row(model) -> np.ndarray:
    """A model's per-lane parameters: each body's inertia, then the armature (see module docs)."""
    nb = model.njoints - 1
    row = np.empty(INERTIA_WIDTH * nb + model.nv)
    for b in range(nb):
        inertia = model.inertias[b + 1]
        Ic = np.asarray(inertia.inertia)
        row[INERTIA_WIDTH * b : INERTIA_WIDTH * (b + 1)] = (
            inertia.mass, *inertia.lever, Ic[0, 0], Ic[1, 1], Ic[2, 2], Ic[0, 1], Ic[0, 2],
            Ic[1, 2],
        )  # fmt: skip
    row[INERTIA_WIDTH * nb :] = model.armature
    return row


def scratch(ji: np.ndarray) -> np.ndarray:
    """The kernels' scratch array for a structure ``ji``: (nb + 1, WORK_WIDTH), gravity-free."""
    return np.zeros((ji.shape[0] + 1, WORK_WIDTH))


@njit
def _placements(ji, G, q, work):
    """Work[b, :12] = R (row-major), p of body b's placement in its parent's frame at q."""
    for b in range(ji.shape[0]):
        kind = ji[b, 0]
        iq = ji[b, 2]
        X = work[b]
        if kind == REVOLUTE or kind == CONTINUOUS:
            if kind == REVOLUTE:
                c = np.cos(q[iq])
                s = np.sin(q[iq])
            else:
                c = q[iq]
                s = q[iq + 1]
            ux = G[b, _S0 + 9]
            uy = G[b, _S0 + 12]
            uz = G[b, _S0 + 15]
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
            px = 0.0
            py = 0.0
            pz = 0.0
        elif kind == PRISMATIC:
            j00 = j11 = j22 = 1.0
            j01 = j10 = j02 = j20 = j12 = j21 = 0.0
            px = G[b, _S0] * q[iq]
            py = G[b, _S0 + 3] * q[iq]
            pz = G[b, _S0 + 6] * q[iq]
        else:  # planar: x, y, cos, sin
            c = q[iq + 2]
            s = q[iq + 3]
            j00 = j11 = c
            j22 = 1.0
            j01 = -s
            j10 = s
            j02 = j20 = j12 = j21 = 0.0
            px = q[iq]
            py = q[iq + 1]
            pz = 0.0
        for r in range(3):
            a0 = G[b, 3 * r]
            a1 = G[b, 3 * r + 1]
            a2 = G[b, 3 * r + 2]
            X[3 * r] = a0 * j00 + a1 * j10 + a2 * j20
            X[3 * r + 1] = a0 * j01 + a1 * j11 + a2 * j21
            X[3 * r + 2] = a0 * j02 + a1 * j12 + a2 * j22
            X[9 + r] = G[b, 9 + r] + (a0 * px + a1 * py + a2 * pz)


@njit
def _motion_in_child(X, m, out):
    """Out = motion m of the parent frame expressed in the child frame (X = R, p)."""
    wx, wy, wz = m[3], m[4], m[5]
    px, py, pz = X[9], X[10], X[11]
    vx = m[0] - (py * wz - pz * wy)
    vy = m[1] - (pz * wx - px * wz)
    vz = m[2] - (px * wy - py * wx)
    for r in range(3):
        out[r] = X[r] * vx + X[3 + r] * vy + X[6 + r] * vz
        out[3 + r] = X[r] * wx + X[3 + r] * wy + X[6 + r] * wz


@njit
def _force_to_parent(X, f, out):
    """Out += force f of the child frame expressed in the parent frame."""
    fx = X[0] * f[0] + X[1] * f[1] + X[2] * f[2]
    fy = X[3] * f[0] + X[4] * f[1] + X[5] * f[2]
    fz = X[6] * f[0] + X[7] * f[1] + X[8] * f[2]
    nx = X[0] * f[3] + X[1] * f[4] + X[2] * f[5]
    ny = X[3] * f[3] + X[4] * f[4] + X[5] * f[5]
    nz = X[6] * f[3] + X[7] * f[4] + X[8] * f[5]
    px, py, pz = X[9], X[10], X[11]
    out[0] += fx
    out[1] += fy
    out[2] += fz
    out[3] += nx + (py * fz - pz * fy)
    out[4] += ny + (pz * fx - px * fz)
    out[5] += nz + (px * fy - py * fx)


@njit
def _inertia_times(P, b, m, out):
    """Out = I_b m: f = mass (v - c x w), n = I_c w + c x f (body b's inertia in row P)."""
    o = INERTIA_WIDTH * b
    mass, cx, cy, cz = P[o], P[o + 1], P[o + 2], P[o + 3]
    ixx, iyy, izz, ixy, ixz, iyz = P[o + 4], P[o + 5], P[o + 6], P[o + 7], P[o + 8], P[o + 9]
    wx, wy, wz = m[3], m[4], m[5]
    fx = mass * (m[0] - (cy * wz - cz * wy))
    fy = mass * (m[1] - (cz * wx - cx * wz))
    fz = mass * (m[2] - (cx * wy - cy * wx))
    out[0] = fx
    out[1] = fy
    out[2] = fz
    out[3] = (ixx * wx + ixy * wy + ixz * wz) + (cy * fz - cz * fy)
    out[4] = (ixy * wx + iyy * wy + iyz * wz) + (cz * fx - cx * fz)
    out[5] = (ixz * wx + iyz * wy + izz * wz) + (cx * fy - cy * fx)


@njit
def _cross_force(v, f, out):
    """Out += v x* f: (w x f, w x n + v x f)."""
    wx, wy, wz = v[3], v[4], v[5]
    out[0] += wy * f[2] - wz * f[1]
    out[1] += wz * f[0] - wx * f[2]
    out[2] += wx * f[1] - wy * f[0]
    out[3] += (wy * f[5] - wz * f[4]) + (v[1] * f[2] - v[2] * f[1])
    out[4] += (wz * f[3] - wx * f[5]) + (v[2] * f[0] - v[0] * f[2])
    out[5] += (wx * f[4] - wy * f[3]) + (v[0] * f[1] - v[1] * f[0])


@njit
def _cross_motion(v, m, out):
    """Out += v x m: (w x mv + v x mw, w x mw)."""
    wx, wy, wz = v[3], v[4], v[5]
    out[0] += (wy * m[2] - wz * m[1]) + (v[1] * m[5] - v[2] * m[4])
    out[1] += (wz * m[0] - wx * m[2]) + (v[2] * m[3] - v[0] * m[5])
    out[2] += (wx * m[1] - wy * m[0]) + (v[0] * m[4] - v[1] * m[3])
    out[3] += wy * m[5] - wz * m[4]
    out[4] += wz * m[3] - wx * m[5]
    out[5] += wx * m[4] - wy * m[3]


@njit
def _joint_motion(G, b, nj, x, iv, out):
    """Out = S_b x[iv : iv + nj] (a joint velocity or acceleration in the child frame)."""
    for r in range(6):
        s = 0.0
        for c in range(nj):
            s += G[b, _S0 + 3 * r + c] * x[iv + c]
        out[r] = s


@njit
def _prepare(G, work):
    """Row nb of work: zero motion and -g (the root's velocity and acceleration)."""
    nb = G.shape[0] - 1
    t = work[nb]
    for r in range(6):
        t[_ZERO + r] = 0.0
        t[_GACC + r] = -G[nb, r]


@njit
def rnea_lane(ji, G, P, q, v, a, tau, work):
    r"""Tau = M(q) a + h(q, v) of one lane (RNEA; armature included; see module docs).

    Forward: :math:`v_b = X_b v_\lambda + S\dot q`, :math:`a_b = X_b a_\lambda + S\ddot q +
    v_b \times S\dot q` (:math:`a_0 = -g`), :math:`f_b = I_b a_b + v_b \times^* I_b v_b`;
    backward: :math:`\tau_b = S^T f_b`, :math:`f_\lambda \mathrel{+}= X_b^* f_b`.
    """
    nb = ji.shape[0]
    _placements(ji, G, q, work)
    _prepare(G, work)
    t = work[nb]
    vj = t[_VJ : _VJ + 6]
    aj = t[_AJ : _AJ + 6]
    for b in range(nb):
        iv = ji[b, 3]
        nj = ji[b, 4]
        par = ji[b, 1]
        X = work[b]
        vel = X[12:18]
        acc = X[18:24]
        frc = X[24:30]
        _joint_motion(G, b, nj, v, iv, vj)
        _joint_motion(G, b, nj, a, iv, aj)
        _motion_in_child(X, t[_ZERO : _ZERO + 6] if par < 0 else work[par, 12:18], vel)
        _motion_in_child(X, t[_GACC : _GACC + 6] if par < 0 else work[par, 18:24], acc)
        for r in range(6):
            vel[r] += vj[r]
            acc[r] += aj[r]
        _cross_motion(vel, vj, acc)
        _inertia_times(P, b, acc, frc)
        _inertia_times(P, b, vel, aj)
        _cross_force(vel, aj, frc)
    arm = INERTIA_WIDTH * nb
    for b in range(nb - 1, -1, -1):
        iv = ji[b, 3]
        frc = work[b, 24:30]
        for c in range(ji[b, 4]):
            s = 0.0
            for r in range(6):
                s += G[b, _S0 + 3 * r + c] * frc[r]
            tau[iv + c] = s + P[arm + iv + c] * a[iv + c]
        par = ji[b, 1]
        if par >= 0:
            _force_to_parent(work[b], frc, work[par, 24:30])


@njit
def _spatial_inertia(P, b, out):
    """Out (36, row-major 6 x 6) = body b's spatial inertia [[m 1, -m[c]], [m[c], I_c - m[c]^2]]."""
    o = INERTIA_WIDTH * b
    m, cx, cy, cz = P[o], P[o + 1], P[o + 2], P[o + 3]
    for i in range(36):
        out[i] = 0.0
    out[0] = out[7] = out[14] = m
    mx, my, mz = m * cx, m * cy, m * cz
    # B = -m [c] (rows 0-2, cols 3-5) and its transpose
    out[4] = mz
    out[5] = -my
    out[9] = -mz
    out[11] = mx
    out[15] = my
    out[16] = -mx
    out[19] = -mz
    out[20] = my
    out[24] = mz
    out[26] = -mx
    out[30] = -my
    out[31] = mx
    # C = I_c + m (|c|^2 1 - c c^T)
    out[21] = P[o + 4] + (my * cy + mz * cz)
    out[28] = P[o + 5] + (mx * cx + mz * cz)
    out[35] = P[o + 6] + (mx * cx + my * cy)
    out[22] = out[27] = P[o + 7] - mx * cy
    out[23] = out[33] = P[o + 8] - mx * cz
    out[29] = out[34] = P[o + 9] - my * cz


@njit
def _inertia_to_parent(X, I6, out, tmp):
    r"""Out += :math:`X^* I X^{-1}`: a 6 x 6 inertia of the child frame in the parent's.

    Rotated blocks :math:`A_1 = RAR^T`, :math:`B_1 = RBR^T`, :math:`C_1 = RCR^T`, then moved to
    the parent's origin: :math:`A_1`, :math:`B_1 - A_1[p]`, :math:`C_1 + [p]B_1 - B_1^T[p] -
    [p]A_1[p]`.  ``tmp``: 45 floats of scratch.
    """
    # tmp: A1 0:9, B1 9:18, C1 18:27, T 27:36, E = A1 [p] 36:45
    for blk in range(3):
        r0 = 0 if blk < 2 else 3
        c0 = 0 if blk == 0 else 3
        for i in range(3):  # T = M R^T
            for j in range(3):
                s = 0.0
                for k in range(3):
                    s += I6[6 * (r0 + i) + c0 + k] * X[3 * j + k]
                tmp[27 + 3 * i + j] = s
        for i in range(3):  # R T
            for j in range(3):
                s = 0.0
                for k in range(3):
                    s += X[3 * i + k] * tmp[27 + 3 * k + j]
                tmp[9 * blk + 3 * i + j] = s
    px, py, pz = X[9], X[10], X[11]
    for i in range(3):  # E = A1 [p]: row i is (row i of A1) x p
        a0, a1, a2 = tmp[3 * i], tmp[3 * i + 1], tmp[3 * i + 2]
        tmp[36 + 3 * i] = a1 * pz - a2 * py
        tmp[36 + 3 * i + 1] = a2 * px - a0 * pz
        tmp[36 + 3 * i + 2] = a0 * py - a1 * px
    for i in range(3):
        for j in range(3):
            out[6 * i + j] += tmp[3 * i + j]
            bij = tmp[9 + 3 * i + j] - tmp[36 + 3 * i + j]
            out[6 * i + 3 + j] += bij
            out[6 * (3 + j) + i] += bij
    for j in range(3):  # column j of [p] B1 and of [p] E
        b0, b1, b2 = tmp[9 + j], tmp[12 + j], tmp[15 + j]
        e0, e1, e2 = tmp[36 + j], tmp[39 + j], tmp[42 + j]
        f0 = py * b2 - pz * b1
        f1 = pz * b0 - px * b2
        f2 = px * b1 - py * b0
        g0 = py * e2 - pz * e1
        g1 = pz * e0 - px * e2
        g2 = px * e1 - py * e0
        tmp[27 + j] = f0
        tmp[30 + j] = f1
        tmp[33 + j] = f2
        out[6 * 3 + 3 + j] += tmp[18 + j] - g0
        out[6 * 4 + 3 + j] += tmp[21 + j] - g1
        out[6 * 5 + 3 + j] += tmp[24 + j] - g2
    for i in range(3):  # + F + F^T
        for j in range(3):
            out[6 * (3 + i) + 3 + j] += tmp[27 + 3 * i + j] + tmp[27 + 3 * j + i]


@njit
def _invert(D, nj, out):
    """Out = D^-1 for a symmetric positive definite nj x nj block (nj <= 3), row-major in 3 x 3."""
    if nj == 1:
        out[0] = 1.0 / D[0]
    elif nj == 2:
        det = D[0] * D[4] - D[1] * D[3]
        out[0] = D[4] / det
        out[4] = D[0] / det
        out[1] = -D[1] / det
        out[3] = -D[3] / det
    else:
        c00 = D[4] * D[8] - D[5] * D[7]
        c01 = D[5] * D[6] - D[3] * D[8]
        c02 = D[3] * D[7] - D[4] * D[6]
        det = D[0] * c00 + D[1] * c01 + D[2] * c02
        out[0] = c00 / det
        out[3] = c01 / det
        out[6] = c02 / det
        out[1] = (D[2] * D[7] - D[1] * D[8]) / det
        out[4] = (D[0] * D[8] - D[2] * D[6]) / det
        out[7] = (D[1] * D[6] - D[0] * D[7]) / det
        out[2] = (D[1] * D[5] - D[2] * D[4]) / det
        out[5] = (D[2] * D[3] - D[0] * D[5]) / det
        out[8] = (D[0] * D[4] - D[1] * D[3]) / det


@njit
def aba_lane(ji, G, P, q, v, tau, ddq, work):
    r"""Ddq = M(q)^-1 (tau - h(q, v)) of one lane (ABA; armature included; see module docs).

    Pass 1: :math:`v_b`, :math:`c_b = v_b \times S\dot q`, :math:`I^A_b = I_b`, :math:`p^A_b =
    v_b \times^* I_b v_b`.  Pass 2 (leaves to root): :math:`U = I^A S`, :math:`D = S^T U +
    \alpha`, :math:`u = \tau - S^T p^A`; the parent gets :math:`X^*(I^A - UD^{-1}U^T)X^{-1}` and
    :math:`X^*(p^A + I^a c + U D^{-1} u)`.  Pass 3: :math:`a_b = X_b a_\lambda + c_b`
    (:math:`a_0 = -g`), :math:`\ddot q = D^{-1}(u - U^T a_b)`, :math:`a_b \mathrel{+}= S\ddot q`.
    """
    nb = ji.shape[0]
    _placements(ji, G, q, work)
    _prepare(G, work)
    t = work[nb]
    vj = t[_VJ : _VJ + 6]
    tmp = t[_TMP:]
    for b in range(nb):
        X = work[b]
        par = ji[b, 1]
        vel = X[12:18]
        cb = X[18:24]
        pA = X[24:30]
        _joint_motion(G, b, ji[b, 4], v, ji[b, 3], vj)
        _motion_in_child(X, t[_ZERO : _ZERO + 6] if par < 0 else work[par, 12:18], vel)
        for r in range(6):
            vel[r] += vj[r]
            cb[r] = 0.0
        _cross_motion(vel, vj, cb)
        _spatial_inertia(P, b, X[30:66])
        _inertia_times(P, b, vel, vj)
        for r in range(6):
            pA[r] = 0.0
        _cross_force(vel, vj, pA)
    arm = INERTIA_WIDTH * nb
    for b in range(nb - 1, -1, -1):
        if ji[b, 4] == 1:
            _aba_backward_1(ji, G, P, b, arm, tau, work)
        else:
            _aba_backward(ji, G, P, b, arm, tau, work)
    for b in range(nb):
        X = work[b]
        par = ji[b, 1]
        iv = ji[b, 3]
        nj = ji[b, 4]
        ax = ji[b, 5]
        acc = X[12:18]  # the velocity is no longer needed
        _motion_in_child(X, t[_GACC : _GACC + 6] if par < 0 else work[par, 12:18], acc)
        for r in range(6):
            acc[r] += X[18 + r]
        if nj == 1:
            s = X[93]
            for r in range(6):
                s -= X[66 + 3 * r] * acc[r]
            x = X[84] * s
            ddq[iv] = x
            if ax >= 0:
                acc[ax] += x
            else:
                for r in range(6):
                    acc[r] += G[b, _S0 + 3 * r] * x
            continue
        w = tmp[:3]
        for c in range(nj):
            s = X[93 + c]
            for r in range(6):
                s -= X[66 + 3 * r + c] * acc[r]
            w[c] = s
        for c in range(nj):
            s = 0.0
            for k in range(nj):
                s += X[84 + 3 * c + k] * w[k]
            ddq[iv + c] = s
        for r in range(6):
            s = 0.0
            for c in range(nj):
                s += G[b, _S0 + 3 * r + c] * ddq[iv + c]
            acc[r] += s


@njit
def _aba_backward_1(ji, G, P, b, arm, tau, work):
    """ABA's pass 2 at a 1-dof body: U = I^A s, D = s.U + alpha, rank-1 update to the parent."""
    X = work[b]
    iv = ji[b, 3]
    ax = ji[b, 5]
    tmp = work[ji.shape[0], _TMP:]
    if ax >= 0:
        for r in range(6):
            X[66 + 3 * r] = X[30 + 6 * r + ax]
        D = X[66 + 3 * ax]
        u = tau[iv] - X[24 + ax]
    else:
        D = 0.0
        u = tau[iv]
        for r in range(6):
            s = 0.0
            for k in range(6):
                s += X[30 + 6 * r + k] * G[b, _S0 + 3 * k]
            X[66 + 3 * r] = s
        for r in range(6):
            D += G[b, _S0 + 3 * r] * X[66 + 3 * r]
            u -= G[b, _S0 + 3 * r] * X[24 + r]
    Di = 1.0 / (D + P[arm + iv])
    X[84] = Di
    X[93] = u
    par = ji[b, 1]
    if par < 0:
        return
    pa = tmp[27:33]
    ud = Di * u
    for r in range(6):
        w = X[66 + 3 * r] * Di
        for k in range(6):
            X[30 + 6 * r + k] -= w * X[66 + 3 * k]
    for r in range(6):
        s = X[24 + r]
        for k in range(6):
            s += X[30 + 6 * r + k] * X[18 + k]
        pa[r] = s + X[66 + 3 * r] * ud
    _force_to_parent(X, pa, work[par, 24:30])
    _inertia_to_parent(X, X[30:66], work[par, 30:66], tmp[33:78])


@njit
def _aba_backward(ji, G, P, b, arm, tau, work):
    """ABA's pass 2 at a body of nj dofs (see :func:`aba_lane`)."""
    X = work[b]
    iv = ji[b, 3]
    nj = ji[b, 4]
    tmp = work[ji.shape[0], _TMP:]
    IA = X[30:66]
    U = X[66:84]
    Di = X[84:93]
    u = X[93:96]
    D = tmp[:9]
    for r in range(6):
        for c in range(nj):
            s = 0.0
            for k in range(6):
                s += IA[6 * r + k] * G[b, _S0 + 3 * k + c]
            U[3 * r + c] = s
    for c1 in range(nj):
        for c2 in range(nj):
            s = 0.0
            for r in range(6):
                s += G[b, _S0 + 3 * r + c1] * U[3 * r + c2]
            D[3 * c1 + c2] = s
        D[4 * c1] += P[arm + iv + c1]
        s = 0.0
        for r in range(6):
            s += G[b, _S0 + 3 * r + c1] * X[24 + r]
        u[c1] = tau[iv + c1] - s
    _invert(D, nj, Di)
    par = ji[b, 1]
    if par < 0:
        return
    UD = tmp[9:27]  # U D^-1
    for r in range(6):
        for c in range(nj):
            s = 0.0
            for k in range(nj):
                s += U[3 * r + k] * Di[3 * k + c]
            UD[3 * r + c] = s
    for r in range(6):  # I^a = I^A - U D^-1 U^T, in place
        for k in range(6):
            s = 0.0
            for c in range(nj):
                s += UD[3 * r + c] * U[3 * k + c]
            IA[6 * r + k] -= s
    pa = tmp[27:33]
    for r in range(6):  # p^a = p^A + I^a c + U D^-1 u
        s = X[24 + r]
        for k in range(6):
            s += IA[6 * r + k] * X[18 + k]
        for c in range(nj):
            s += UD[3 * r + c] * u[c]
        pa[r] = s
    _force_to_parent(X, pa, work[par, 24:30])
    _inertia_to_parent(X, IA, work[par, 30:66], tmp[33:78])


@njit
def crba_lane(ji, G, P, q, M, work):
    r"""M = M(q) of one lane, both triangles (CRBA; armature on the diagonal).

    Composite inertias :math:`I^c_\lambda \mathrel{+}= X^* I^c_b X^{-1}` from the leaves;
    :math:`F = I^c_b S_b`, :math:`M_{bb} = S_b^T F + \alpha`, then :math:`F` carried to each
    ancestor j gives :math:`M_{jb} = S_j^T F = M_{bj}^T`.
    """
    nb = ji.shape[0]
    _placements(ji, G, q, work)
    tmp = work[nb, _TMP:]
    arm = INERTIA_WIDTH * nb
    for i in range(M.shape[0]):  # the entries of bodies on different branches stay 0
        for j in range(M.shape[1]):
            M[i, j] = 0.0
    for b in range(nb):
        _spatial_inertia(P, b, work[b, 30:66])
    for b in range(nb - 1, -1, -1):
        X = work[b]
        iv = ji[b, 3]
        nj = ji[b, 4]
        F = X[66:84]
        Ic = X[30:66]
        for r in range(6):
            for c in range(nj):
                s = 0.0
                for k in range(6):
                    s += Ic[6 * r + k] * G[b, _S0 + 3 * k + c]
                F[3 * r + c] = s
        for c1 in range(nj):
            for c2 in range(nj):
                s = 0.0
                for r in range(6):
                    s += G[b, _S0 + 3 * r + c1] * F[3 * r + c2]
                M[iv + c1, iv + c2] = s
            M[iv + c1, iv + c1] += P[arm + iv + c1]
        j = b
        par = ji[j, 1]
        col = tmp[:6]
        moved = tmp[6:12]
        while par >= 0:
            jv = ji[par, 3]
            for c in range(nj):  # carry each column of F to the parent's frame
                for r in range(6):
                    col[r] = F[3 * r + c]
                    moved[r] = 0.0
                _force_to_parent(work[j], col, moved)
                for r in range(6):
                    F[3 * r + c] = moved[r]
            for c1 in range(ji[par, 4]):
                for c2 in range(nj):
                    s = 0.0
                    for r in range(6):
                        s += G[par, _S0 + 3 * r + c1] * F[3 * r + c2]
                    M[jv + c1, iv + c2] = s
                    M[iv + c2, jv + c1] = s
            j = par
            par = ji[j, 1]
        par = ji[b, 1]
        if par >= 0:
            _inertia_to_parent(X, Ic, work[par, 30:66], tmp[12:57])
