r"""The controller interface, and the controllers that run a law of :mod:`smc_mm.laws`.

A controller owns a *nominal* robot model (what it believes the robot is; it may differ from
the simulated plant) and maps the measured state (q, v) and the reference sample
:math:`(z_d, \dot z_d, \ddot z_d)` at one control instant to generalized forces :math:`\tau`.

The model-based ones choose a desired acceleration :math:`u` of the tracked coordinates and
realise it through the nominal inverse dynamics (the paper's Eq. 12)

.. math:: \tau = \hat M(q)\, \dot v(u) + \hat h(q, v) = \mathrm{RNEA}_{\hat{}}(q, v, \dot v(u)),

where :math:`\dot v(u)` converts coordinate accelerations to Pinocchio's (see
:meth:`smc_mm.robot.CoordinateMap.tangent_acceleration`).  One RNEA call gives
:math:`\hat M \dot v + \hat h` without forming :math:`\hat M`.

:class:`LawController` is a thin wrapper on a :class:`~smc_mm.laws.Law`: its :meth:`compute`
calls the same compiled kernels as the engine (:mod:`smc_mm.engine.kernels`), and
:func:`smc_mm.simulate` runs its law on the engine directly.  Any other subclass of
:class:`Controller` is called through :meth:`Controller.compute` at every step.
"""

from __future__ import annotations

import abc

import numpy as np
import pinocchio as pin

from .._validate import check_instance
from ..engine import kernels as kn
from ..engine.layout import layout
from ..errors import ArgumentTypeError
from ..robot import RobotModel

__all__ = ["Controller", "LawController"]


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
        nq, nv = model.nq, model.nv
        self._nv = nv
        self.sliding: list[float] = [float("nan")] * nv
        # The passive joint torque the nominal model knows ([nominal] passive): compensated.
        passive = model.passive
        self._passive = None if passive.is_zero else passive
        # A diff-drive base: errors and feedback in reduced coordinates (controllers/rolling.py).
        self._rolling = None
        if getattr(model, "rolling", None) is not None:
            from .rolling import RollingFeedback

            self._rolling = RollingFeedback(
                model, self._pin_model, self._pin_data, passive=self._passive
            )
        # Coordinates the law acts on (a diff-drive base's root has no surface: it is unactuated)
        active = model.actuated_v_index if self._rolling is not None else np.arange(nv)
        self._cols = np.asarray(active, dtype=np.int64)
        # One-lane buffers of the engine's kernels (see smc_mm.engine.kernels).
        self._lay = layout(model.model, model.coords)
        self._planar = model.coords.planar is not None
        self._Q = np.zeros((1, nq))
        self._V = np.zeros((1, nv))
        self._Qm = np.zeros((1, nq))
        self._W = np.zeros((kn.N_WORK, 1, nv))
        self._R = np.zeros((3, 1, nv))
        self._IN = np.zeros((1, 1, nv))
        self._inp = np.array([[-1, -1, -1, 0, 0]], dtype=np.int64)

    # -- errors in tracked coordinates ------------------------------------------------
    def _measure(self, q, v, z_ref, zd_ref, zdd_ref) -> None:
        self._Q[0] = q
        self._V[0] = v
        R = self._R
        R[0, 0], R[1, 0], R[2, 0] = z_ref, zd_ref, zdd_ref
        kn.measure(0, self._Q, self._V, self._Qm, self._W, self._IN, self._inp, R, self._lay)

    def tracking_error(self, q, v, z_ref, zd_ref) -> tuple[list[float], list[float]]:
        """Errors e = z - z_d (angles wrapped to [-pi, pi)) and edot = zdot - zdot_d.

        Args:
            q: Configuration (nq,).
            v: Pinocchio velocity (nv,).
            z_ref: Reference coordinates (nv floats).
            zd_ref: Reference rates (nv floats).

        Returns:
            Two lists of nv floats.
        """
        self._measure(q, v, z_ref, zd_ref, 0.0)
        return self._W[kn.E, 0].tolist(), self._W[kn.ED, 0].tolist()

    def reference_errors(self, q, v, z_ref, zd_ref, zdd_ref):
        """Errors and desired acceleration (e, edot, zdd_d), three lists of nv floats.

        :meth:`tracking_error` and the reference acceleration, or, on a diff-drive base, the
        reduced-coordinate errors of :mod:`smc_mm.controllers.rolling` (wheel-rate errors
        against Kanayama's law).
        """
        if self._rolling is not None:
            return self._rolling.errors(q, v, z_ref, zd_ref, zdd_ref)
        self._measure(q, v, z_ref, zd_ref, zdd_ref)
        W = self._W
        return W[kn.E, 0].tolist(), W[kn.ED, 0].tolist(), W[kn.ZDD, 0].tolist()

    def _errors(self, q, v, z_ref, zd_ref, zdd_ref) -> None:
        """The errors into the one-lane work rows (E, ED, ZDD)."""
        if self._rolling is None:
            self._measure(q, v, z_ref, zd_ref, zdd_ref)
            return
        W = self._W
        self._V[0] = v
        W[kn.VM, 0] = v
        W[kn.E, 0], W[kn.ED, 0], W[kn.ZDD, 0] = self._rolling.errors(q, v, z_ref, zd_ref, zdd_ref)

    def inverse_dynamics(self, q, v, u) -> np.ndarray:
        """Tau = M_hat dv(u) + h_hat(q, v) - tau_p_hat(v) for coordinate accelerations u.

        ``tau_p_hat`` is the passive joint torque the nominal model knows
        (:mod:`smc_mm.robot.passive`; zero unless its variant has ``passive = "urdf"`` and
        its URDF declares damping or friction), as the engine's nominal RNEA subtracts it.

        On a diff-drive base, Eq. 12 in reduced coordinates: tau = S^T RNEA(q, v, S u) (root
        entries 0).
        """
        if self._rolling is not None:
            return self._rolling.inverse_dynamics(q, v, list(np.asarray(u, dtype=float)))
        W = self._W
        W[kn.U, 0] = u
        return self._dynamics(q, v)

    def _dynamics(self, q, v) -> np.ndarray:
        """RNEA of the nominal model at (q, v) for the coordinate accelerations in W[U]."""
        W = self._W
        if self._planar:
            self._Qm[0] = q
            W[kn.VM, 0] = v
            kn.tangent(self._Qm, W, self._lay)
            a = W[kn.A, 0]
        else:
            a = W[kn.U, 0]
        tau = pin.rnea(self._pin_model, self._pin_data, q, v, a)
        if self._passive is not None:
            return tau - self._passive.torque(v)
        return tau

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


class LawController(Controller):
    """A controller that runs one law of :mod:`smc_mm.laws` (subclasses set :attr:`law`).

    Args:
        model: The controller's nominal model.
        gains: An instance of ``law.gains_type``.

    Attributes:
        gains: Those gains.
        params: The law's parameter block (n_params, nv) (:meth:`smc_mm.laws.Law.params`).

    :meth:`compute` evaluates the law on one state with the controller state at its initial
    value (zero-order hold step 0): a law with state is meant to run on the engine.
    """

    law: type = None  # type: ignore[assignment]

    def __init__(self, model: RobotModel, gains) -> None:
        super().__init__(model)
        kind = self.law.gains_type
        if not isinstance(gains, kind):
            raise ArgumentTypeError(f"gains must be {kind.__name__}, got {type(gains).__name__}")
        self.gains = gains
        self.params = self.law.params(gains, model.nv)
        self._P = np.ascontiguousarray(self.params[None])
        self._X = np.zeros((1, len(self.law.state_names), model.nv))

    def compute(self, q, v, z_ref, zd_ref, zdd_ref) -> np.ndarray:
        """Torque of the law at one state (see the law's module docs)."""
        self._errors(q, v, z_ref, zd_ref, zdd_ref)
        W = self._W
        self.law.step(W[kn.E], W[kn.ED], W[kn.ZDD], self._P, self._X, 0.0, self._cols,
                      W[kn.U], W[kn.S])  # fmt: skip
        self.sliding = W[kn.S, 0].tolist()
        if self._rolling is not None:
            return self._rolling.inverse_dynamics(q, v, W[kn.U, 0].tolist())
        return self._dynamics(q, v)

    def describe(self) -> dict:
        """Law name, gains per coordinate, and the nominal model."""
        return {**self.law.describe(self.gains, self.model.nv),
                "nominal_model": self.model.describe()}  # fmt: skip
