r"""The plant of a differential-drive robot: reduced dynamics, rolling without slip by construction.

The state is Pinocchio's :math:`(q, v)` with :math:`v = S\nu` always (see
:mod:`smc_mm.bases.diff_drive`): the reduced velocity :math:`\nu` (wheel rates and arm rates) is
what evolves, by the reduced forward dynamics

.. math:: S^T M S\, \dot\nu = S^T (B\,\mathrm{clip}(\tau) - h(q, S\nu)), \qquad \dot v = S \dot\nu,

and :math:`q` is advanced on the manifold by ``pin.integrate(model, q, S ν dt)``.  Both
integrators of :mod:`smc_mm.integrators` combine accelerations linearly
(:math:`v^+ = v + h\sum_i b_i \dot v_i`), and every :math:`\dot v_i = S\dot\nu_i` lies in the range
of the constant :math:`S`, so :math:`v^+` does too: the lateral velocity of the axle and the
wheels' slip stay at rounding level over a whole run.  The wheel angles are ordinary continuous
joints of the model, so they are states and turn in the replay.

One class, one step: :meth:`RollingPlantStepper.step` maps (state, held torque, dt) to the next
state, with the same interface as :class:`~smc_mm.integrators.PlantStepper`.  The engine steps
the same dynamics for every lane of a batch in one compiled call
(:func:`smc_mm.engine.rolling_kernels.rolling_plant`: CRBA, RNEA and a Cholesky solve of
:math:`S^T M S`, equal to this KKT solve to 1e-12, ``tests/test_rolling_kernels.py``).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .integrators import PlantStepper

__all__ = ["RollingPlantStepper"]


class RollingPlantStepper(PlantStepper):
    """A :class:`~smc_mm.integrators.PlantStepper` whose acceleration obeys the rolling constraint.

    Args:
        model: Pinocchio model of the true plant (planar root, wheels, arm).
        projection: Its :class:`~smc_mm.bases.DiffDriveProjection` (``RobotModel.rolling``).
        stall, slope: Actuator envelope coefficients per velocity entry (root entries unused).
        integrator: ``"semi_implicit_euler"`` or ``"rk4"``.
        planar_v: First v index of the planar root joint (0).
    """

    def __init__(self, model, projection, stall, slope, integrator: str, planar_v=0) -> None:
        super().__init__(model, stall, slope, integrator, planar_v)
        self.projection = projection
        self._A = projection.A
        self._zero3 = np.zeros(3)
        self._tau = np.zeros(model.nv)  # B tau: the root entries stay 0 (unactuated)

    def acceleration(self, q, v, tau, disturbance=None):
        """dv/dt = S dnu/dt of the constrained plant under command tau (clipped at speed v).

        The root entries of tau are dropped (the root is unactuated); an external
        ``disturbance`` (nv,) [N, N m] acts in full, projected by the constraint like any force.
        """
        buf = self._tau
        buf[3:] = self.applied(tau, v)[3:]
        if disturbance is not None:
            buf = buf + disturbance
        return pin.forwardDynamics(self.model, self.data, q, v, buf, self._A, self._zero3, 0.0)
