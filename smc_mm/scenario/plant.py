"""Scenario sections ``[actuators]``, ``[plant]``, ``[nominal]`` and ``[initial]``."""

from __future__ import annotations

from ..actuators import TorqueSpeedLimit
from ..errors import ConfigError
from ..robot import ModelVariant
from .table import Table, checked

__all__ = ["read_actuators", "read_initial", "read_offsets", "read_variant"]


def read_limit(tab: Table) -> TorqueSpeedLimit:
    """One actuator table: ``kind`` = torque_speed (stall, slope), constant (max) or unlimited."""
    kind = tab.get("kind", str, "torque_speed")
    if kind == "unlimited":
        lim = TorqueSpeedLimit()
    elif kind == "constant":
        lim = checked(
            tab.source, tab.path, lambda: TorqueSpeedLimit.constant(tab.get("max", float))
        )
    elif kind == "torque_speed":
        lim = checked(
            tab.source,
            tab.path,
            lambda: TorqueSpeedLimit(tab.get("stall", float), tab.get("slope", float)),
        )
    else:
        raise ConfigError(
            f"{tab.source}: {tab.key('kind')} {kind!r} unknown; "
            "valid: constant, torque_speed, unlimited"
        )
    tab.finish()
    return lim


def read_actuators(tab: Table) -> dict[str, TorqueSpeedLimit]:
    """``[actuators.<coordinate>]`` tables, by coordinate name."""
    out = {n: read_limit(tab.sub(n)) for n in list(tab.data)}
    tab.finish()
    return out


def read_variant(tab: Table) -> ModelVariant:
    """A model variant: mass scaling (global and per joint) and a payload at the end effector."""
    scales = tab.get("joint_mass_scale", dict, {})
    for joint, x in scales.items():
        if isinstance(x, bool) or not isinstance(x, (int, float)):
            raise ConfigError(
                f"{tab.source}: {tab.key('joint_mass_scale')}.{joint} must be a number, got {x!r}"
            )
    v = checked(
        tab.source,
        tab.path,
        lambda: ModelVariant(
            mass_scale=tab.get("mass_scale", float, 1.0),
            joint_mass_scale={str(k): float(x) for k, x in scales.items()},
            payload_mass=tab.get("payload_mass", float, 0.0),
            payload_radius=tab.get("payload_radius", float, 0.0),
        ),
    )
    tab.finish()
    return v


def read_offsets(tab: Table) -> dict[str, float]:
    """A table of numbers by coordinate name."""
    out = {}
    for name in list(tab.data):
        out[name] = tab.get(name, float)
    tab.finish()
    return out


def read_initial(tab: Table) -> tuple[dict[str, float], dict[str, float]]:
    """``[initial]``: ``offset`` and ``rate_offset`` tables by coordinate name."""
    offset = read_offsets(tab.sub("offset"))
    rate = read_offsets(tab.sub("rate_offset"))
    tab.finish()
    return offset, rate
