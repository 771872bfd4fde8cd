r"""Rates and accelerations of the constrained IK solution, all samples at once.

Given the positions :math:`x_k` and multipliers :math:`\lambda_k` that solve
:math:`F(x, \lambda, t) = 0` (:mod:`smc_mm.ik.constrained`), the implicit function theorem
gives the exact time derivatives

.. math::
    K \begin{bmatrix}\dot x\\ \dot\lambda\end{bmatrix} = -\partial_t F, \qquad
    K \begin{bmatrix}\ddot x\\ \ddot\lambda\end{bmatrix} = -\frac{d^2}{ds^2}
        F\bigl(x + s\dot x,\ \lambda + s\dot\lambda,\
        z_b + s\dot z_b + \tfrac{s^2}{2}\ddot z_b,\ p^* + s\dot p^* + \tfrac{s^2}{2}\ddot p^*\bigr)
        \Big|_{s=0}.

Every term is in closed form except one:

- :math:`K` and the base part of :math:`\partial_t F`: the curvature of
  :mod:`smc_mm.ik.curvature` from one Jacobian per sample.
- Task rows of the second derivative: the frame's classical acceleration at arm acceleration
  zero (Pinocchio ``forwardKinematics(q, v, a)``), less :math:`\ddot p^*`; for a held
  orientation :math:`R^T \alpha` (the residual's second derivative where it vanishes,
  :math:`\alpha` the frame's world angular acceleration).
- Posture rows: :math:`V'''\,\dot x^2` (the barrier's third derivative) plus
  :math:`\frac{d^2}{ds^2} \tilde J^T\lambda`, the one difference: a central difference of its
  closed-form first derivative :math:`M(s)\dot x + \Omega(s) \cdot T(s) + \tilde J(s)^T
  \dot\lambda` at :math:`s = \pm h`, :math:`h = 10^{-5}` s per unit of the largest rate (error
  :math:`h^2/6` of the third derivative plus round-off :math:`\varepsilon/h`, both
  ~1e-11 relative).

The orientation rows use :math:`\partial r / \partial x = R^T J_\omega`, exact where the
residual is zero (``Jlog3`` is the identity there; the solution's residual is ~1e-13 rad).
Pinocchio is called once per sample for the Jacobian, once for the acceleration and twice
for the probes; the linear algebra is batched over samples (``numpy.linalg.solve`` on
(N, n + m, n + m)).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .curvature import curvature

__all__ = ["frame_state", "kkt_matrices", "path_derivatives", "task_rows"]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_PROBE = 1e-5  # probe step along the solution curve [s] per unit of the largest rate


def task_rows(ik, J, R):
    """The task rows dr/dv of every sample: (N, m, nv) (position rows, then R^T J_omega)."""
    rows = J[:, ik.prow, :]
    if ik._rstar is None:
        return rows
    return np.concatenate([rows, np.matmul(R.transpose(0, 2, 1), J[:, 3:, :])], axis=1)


def _multipliers(ik, lam):
    L = np.zeros((lam.shape[0], 6))
    L[:, ik.rows] = lam
    return L


def kkt_matrices(ik, J, R, lam, x) -> np.ndarray:
    """K = dF/d(x, lambda) for every sample, (N, n + m, n + m).

    Args:
        ik: The :class:`~smc_mm.ik.ConstrainedIK` (rows, bounds, weights).
        J: World-aligned frame Jacobians, (N, 6, nv).
        R: Frame rotations, (N, 3, 3).
        lam: Multipliers, (N, m).
        x: Arm coordinates, (N, n).

    """
    n, m = ik.arm.size, lam.shape[1]
    Ja = J[:, :, ik.arm]
    M, _ = curvature(Ja, _multipliers(ik, lam), ik.revolute)
    K = np.zeros((x.shape[0], n + m, n + m))
    K[:, :n, :n] = M
    diag = np.arange(n)
    K[:, diag, diag] += ik._hess_diag(x)
    K[:, :n, n:] = Ja[:, ik.rows, :].transpose(0, 2, 1)
    K[:, n:, :n] = task_rows(ik, J, R)[:, :, ik.arm]
    return K


def _jacobians(ik, Q):
    model, data, fid = ik.robot.model, ik.robot.data, ik.fid
    J = np.empty((Q.shape[0], 6, model.nv))
    for k, q in enumerate(Q):
        pin.computeJointJacobians(model, data, q)
        J[k] = pin.getFrameJacobian(model, data, fid, _LWA)
    return J


def frame_state(ik, Q):
    """(Jacobians (N, 6, nv), positions (N, 3), rotations (N, 3, 3)) of the frame at Q."""
    model, data, fid = ik.robot.model, ik.robot.data, ik.fid
    N = Q.shape[0]
    J, P, R = np.empty((N, 6, model.nv)), np.empty((N, 3)), np.empty((N, 3, 3))
    for k, q in enumerate(Q):
        pin.computeJointJacobians(model, data, q)
        M = pin.updateFramePlacement(model, data, fid)
        J[k] = pin.getFrameJacobian(model, data, fid, _LWA)
        P[k] = M.translation
        R[k] = M.rotation
    return J, P, R


def _solve(K, rhs):
    return np.linalg.solve(K, -rhs[..., None])[..., 0]


def path_derivatives(ik, X, lam, ee, base, frame):
    """Rates and accelerations of the solution (module formulas), with its frame state.

    Args:
        ik: The solver (rows and target orientation already chosen).
        X: Arm coordinates, (N, n).
        lam: Multipliers, (N, m).
        ee: World target sample (p, v, a), each (N, 3).
        base: Base coordinates and their two derivatives, each (N, nb).
        frame: :func:`frame_state` at the solution: Jacobians (N, 6, nv), positions (N, 3),
            rotations (N, 3, 3).

    Returns:
        ``(xd, xdd, lamd, lamdd)``: rates and accelerations (N, n), and those of the
        multipliers (N, m).

    """
    robot, coords, arm, nb = ik.robot, ik.robot.coords, ik.arm, ik.nb
    zb, zbd, zbdd = base
    J, _, R = frame
    N, n = X.shape
    model, data, fid = robot.model, robot.data, ik.fid
    Z = np.zeros((N, robot.nv))
    Zd, Zdd = np.zeros_like(Z), np.zeros_like(Z)
    Z[:, :nb], Zd[:, :nb], Zdd[:, :nb] = zb, zbd, zbdd
    Z[:, arm] = X
    Q = coords.configuration(Z)
    K = kkt_matrices(ik, J, R, lam, X)
    L = _multipliers(ik, lam)
    Ja = J[:, :, arm]
    dr = task_rows(ik, J, R)
    yaw_rate = zbd[:, 2] if nb else np.zeros(N)

    # rates: K [xd; lamd] = -dF/dt (base and target motion at fixed x, lambda)
    rhs = np.zeros((N, n + lam.shape[1]))
    if nb:
        _, T = curvature(Ja, L, ik.revolute)
        rhs[:, :n] = yaw_rate[:, None] * T[:, 2, :]
        vb = coords.velocity(Z, Zd)
        rhs[:, n:] = np.matmul(dr, vb[..., None])[..., 0]
    rhs[:, n : n + ik.prow.size] -= ee.v[:, ik.prow]
    sol = _solve(K, rhs)
    xd, lamd = sol[:, :n], sol[:, n:]

    # accelerations: the second derivative of F along the curve with zero x'' and lambda''
    Zd[:, arm] = xd
    V = coords.velocity(Z, Zd)
    A = coords.tangent_acceleration(Q, V, Zdd)
    acc = np.empty((N, 6))
    for k in range(N):
        pin.forwardKinematics(model, data, Q[k], V[k], A[k])
        a = pin.getFrameClassicalAcceleration(model, data, fid, _LWA)
        acc[k, :3], acc[k, 3:] = a.linear, a.angular
    task = (acc[:, :3] - ee.a)[:, ik.prow]
    if ik._rstar is not None:
        task = np.concatenate(
            [task, np.matmul(R.transpose(0, 2, 1), acc[:, 3:, None])[..., 0]], axis=1
        )
    b = ik.bounds
    with np.errstate(divide="ignore", invalid="ignore"):
        third = np.where(
            b.bounded, 2.0 * (1.0 / (b.inner_upper - X) ** 3 - 1.0 / (X - b.inner_lower) ** 3), 0.0
        )
    scale = np.maximum(1.0, np.max(np.abs(np.concatenate([xd, zbd], axis=1)), axis=1))
    h = (_PROBE / scale)[:, None]
    slopes = []
    for sg in (1.0, -1.0):
        s = sg * h
        Zs = Z + s * Zd + 0.5 * s * s * Zdd
        Js = _jacobians(ik, coords.configuration(Zs))[:, :, arm]
        Ms, Ts = curvature(Js, L + s * _multipliers(ik, lamd), ik.revolute)
        slope = (
            np.matmul(Ms, xd[..., None])[..., 0]
            + np.matmul(Js[:, ik.rows].transpose(0, 2, 1), lamd[..., None])[..., 0]
        )
        if nb:
            slope += (yaw_rate + s[:, 0] * zbdd[:, 2])[:, None] * Ts[:, 2, :]
        slopes.append(slope)
    top = ik.beta * third * xd * xd + (slopes[0] - slopes[1]) / (2.0 * h)
    sol = _solve(K, np.concatenate([top, task], axis=1))
    return xd, sol[:, :n], lamd, sol[:, n:]
