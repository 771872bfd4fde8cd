r"""Inverse kinematics for any arm: exact task, joint limits, posture, exact time derivatives.

The base coordinates :math:`z_b(t)` come from the base path; the arm coordinates
:math:`x(t) \in \mathbb{R}^n` are DEFINED, at every time, as the solution of

.. math::
    \min_x\; V(x) = \tfrac{w}{2}\lVert x - \bar x\rVert^2
        - \beta \sum_{i\ \text{bounded}} \Bigl[\ln\frac{x_i - \ell_i}{u_i - \ell_i}
        + \ln\frac{u_i - x_i}{u_i - \ell_i}\Bigr]
    \quad\text{s.t.}\quad r(x, t) = 0,

with :math:`r = [p(x, z_b) - p^*(t);\ \log_3(R^{*T} R(x, z_b))]` (the position of the
end-effector frame, and its world orientation when one is asked for), :math:`\bar x` the rest
posture, and :math:`(\ell_i, u_i)` the URDF limits shrunk by the margin
(:mod:`smc_mm.ik.options`).  The posture term resolves the redundancy; the log barrier keeps
every bounded joint strictly inside its margin and pushes it toward mid-range (limit
avoidance).  The optimum satisfies the first-order conditions

.. math:: F(x, \lambda, t) = \begin{bmatrix} \nabla V(x) + \tilde J(x, z_b)^T \lambda \\
    r(x, t) \end{bmatrix} = 0,

where :math:`\tilde J` is the task rows of the world-aligned frame Jacobian (on
:math:`r = 0` its rows span the same space as :math:`\partial r / \partial x`).  While the KKT
matrix :math:`K = \partial F / \partial(x, \lambda)` is regular, :math:`x(t)` is a smooth
function of time, and its derivatives follow from differentiating :math:`F = 0` along
:math:`c(t) = (x, \lambda, z_b, p^*)` (implicit function theorem):

.. math::
    K \begin{bmatrix}\dot x\\ \dot\lambda\end{bmatrix} = -\partial_t F, \qquad
    K \begin{bmatrix}\ddot x\\ \ddot\lambda\end{bmatrix}
        = -\frac{d^2}{ds^2} F\bigl(x + s\dot x,\ \lambda + s\dot\lambda,\
            z_b + s\dot z_b + \tfrac{s^2}{2}\ddot z_b,\
            p^* + s\dot p^* + \tfrac{s^2}{2}\ddot p^*\bigr)\Big|_{s=0}.

The task rows of these equations are :math:`A\dot x = \dot p^* - A_b \dot z_b` and
:math:`A\ddot x = \ddot p^* - \dot J \dot q` (the rates realise the path's velocity and
acceleration exactly); the other rows are the time derivatives of the optimality condition,
so :math:`(\dot x, \ddot x)` are the time derivatives of the positions (to the accuracy below),
continuous from sample to sample.

Numerics.  Positions: on paths of more than a few coarse steps, the solution is followed one
sample at a time only every ``_COARSE`` = 20 ms; every sample is then finished at once by
Newton from a quintic Hermite interpolant of the nodes (:mod:`smc_mm.ik.sample_newton`).  The
sample-by-sample solver (the nodes, short paths, and the fallback when any sample does not
settle): chord Newton on :math:`F = 0` from a cubic extrapolation of the previous samples with
a kept inverse of :math:`K` (refreshed when a step does not contract), with a
fraction-to-boundary rule; it stops when the task residual and the step are below ``tol``
(default 1e-12 m / rad).  The first sample, and any sample where Newton stalls, first reaches
the target by damped Gauss-Newton inside the bounds, then polishes by Newton.
:math:`K` and the base part of :math:`\partial_t F` are in closed form from one Jacobian
(:mod:`smc_mm.ik.curvature`); the rates and accelerations of all samples are solved together
(:mod:`smc_mm.ik.derivatives`).  The joint rate and acceleration bounds are kept by
re-weighting the posture (:mod:`smc_mm.ik.rate_limits`).

A target the limited arm cannot reach, or a singular arm, is one :class:`UnreachableError`
naming the time, the joint(s) at their bounds and the distance left (from a bounded least
squares of the task residual, a local minimum).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..errors import ConfigError, UnreachableError
from ..trajectories.sample import PathSample, as_times
from .curvature import chain_kinds
from .derivatives import frame_state, kkt_matrices, path_derivatives, task_rows
from .options import IKOptions, joint_bounds
from .rate_limits import limited, rate_bounds
from .reach import closest_reach
from .sample_newton import hermite, newton_all
from .two_link import where

__all__ = ["ConstrainedIK"]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_MIN_SV_RATIO = 1e-6
_COARSE = 0.02  # spacing of the samples followed one by one [s] (sample_newton)


class ConstrainedIK:
    """Arm coordinates, rates and accelerations along an end-effector path (module docs).

    Args:
        robot: The robot model (planar or fixed base).
        options: :class:`~smc_mm.ik.IKOptions` (margin, orientation, posture, weights, tol).
        q_arm_init: Rest posture and first guess [rad or m], (n_arm,), for the joints that
            neither ``options.posture`` nor ``robot.posture`` place (default 0.5 each; a
            ``robot.posture`` that is all zeros, the URDF zero, is not used).  A rest value
            outside the bounds less the margin (or within 1 % of the band's edges) is
            replaced by the middle of the band.

    Raises:
        ConfigError: no arm joints, an unknown joint in ``options.posture``, a rest posture
            or ``q_arm_init`` of the wrong shape, a bounded joint with an empty range.

    """

    def __init__(self, robot, options: IKOptions | None = None, q_arm_init=None) -> None:
        self.robot = robot
        self.options = options if options is not None else IKOptions()
        self.arm = np.asarray(robot.arm_v_index, dtype=np.intp)
        self.nb = int(robot.base.nv)
        n = self.arm.size
        if n == 0:
            raise ConfigError("ConstrainedIK needs at least one arm joint; the robot has none")
        self.bounds = joint_bounds(robot, self.options.margin)
        b = self.bounds
        empty = np.flatnonzero(b.bounded & ~(b.inner_upper > b.inner_lower))
        if empty.size:
            i = int(empty[0])
            raise ConfigError(
                f"joint {b.names[i]} has an empty range [{b.lower[i]}, {b.upper[i]}]: "
                "lock it instead of controlling it"
            )
        self.rest = self._rest_posture(q_arm_init)
        self.w = self.options.posture_weight
        self.beta = self.options.limit_weight
        self.fid = robot.ee_frame_id
        self.revolute = chain_kinds(robot, self.arm)
        self.rate_bounds = rate_bounds(robot, self.arm, b.names, self.revolute, self.options)
        self._set_rows(np.arange(3), None)

    # -- set-up ------------------------------------------------------------------------
    def _rest_posture(self, q_arm_init) -> np.ndarray:
        n, b = self.arm.size, self.bounds
        if q_arm_init is None:
            rest = np.full(n, 0.5)
        else:
            rest = np.asarray(q_arm_init, dtype=float)
            if rest.shape != (n,) or not np.all(np.isfinite(rest)):
                raise ConfigError(
                    f"q_arm_init must be {n} finite arm coordinates ({', '.join(b.names)}), "
                    f"got {np.asarray(q_arm_init).tolist()!r}"
                )
            rest = rest.copy()
        posture = getattr(self.robot, "posture", None)
        if posture is not None and not callable(posture):
            robot_rest = self.robot.coords.coordinates(np.asarray(posture, dtype=float))[self.arm]
            if np.any(robot_rest != 0.0):  # an all-zero posture is the URDF zero: a stretched arm
                rest = robot_rest
        for name, value in self.options.posture.items():
            if name not in b.names:
                raise ConfigError(
                    f"posture names unknown joint {name!r}; arm joints: {', '.join(b.names)}"
                )
            rest[b.names.index(name)] = value
        lo, hi = np.where(b.bounded, b.inner_lower, 0.0), np.where(b.bounded, b.inner_upper, 0.0)
        span = hi - lo  # zero on unbounded (continuous) joints: no inf - inf
        middle = 0.5 * (lo + hi)
        outside = (rest < lo + 0.01 * span) | (rest > hi - 0.01 * span)
        return np.where(b.bounded & outside, middle, rest)

    def _set_rows(self, prow: np.ndarray, rstar: np.ndarray | None) -> None:
        """Task rows: kept position rows, then the angular rows when an orientation is held."""
        self.prow = prow
        self._off = np.array([i for i in range(3) if i not in prow], dtype=np.intp)
        self._rstar = rstar
        self.rows = prow if rstar is None else np.concatenate([prow, [3, 4, 5]])

    # -- kinematics and the optimality conditions -----------------------------------------
    def _z(self, zb, xa) -> np.ndarray:
        z = np.empty(self.robot.nv)
        z[: self.nb] = zb
        z[self.arm] = xa
        return z

    def _kin(self, z):
        """(position, rotation, 6 x nv world-aligned Jacobian) of the ee frame at z."""
        model, data = self.robot.model, self.robot.data
        q = self.robot.coords.configuration(z)
        pin.computeJointJacobians(model, data, q)
        M = pin.updateFramePlacement(model, data, self.fid)
        J = pin.getFrameJacobian(model, data, self.fid, _LWA)
        return M.translation.copy(), M.rotation.copy(), J.copy()

    def _grad(self, x) -> np.ndarray:
        b = self.bounds
        g = self.w * (x - self.rest)
        lo, hi = x - b.inner_lower, b.inner_upper - x
        return g + self.beta * np.where(b.bounded, 1.0 / hi - 1.0 / lo, 0.0)

    def _hess_diag(self, x) -> np.ndarray:
        b = self.bounds
        lo, hi = x - b.inner_lower, b.inner_upper - x
        return self.w + self.beta * np.where(b.bounded, 1.0 / lo**2 + 1.0 / hi**2, 0.0)

    def _residual(self, p, R, pstar) -> np.ndarray:
        rp = (p - pstar)[self.prow]
        if self._rstar is None:
            return rp
        return np.concatenate([rp, pin.log3(self._rstar.T @ R)])

    def _dr(self, R, J, cols) -> np.ndarray:
        """Exact derivative of the residual along the Pinocchio velocity columns ``cols``."""
        d = J[self.prow][:, cols]
        if self._rstar is None:
            return d
        jlog = pin.Jlog3(self._rstar.T @ R)
        return np.vstack([d, jlog @ R.T @ J[3:, cols]])

    def _F(self, xa, lam, zb, pstar, kin=None) -> tuple[np.ndarray, tuple]:
        if kin is None:
            kin = self._kin(self._z(zb, xa))
        p, R, J = kin
        top = self._grad(xa) + J[self.rows][:, self.arm].T @ lam
        return np.concatenate([top, self._residual(p, R, pstar)]), kin

    def _kkt(self, xa, lam, zb, kin) -> np.ndarray:
        """The KKT matrix K = dF/d(x, lambda) at one point (curvature in closed form)."""
        _, R, J = kin
        return kkt_matrices(self, J[None], R[None], lam[None], xa[None])[0]

    # -- position solvers ----------------------------------------------------------------
    def _step_limit(self, x, dx) -> float:
        b = self.bounds
        room = np.where(dx < 0, x - b.inner_lower, b.inner_upper - x)  # inf when unbounded
        need = np.abs(dx)
        hit = need > 0.99 * room
        if not np.any(hit):
            return 1.0
        return float(np.min(0.99 * room[hit] / need[hit]))

    def _pressed(self, x) -> bool:
        """Whether a coordinate is within 1e-10 of its bound (Newton is pushing it out)."""
        b = self.bounds
        return bool(np.any(np.minimum(x - b.inner_lower, b.inner_upper - x) < 1e-10))

    def _newton(self, x, lam, zb, pstar, K, iters, max_step=np.inf):
        """Newton on F = 0 from (x, lam); returns (x, lam, kin, converged).

        With ``K`` None the KKT matrix is formed at every iterate (Newton); else ``K`` (the
        inverse of a nearby one) is kept (chord Newton, linear convergence at the rate of
        its distance to the true one) and a step that does not contract ends the attempt.
        """
        n, tol = self.arm.size, self.options.tol
        kin, last = None, np.inf
        for _ in range(iters):
            F, kin = self._F(x, lam, zb, pstar)
            if K is None:
                try:
                    step = np.linalg.solve(self._kkt(x, lam, zb, kin), -F)
                except np.linalg.LinAlgError:
                    return x, lam, kin, False
            else:
                step = -(K @ F)
            dx = step[:n]
            norm = float(np.max(np.abs(dx)))
            if K is not None and norm > 0.5 * last:
                return x, lam, kin, False  # the kept matrix is too far off
            last = norm
            alpha = min(self._step_limit(x, dx), max_step / max(norm, 1e-300))
            x = x + alpha * dx
            lam = lam + alpha * step[n:]
            if alpha < 1.0 and self._pressed(x):
                return x, lam, kin, False  # driven into a bound: the target needs more
            if alpha == 1.0 and norm <= tol and float(np.max(np.abs(F[n:]))) <= 10 * tol:
                return x, lam, kin, True
        return x, lam, kin, False

    def _polish(self, x, zb, pstar, iters):
        """Reach the target inside the bounds, then Newton from there (first sample, rescue)."""
        x, dist, _ = closest_reach(self, x, zb, pstar)
        if dist > 1e-6:
            return x, None, None, False
        p, R, J = self._kin(self._z(zb, x))
        A = J[self.rows][:, self.arm]
        lam = -np.linalg.lstsq(A.T, self._grad(x), rcond=None)[0]
        return self._newton(x, lam, zb, pstar, None, iters, max_step=0.2)

    # -- the path ------------------------------------------------------------------------
    def solve(self, ee: PathSample, base: PathSample | None = None, t=None) -> PathSample:
        """Arm coordinates, rates and accelerations along a world end-effector target.

        Args:
            ee: World target [m, m/s, m/s^2], (N, 3).
            base: Base pose (x, y, yaw) with derivatives, (N, 3); None for a fixed base.
            t: Times [s], (N,), naming the failing time in errors and spacing the warm start.

        Returns:
            ``PathSample(z_arm, zd_arm, zdd_arm)``, each (N, n_arm).

        Raises:
            ConfigError: shapes disagree.
            UnreachableError: the limited arm cannot follow the target, or is singular.

        """
        ee = PathSample(*(np.asarray(a, dtype=float) for a in ee))
        n_s = ee.p.shape[0] if ee.p.ndim == 2 else -1
        for name, arr in zip("pva", ee):
            if arr.shape != (n_s, 3):
                raise ConfigError(f"ee sample {name} must have shape (N, 3), got {arr.shape}")
        if self.nb:
            if base is None:
                raise ConfigError(f"robot has a {self.robot.base.kind} base: pass a base sample")
            zb_all = [np.asarray(a, dtype=float)[:, : self.nb] for a in base]
            if any(a.shape != (n_s, self.nb) for a in zb_all):
                raise ConfigError(f"base sample must have shape ({n_s}, 3)")
        else:
            zb_all = [np.zeros((n_s, 0))] * 3
        if t is not None:
            t = as_times(t)
            if t.shape != (n_s,):
                raise ConfigError(f"t must have shape ({n_s},), got {t.shape}")
        w = self.options.posture_weight

        def once(weights):
            self.w = weights
            return self._solve_once(ee, zb_all, t)

        try:
            return limited(once, self.rate_bounds, w, t)
        finally:
            self.w = w

    def _solve_once(self, ee, zb_all, t) -> PathSample:
        """The reference with the current posture weights (no rate bounds)."""
        self._set_rows(np.arange(3), None)
        X, lam, frame = self._all_positions(ee, zb_all, t)
        if frame is None:
            frame = frame_state(self, self._configurations(X, zb_all[0]))
        self._check(frame, ee.p, t)
        xd, xdd, _, _ = path_derivatives(self, X, lam, ee, zb_all, frame)
        return PathSample(X, xd, xdd)

    def _configurations(self, X, zb) -> np.ndarray:
        Z = np.zeros((X.shape[0], self.robot.nv))
        Z[:, : self.nb] = zb
        Z[:, self.arm] = X
        return self.robot.coords.configuration(Z)

    def _all_positions(self, ee, zb_all, t):
        """Positions and multipliers of every sample: coarse, interpolated, Newton at once.

        :mod:`smc_mm.ik.sample_newton`; returns ``(X, lam, frame or None)``.  A path too short
        or too coarse for it, unordered times, or any trouble (a coarse node out of reach, a
        sample Newton does not settle) is solved sample by sample on the fine grid instead.
        """
        n_s = ee.p.shape[0]
        stride = 0
        if t is not None and n_s > 1:
            dt = float(np.median(np.diff(t)))
            stride = int(round(_COARSE / dt)) if dt > 0.0 else 0
        if stride < 2 or n_s < 4 * stride:
            return *self._positions(ee, zb_all, t), None
        c = np.unique(np.r_[np.arange(0, n_s, stride), n_s - 1])
        tc = t[c]
        if np.any(np.diff(tc) <= 0.0):
            return *self._positions(ee, zb_all, t), None
        sub = PathSample(ee.p[c], ee.v[c], ee.a[c])
        zbc = [a[c] for a in zb_all]
        try:
            Xc, Lc = self._positions(sub, zbc, tc)
            frame = frame_state(self, self._configurations(Xc, zbc[0]))
            self._check(frame, sub.p, tc)
        except UnreachableError:
            return *self._positions(ee, zb_all, t), None
        xd, xdd, ld, ldd = path_derivatives(self, Xc, Lc, sub, zbc, frame)
        guess = hermite(tc, Xc, xd, xdd, t), hermite(tc, Lc, ld, ldd, t)
        b = self.bounds
        x0 = np.clip(guess[0], b.inner_lower + 1e-9, b.inner_upper - 1e-9)
        out = newton_all(self, x0, guess[1], zb_all[0], ee.p)
        if out is None:
            return *self._positions(ee, zb_all, t), None
        return out

    def _positions(self, ee, zb_all, t):
        """Arm coordinates and multipliers of every sample, in time order (module docs)."""
        n_s, n = ee.p.shape[0], self.arm.size
        X = np.empty((n_s, n))
        x, lam, K, kin = self._first(self.rest.copy(), zb_all[0][0], ee.p[0], where(0, t))
        Lam = np.empty((n_s, lam.size))
        X[0], Lam[0] = x, lam
        Kinv = np.linalg.inv(K)
        b, iters = self.bounds, self.options.max_iter
        steps = np.diff(t) if t is not None else np.zeros(max(n_s - 1, 0))
        order = _orders(steps)
        for k in range(1, n_s):
            zb, pstar = zb_all[0][k], ee.p[k]
            guess, lam_guess = _extrapolate(X, k, order[k]), _extrapolate(Lam, k, order[k])
            x = X[k - 1]  # the guess may not cross a bound: go at most halfway there
            guess = np.clip(guess, 0.5 * (x + b.inner_lower), 0.5 * (x + b.inner_upper))
            xn, ln, ok = self._track(guess, lam_guess, zb, pstar, Kinv, iters)
            if not ok:  # refresh the kept matrix at the last solution, then try again
                kin = self._kin(self._z(zb_all[0][k - 1], x))
                Kinv = np.linalg.inv(self._kkt(x, Lam[k - 1], zb_all[0][k - 1], kin))
                xn, ln, kin, ok = self._newton(guess, lam_guess, zb, pstar, Kinv, iters)
            if not ok:
                xn, ln, kin, ok = self._polish(x, zb, pstar, 4 * iters)
                if ok:
                    Kinv = np.linalg.inv(self._kkt(xn, ln, zb, kin))
            if not ok:
                frame = frame_state(self, self._configurations(X[:k], zb_all[0][:k]))
                self._check(frame, ee.p[:k], t)
                self._unreachable(x, zb, pstar, where(k, t))
            X[k], Lam[k] = xn, ln
        return X, Lam

    def _track(self, x, lam, zb, pstar, Kinv, iters):
        """Chord Newton with the kept inverse Kinv, lean: the hot loop of :meth:`_positions`.

        Same iteration and stopping rule as :meth:`_newton` with a kept matrix; anything
        unusual (a step that does not contract or would leave the bounds) returns not
        converged and :meth:`_positions` takes the careful path.
        """
        model, data, fid, coords = self.robot.model, self.robot.data, self.fid, self.robot.coords
        n, tol, b = self.arm.size, self.options.tol, self.bounds
        z = self._z(zb, x)
        q = coords.configuration(z)
        lin, zlin, ang = coords.q_lin, coords.z_lin, coords.z_ang
        cos_i, sin_i = coords.cos_idx, coords.sin_idx
        rows, prow, arm, rstar = self.rows, self.prow, self.arm, self._rstar
        gap = float(np.min(np.minimum(x - b.inner_lower, b.inner_upper - x)))
        last = np.inf
        for _ in range(iters):
            z[arm] = x
            q[lin] = z[zlin]
            if ang.size:
                q[cos_i] = np.cos(z[ang])
                q[sin_i] = np.sin(z[ang])
            pin.computeJointJacobians(model, data, q)
            M = pin.updateFramePlacement(model, data, fid)
            A = pin.getFrameJacobian(model, data, fid, _LWA)[rows][:, arm]
            g = self.w * (x - self.rest) + self.beta * (
                1.0 / (b.inner_upper - x) - 1.0 / (x - b.inner_lower)
            )
            r = (M.translation - pstar)[prow]
            if rstar is not None:
                r = np.concatenate([r, pin.log3(rstar.T @ M.rotation)])
            step = Kinv @ np.concatenate([g + A.T @ lam, r])
            norm = float(np.max(np.abs(step[:n])))
            if norm > 0.5 * last or norm > 0.5 * gap:
                return x, lam, False
            last = norm
            x = x - step[:n]
            lam = lam - step[n:]
            if norm <= tol and float(np.max(np.abs(r))) <= 10 * tol:
                return x, lam, True
        return x, lam, False

    def _first(self, x, zb, pstar, when):
        """The first sample: choose the task rows and the orientation, reach, polish."""
        p, R, J = self._kin(self._z(zb, x))
        moving = np.linalg.norm(J[:3][:, self.arm], axis=1) > 1e-10
        self._set_rows(np.flatnonzero(moving), None)
        iters = 10 * self.options.max_iter
        orient = self.options.orientation
        if orient == "initial":
            x, lam, kin, ok = self._polish(x, zb, pstar, iters)
            if not ok:
                self._unreachable(x, zb, pstar, when)
            self._set_rows(self.prow, kin[1].copy())
        elif orient != "none":
            self._set_rows(self.prow, pin.rpy.rpyToMatrix(*orient))
        x, lam, kin, ok = self._polish(x, zb, pstar, iters)
        if not ok:
            self._unreachable(x, zb, pstar, when)
        return x, lam, self._kkt(x, lam, zb, kin), kin

    def _check(self, frame, pstar, t) -> None:
        """The rows the arm cannot move must already match; the task must not be singular."""
        J, P, R = frame
        off = self._off
        far = np.zeros(P.shape[0], dtype=bool)
        if off.size:
            far = np.max(np.abs((P - pstar)[:, off]), axis=1) > 1e-9
        s = np.linalg.svd(task_rows(self, J, R)[:, :, self.arm], compute_uv=False)
        singular = s[:, -1] <= _MIN_SV_RATIO * s[:, 0]
        if not (np.any(far) or np.any(singular)):
            return
        k = int(np.argmax(far | singular))
        when = where(k, t)
        if far[k]:
            d = float(np.linalg.norm((P[k] - pstar[k])[off]))
            raise UnreachableError(
                f"end-effector target out of reach at {when}: it is {d:.4g} m off the set the "
                f"arm can reach (the arm cannot move its end effector along world "
                f"{', '.join('xyz'[i] for i in off)})"
            )
        raise UnreachableError(
            f"end-effector target at a singular arm configuration at {when}: "
            f"singular-value ratio {s[k, -1] / s[k, 0]:.2e} of the task Jacobian "
            f"< {_MIN_SV_RATIO:.0e}"
        )

    def _unreachable(self, x, zb, pstar, when) -> None:
        from .reach import unreachable_message

        raise UnreachableError(unreachable_message(self, x, zb, pstar, when))

    def __repr__(self) -> str:
        return f"ConstrainedIK({self.options!r})"


def _orders(steps: np.ndarray) -> np.ndarray:
    """How many of the rows before sample k lie on an even grid ending at t_k (1 to 4)."""
    n_s = steps.size + 1
    order = np.ones(n_s, dtype=np.intp)
    for k in range(2, n_s):
        h = steps[k - 1]
        same = 1
        while h > 0.0 and same < min(k, 4) and abs(steps[k - 1 - same] - h) <= 1e-9 * h:
            same += 1
        order[k] = same if h > 0.0 else 0
    order[1] = 1 if n_s > 1 and steps[0] > 0.0 else 0
    return order


def _extrapolate(X: np.ndarray, k: int, order: int) -> np.ndarray:
    """Guess of row k from the ``order`` rows before it on an even grid (:func:`_orders`).

    Cubic through four rows (error h^4 times the fourth derivative), lower order where the
    last steps differ, the last row where the time stands still.
    """
    if order >= 4:
        return 4.0 * X[k - 1] - 6.0 * X[k - 2] + 4.0 * X[k - 3] - X[k - 4]
    if order == 3:
        return 3.0 * X[k - 1] - 3.0 * X[k - 2] + X[k - 3]
    if order == 2:
        return 2.0 * X[k - 1] - X[k - 2]
    return X[k - 1].copy()
