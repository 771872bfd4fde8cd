r"""Analytic inverse kinematics of a planar 2R arm, with closed-form rates and accelerations.

Forward kinematics in the arm's base (joint-1) frame, :math:`c_{12} = \cos(\theta_1+\theta_2)`:

.. math::
    p = \begin{bmatrix} l_1 c_1 + l_2 c_{12} \\ l_1 s_1 + l_2 s_{12} \end{bmatrix},\qquad
    J = \begin{bmatrix} -l_1 s_1 - l_2 s_{12} & -l_2 s_{12} \\
                        \phantom{-}l_1 c_1 + l_2 c_{12} & \phantom{-}l_2 c_{12} \end{bmatrix},
    \qquad \det J = l_1 l_2 \sin\theta_2.

Inverse: :math:`\cos\theta_2 = (|p|^2 - l_1^2 - l_2^2) / (2 l_1 l_2)`,
:math:`\sin\theta_2 = \pm\sqrt{1 - \cos^2\theta_2}` (+ for elbow ``"up"``, - for ``"down"``),
:math:`\theta_1 = \operatorname{atan2}(p_y, p_x) - \operatorname{atan2}(l_2 s_2, l_1 + l_2 c_2)`;
then :math:`\dot\theta = J^{-1}\dot p` and :math:`\ddot\theta = J^{-1}(\ddot p - \dot J\dot\theta)`
with :math:`\dot J \dot\theta = -l_1\dot\theta_1^2 (c_1, s_1)
- l_2(\dot\theta_1+\dot\theta_2)^2 (c_{12}, s_{12})`.
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError, UnreachableError
from ..trajectories.sample import PathSample, as_times, finite_number

__all__ = ["ELBOWS", "TwoLinkIK", "where"]

ELBOWS = ("down", "up")


def where(k: int, t: np.ndarray | None) -> str:
    """``"t = 2.350 s"`` for sample k when times are known, else ``"sample k"``."""
    return f"t = {t[k]:.3f} s" if t is not None else f"sample {k}"


class TwoLinkIK:
    r"""Analytic planar 2R arm: joint angles, rates and accelerations in closed form.

    Elbow ``"up"`` is the branch with :math:`\sin\theta_2 > 0`: seen from +z the second link
    turns counter-clockwise from the first, so the elbow lies to the right of (clockwise from)
    the line from joint 1 to the target.  ``"down"`` is the mirror branch, :math:`\sin\theta_2 < 0`.

    Args:
        l1: Length of link 1 [m] (joint 1 to joint 2, > 0).
        l2: Length of link 2 [m] (joint 2 to the end effector, > 0).
        elbow: ``"up"`` or ``"down"``.
        min_sin: Smallest :math:`|\sin\theta_2|` accepted [-]; closer to the singularity
            (arm stretched or folded) the rates grow like :math:`1/\sin\theta_2` and
            :meth:`solve` raises instead.
        joint_name: Name of joint 1 used in error messages.

    Raises:
        ConfigError: a length <= 0 or non-finite, an unknown elbow, ``min_sin`` outside (0, 1).

    """

    def __init__(
        self,
        l1: float,
        l2: float,
        elbow: str = "up",
        *,
        min_sin: float = 1e-6,
        joint_name: str = "joint_1",
    ) -> None:
        self.l1 = finite_number("l1", l1, "m")
        self.l2 = finite_number("l2", l2, "m")
        for name, value in (("l1", self.l1), ("l2", self.l2)):
            if value <= 0:
                raise ConfigError(f"link length {name} must be > 0 m, got {value!r}")
        if elbow not in ELBOWS:
            raise ConfigError(f"unknown elbow {elbow!r}; valid: {', '.join(ELBOWS)}")
        self.min_sin = finite_number("min_sin", min_sin, "-")
        if not 0.0 < self.min_sin < 1.0:
            raise ConfigError(f"min_sin must be in (0, 1), got {min_sin!r}")
        self.elbow = elbow
        self.joint_name = joint_name
        self.reach = (abs(self.l1 - self.l2), self.l1 + self.l2)

    def forward(self, q: np.ndarray) -> np.ndarray:
        """End-effector position [m], (N, 2), of joint angles q [rad], (N, 2)."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        q12 = q[:, 0] + q[:, 1]
        return np.column_stack(
            [
                self.l1 * np.cos(q[:, 0]) + self.l2 * np.cos(q12),
                self.l1 * np.sin(q[:, 0]) + self.l2 * np.sin(q12),
            ]
        )

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """Position Jacobians dp/dq [m/rad], (N, 2, 2), at joint angles q [rad], (N, 2)."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        q12 = q[:, 0] + q[:, 1]
        s1, c1, s12, c12 = np.sin(q[:, 0]), np.cos(q[:, 0]), np.sin(q12), np.cos(q12)
        J = np.empty((q.shape[0], 2, 2))
        J[:, 0, 0] = -self.l1 * s1 - self.l2 * s12
        J[:, 0, 1] = -self.l2 * s12
        J[:, 1, 0] = self.l1 * c1 + self.l2 * c12
        J[:, 1, 1] = self.l2 * c12
        return J

    def solve(
        self,
        p: np.ndarray,
        pd: np.ndarray,
        pdd: np.ndarray,
        t: np.ndarray | None = None,
    ) -> PathSample:
        r"""Joint angles, rates and accelerations for a target path in the joint-1 frame.

        Args:
            p: Target positions [m], (N, 2).
            pd: Target velocities [m/s], (N, 2).
            pdd: Target accelerations [m/s^2], (N, 2).
            t: Times [s], (N,), used only to name the failing time in errors.

        Returns:
            ``PathSample(q, qd, qdd)`` [rad, rad/s, rad/s^2], each (N, 2).  :math:`\theta_2`
            lies in (0, pi) for elbow up and (-pi, 0) for down; :math:`\theta_1` starts in
            [-pi, pi) and is unwrapped along the samples (no 2 pi jumps between neighbours).

        Raises:
            ConfigError: shapes disagree or entries are not finite.
            UnreachableError: a target is out of reach, or so close to the edge of the
                workspace that ``|sin theta_2|`` < ``min_sin`` (names the first time).

        """
        p, pd, pdd = (np.asarray(x, dtype=float) for x in (p, pd, pdd))
        n = p.shape[0] if p.ndim == 2 else -1
        for name, arr in (("p", p), ("pd", pd), ("pdd", pdd)):
            if arr.ndim != 2 or arr.shape != (n, 2):
                raise ConfigError(
                    f"{name} must have shape (N, 2) like p {p.shape}, got {arr.shape}"
                )
            if not np.all(np.isfinite(arr)):
                raise ConfigError(f"{name} has non-finite entries")
        if t is not None:
            t = as_times(t)
            if t.shape != (n,):
                raise ConfigError(f"t must have shape ({n},), got {t.shape}")
        l1, l2 = self.l1, self.l2
        r = np.hypot(p[:, 0], p[:, 1])
        lo, hi = self.reach
        tol = 1e-9 * hi
        bad = np.flatnonzero((r > hi + tol) | (r < lo - tol))
        if bad.size:
            k = int(bad[0])
            raise UnreachableError(
                f"end-effector target out of reach at {where(k, t)}: distance {r[k]:.4f} m "
                f"from {self.joint_name}, reachable {lo:.4f}..{hi:.4f} m"
            )
        c2 = np.clip((r * r - l1 * l1 - l2 * l2) / (2.0 * l1 * l2), -1.0, 1.0)
        s2 = (1.0 if self.elbow == "up" else -1.0) * np.sqrt(1.0 - c2 * c2)
        bad = np.flatnonzero(np.abs(s2) < self.min_sin)
        if bad.size:
            k = int(bad[0])
            raise UnreachableError(
                f"end-effector target at a singular arm configuration at {where(k, t)}: "
                f"|sin(theta_2)| = {abs(s2[k]):.2e} < {self.min_sin:.0e} (distance {r[k]:.4f} m "
                f"from {self.joint_name}, arm stretched or folded; reachable {lo:.4f}..{hi:.4f} m)"
            )
        q2 = np.arctan2(s2, c2)
        q1 = np.arctan2(p[:, 1], p[:, 0]) - np.arctan2(l2 * s2, l1 + l2 * c2)
        q1 = np.unwrap(np.mod(q1 + np.pi, 2.0 * np.pi) - np.pi)  # continuous along the samples
        q = np.column_stack([q1, q2])
        qd = self._inverse_jacobian_apply(q, pd)
        q12 = q1 + q2
        w1, w12 = qd[:, 0], qd[:, 0] + qd[:, 1]
        jdot_qd = np.column_stack(
            [
                -l1 * w1 * w1 * np.cos(q1) - l2 * w12 * w12 * np.cos(q12),
                -l1 * w1 * w1 * np.sin(q1) - l2 * w12 * w12 * np.sin(q12),
            ]
        )
        qdd = self._inverse_jacobian_apply(q, pdd - jdot_qd)
        return PathSample(q, qd, qdd)

    def _inverse_jacobian_apply(self, q: np.ndarray, x: np.ndarray) -> np.ndarray:
        """J(q)^-1 x row by row, with the closed-form 2 x 2 inverse."""
        l1, l2 = self.l1, self.l2
        q12 = q[:, 0] + q[:, 1]
        s1, c1, s12, c12 = np.sin(q[:, 0]), np.cos(q[:, 0]), np.sin(q12), np.cos(q12)
        det = l1 * l2 * np.sin(q[:, 1])
        out = np.empty_like(x)
        out[:, 0] = (l2 * c12 * x[:, 0] + l2 * s12 * x[:, 1]) / det
        out[:, 1] = (-(l1 * c1 + l2 * c12) * x[:, 0] - (l1 * s1 + l2 * s12) * x[:, 1]) / det
        return out

    def __repr__(self) -> str:
        return f"TwoLinkIK(l1={self.l1!r}, l2={self.l2!r}, elbow={self.elbow!r})"
