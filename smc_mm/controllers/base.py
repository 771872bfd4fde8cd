r"""The controller interface.

A controller owns a *nominal* robot model (what it believes the robot is; it may differ from
the simulated plant) and maps the measured state (q, v) and the reference sample
:math:`(z_d, \dot z_d, \ddot z_d)` at one control instant to generalized forces :math:`\tau`.

Both controllers here are model-based: they choose a desired acceleration :math:`u` of the
tracked coordinates and realise it through the nominal inverse dynamics (the paper's Eq. 12)

.. math:: \tau = \hat M(q)\, \dot v(u) + \hat h(q, v) = \mathrm{RNEA}_{\hat{}}(q, v, \dot v(u)),

where :math:`\dot v(u)` converts coordinate accelerations to Pinocchio's (see
:meth:`smc_mm.robot.CoordinateMap.tangent_acceleration`).  One RNEA call gives
:math:`\hat M \dot v + \hat h` without forming :math:`\hat M`.
"""

from __future__ import annotations

import abc
import math
from operator import sub as _sub

import numpy as np
import pinocchio as pin

from .._validate import check_instance
from ..robot import RobotModel

__all__ = ["Controller"]

_TWO_PI = 2.0 * math.pi


class Controller(abc.ABC):
    """Base class: tracking error bookkeeping and the nominal inverse dynamics.

    Args:
        model: The controller's nominal model.

    Attributes:
        model: That model.
        sliding: The sliding variables of the last :meth:`compute` call, a sequence of nv
            floats (NaN if the law has none).
    """

    name: str = ""

    def __init__(self, model: RobotModel) -> None:
        check_instance("model", model, RobotModel, "a RobotModel (the nominal model)")
        self.model = model
        self._pin_model = model.model
        self._pin_data = model.model.createData()
        cm = model.coords
        self._nv = model.nv
        self.sliding: list[float] = [float("nan")] * model.nv
        # Fast path: optional planar root first, then 1-dof and continuous joints in any order.
        self._planar = cm.planar is not None
        segments = cm.joint_segments()
        self._fast = segments is not None
        self._nb = 3 if self._planar else 0
        # With no continuous joint the arm coordinates are one slice of q; else the segments
        # give them, and the e entries of the continuous joints are wrapped like the yaw.
        self._plain_arm = segments is None or all(kind == 0 for kind, _, _ in segments)
        self._segments = segments or ()
        self._wrap = [int(z) for z in cm.z_ang if not (self._planar and z == 2)]
        self._cm = cm
        self._base_state: tuple | None = None  # (q, v, c, s, vx, vy, wz) of tracking_error
        # A diff-drive base: errors and feedback in reduced coordinates (controllers/rolling.py).
        self._rolling = None
        if getattr(model, "rolling", None) is not None:
            from .rolling import RollingFeedback

            self._rolling = RollingFeedback(model, self._pin_model, self._pin_data)
        # Coordinates the law acts on (a diff-drive base's root has no surface: it is unactuated)
        self._active = (
            model.actuated_v_index.tolist() if self._rolling is not None else list(range(self._nv))
        )

    # -- errors in tracked coordinates ------------------------------------------------
    # The per-step helpers work on Python floats: for 5-10 coordinates numpy's per-call
    # overhead (~0.3 us a ufunc) costs more than the arithmetic, and the control loop
    # must stay within a few microseconds (see benchmarks/step_time.py).
    def tracking_error(self, q, v, z_ref, zd_ref) -> tuple[list[float], list[float]]:
        """Errors e = z - z_d (angles wrapped to [-pi, pi)) and edot = zdot - zdot_d.

        Args:
            q: Configuration (nq,).
            v: Pinocchio velocity (nv,).
            z_ref: Reference coordinates (list or array of nv floats).
            zd_ref: Reference rates (list or array of nv floats).

        Returns:
            Two lists of nv floats.
        """
        if not isinstance(z_ref, list):
            z_ref = np.asarray(z_ref, dtype=float).tolist()
            zd_ref = np.asarray(zd_ref, dtype=float).tolist()
        if not self._fast:
            cm = self._cm
            e = cm.error(cm.coordinates(q), np.asarray(z_ref))
            return e.tolist(), (cm.rates(q, v) - np.asarray(zd_ref)).tolist()
        ql = q.tolist()
        vl = v.tolist()
        nb = self._nb
        if self._plain_arm:
            za = ql[4:] if nb else ql
        else:
            atan2 = math.atan2
            za = []
            for kind, a, b in self._segments:
                if kind:
                    za.append(atan2(ql[a + 1], ql[a]))
                else:
                    za += ql[a:b]
        if nb:
            c, s = ql[2], ql[3]
            vx, vy = vl[0], vl[1]
            self._base_state = (q, v, c, s, vx, vy, vl[2])  # reused by inverse_dynamics
            dpsi = (math.atan2(s, c) - z_ref[2] + math.pi) % _TWO_PI - math.pi
            e = [ql[0] - z_ref[0], ql[1] - z_ref[1], dpsi]
            e += map(_sub, za, z_ref[3:])
            ed = [c * vx - s * vy - zd_ref[0], s * vx + c * vy - zd_ref[1]]
            ed += map(_sub, vl[2:], zd_ref[2:])
        else:
            e = list(map(_sub, za, z_ref))
            ed = list(map(_sub, vl, zd_ref))
        for i in self._wrap:  # continuous joints: compare modulo 2 pi
            e[i] = (e[i] + math.pi) % _TWO_PI - math.pi
        return e, ed

    def reference_errors(self, q, v, z_ref, zd_ref, zdd_ref):
        """Errors and desired acceleration (e, edot, zdd_d), three lists of nv floats.

        :meth:`tracking_error` and the reference acceleration, or, on a diff-drive base, the
        reduced-coordinate errors of :mod:`smc_mm.controllers.rolling` (wheel-rate errors
        against Kanayama's law).
        """
        if self._rolling is not None:
            return self._rolling.errors(q, v, z_ref, zd_ref, zdd_ref)
        e, ed = self.tracking_error(q, v, z_ref, zd_ref)
        if not isinstance(zdd_ref, list):
            zdd_ref = np.asarray(zdd_ref, dtype=float).tolist()
        return e, ed, zdd_ref

    def inverse_dynamics(self, q, v, u) -> np.ndarray:
        """Tau = M_hat dv(u) + h_hat(q, v) for coordinate accelerations u.

        A list ``u`` is modified in place.  On the fast path the base rotation and velocity
        are reused from a :meth:`tracking_error` call on the same ``q`` and ``v`` objects
        (the same state), else read from ``q`` and ``v``.  On a diff-drive base, Eq. 12 in
        reduced coordinates: tau = S^T RNEA(q, v, S u) (root entries 0).
        """
        if self._rolling is not None:
            return self._rolling.inverse_dynamics(q, v, u)
        if self._planar:
            if self._fast and isinstance(u, list):
                state = self._base_state
                self._base_state = None
                if state is not None and state[0] is q and state[1] is v:
                    c, s, vx, vy, w = state[2:]
                else:
                    ql, vl = q.tolist(), v.tolist()
                    c, s, vx, vy, w = ql[2], ql[3], vl[0], vl[1], vl[2]
                ax, ay = u[0], u[1]
                u[0] = c * ax + s * ay + w * vy
                u[1] = -s * ax + c * ay - w * vx
            else:
                u = self._cm.tangent_acceleration(q, v, np.asarray(u, dtype=float))
        return pin.rnea(self._pin_model, self._pin_data, q, v, np.array(u, dtype=float))

    # -- interface ---------------------------------------------------------------------
    @abc.abstractmethod
    def compute(self, q, v, z_ref, zd_ref, zdd_ref) -> np.ndarray:
        """Generalized forces [N, N m] for state (q, v) and the reference sample.

        Args:
            q: Configuration (nq,).
            v: Pinocchio velocity (nv,).
            z_ref: Reference coordinates (nv,) [m, rad].
            zd_ref: Their rates (nv,).
            zdd_ref: Their accelerations (nv,).

        Returns:
            tau (nv,); the array may be reused by the next call, copy it to keep it.
        """

    def sliding_variables(self, e: np.ndarray, ed: np.ndarray) -> np.ndarray:
        """Sliding variables for error histories (N, nv); NaN for laws without a surface."""
        return np.full(np.shape(e), np.nan)

    def _mask_unsurfaced(self, s: np.ndarray) -> np.ndarray:
        """NaN on the coordinates whose surface is not a function of (e, edot) histories.

        On a diff-drive base the wheels' surfaces are on rates against Kanayama's law (known
        only inside the loop) and the base coordinates have none.
        """
        if self._rolling is not None:
            s = np.array(s, dtype=float)
            s[..., self._rolling.unsurfaced] = np.nan
        return s

    @abc.abstractmethod
    def describe(self) -> dict:
        """Plain data describing the law and its gains."""
