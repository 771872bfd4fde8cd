"""Scenario section ``[robot]``: which URDF, which base kind, which end-effector frame."""

from __future__ import annotations

from pathlib import Path

from ..resources import resolve_packaged
from .table import Table

__all__ = ["read_robot"]


def read_robot(rob: Table, base_dir: Path | None) -> tuple[Path, str, str]:
    """(URDF path, base kind, end-effector frame)."""
    urdf = resolve_packaged(rob.get("urdf", str, "package://smc_mm/urdf/mm2link.urdf"), base_dir)
    base = rob.get("base", str, "planar")
    ee_frame = rob.get("ee_frame", str, "ee")
    rob.finish()
    return urdf, base, ee_frame
