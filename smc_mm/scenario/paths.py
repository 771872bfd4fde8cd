"""Scenario sections ``[base_path]`` and ``[ee_path]``: the paths the robot tracks.

``[base_path] kind`` is ``"line"`` (default; keys ``start``, ``heading``, ``speed``,
``ramp_time``), ``"arc"`` (``center``, ``radius``, ``start_angle``, ``speed``, ``direction``,
``ramp_time``; :class:`~smc_mm.trajectories.ArcPath`), ``"s_curve"`` (``start``, ``heading``,
``speed``, ``amplitude``, ``wavelength``; a lane change for a differential drive) or
``"waypoints"`` (``times``, ``poses`` = list of [x, y, yaw]).

``[ee_path] kind`` is ``"circle"`` (default; ``center``, ``radius``, ``period``, ``plane`` or
``normal``, ``phase``, ``direction``), ``"line"`` (``start``, ``end``, ``duration``,
``start_time``), ``"figure_eight"`` (``center``, ``half_width``, ``half_height``, ``period``,
``plane`` or ``normal``, ``phase``, ``direction``) or ``"spline"`` (``times``, ``points`` = list
of [x, y, z]); every kind takes ``moves_with_base`` (default true on a planar base).
"""

from __future__ import annotations

from ..errors import ConfigError
from ..trajectories import (
    ArcPath,
    CirclePath,
    FigureEightPath,
    LineSegmentPath,
    SCurvePath,
    SplinePath,
    StraightLinePath,
    WaypointPath,
)
from .table import Table, checked

__all__ = ["BASE_PATH_KINDS", "EE_PATH_KINDS", "read_base_path", "read_ee_path"]


def _times(tab: Table) -> tuple[float, ...]:
    """``times``: a list of numbers (one number is one time)."""
    value = tab.floats("times")
    return value if isinstance(value, tuple) else (value,)


def _rows(tab: Table, name: str, width: int) -> list[list[float]]:
    """A list of lists of ``width`` numbers (waypoints)."""
    rows = tab.get(name, list)
    ok = all(
        isinstance(r, list)
        and len(r) == width
        and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in r)
        for r in rows
    )
    if not ok:
        raise ConfigError(
            f"{tab.source}: {tab.key(name)} must be a list of [{width} numbers] rows, got {rows!r}"
        )
    return [[float(x) for x in r] for r in rows]


def _line(bp: Table) -> StraightLinePath:
    return StraightLinePath(
        start=bp.floats("start", 2, (0.0, 0.0)),
        heading=bp.get("heading", float, 0.0),
        speed=bp.get("speed", float, 0.1),
        ramp_time=bp.get("ramp_time", float, 0.0),
    )


def _arc(bp: Table) -> ArcPath:
    return ArcPath(
        center=bp.floats("center", 2, (0.0, 1.0)),
        radius=bp.get("radius", float, 1.0),
        start_angle=bp.get("start_angle", float, -1.5707963267948966),
        speed=bp.get("speed", float, 0.1),
        direction=bp.get("direction", int, 1),
        ramp_time=bp.get("ramp_time", float, 0.0),
    )


def _waypoints(bp: Table) -> WaypointPath:
    return WaypointPath(times=_times(bp), poses=tuple(map(tuple, _rows(bp, "poses", 3))))


def _s_curve(bp: Table) -> SCurvePath:
    return SCurvePath(
        start=bp.floats("start", 2, (0.0, 0.0)),
        heading=bp.get("heading", float, 0.0),
        speed=bp.get("speed", float, 0.1),
        amplitude=bp.get("amplitude", float, 0.2),
        wavelength=bp.get("wavelength", float, 1.0),
    )


BASE_PATH_KINDS = {"arc": _arc, "line": _line, "s_curve": _s_curve, "waypoints": _waypoints}


def read_base_path(bp: Table, base: str):
    """The base path (``None`` for a fixed base)."""
    base_path = None
    if base == "fixed" and bp.present:
        raise ConfigError(
            f"{bp.source}: robot.base is 'fixed' and a fixed base takes no base path; "
            "remove the [base_path] table or use base = 'planar'"
        )
    if base != "fixed":
        kind = bp.get("kind", str, "line")
        if kind not in BASE_PATH_KINDS:
            raise ConfigError(
                f"{bp.source}: base_path.kind {kind!r} unknown; valid: {', '.join(BASE_PATH_KINDS)}"
            )
        base_path = checked(bp.source, "base_path", lambda: BASE_PATH_KINDS[kind](bp))
    bp.finish()
    return base_path


def _plane_keys(ep: Table) -> dict:
    normal = ep.floats("normal", 3, None)
    return {"plane": ep.get("plane", str, "xy"), "normal": normal}


def _circle(ep: Table, mwb: bool) -> CirclePath:
    return CirclePath(
        center=ep.floats("center", 3),
        radius=ep.get("radius", float),
        period=ep.get("period", float),
        phase=ep.get("phase", float, 0.0),
        direction=ep.get("direction", int, 1),
        moves_with_base=mwb,
        **_plane_keys(ep),
    )


def _segment(ep: Table, mwb: bool) -> LineSegmentPath:
    return LineSegmentPath(
        start=ep.floats("start", 3),
        end=ep.floats("end", 3),
        duration=ep.get("duration", float),
        start_time=ep.get("start_time", float, 0.0),
        moves_with_base=mwb,
    )


def _figure_eight(ep: Table, mwb: bool) -> FigureEightPath:
    return FigureEightPath(
        center=ep.floats("center", 3),
        half_width=ep.get("half_width", float),
        half_height=ep.get("half_height", float),
        period=ep.get("period", float),
        phase=ep.get("phase", float, 0.0),
        direction=ep.get("direction", int, 1),
        moves_with_base=mwb,
        **_plane_keys(ep),
    )


def _spline(ep: Table, mwb: bool) -> SplinePath:
    return SplinePath(
        times=_times(ep),
        points=tuple(map(tuple, _rows(ep, "points", 3))),
        moves_with_base=mwb,
    )


EE_PATH_KINDS = {
    "circle": _circle,
    "figure_eight": _figure_eight,
    "line": _segment,
    "spline": _spline,
}


def read_ee_path(ep: Table, base: str):
    """The end-effector path."""
    kind = ep.get("kind", str, "circle")
    if kind not in EE_PATH_KINDS:
        raise ConfigError(
            f"{ep.source}: ee_path.kind {kind!r} unknown; valid: {', '.join(EE_PATH_KINDS)}"
        )
    mwb = ep.get("moves_with_base", bool, base != "fixed")
    ee_path = checked(ep.source, "ee_path", lambda: EE_PATH_KINDS[kind](ep, mwb))
    ep.finish()
    return ee_path
