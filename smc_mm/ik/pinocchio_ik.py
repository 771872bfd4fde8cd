r"""General position inverse kinematics on a :class:`~smc_mm.robot.RobotModel` (Pinocchio).

The base coordinates come from the base path; only the arm joints are solved for.  Positions
come from damped least squares (Levenberg-Marquardt) on the end-effector frame, warm-started
along the path; rates and accelerations come from the Jacobian in closed form:

.. math::
    J_{arm}\,\dot z_{arm} = \dot p - J_{base} v_{base}, \qquad
    J_{arm}\,\ddot z_{arm} = \ddot p - J_{base} a_{base} - \dot J v,

where :math:`J` is the world-aligned linear Jacobian of the end-effector frame, :math:`v` the
Pinocchio velocity of the whole robot and :math:`a_{base}` the tangent acceleration that
realises the base path (:meth:`CoordinateMap.tangent_acceleration`).  The drift
:math:`J_{base} a_{base} + \dot J v` is the frame's classical acceleration at arm acceleration
zero (:meth:`RobotModel.frame_acceleration`).  No finite differences anywhere.

For an arm that is redundant for the position task the rates are the minimum-norm solution
of the equations above; they are then the derivatives of the positions only if the
warm-started position solver follows the same branch (not guaranteed).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .._validate import check_instance, check_vector
from ..errors import ConfigError, UnreachableError
from ..robot import RobotModel
from ..trajectories.sample import PathSample, as_times, finite_number
from .options import MAX_ITER
from .two_link import where

__all__ = ["PinocchioIK"]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class PinocchioIK:
    r"""Damped least-squares position IK of the end-effector frame, arm joints only.

    Each iteration solves :math:`(J^T J + \mu I)\,\Delta z = J^T e` with
    :math:`e = p^* - p(z)` and :math:`J = \partial p / \partial z_{arm}`; steps longer than
    ``max_step`` are shortened.  It stops when :math:`\|e\| \le` ``tol``.

    Args:
        robot: The robot model (planar or fixed base).
        damping: Levenberg-Marquardt damping :math:`\mu` [m^2] (>= 0).
        tol: Position tolerance [m] (> 0).
        max_iter: Iterations allowed per sample (>= 1).
        q_arm_init: Initial guess of the arm coordinates [rad or m] for the first sample
            (default 0.5 rad on every arm joint; a stretched arm is singular).
        max_step: Largest step per iteration [rad or m] (> 0).
        min_sv_ratio: Smallest accepted ratio of the smallest to the largest singular value
            of the arm Jacobian; below it the configuration counts as singular.

    Raises:
        ConfigError: bad parameters, a robot without arm joints, a wrong ``q_arm_init`` shape.

    """

    def __init__(
        self,
        robot,
        damping: float = 1e-6,
        tol: float = 1e-10,
        max_iter: int = 100,
        q_arm_init=None,
        *,
        max_step: float = 0.5,
        min_sv_ratio: float = 1e-6,
    ) -> None:
        check_instance("robot", robot, RobotModel)
        self.robot = robot
        self.damping = finite_number("damping", damping, "m^2")
        self.tol = finite_number("tol", tol, "m")
        self.max_step = finite_number("max_step", max_step, "rad")
        self.min_sv_ratio = finite_number("min_sv_ratio", min_sv_ratio, "-")
        if self.damping < 0:
            raise ConfigError(f"damping must be >= 0, got {damping!r}")
        if self.tol <= 0:
            raise ConfigError(f"tol must be > 0 m, got {tol!r}")
        if self.max_step <= 0:
            raise ConfigError(f"max_step must be > 0, got {max_step!r}")
        if not 0 <= self.min_sv_ratio < 1:
            raise ConfigError(f"min_sv_ratio must be in [0, 1), got {min_sv_ratio!r}")
        if isinstance(max_iter, bool) or int(max_iter) != max_iter or max_iter < 1:
            raise ConfigError(f"max_iter must be an integer >= 1, got {max_iter!r}")
        if max_iter > MAX_ITER:  # every sample's Newton loop stays bounded
            raise ConfigError(f"max_iter must be at most {MAX_ITER}, got {max_iter!r}")
        self.max_iter = int(max_iter)
        self.arm = np.asarray(robot.arm_v_index, dtype=np.intp)
        self.nb = int(robot.base.nv)
        if self.arm.size == 0:
            raise ConfigError("PinocchioIK needs at least one arm joint; the robot has none")
        if q_arm_init is None:
            q_arm_init = np.full(self.arm.size, 0.5)
        q_arm_init = np.asarray(q_arm_init, dtype=float)
        if q_arm_init.shape != (self.arm.size,) or not np.all(np.isfinite(q_arm_init)):
            raise ConfigError(
                f"q_arm_init must be {self.arm.size} finite arm coordinates "
                f"({', '.join(robot.arm_joint_names)}), got {q_arm_init.tolist()!r}"
            )
        self.q_arm_init = q_arm_init
        self.joint1 = robot.arm_joint_names[0]
        self._joint1_id = robot.model.getJointId(self.joint1)

    def _full(self, z_base, z_arm) -> np.ndarray:
        z = np.zeros(self.robot.nv)  # joints outside the arm (wheels) at 0
        z[: self.nb] = z_base if self.nb else ()
        z[self.arm] = z_arm
        return z

    def solve_configuration(
        self, p_target, z_base=None, z_arm_init=None, when: str = "the target"
    ) -> np.ndarray:
        """Arm coordinates that put the end-effector frame at a world point.

        Args:
            p_target: World target [m], (3,).
            z_base: Base coordinates (x, y, yaw) [m, m, rad] (None or empty for a fixed base).
            z_arm_init: Initial guess (default ``q_arm_init``).
            when: Where this sample is, for error messages (e.g. ``"t = 2.350 s"``).

        Returns:
            Arm coordinates [rad or m], (n_arm,).

        Raises:
            UnreachableError: no convergence to ``tol`` in ``max_iter`` iterations (names
                ``when``, the distance left to the target and its distance from joint 1).

        """
        model, data, fid = self.robot.model, self.robot.data, self.robot.ee_frame_id
        coords = self.robot.coords
        p_target = check_vector("p_target", p_target, 3, what="world x, y, z [m]")
        z = self._full(z_base, self.q_arm_init if z_arm_init is None else z_arm_init)
        reg = self.damping * np.eye(self.arm.size)
        for it in range(self.max_iter + 1):
            q = coords.configuration(z)
            pin.computeJointJacobians(model, data, q)
            err = p_target - pin.updateFramePlacement(model, data, fid).translation
            dist = float(np.linalg.norm(err))
            if dist <= self.tol:
                return z[self.arm].copy()
            if it == self.max_iter:
                break
            J = pin.getFrameJacobian(model, data, fid, _LWA)[:3, self.arm]
            dz = np.linalg.solve(J.T @ J + reg, J.T @ err)
            norm = float(np.linalg.norm(dz))
            if norm > self.max_step:
                dz *= self.max_step / norm
            z[self.arm] += dz
        reach = float(np.linalg.norm(p_target - data.oMi[self._joint1_id].translation))
        raise UnreachableError(
            f"end-effector target out of reach at {when}: IK stopped {dist:.4g} m from the "
            f"target after {self.max_iter} iterations (tolerance {self.tol:.0e} m; target "
            f"{reach:.4f} m from {self.joint1})"
        )

    def _arm_solve(self, J_arm: np.ndarray, rhs: np.ndarray, when: str) -> np.ndarray:
        """Minimum-norm solution of J_arm x = rhs on the task rows the arm can move."""
        rows = np.any(np.abs(J_arm) > 1e-12, axis=1)
        U, s, Vt = np.linalg.svd(J_arm[rows], full_matrices=False)
        if s.size == 0 or s[-1] <= self.min_sv_ratio * s[0]:
            ratio = s[-1] / s[0] if s.size and s[0] > 0 else 0.0
            raise UnreachableError(
                f"end-effector target at a singular arm configuration at {when}: "
                f"singular-value ratio {ratio:.2e} of the arm Jacobian < {self.min_sv_ratio:.0e}"
            )
        return Vt.T @ ((U.T @ rhs[rows]) / s)

    def solve(self, ee: PathSample, base: PathSample | None = None, t=None) -> PathSample:
        """Arm coordinates, rates and accelerations along a world end-effector target.

        Args:
            ee: World target [m, m/s, m/s^2], (N, 3).
            base: Base pose (x, y, yaw) with derivatives, (N, 3); None for a fixed base.
            t: Times [s], (N,): names the failing time in errors and lets the warm start
                extrapolate with the previous rates and accelerations.

        Returns:
            ``PathSample(z_arm, zd_arm, zdd_arm)``, each (N, n_arm).

        Raises:
            ConfigError: shapes disagree, or the base sample does not fit the robot's base.
            UnreachableError: a target cannot be reached, or the arm is singular there.

        """
        p, pd, pdd = (np.asarray(x, dtype=float) for x in ee)
        n = p.shape[0] if p.ndim == 2 else -1
        for name, arr in (("p", p), ("v", pd), ("a", pdd)):
            if arr.shape != (n, 3):
                raise ConfigError(f"ee sample {name} must have shape (N, 3), got {arr.shape}")
        if self.nb:
            if base is None:
                raise ConfigError(f"robot has a {self.robot.base.kind} base: pass a base sample")
            bp, bv, ba = (np.asarray(x, dtype=float) for x in base)
            for name, arr in (("p", bp), ("v", bv), ("a", ba)):
                if arr.shape != (n, self.nb):
                    raise ConfigError(
                        f"base sample {name} must have shape ({n}, {self.nb}), got {arr.shape}"
                    )
        else:
            if base is not None and np.any(np.asarray(base.p)):
                raise ConfigError("robot has a fixed base: the base sample must be None or zeros")
            bp = bv = ba = np.zeros((n, 0))
        if t is not None:
            t = as_times(t)
            if t.shape != (n,):
                raise ConfigError(f"t must have shape ({n},), got {t.shape}")
        robot, coords, arm = self.robot, self.robot.coords, self.arm
        na = arm.size
        zs, zds, zdds = np.empty((n, na)), np.empty((n, na)), np.empty((n, na))
        guess = self.q_arm_init
        for k in range(n):
            when = where(k, t)
            za = self.solve_configuration(p[k], bp[k], guess, when)
            z = self._full(bp[k], za)
            q = coords.configuration(z)
            J = robot.frame_jacobian(q)[:3]
            v_base = coords.velocity(z, self._full(bv[k], np.zeros(na)))
            zda = self._arm_solve(J[:, arm], pd[k] - J @ v_base, when)
            v = coords.velocity(z, self._full(bv[k], zda))
            a_base = coords.tangent_acceleration(q, v, self._full(ba[k], np.zeros(na)))
            drift = robot.frame_acceleration(q, v, a_base)
            zdda = self._arm_solve(J[:, arm], pdd[k] - drift, when)
            zs[k], zds[k], zdds[k] = za, zda, zdda
            if t is not None and k + 1 < n:
                dt = t[k + 1] - t[k]
                guess = za + dt * zda + 0.5 * dt * dt * zdda
            else:
                guess = za
        return PathSample(zs, zds, zdds)

    def __repr__(self) -> str:
        return f"PinocchioIK(damping={self.damping!r}, tol={self.tol!r}, max_iter={self.max_iter})"
