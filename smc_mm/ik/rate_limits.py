r"""Velocity and acceleration limits of the IK reference, kept by re-weighting the posture.

The bounds.  Arm coordinate :math:`i` keeps :math:`|\dot x_i(t)| \le f\,\bar v_i` (``f`` =
``velocity_fraction``, default 0.9; :math:`\bar v_i` the URDF ``<limit velocity>``, none where
the URDF gives none) and, when ``max_acceleration`` is given, :math:`|\ddot x_i(t)| \le
\bar a_i` (by joint name, ``default`` for the joints not named).

How the redundancy keeps them.  The reference is the exact optimum of the posture problem
of :mod:`smc_mm.ik.constrained`, whose rates solve the differentiated optimality conditions:
where the posture term dominates the curvature, the null-space part of :math:`\dot x`
minimises :math:`\dot x^T W \dot x` with :math:`W = \mathrm{diag}(w_i)` (the posture weights)
among the rates that realise the path.  So the weights decide which joints carry the
redundant motion.  When the reference with the given (uniform) weight breaks a bound, it is
solved again with weights normalised by the limits,

.. math:: w_i = w\,\bigl(\tilde v / \bar v_i\bigr)^2, \qquad
    \tilde v = \text{geometric mean of the finite } \bar v_i,

(the rates then minimise :math:`\sum_i (\dot x_i / \bar v_i)^2`: each joint moves in
proportion to its limit), and then, round after round, every weight is multiplied by
:math:`\max(\rho_i, 1/2)^2`, :math:`\rho_i` the joint's peak over its bound (joints over a bound
get stiffer, joints with room take more of the motion; at most ``_ROUNDS`` solves).  Every
round's reference is a complete, exact solution of a posture problem with constant weights:
FK equals the target to ``tol`` and the rates and accelerations are its exact derivatives.
When the last round still breaks a bound, the path cannot be followed within the limits
and :class:`~smc_mm.errors.UnreachableError` names the time, the joint, its speed (or
acceleration) and the bound.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from .two_link import where

__all__ = ["RateBounds", "limited", "rate_bounds"]

_ROUNDS = 8  # solves at most: the given weights, the normalised ones, then re-weightings


@dataclass(frozen=True)
class RateBounds:
    """Rate and acceleration bounds of the arm coordinates (``robot.arm_v_index`` order).

    Attributes:
        names: Joint names.
        velocity: URDF velocity limit [rad/s or m/s] (inf where none).
        fraction: The share of it the reference may use.
        acceleration: Bound [rad/s^2 or m/s^2] (inf where none).
        units: ``("rad", ...)`` or ``"m"`` per coordinate, for messages.

    """

    names: tuple[str, ...]
    velocity: np.ndarray
    fraction: float
    acceleration: np.ndarray
    units: tuple[str, ...]

    def violation(self, xd: np.ndarray, xdd: np.ndarray):
        """The worst excess, or None: ``(kind, sample, joint, value, bound, peaks)``.

        ``peaks`` (n,) is each joint's largest ratio of |value| to its bound (the larger of
        rate and acceleration).
        """
        vb = self.fraction * self.velocity
        with np.errstate(divide="ignore", invalid="ignore"):
            rv = np.where(np.isfinite(vb), np.abs(xd) / vb, 0.0)
            ra = np.where(np.isfinite(self.acceleration), np.abs(xdd) / self.acceleration, 0.0)
        peaks = np.maximum(rv.max(axis=0, initial=0.0), ra.max(axis=0, initial=0.0))
        if not np.any(peaks > 1.0):
            return None
        if rv.max(initial=0.0) >= ra.max(initial=0.0):
            k, i = np.unravel_index(np.argmax(rv), rv.shape)
            return "speed", int(k), int(i), float(abs(xd[k, i])), float(vb[i]), peaks
        k, i = np.unravel_index(np.argmax(ra), ra.shape)
        return "acceleration", int(k), int(i), float(abs(xdd[k, i])), self.acceleration[i], peaks

    def normalised_weights(self, w: float) -> np.ndarray:
        r"""Posture weights :math:`w (\tilde v / \bar v_i)^2` (module docs); w where no limit."""
        finite = np.isfinite(self.velocity) & (self.velocity > 0)
        if not np.any(finite):
            return np.full(self.velocity.size, w)
        vbar = float(np.exp(np.mean(np.log(self.velocity[finite]))))
        return np.where(finite, w * (vbar / np.where(finite, self.velocity, 1.0)) ** 2, w)

    def message(self, found, t, rounds: int) -> str:
        """One line: the time, the joint, its speed (acceleration) and its bound."""
        kind, k, i, value, bound, _ = found
        unit = self.units[i] + ("/s" if kind == "speed" else "/s^2")
        limit = (
            f"{self.fraction:g} x its URDF limit {self.velocity[i]:.4g} {unit} = {bound:.4g} {unit}"
            if kind == "speed"
            else f"its bound {bound:.4g} {unit} (ik.max_acceleration)"
        )
        return (
            f"end-effector path cannot be followed within the joint {kind} limits at "
            f"{where(k, t)}: {self.names[i]} needs {value:.4g} {unit}, over {limit}, after "
            f"{rounds} posture weightings (this one came closest); slow the path or change it "
            "(or raise ik.velocity_fraction / ik.max_acceleration)"
        )


def rate_bounds(robot, arm, names, revolute, options) -> RateBounds:
    """The bounds of :class:`RateBounds` from the URDF and the options.

    Raises:
        ConfigError: ``max_acceleration`` names a joint that is not an arm joint.

    """
    limits = robot.joint_limits
    velocity = np.asarray(limits.velocity, dtype=float)[np.asarray(arm)]
    acc_spec = dict(options.max_acceleration)
    default = acc_spec.pop("default", np.inf)
    for name in acc_spec:
        if name not in names:
            raise ConfigError(
                f"max_acceleration names unknown joint {name!r}; arm joints: {', '.join(names)}"
                " (or 'default')"
            )
    acceleration = np.array([acc_spec.get(n, default) for n in names], dtype=float)
    units = tuple("rad" if r else "m" for r in revolute)
    return RateBounds(tuple(names), velocity, options.velocity_fraction, acceleration, units)


def limited(solve_once, bounds: RateBounds, w: float, t):
    """Run ``solve_once(weights)`` until the bounds hold (module docs); returns its result.

    Raises:
        UnreachableError: the bounds still fail after ``_ROUNDS`` solves.

    """
    from ..errors import UnreachableError

    weights = np.full(bounds.velocity.size, w)
    found, best, first_error = None, None, None
    for rounds in range(1, _ROUNDS + 1):
        try:
            sample = solve_once(weights)
        except UnreachableError as error:
            if found is not None:
                raise UnreachableError(bounds.message(best, t, rounds - 1)) from None
            if first_error is not None or rounds > 1:
                raise first_error or error
            first_error = error  # the given weights hit a limit: try the normalised ones
            weights = bounds.normalised_weights(w)
            continue
        found = bounds.violation(sample.v, sample.a)
        if found is None:
            return sample
        if best is None or found[-1].max() < best[-1].max():
            best = found  # the message names the round that came closest
        if rounds == 1 and first_error is None:
            weights = bounds.normalised_weights(w)
        else:
            peaks = found[-1]
            weights = weights * np.maximum(peaks, 0.5) ** 2
    raise UnreachableError(bounds.message(best, t, _ROUNDS))
