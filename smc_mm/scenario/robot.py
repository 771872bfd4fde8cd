"""Scenario section ``[robot]``: which URDF, which base kind, which end-effector frame."""

from __future__ import annotations

from pathlib import Path

from ..resources import resolve_packaged
from .table import Table

__all__ = ["IK_METHODS", "read_ik", "read_robot"]

IK_METHODS = ("analytic", "auto", "pinocchio")


def read_robot(rob: Table, base_dir: Path | None) -> tuple[Path, str, str]:
    """(URDF path, base kind, end-effector frame)."""
    urdf = resolve_packaged(rob.get("urdf", str, "package://smc_mm/urdf/mm2link.urdf"), base_dir)
    base = rob.get("base", str, "planar")
    ee_frame = rob.get("ee_frame", str, "ee")
    rob.finish()
    return urdf, base, ee_frame


def read_ik(ikt: Table) -> tuple[str, str]:
    """(IK method, elbow branch of the analytic 2R solution)."""
    from ..errors import ConfigError

    ik = ikt.get("method", str, "auto")
    if ik not in IK_METHODS:
        raise ConfigError(f"{ikt.source}: ik.method {ik!r} unknown; valid: {', '.join(IK_METHODS)}")
    elbow = ikt.get("elbow", str, "up")
    ikt.finish()
    return ik, elbow
