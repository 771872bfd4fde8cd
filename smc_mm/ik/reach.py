r"""How close the limited arm gets to a target: bounded least squares, and the error it names.

:func:`closest_reach` minimises :math:`\tfrac12\lVert r(x)\rVert^2` (the task residual of
:class:`~smc_mm.ik.ConstrainedIK`) over the box :math:`\ell_i + m_i \le x_i \le u_i - m_i` by
projected Levenberg-Marquardt: coordinates at a bound whose descent direction points out of
the box are frozen for the step, the step is clipped into the box, and the damping adapts.  It
finds a local minimum, so the distance it reports is how close the arm gets from where it
was (the previous sample's configuration), within its limits.
"""

from __future__ import annotations

import numpy as np

__all__ = ["closest_reach", "unreachable_message"]


def closest_reach(ik, x, zb, pstar, iters: int = 300):
    """Bounded least squares of the task residual from x.

    Returns:
        ``(x, distance, at_bound)``: the best arm coordinates, the residual norm there (task
        units: m, with rad for orientation rows) and the mask of coordinates at a bound.

    """
    b = ik.bounds
    span = np.where(b.bounded, b.inner_upper, 0.0) - np.where(b.bounded, b.inner_lower, 0.0)
    lo = np.where(b.bounded, b.inner_lower + 1e-9 * span, -np.inf)  # no inf - inf: span 0
    hi = np.where(b.bounded, b.inner_upper - 1e-9 * span, np.inf)
    x = np.clip(np.asarray(x, dtype=float), lo, hi)
    mu = 1e-4

    def evaluate(x):
        p, R, J = ik._kin(ik._z(zb, x))
        return ik._residual(p, R, pstar), ik._dr(R, J, ik.arm)

    r, A = evaluate(x)
    cost = float(r @ r)
    for _ in range(iters):
        if cost <= 1e-26:
            break
        g = A.T @ r
        at_lo, at_hi = x <= lo + 1e-12, x >= hi - 1e-12
        free = ~((at_lo & (g > 0)) | (at_hi & (g < 0)))
        if not np.any(free):
            break
        Af = A[:, free]
        dx = np.zeros_like(x)
        dx[free] = np.linalg.solve(Af.T @ Af + mu * np.eye(Af.shape[1]), -Af.T @ r)
        norm = float(np.max(np.abs(dx)))
        if norm > 0.3:
            dx *= 0.3 / norm
        xn = np.clip(x + dx, lo, hi)
        rn, An = evaluate(xn)
        cn = float(rn @ rn)
        if cn < cost:
            x, r, A, cost = xn, rn, An, cn
            mu = max(mu / 3.0, 1e-12)
            if norm < 1e-14:
                break
        else:
            mu *= 10.0
            if mu > 1e8:
                break
    at_bound = (x <= lo + 1e-6) | (x >= hi - 1e-6)
    return x, float(np.sqrt(cost)), at_bound & b.bounded


def unreachable_message(ik, x, zb, pstar, when: str) -> str:
    """One line: the time, how close the limited arm gets, and the joints at their bounds."""
    b = ik.bounds
    xb, dist, at = closest_reach(ik, x, zb, pstar)
    margin = ik.options.margin
    at_bounds = []
    for i in np.flatnonzero(at):
        side, limit = (
            ("lower", b.lower[i]) if xb[i] < b.inner_lower[i] + 1e-6 else ("upper", b.upper[i])
        )
        at_bounds.append(f"{b.names[i]} at its {side} limit ({limit:.4g} less the margin)")
    if dist > 1e-6:
        if at_bounds:
            why = "stopped by " + ", ".join(at_bounds)
        else:
            model, data = ik.robot.model, ik.robot.data
            name = b.names[0] if model.existJointName(b.names[0]) else model.names[1]
            j1 = model.getJointId(name)
            reach = float(np.linalg.norm(pstar - data.oMi[j1].translation))
            why = f"no joint at a limit: beyond the arm's reach, {reach:.4f} m from {b.names[0]}"
        return (
            f"end-effector target out of reach at {when}: within its limits (margin "
            f"{margin:g}) the arm gets no closer than {dist:.4g} m to it; {why}"
        )
    near = np.argsort(np.minimum(xb - b.inner_lower, b.inner_upper - xb))[0]
    return (
        f"end-effector path cannot be followed at {when}: the solution followed since the "
        f"first sample runs into the limit of {b.names[near]} (margin {margin:g}); the target "
        "is reachable within the limits from another posture: change the posture or the path"
    )
