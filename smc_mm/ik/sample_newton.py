r"""The constrained IK positions of all samples at once, from a coarse solution.

The solution :math:`x(t)` is followed sample by sample only on a coarse grid (every
``stride``-th sample, about 10 ms apart: :meth:`ConstrainedIK._positions`, which keeps the
branch, the bounds and the errors).  Its exact rates and accelerations there
(:mod:`smc_mm.ik.derivatives`) give a quintic Hermite interpolant between the nodes,

.. math::
    x(t_i + u h) \approx H_0 x_i + H_1 h\dot x_i + H_2 h^2 \ddot x_i
        + H_5 x_{i+1} + H_4 h\dot x_{i+1} + H_3 h^2 \ddot x_{i+1},

(the same for the multipliers) whose error is :math:`O(h^6)` on a smooth path, ~1e-12 at
10 ms.  From there Newton on :math:`F = 0` runs for every sample at once: one Jacobian per
sample and iteration (Pinocchio), then batched linear algebra (the KKT matrices of
:func:`~smc_mm.ik.derivatives.kkt_matrices`, ``numpy.linalg.solve`` over samples).  A sample
is done when its Newton step and its task residual are both below ``tol`` at the point
evaluated; that point is the solution (no unverified last step).  Any sample that is not done
after ``max_iter`` iterations, or whose step would approach a bound, makes the caller fall
back to the sample-by-sample solver on the fine grid (same result, its own error messages).
"""

from __future__ import annotations

import numpy as np

from .derivatives import frame_state, kkt_matrices

__all__ = ["hermite", "log3_batch", "newton_all"]


def hermite(t_nodes, p, v, a, t) -> np.ndarray:
    """Quintic Hermite interpolation of values p, rates v, accelerations a, (M, d), at t.

    Args:
        t_nodes: Strictly increasing node times [s], (M,), with t inside [t_0, t_M-1].
        p: Values at the nodes, (M, d).
        v: Their rates, (M, d).
        a: Their accelerations, (M, d).
        t: Times [s], (N,).

    Returns:
        The interpolant at t, (N, d); exact for polynomials of degree <= 5.

    """
    i = np.clip(np.searchsorted(t_nodes, t, side="right") - 1, 0, t_nodes.size - 2)
    h = (t_nodes[i + 1] - t_nodes[i])[:, None]
    u = (t - t_nodes[i])[:, None] / h
    u2, u3 = u * u, u * u * u
    u4, u5 = u3 * u, u3 * u2
    h0 = 1.0 - 10.0 * u3 + 15.0 * u4 - 6.0 * u5
    h1 = u - 6.0 * u3 + 8.0 * u4 - 3.0 * u5
    h2 = 0.5 * (u2 - 3.0 * u3 + 3.0 * u4 - u5)
    h3 = 0.5 * (u3 - 2.0 * u4 + u5)
    h4 = -4.0 * u3 + 7.0 * u4 - 3.0 * u5
    h5 = 10.0 * u3 - 15.0 * u4 + 6.0 * u5
    j = i + 1
    return (
        h0 * p[i]
        + h1 * h * v[i]
        + h2 * h * h * a[i]
        + h3 * h * h * a[j]
        + h4 * h * v[j]
        + h5 * p[j]
    )


def log3_batch(E: np.ndarray):
    r"""Rotation vectors :math:`\log_3(E)` of rotations (N, 3, 3) within 1 rad of identity.

    :math:`\theta = \arccos((\mathrm{tr} E - 1)/2)`, :math:`\log E = \frac{\theta}{2\sin\theta}
    \,\mathrm{vee}(E - E^T)` (the factor by its series :math:`\frac12 + \theta^2/12` below
    1e-4 rad).  Returns ``(r, ok)``: r (N, 3) and the mask of rotations within 1 rad.
    """
    w = np.stack([E[:, 2, 1] - E[:, 1, 2], E[:, 0, 2] - E[:, 2, 0], E[:, 1, 0] - E[:, 0, 1]], 1)
    c = np.clip(0.5 * (np.trace(E, axis1=1, axis2=2) - 1.0), -1.0, 1.0)
    theta = np.arccos(c)
    small = theta < 1e-4
    with np.errstate(divide="ignore", invalid="ignore"):
        f = np.where(small, 0.5 + theta * theta / 12.0, theta / (2.0 * np.sin(theta)))
    return f[:, None] * w, theta < 1.0


def newton_all(ik, X, lam, zb, pstar):
    """Newton on F = 0 at every sample at once (module docs).

    Args:
        ik: The :class:`~smc_mm.ik.ConstrainedIK` (rows and target orientation chosen).
        X: First guess of the arm coordinates, (N, n).
        lam: First guess of the multipliers, (N, m).
        zb: Base coordinates, (N, nb).
        pstar: World targets, (N, 3).

    Returns:
        ``(X, lam, frame)`` with the frame state at the solution, or None when a sample
        does not converge (the caller falls back).

    """
    n, tol, b = ik.arm.size, ik.options.tol, ik.bounds
    N = X.shape[0]
    X, lam = X.copy(), lam.copy()
    J = np.empty((N, 6, ik.robot.nv))
    P, R = np.empty((N, 3)), np.empty((N, 3, 3))
    Z = np.zeros((N, ik.robot.nv))
    Z[:, : ik.nb] = zb
    active = np.arange(N)
    for _ in range(ik.options.max_iter):
        x, la = X[active], lam[active]
        Z[active[:, None], ik.arm] = x
        Ja, Pa, Ra = frame_state(ik, ik.robot.coords.configuration(Z[active]))
        r = (Pa - pstar[active])[:, ik.prow]
        if ik._rstar is not None:
            rot, ok = log3_batch(np.matmul(ik._rstar.T, Ra))
            if not np.all(ok):
                return None
            r = np.concatenate([r, rot], axis=1)
        g = (
            ik._grad(x)
            + np.matmul(Ja[:, ik.rows][:, :, ik.arm].transpose(0, 2, 1), la[..., None])[..., 0]
        )
        K = kkt_matrices(ik, Ja, Ra, la, x)
        try:
            step = np.linalg.solve(K, np.concatenate([g, r], axis=1)[..., None])[..., 0]
        except np.linalg.LinAlgError:
            return None
        size = np.max(np.abs(step[:, :n]), axis=1)
        done = (size <= tol) & (np.max(np.abs(r), axis=1) <= tol)
        idx = active[done]
        J[idx], P[idx], R[idx] = Ja[done], Pa[done], Ra[done]
        keep = ~done
        active, x, la, step = active[keep], x[keep], la[keep], step[keep]
        if active.size == 0:
            return X, lam, (J, P, R)
        room = np.minimum(x - b.inner_lower, b.inner_upper - x)
        if np.any(np.abs(step[:, :n]) > 0.5 * room):
            return None  # close to a bound: the careful solver takes over
        X[active] = x - step[:, :n]
        lam[active] = la - step[:, n:]
    return None
