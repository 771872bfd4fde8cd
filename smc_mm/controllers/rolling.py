r"""Eq. 12's feedback in reduced coordinates, for a differential-drive base.

Used by every :class:`~smc_mm.controllers.Controller` whose model has a diff-drive base
(``model.rolling`` set).  Per control step:

1. **Base path to wheel-speed references.**  Kanayama's law (:mod:`smc_mm.bases.kanayama`) runs
   on the MEASURED base pose: the reference posture is the base path's sample (tracked
   coordinates base x, y, yaw of the reference, moved to the axle midpoint :math:`c`), the
   measured one comes from :math:`q`; it returns :math:`(v_d, \omega_d)` and their exact time
   derivatives, turned into wheel rates :math:`\eta_d = (\omega_{r,d}, \omega_{l,d})` and
   :math:`\dot\eta_d` by the inverse of :math:`V, \Omega` (``DiffDriveProjection.wheel_rates``).
2. **Errors in reduced coordinates.**  The wheels are velocity-controlled: their position error
   is set to 0 and their rate error is :math:`\dot e_w = \eta - \eta_d`, so the sliding
   surface of a wheel is :math:`s_w = \eta - \eta_d` and the law's desired acceleration becomes
   :math:`u_w = \dot\eta_d - \lambda s_w - k\varphi(s_w/\Phi)` (SMC; :math:`\dot s_w = -\lambda
   s_w - k\varphi` with a perfect model) or :math:`u_w = \dot\eta_d - K_d s_w` (computed
   torque).  Arm joints keep :math:`e = q_r - q_{r,d}`, :math:`s = \dot e + \lambda e`.  The
   base coordinates have no surface (their entries of :math:`u` are unused).
3. **Feedback.**  :math:`\tau = Q^{-1}(P u - \xi) = S^T(M S u + h) = S^T\,\mathrm{RNEA}(q, v,
   S u)` with :math:`u` the reduced desired acceleration (every non-root entry); one RNEA call,
   :math:`Q = S^T B = I` and :math:`\dot S = 0` (module docs of :mod:`smc_mm.bases.diff_drive`).
   The root entries of the returned torque are 0 (the root is unactuated).

Plain floats per step, as in :mod:`smc_mm.controllers.base`: the reference of the engine's
kernels over lanes (:mod:`smc_mm.engine.rolling_kernels`: the same steps compiled, every lane in
one call), and what it runs for models those kernels do not support.  Steps 1 and 2's wheel
references are one function for both (:func:`~smc_mm.engine.rolling_kernels.wheel_references`,
run here as plain Python on lists), as is Kanayama's law
(:func:`~smc_mm.bases.kanayama.kanayama_commands`).
"""

from __future__ import annotations

import math
from operator import sub as _sub

import numpy as np
import pinocchio as pin

from ..engine.rolling_kernels import rolling_table, wheel_references

__all__ = ["RollingFeedback"]

_WHEEL_REFERENCES = wheel_references.py_func  # plain Python on lists (module docs)


class RollingFeedback:
    """Tracking errors and inverse dynamics of a controller on a diff-drive model.

    Args:
        model: The controller's nominal :class:`~smc_mm.robot.RobotModel` (``rolling`` set).
        pin_model, pin_data: Its Pinocchio model and the controller's own data.
        passive: The passive joint torque the nominal model knows (subtracted from RNEA
            before the projection), or ``None``.
    """

    def __init__(self, model, pin_model, pin_data, passive=None) -> None:
        self._passive = passive
        proj = model.rolling
        self.projection = proj
        self._pin_model, self._pin_data = pin_model, pin_data
        self.nv = model.nv
        self._ir, self._il = proj.wheel_v
        (self._s0r, self._s0l), (self._s1r, self._s1l), (self._s2r, self._s2l) = proj._sb
        table, index = rolling_table(model)
        self.table, self.index = table, index
        self._table, self._index = table.tolist(), index.tolist()
        # Arm coordinates: (v index, q index) of 1-dof joints, (v index, cos index, sin index) of
        # continuous ones.
        cm = model.coords
        ang = {int(iv): (int(c), int(s)) for iv, c, s in zip(cm.z_ang, cm.cos_idx, cm.sin_idx)}
        lin = {int(iv): int(iq) for iv, iq in zip(cm.z_lin, cm.q_lin)}
        self._arm_lin = [(i, lin[i]) for i in model.arm_v_index.tolist() if i in lin]
        self._arm_ang = [(i, *ang[i]) for i in model.arm_v_index.tolist() if i in ang]
        self.unsurfaced = np.array([0, 1, 2, self._ir, self._il], dtype=np.intp)

    def wheel_references(self, ql, vl, zr, zdr, zddr):
        """Wheel-rate references (eta_r, eta_l) and their rates from Kanayama's law [rad/s(^2)].

        :func:`smc_mm.engine.rolling_kernels.wheel_references` run as plain Python on lists
        (the engine's kernels over lanes run it compiled).

        Args:
            ql: Measured configuration (list of nq floats).
            vl: Measured velocity (list of nv floats).
            zr: Reference coordinates (base x, y, yaw first).
            zdr: Their rates.
            zddr: Their accelerations.
        """
        return _WHEEL_REFERENCES(self._table, self._index, ql, vl, zr, zdr, zddr)

    def errors(self, q, v, z_ref, zd_ref, zdd_ref):
        """(e, edot, zdd_d): three lists of nv floats in reduced coordinates (module docs)."""
        if not isinstance(z_ref, list):
            z_ref = np.asarray(z_ref, dtype=float).tolist()
            zd_ref = np.asarray(zd_ref, dtype=float).tolist()
        if not isinstance(zdd_ref, list):
            zdd_ref = np.asarray(zdd_ref, dtype=float).tolist()
        ql, vl = q.tolist(), v.tolist()
        er, el, ddr, ddl = self.wheel_references(ql, vl, z_ref, zd_ref, zdd_ref)
        n = self.nv
        e = [0.0] * n
        ed = list(map(_sub, vl, zd_ref))
        zdd = list(zdd_ref)
        for i, iq in self._arm_lin:
            e[i] = ql[iq] - z_ref[i]
        for i, ic, is_ in self._arm_ang:
            e[i] = (math.atan2(ql[is_], ql[ic]) - z_ref[i] + math.pi) % (2.0 * math.pi) - math.pi
        ir, il = self._ir, self._il
        ed[0] = ed[1] = ed[2] = 0.0
        zdd[0] = zdd[1] = zdd[2] = 0.0
        ed[ir], ed[il] = vl[ir] - er, vl[il] - el
        zdd[ir], zdd[il] = ddr, ddl
        return e, ed, zdd

    def inverse_dynamics(self, q, v, u) -> np.ndarray:
        """Tau = S^T (RNEA(q, v, S u) - tau_p(v)) for reduced accelerations u (root ignored).

        A list ``u`` is modified in place.
        """
        ir, il = self._ir, self._il
        if not isinstance(u, list):
            u = np.asarray(u, dtype=float).tolist()
        ur, ul = u[ir], u[il]
        u[0] = self._s0r * ur + self._s0l * ul
        u[1] = self._s1r * ur + self._s1l * ul
        u[2] = self._s2r * ur + self._s2l * ul
        f = pin.rnea(self._pin_model, self._pin_data, q, v, np.array(u))
        if self._passive is not None:
            f = f - self._passive.torque(v)
        f = f.tolist()
        f0, f1, f2 = f[0], f[1], f[2]
        f[ir] += self._s0r * f0 + self._s1r * f1 + self._s2r * f2
        f[il] += self._s0l * f0 + self._s1l * f1 + self._s2l * f2
        f[0] = f[1] = f[2] = 0.0
        return np.array(f)
