r"""A differential drive's feedback and plant as compiled kernels over the lanes of a batch.

The three per-step pieces of a diff-drive lane (:mod:`smc_mm.controllers.rolling`,
:mod:`smc_mm.rolling_plant`, :mod:`smc_mm.bases.diff_drive`), each one call for every lane; a
lane's operations depend on its own rows only, so its bits do not depend on N:

- :func:`rolling_errors`: the reduced-coordinate errors.  After :func:`~.kernels.measure`, the
  wheels' rate errors :math:`\dot e_w = \eta - \eta_d` and references :math:`\dot\eta_d` from
  Kanayama's law on the measured base pose (:func:`wheel_references`), the base and wheel
  position errors 0, the base rates and accelerations 0; the arm keeps :math:`e = q_r - q_{r,d}`.
- :func:`rolling_command`: Eq. 12 in reduced coordinates,
  :math:`\tau = S^T(\mathrm{RNEA}(q, S u, \cdot) - \hat\tau_p)` with :math:`u` the law's
  reduced accelerations: the root entries of the acceleration are :math:`S_b u`, one compiled
  RNEA per lane (:func:`~.compiled_dynamics.nominal_lanes`, the nominal's known passive torque
  subtracted), then the root forces carried to the wheels by :math:`S_b^T` and zeroed.
- :func:`rolling_plant`: the constrained forward dynamics
  :math:`S^T (M + hC) S\,\dot\nu = S^T(f + \tau_p(v) - h(q, v))`, :math:`\dot v =
  S\dot\nu`, with :math:`f` the applied force and :math:`\tau_p` the plant's passive torque,
  :math:`M` from the compiled CRBA, :math:`h - \tau_p` from the compiled RNEA at zero
  acceleration (gravity included; :func:`~.compiled_dynamics.nominal_lanes`, vectorised over
  blocks of lanes) and a Cholesky solve of the :math:`(n_v - 3)`-square reduced inertia; the
  linearly implicit passive term :math:`hC` only under the semi-implicit Euler step (``h`` > 0)
  on a lane with passive dynamics (:mod:`.dynamics`).  It equals Pinocchio's KKT solve
  ``forwardDynamics(q, v, f + tau_p, A, 0)``: :math:`A S = 0` and :math:`S` spans the null
  space of :math:`A`.

Packed arguments (:func:`rolling_table`):

- ``RG`` (float64, (N, :data:`TABLE_WIDTH`)): per lane the geometry and gains of its model's
  projection: axle midpoint :math:`c` [m], cos and sin of the forward direction's angle, wheel
  radius R [m], half-track b [m], roll signs, :math:`1/(\sigma R)` of each wheel, a flag for
  :math:`c = 0` with forward = base x, Kanayama's gains, then the six entries of :math:`S_b`
  on the (right, left) wheel columns.
- ``ri`` (int64, (2 + nv,)): the (right, left) wheel v indices, then 1 on the arm coordinates
  whose position error is kept (0 elsewhere).
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import njit
from .._linalg import cholesky_solve
from ..bases.kanayama import kanayama_commands
from .compiled_dynamics import lane_dynamics, nominal_lanes
from .kernels import ED, TAU, VM, ZDD, A, E, U
from .rigid_body import WORK_WIDTH, crba_lane

__all__ = [
    "TABLE_WIDTH",
    "RollingLanes",
    "lane_tables",
    "rolling_command",
    "rolling_errors",
    "rolling_plant",
    "rolling_lanes",
    "rolling_table",
    "wheel_references",
]

(_CX, _CY, _CB, _SB, _R, _B, _SR, _SL, _KR, _KL, _CENTRED, _KX, _KY, _KT,
 _S0R, _S0L, _S1R, _S1L, _S2R, _S2L) = range(20)  # fmt: skip
TABLE_WIDTH = 20


def rolling_table(model) -> tuple[np.ndarray, np.ndarray]:
    """(RG row, ri) of a diff-drive :class:`~smc_mm.robot.RobotModel` (see module docs)."""
    proj = model.rolling
    ir, il = proj.wheel_v
    (fx, fy), (cx, cy) = proj.forward, proj.axle
    beta = math.atan2(fy, fx)
    R, b = float(proj.radius), float(proj.half_track)
    sr, sl = proj.signs
    law = proj.law
    S = proj.S
    row = np.empty(TABLE_WIDTH)
    row[:_KX] = (cx, cy, math.cos(beta), math.sin(beta), R, b, sr, sl, 1.0 / (sr * R),
                 1.0 / (sl * R), float(cx == 0.0 and cy == 0.0 and beta == 0.0))  # fmt: skip
    row[_KX:_S0R] = (law.kx, law.ky, law.ktheta)
    row[_S0R:] = [S[i, w - 3] for i in range(3) for w in (ir, il)]
    cm = model.coords
    tracked = set(cm.z_lin.tolist()) | set(cm.z_ang.tolist())
    ri = np.zeros(2 + model.nv, dtype=np.int64)
    ri[:2] = (ir, il)
    for i in model.arm_v_index.tolist():
        ri[2 + i] = int(i in tracked)
    return row, ri


@njit
def wheel_references(g, ri, ql, vl, zr, zdr, zddr):
    """Wheel-rate references (eta_r, eta_l) and their rates from Kanayama's law [rad/s(^2)].

    Args:
        g: The lane's ``RG`` row.
        ri: The ``ri`` table (the wheel indices first).
        ql: Measured configuration (nq,).
        vl: Measured velocity (nv,).
        zr: Reference coordinates (base x, y, yaw first) [m, rad].
        zdr: Their rates.
        zddr: Their accelerations.
    """
    c = ql[2]
    s = ql[3]
    R = g[_R]
    b = g[_B]
    sr = g[_SR]
    sl = g[_SL]
    wr_m = vl[ri[0]]
    wl_m = vl[ri[1]]
    V = 0.5 * R * (sr * wr_m + sl * wl_m)
    W = 0.5 * R * (sr * wr_m - sl * wl_m) / b
    psi_r = zr[2]
    c0 = math.cos(psi_r)
    s0 = math.sin(psi_r)
    w_r = zdr[2]
    a_r = zddr[2]
    if g[_CENTRED] != 0.0:  # axle midpoint at the base origin, forward = base x (the usual case)
        px, py, pxr, pyr = ql[0], ql[1], zr[0], zr[1]
        vrx, vry, arx, ary = zdr[0], zdr[1], zddr[0], zddr[1]
        ch, sh, chr_, shr = c, s, c0, s0
    else:
        cx, cy, cb, sb = g[_CX], g[_CY], g[_CB], g[_SB]
        rcx, rcy = c0 * cx - s0 * cy, s0 * cx + c0 * cy
        px, py = ql[0] + c * cx - s * cy, ql[1] + s * cx + c * cy
        pxr, pyr = zr[0] + rcx, zr[1] + rcy
        vrx, vry = zdr[0] - w_r * rcy, zdr[1] + w_r * rcx
        arx = zddr[0] - a_r * rcy - w_r * w_r * rcx
        ary = zddr[1] + a_r * rcx - w_r * w_r * rcy
        ch, sh = c * cb - s * sb, s * cb + c * sb
        chr_, shr = c0 * cb - s0 * sb, s0 * cb + c0 * sb
    v_r = chr_ * vrx + shr * vry
    vr_dot = chr_ * arx + shr * ary + w_r * (chr_ * vry - shr * vrx)
    v_d, w_d, vd_dot, wd_dot = kanayama_commands(
        g[_KX], g[_KY], g[_KT], px, py, ch, sh, V, W, pxr, pyr, chr_, shr, v_r, w_r, vr_dot, a_r
    )
    bw = b * w_d
    bwd = b * wd_dot
    kr = g[_KR]
    kl = g[_KL]
    return (v_d + bw) * kr, (v_d - bw) * kl, (vd_dot + bwd) * kr, (vd_dot - bwd) * kl


@njit
def rolling_errors(k, Qm, W, R, RG, ri):
    """The reduced-coordinate errors of every lane at sample k into W[E], W[ED], W[ZDD].

    Called after :func:`~.kernels.measure` at k (its measured state and arm errors are kept).
    """
    N, nv = W.shape[1], W.shape[2]
    ir = ri[0]
    il = ri[1]
    for n in range(N):
        er, el, ddr, ddl = wheel_references(RG[n], ri, Qm[n], W[VM, n], R[0, k], R[1, k], R[2, k])
        for i in range(nv):
            if ri[2 + i] == 0:
                W[E, n, i] = 0.0
        for i in range(3):
            W[ED, n, i] = 0.0
            W[ZDD, n, i] = 0.0
        W[ED, n, ir] = W[VM, n, ir] - er
        W[ED, n, il] = W[VM, n, il] - el
        W[ZDD, n, ir] = ddr
        W[ZDD, n, il] = ddl


@njit
def rolling_command(Qm, W, RG, ri, ji, G, P):
    """W[TAU] = S^T (RNEA(Qm, W[VM], S W[U]) - tau_p) of every lane (root entries 0).

    ``ji``, ``G``, ``P``: the nominal models' compiled dynamics (:mod:`.compiled_dynamics`).
    """
    N, nv = W.shape[1], W.shape[2]
    ir = ri[0]
    il = ri[1]
    for n in range(N):
        g = RG[n]
        for i in range(3, nv):
            W[A, n, i] = W[U, n, i]
        ur = W[U, n, ir]
        ul = W[U, n, il]
        W[A, n, 0] = g[_S0R] * ur + g[_S0L] * ul
        W[A, n, 1] = g[_S1R] * ur + g[_S1L] * ul
        W[A, n, 2] = g[_S2R] * ur + g[_S2L] * ul
    nominal_lanes(ji, G, P, Qm, W[VM], W[A], W[TAU])
    for n in range(N):
        g = RG[n]
        f0 = W[TAU, n, 0]
        f1 = W[TAU, n, 1]
        f2 = W[TAU, n, 2]
        W[TAU, n, ir] += g[_S0R] * f0 + g[_S1R] * f1 + g[_S2R] * f2
        W[TAU, n, il] += g[_S0L] * f0 + g[_S1L] * f1 + g[_S2L] * f2
        W[TAU, n, 0] = 0.0
        W[TAU, n, 1] = 0.0
        W[TAU, n, 2] = 0.0


@njit
def rolling_plant(ji, G, P, RG, ri, h, Q, V, T, out):
    """Out[n] = the constrained plant's acceleration S nu_dot under applied forces T[n].

    ``P``'s rows end with the passive columns of :mod:`.compiled_dynamics` (damping, friction,
    v_s, flag); ``h`` > 0: the plant step of the linearly implicit passive term (module docs).
    """
    nb = ji.shape[0]
    N, nv = V.shape
    nr = nv - 3
    ir = ri[0] - 3
    il = ri[1] - 3
    base = P.shape[1] - 2 * nv - 2
    # h(q, v) - tau_p(v) of every lane: RNEA at zero acceleration (gravity included), in
    # blocks of lanes where there are enough (smc_mm.engine.compiled_dynamics)
    bias = np.empty((N, nv))
    nominal_lanes(ji, G, P, Q, V, np.zeros((N, nv)), bias)
    work = np.empty((nb + 1, WORK_WIDTH))
    M = np.empty((nv, nv))
    f = np.empty(nv)
    S = np.zeros((nv, nr))
    MS = np.empty((nv, nr))
    K = np.empty((nr, nr))
    y = np.empty(nr)
    x = np.empty(nr)
    for j in range(nr):
        S[3 + j, j] = 1.0
    for n in range(Q.shape[0]):
        p = P[n]
        g = RG[n]
        S[0, ir] = g[_S0R]
        S[0, il] = g[_S0L]
        S[1, ir] = g[_S1R]
        S[1, il] = g[_S1L]
        S[2, ir] = g[_S2R]
        S[2, il] = g[_S2L]
        for i in range(nv):
            f[i] = T[n, i] - bias[n, i]  # f + tau_p - h
        crba_lane(ji, G, p, Q[n], M, work)
        if p[base + 2 * nv + 1] != 0.0 and h > 0.0:  # + h C(v), C = diag(b + F/v_s sech^2(v/v_s))
            vs = p[base + 2 * nv]
            for i in range(nv):
                th = math.tanh(V[n, i] / vs)
                M[i, i] += h * (p[base + i] + p[base + nv + i] / vs * (1.0 - th * th))
        for i in range(nv):  # MS = M S, K = S^T M S, y = S^T (f - h)
            for j in range(nr):
                s = 0.0
                for m in range(nv):
                    s += M[i, m] * S[m, j]
                MS[i, j] = s
        for i in range(nr):
            for j in range(nr):
                s = 0.0
                for m in range(nv):
                    s += S[m, i] * MS[m, j]
                K[i, j] = s
            s = 0.0
            for m in range(nv):
                s += S[m, i] * f[m]
            y[i] = s
        cholesky_solve(K, nr, y, x)
        for i in range(nv):
            s = 0.0
            for j in range(nr):
                s += S[i, j] * x[j]
            out[n, i] = s


class RollingLanes:
    """Every diff-drive lane's plant acceleration in one compiled call (:func:`rolling_plant`).

    The interface of :class:`~.compiled_dynamics.LaneDynamics` (``aba``), so the engine's
    general step and its RK4 stages call it as any plant.

    Args:
        dynamics: The plants' :class:`~.compiled_dynamics.LaneDynamics` (structure, rows).
        RG: Each lane's projection table (N, :data:`TABLE_WIDTH`).
        ri: The wheel and arm indices (2 + nv,).

    Attributes:
        ji, G, P, implicit_h: Those of ``dynamics``.
    """

    rows = slice(None)
    passive = None

    def __init__(self, dynamics, RG, ri) -> None:
        self.ji, self.G, self.P = dynamics.ji, dynamics.G, dynamics.P
        self.implicit_h = dynamics.implicit_h
        self.RG, self.ri = np.ascontiguousarray(RG), np.ascontiguousarray(ri)

    def aba(self, Q, V, T, out) -> None:
        """Out = the constrained plant's acceleration under applied forces T, every lane."""
        rolling_plant(self.ji, self.G, self.P, self.RG, self.ri, self.implicit_h, Q, V, T, out)


def rolling_lanes(keys: list, models: dict, implicit_h: float = 0.0) -> RollingLanes | None:
    """The :class:`RollingLanes` of diff-drive plant lanes with variant keys ``keys``, or None.

    None (the engine then steps Pinocchio's constrained forward dynamics lane by lane,
    :class:`~.dynamics.RollingGroup`) when the compiled dynamics do not support the models
    (:func:`~.compiled_dynamics.lane_dynamics`) or their wheel and arm indices differ.

    Args:
        keys: Each lane's variant key.
        models: Key -> diff-drive :class:`~smc_mm.robot.RobotModel`.
        implicit_h: Plant step [s] of the linearly implicit passive term (0: explicit).
    """
    dynamics = lane_dynamics(keys, models, implicit_h)
    if dynamics is None:
        return None
    tables = lane_tables(keys, models)
    return None if tables is None else RollingLanes(dynamics, *tables)


def lane_tables(keys: list, models: dict) -> tuple[np.ndarray, np.ndarray] | None:
    """(RG, ri) of lanes with variant keys ``keys`` (:func:`rolling_table`), or None.

    None when the models' wheel and arm indices differ (the tables assume one structure).
    """
    rows: dict = {}
    ri = None
    for key in keys:
        if key in rows:
            continue
        rows[key], kri = rolling_table(models[key])
        if ri is None:
            ri = kri
        elif not np.array_equal(ri, kri):
            return None
    return np.stack([rows[k] for k in keys]), ri
