"""Scenario sections ``[base_path]`` and ``[ee_path]``: the paths the robot tracks."""

from __future__ import annotations

from ..errors import ConfigError
from ..trajectories import BaseArcPath, CirclePath, SCurvePath, StraightLinePath
from .table import Table, checked

__all__ = ["read_base_path", "read_ee_path"]


def _line(bp: Table) -> StraightLinePath:
    return StraightLinePath(
        start=bp.floats("start", 2, (0.0, 0.0)),
        heading=bp.get("heading", float, 0.0),
        speed=bp.get("speed", float, 0.1),
        ramp_time=bp.get("ramp_time", float, 0.0),
    )


def _arc(bp: Table) -> BaseArcPath:
    return BaseArcPath(
        center=bp.floats("center", 2, (0.0, 1.0)),
        radius=bp.get("radius", float, 1.0),
        speed=bp.get("speed", float, 0.1),
        start_angle=bp.get("start_angle", float, -1.5707963267948966),
        direction=bp.get("direction", int, 1),
    )


def _s_curve(bp: Table) -> SCurvePath:
    return SCurvePath(
        start=bp.floats("start", 2, (0.0, 0.0)),
        heading=bp.get("heading", float, 0.0),
        speed=bp.get("speed", float, 0.1),
        amplitude=bp.get("amplitude", float, 0.2),
        wavelength=bp.get("wavelength", float, 1.0),
    )


_BASE_PATHS = {"arc": _arc, "line": _line, "s_curve": _s_curve}


def read_base_path(bp: Table, base: str) -> StraightLinePath | None:
    """The base path (``None`` for a fixed base)."""
    source = bp.source
    base_path = None
    if base == "fixed" and bp.present:
        raise ConfigError(
            f"{source}: robot.base is 'fixed' and a fixed base takes no base path; "
            "remove the [base_path] table or use base = 'planar'"
        )
    if base != "fixed":
        kind = bp.get("kind", str, "line")
        if kind not in _BASE_PATHS:
            raise ConfigError(
                f"{source}: base_path.kind {kind!r} unknown; valid: {', '.join(_BASE_PATHS)}"
            )
        base_path = checked(source, "base_path", lambda: _BASE_PATHS[kind](bp))
    bp.finish()
    return base_path


def read_ee_path(ep: Table, base: str) -> CirclePath:
    """The end-effector path."""
    source = ep.source
    kind = ep.get("kind", str, "circle")
    if kind != "circle":
        raise ConfigError(f"{source}: ee_path.kind {kind!r} unknown; valid: circle")
    ee_path = checked(
        source,
        "ee_path",
        lambda: CirclePath(
            center=ep.floats("center", 3),
            radius=ep.get("radius", float),
            period=ep.get("period", float),
            plane=ep.get("plane", str, "xy"),
            phase=ep.get("phase", float, 0.0),
            direction=ep.get("direction", int, 1),
            moves_with_base=ep.get("moves_with_base", bool, base != "fixed"),
        ),
    )
    ep.finish()
    return ee_path
