r"""Exact first derivatives of the frame Jacobian of a serial chain, from the Jacobian alone.

For an end-effector frame on a chain of revolute and prismatic joints, the world-aligned
Jacobian column of joint :math:`a` is :math:`J_a = [\omega_a \times (p - o_a);\ \omega_a]`
(revolute, world axis :math:`\omega_a` through :math:`o_a`) or :math:`[\omega_a;\ 0]`
(prismatic).  Moving an earlier joint :math:`b \le a` of the chain rotates everything after
it, moving a later joint :math:`b > a` moves only the frame:

.. math::
    \frac{\partial J_a}{\partial x_b} =
    \begin{cases} \omega_b \times J_a & b \le a,\ b \text{ revolute} \\
    [\omega_a \times J^{lin}_b;\ 0] & b > a,\ a \text{ revolute} \\
    0 & \text{else (a prismatic } b\text{, or } b > a \text{ with } a \text{ prismatic)}
    \end{cases}

(both sides of each vector taken separately for the linear and angular rows), and a base
turning at the world rate :math:`\Omega` gives :math:`\dot J_a = \Omega \times J_a`.  With the
multipliers :math:`L = (L_p, L_\omega)` of the task rows (zero on rows not in the task), the
curvature of the optimality conditions is

.. math::
    M_{ab} = \frac{\partial (J_a \cdot L)}{\partial x_b} =
    \begin{cases} \omega_b \cdot T_a & b \le a,\ b \text{ revolute}\\
    \omega_a \cdot (J^{lin}_b \times L_p) & b > a,\ a \text{ revolute}\end{cases}
    \qquad T_a = J^{lin}_a \times L_p + J^{ang}_a \times L_\omega,

and the base term is :math:`\Omega \cdot T_a`.  No finite differences and no second-order
Pinocchio call: one Jacobian gives M.  The chain order is the velocity index order (Pinocchio
numbers a parent before its children; columns of joints off the frame's chain are zero).
Everything is vectorised over a leading sample axis.  Tested against central differences of
Pinocchio's Jacobian on the manifold (``tests/test_ik_speed.py``).
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError

__all__ = ["chain_kinds", "curvature"]


def chain_kinds(robot, arm: np.ndarray) -> np.ndarray:
    """Mask of the revolute arm coordinates (the others prismatic), in ``arm`` order.

    Raises:
        ConfigError: an arm joint that is neither revolute nor prismatic (names it).

    """
    model = robot.model
    by_v = {}
    for jid in range(1, model.njoints):
        j = model.joints[jid]
        for k in range(j.nv):
            by_v[j.idx_v + k] = jid
    revolute = []
    for iv in arm:
        jid = by_v[int(iv)]
        kind = model.joints[jid].shortname()
        if kind.startswith(("JointModelR", "JointModelRevolute")):
            revolute.append(True)
        elif kind.startswith(("JointModelP", "JointModelPrismatic")) and "Planar" not in kind:
            revolute.append(False)
        else:
            raise ConfigError(
                f"joint {model.names[jid]} is a {kind}: the constrained IK handles revolute "
                "and prismatic arm joints"
            )
    return np.array(revolute, dtype=bool)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross products along axis 1 of (N, 3, k) arrays (b may broadcast, (N, 3, 1))."""
    a0, a1, a2 = a[:, 0], a[:, 1], a[:, 2]
    b0, b1, b2 = b[:, 0], b[:, 1], b[:, 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=1)


def curvature(J: np.ndarray, L: np.ndarray, revolute: np.ndarray):
    r"""Curvature M (module formula) and the vectors :math:`T_a` of every sample.

    Args:
        J: World-aligned Jacobian columns of the arm coordinates, (N, 6, n) (chain order).
        L: Multipliers on the six task rows, (N, 6) (zero on rows not in the task).
        revolute: Mask of the revolute coordinates, (n,).

    Returns:
        ``(M, T)``: M (N, n, n) with ``M[:, a, b]`` = d(J_a . L)/dx_b, and T (N, 3, n).

    """
    lin, ang = J[:, :3, :], J[:, 3:, :]
    lp, lw = L[:, :3, None], L[:, 3:, None]
    U = _cross(lin, lp)  # J_lin_b x L_p
    T = U + _cross(ang, lw)  # (N, 3, n)
    axis = np.where(revolute, 1.0, 0.0)[None, None, :] * ang  # omega_b of revolute b, else 0
    early = np.matmul(T.transpose(0, 2, 1), axis)  # omega_b . T_a
    late = np.matmul(axis.transpose(0, 2, 1), U)  # omega_a . (J_lin_b x L_p), zero for prismatic a
    n = J.shape[2]
    lower = np.tril(np.ones((n, n), dtype=bool))  # b <= a
    return np.where(lower, early, late), T
