r"""Plant integrators on the configuration manifold.

The plant is :math:`\dot q = q \cdot v` (Pinocchio's integrate: body-frame velocity on the
planar joint) and :math:`\dot v = \mathrm{ABA}(q, v, \mathrm{clip}(\tau, \bar\tau(v)))`, with
:math:`\tau` held by the zero-order hold over the control period and clipped to the actuator
envelope at the current speed.

- ``semi_implicit_euler``: :math:`v^+ = v + h a(q, v)`, :math:`q^+ = q \oplus h v^+` (1st order,
  symplectic-like, one ABA per step; the default).
- ``rk4``: the classical Runge-Kutta tableau in the Munthe-Kaas form (RKMK4): stages
  :math:`q_i = q \oplus \theta_i` with :math:`\theta_i` in the Lie algebra, and the algebra
  velocity :math:`\dot\theta = \mathrm{dexp}^{-1}_{-\theta}(v) = v + \tfrac12[\theta, v] +
  \tfrac1{12}[\theta, [\theta, v]]`, which keeps 4th order when the base turns (the naive
  "integrate with each stage velocity" is only 2nd order on SE(2)).

Only the planar block of the velocity has a non-zero bracket
(se(2): :math:`[(u, \alpha), (w, \beta)] = (\alpha J w - \beta J u, 0)`); 1-dof joints commute.

The schemes (:func:`semi_implicit_euler`, :func:`rkmk4`, :func:`advance`) are written once, for a
single state (nv,) or a batch (N, nv) alike: they take the plant's acceleration and the manifold's
integrate as functions.  :class:`PlantStepper` plugs in Pinocchio's ``aba`` and ``integrate`` for
one run; :mod:`smc_mm.batch` plugs in the batched ABA and
:class:`~smc_mm.robot.batch_manifold.BatchIntegrator`.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial

import numpy as np
import pinocchio as pin

from .errors import ConfigError

__all__ = ["INTEGRATORS", "PlantStepper", "advance", "dexpinv", "rkmk4", "semi_implicit_euler"]

INTEGRATORS = ("rk4", "semi_implicit_euler")

Acceleration = Callable[[np.ndarray, np.ndarray], np.ndarray]
Integrate = Callable[[np.ndarray, np.ndarray], np.ndarray]


def semi_implicit_euler(q, v, a, h: float, integrate: Integrate):
    """One semi-implicit Euler step: v+ = v + h a, then q+ = q (+) h v+ (the NEW velocity).

    Args:
        q: Configuration(s) (nq,) or (N, nq).
        v: Velocity(ies) (nv,) or (N, nv).
        a: The plant's acceleration dv/dt at (q, v), same shape as v.
        h: Step [s].
        integrate: The manifold's q (+) dq.

    Returns:
        (q+, v+), new arrays.
    """
    v = v + h * a
    return integrate(q, h * v), v


def dexpinv(theta, w, planar_v: int | None):
    """dexp^-1 on the planar block: w + [theta, w] / 2 + [theta, [theta, w]] / 12.

    Works on one tangent vector (nv,) or a batch (N, nv); returns ``w`` itself without a planar
    joint (1-dof joints commute).
    """
    if planar_v is None:
        return w
    i = planar_v
    ux, uy, a = _columns(theta[..., i : i + 3])
    wx, wy, b = _columns(w[..., i : i + 3])
    c1x, c1y = -a * wy + b * uy, a * wx - b * ux  # [theta, w]; its angular part is 0
    c2x, c2y = -a * c1y, a * c1x  # [theta, c1]
    out = w.copy()
    out[..., i] = wx + 0.5 * c1x + c2x / 12.0
    out[..., i + 1] = wy + 0.5 * c1y + c2y / 12.0
    return out


def _columns(x):
    """The three entries of a (3,) block as floats, or the three columns of an (N, 3) block.

    Floats for one state: numpy's per-element overhead would dominate the arithmetic.
    """
    return x.tolist() if x.ndim == 1 else x.T


def rkmk4(q, v, h: float, acc: Acceleration, integrate: Integrate, planar_v: int | None):
    """One Munthe-Kaas RK4 step (see module docs) for one state or a batch."""
    a1 = acc(q, v)
    k1 = v
    th = 0.5 * h * k1
    v2 = v + 0.5 * h * a1
    a2 = acc(integrate(q, th), v2)
    k2 = dexpinv(th, v2, planar_v)
    th = 0.5 * h * k2
    v3 = v + 0.5 * h * a2
    a3 = acc(integrate(q, th), v3)
    k3 = dexpinv(th, v3, planar_v)
    th = h * k3
    v4 = v + h * a3
    a4 = acc(integrate(q, th), v4)
    k4 = dexpinv(th, v4, planar_v)
    theta = (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    v_new = v + (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
    return integrate(q, theta), v_new


def advance(
    integrator: str,
    q,
    v,
    h: float,
    substeps: int,
    acc: Acceleration,
    integrate: Integrate,
    planar_v: int | None,
):
    """(q, v) after ``substeps`` steps of size h / substeps of the named integrator."""
    dt = h / substeps
    for _ in range(substeps):
        if integrator == "semi_implicit_euler":
            q, v = semi_implicit_euler(q, v, acc(q, v), dt, integrate)
        else:
            q, v = rkmk4(q, v, dt, acc, integrate, planar_v)
    return q, v


class PlantStepper:
    """Advances (q, v) of a plant over one control period with a held torque.

    Args:
        model: Pinocchio model of the true plant.
        stall, slope: Actuator envelope coefficients per velocity entry (see actuators.py).
        integrator: ``"semi_implicit_euler"`` or ``"rk4"``.
        planar_v: First v index of the planar root joint, or ``None``.

    Attributes:
        integrate: ``pin.integrate`` bound to the model: integrate(q, dq).
    """

    def __init__(self, model, stall, slope, integrator: str, planar_v: int | None) -> None:
        if integrator not in INTEGRATORS:
            raise ConfigError(f"unknown integrator {integrator!r}; valid: {', '.join(INTEGRATORS)}")
        self.model = model
        self.data = model.createData()
        self.stall = np.asarray(stall, dtype=float)
        self.slope = np.asarray(slope, dtype=float)
        self.limited = bool(np.isfinite(self.stall).any())
        self.integrator = integrator
        self.planar_v = planar_v
        self.integrate = partial(pin.integrate, model)
        # Per-step clipping runs on floats over the limited coordinates only (few of them).
        self._limits = [
            (i, float(self.stall[i]), float(self.slope[i]))
            for i in np.flatnonzero(np.isfinite(self.stall)).tolist()
        ]

    def applied(self, tau, v):
        """Torque the actuators deliver at speed v for command tau.

        The float twin of :meth:`smc_mm.actuators.ActuatorLimits.apply` (for the per-step loop;
        ``tests/test_step_physics.py`` checks both against the envelope worked out by hand).
        Returns ``tau`` itself when no coordinate is clipped, else a new array.
        """
        if not self._limits:
            return tau
        tl = None
        for i, stall, slope in self._limits:
            bound = stall - slope * abs(float(v[i]))
            if bound < 0.0:
                bound = 0.0
            ti = float(tau[i])
            if ti > bound or ti < -bound:
                if tl is None:
                    tl = tau.tolist()
                tl[i] = bound if ti > 0.0 else -bound
        return tau if tl is None else np.array(tl)

    def acceleration(self, q, v, tau, disturbance=None):
        """dv/dt of the plant under command tau (clipped at speed v) plus an external torque."""
        applied = self.applied(tau, v)
        if disturbance is not None:
            applied = applied + disturbance
        return pin.aba(self.model, self.data, q, v, applied)

    def bracket(self, x, y):
        """Lie bracket [x, y] of two tangent vectors (non-zero only on the planar block)."""
        out = np.zeros_like(y)
        if self.planar_v is not None:
            i = self.planar_v
            a, b = x[i + 2], y[i + 2]
            out[i] = -a * y[i + 1] + b * x[i + 1]
            out[i + 1] = a * y[i] - b * x[i]
        return out

    def step(self, q, v, tau, h: float, substeps: int = 1, disturbance=None):
        """(q, v) after ``substeps`` steps of size h / substeps with torque tau held.

        ``disturbance`` (nv,) is an external generalized force added after the clip [N, N m].
        """

        def acc(q, v):
            return self.acceleration(q, v, tau, disturbance)

        return advance(self.integrator, q, v, h, substeps, acc, self.integrate, self.planar_v)
