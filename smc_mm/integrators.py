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
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .errors import ConfigError

__all__ = ["INTEGRATORS", "PlantStepper"]

INTEGRATORS = ("rk4", "semi_implicit_euler")


class PlantStepper:
    """Advances (q, v) of a plant over one control period with a held torque.

    Args:
        model: Pinocchio model of the true plant.
        stall, slope: Actuator envelope coefficients per velocity entry (see actuators.py).
        integrator: ``"semi_implicit_euler"`` or ``"rk4"``.
        planar_v: First v index of the planar root joint, or ``None``.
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
        # Per-step clipping runs on floats over the limited coordinates only (few of them).
        self._limits = [
            (i, float(self.stall[i]), float(self.slope[i]))
            for i in np.flatnonzero(np.isfinite(self.stall)).tolist()
        ]

    def applied(self, tau, v):
        """Torque the actuators deliver at speed v for command tau.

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

    def acceleration(self, q, v, tau):
        """dv/dt of the plant under command tau (clipped at speed v)."""
        return pin.aba(self.model, self.data, q, v, self.applied(tau, v))

    def bracket(self, x, y):
        """Lie bracket [x, y] of two tangent vectors (non-zero only on the planar block)."""
        out = np.zeros_like(y)
        if self.planar_v is not None:
            i = self.planar_v
            a, b = x[i + 2], y[i + 2]
            out[i] = -a * y[i + 1] + b * x[i + 1]
            out[i + 1] = a * y[i] - b * x[i]
        return out

    def _dexpinv(self, theta, w):
        """dexp^-1: w + [theta, w] / 2 + [theta, [theta, w]] / 12 (planar block only)."""
        if self.planar_v is None:
            return w
        i = self.planar_v
        ux, uy, a = float(theta[i]), float(theta[i + 1]), float(theta[i + 2])
        wx, wy, b = float(w[i]), float(w[i + 1]), float(w[i + 2])
        c1x, c1y = -a * wy + b * uy, a * wx - b * ux  # [theta, w]; its angular part is 0
        c2x, c2y = -a * c1y, a * c1x  # [theta, c1]
        out = w.copy()
        out[i] = wx + 0.5 * c1x + c2x / 12.0
        out[i + 1] = wy + 0.5 * c1y + c2y / 12.0
        return out

    def step(self, q, v, tau, h: float, substeps: int = 1):
        """(q, v) after ``substeps`` steps of size h / substeps with torque tau held."""
        dt = h / substeps
        model = self.model
        if self.integrator == "semi_implicit_euler":
            for _ in range(substeps):
                v = v + dt * self.acceleration(q, v, tau)
                q = pin.integrate(model, q, dt * v)
            return q, v
        for _ in range(substeps):
            q, v = self._rkmk4(q, v, tau, dt)
        return q, v

    def _rkmk4(self, q, v, tau, h):
        acc = self.acceleration
        a1 = acc(q, v, tau)
        k1 = v
        th = 0.5 * h * k1
        v2 = v + 0.5 * h * a1
        a2 = acc(pin.integrate(self.model, q, th), v2, tau)
        k2 = self._dexpinv(th, v2)
        th = 0.5 * h * k2
        v3 = v + 0.5 * h * a2
        a3 = acc(pin.integrate(self.model, q, th), v3, tau)
        k3 = self._dexpinv(th, v3)
        th = h * k3
        v4 = v + h * a3
        a4 = acc(pin.integrate(self.model, q, th), v4, tau)
        k4 = self._dexpinv(th, v4)
        theta = (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        v_new = v + (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
        return pin.integrate(self.model, q, theta), v_new
