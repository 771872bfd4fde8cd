"""Fixed base: the URDF root is welded to the world."""

from __future__ import annotations

from .base import Base


class FixedBase(Base):
    """No base motion: the arm is bolted to the world at the URDF root."""

    kind = "fixed"
    coordinate_names = ()

    def root_joint(self):
        """No root joint: Pinocchio welds the root link to the world."""
        return None
