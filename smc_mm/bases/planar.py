"""Holonomic planar base: Pinocchio's planar root joint (x, y, yaw)."""

from __future__ import annotations

import pinocchio as pin

from .base import Base


class PlanarBase(Base):
    r"""A holonomic (omni-directional) base moving in the world's horizontal plane.

    Pinocchio's planar joint has ``nq = 4`` configuration entries
    :math:`(x, y, \cos\psi, \sin\psi)` and ``nv = 3`` velocity entries
    :math:`(v_x, v_y, \omega_z)` expressed in the base's *local* frame.  The controller
    tracks the world coordinates :math:`(x, y, \psi)` [m, m, rad]; the maps between the two
    live in :class:`smc_mm.robot.CoordinateMap`.  All three base coordinates are actuated by
    a planar wrench :math:`(f_x, f_y, \tau_z)` [N, N, N m] in the base frame.
    """

    kind = "planar"
    coordinate_names = ("base_x", "base_y", "base_yaw")

    def root_joint(self):
        """Pinocchio's planar joint."""
        return pin.JointModelPlanar()
