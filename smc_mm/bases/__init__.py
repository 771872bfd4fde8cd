"""Mobile bases: how the root of a URDF is attached to the world.

A base kind says which Pinocchio root joint is added in code and how the base's
configuration maps to the coordinates the controller tracks.  Kinds:

- ``"planar"``: Pinocchio's planar joint (x, y, yaw), fully actuated (holonomic / omni base).
- ``"fixed"``: the URDF root is welded to the world (an arm on a bench).
- ``"diff_drive"``: the planar joint constrained by two wheels rolling without slip
  (non-holonomic; :mod:`~smc_mm.bases.diff_drive`), its path followed by Kanayama's law
  (:mod:`~smc_mm.bases.kanayama`).
"""

from __future__ import annotations

from .base import BASE_KINDS, Base, base_from_kind
from .diff_drive import DiffDriveBase, DiffDriveProjection
from .fixed import FixedBase
from .kanayama import KanayamaLaw
from .planar import PlanarBase

__all__ = [
    "BASE_KINDS",
    "Base",
    "DiffDriveBase",
    "DiffDriveProjection",
    "FixedBase",
    "KanayamaLaw",
    "PlanarBase",
    "base_from_kind",
]
