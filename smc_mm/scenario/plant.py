"""Scenario sections ``[actuators]``, ``[plant]``, ``[nominal]`` and ``[initial]``.

``[plant]`` and ``[nominal]`` are model variants (:func:`read_variant`): masses, a payload,
the URDF's passive joint dynamics (``passive``, ``friction_speed``) and rotor ``armature``.

``[actuators]`` names coordinates (``joint_1 = { kind = "torque_speed", stall = 34.67, slope =
12.21 }``); kinds are ``torque_speed`` (stall, slope), ``constant`` (max), ``unlimited`` and
``urdf`` (the URDF's effort, ``model = "constant"`` or ``"dc_motor"``, see
:mod:`smc_mm.actuators`).  A joint not named gets the ``default`` entry, which is
``{ kind = "urdf" }`` unless given: the URDF's effort limits hold unless a scenario asks for
something else (``default = { kind = "unlimited" }``).  Base coordinates not named stay unlimited.
"""

from __future__ import annotations

from collections.abc import Mapping

from ..actuators import ACTUATOR_MODELS, ActuatorLimits, TorqueSpeedLimit, UrdfLimit
from ..errors import ConfigError
from ..robot import ModelVariant
from ..robot.passive import DEFAULT_FRICTION_SPEED, PASSIVE_MODES
from .table import Table, checked

__all__ = [
    "ACTUATOR_KINDS",
    "read_actuators",
    "read_initial",
    "read_offsets",
    "read_variant",
    "resolve_actuators",
]

ACTUATOR_KINDS = ("constant", "torque_speed", "unlimited", "urdf")


def read_limit(tab: Table) -> TorqueSpeedLimit | UrdfLimit:
    """One actuator table: ``kind`` = torque_speed, constant, unlimited or urdf."""
    kind = tab.get("kind", str, "torque_speed")
    if kind == "urdf":
        model = tab.get("model", str, "constant")
        if model not in ACTUATOR_MODELS:
            raise ConfigError(
                f"{tab.source}: {tab.key('model')} {model!r} unknown; "
                f"valid: {', '.join(ACTUATOR_MODELS)}"
            )
        lim = UrdfLimit(model)
    elif kind == "unlimited":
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
            f"{tab.source}: {tab.key('kind')} {kind!r} unknown; valid: {', '.join(ACTUATOR_KINDS)}"
        )
    tab.finish()
    return lim


def read_actuators(tab: Table) -> dict[str, TorqueSpeedLimit | UrdfLimit]:
    """``[actuators.<coordinate>]`` tables by coordinate name, and the ``default`` entry."""
    out = {n: read_limit(tab.sub(n)) for n in list(tab.data)}
    tab.finish()
    return out


def resolve_actuators(
    robot, spec: Mapping[str, TorqueSpeedLimit | UrdfLimit], source: str = "[actuators]"
) -> ActuatorLimits:
    """The limits of ``[actuators]`` on a built robot (URDF limits where not named).

    A joint whose limit is ``kind = "urdf"`` (named, or by ``default``) must have a URDF
    effort limit: an effort of 0 or none would silently leave it unlimited, which a scenario
    must ask for (``{ kind = "unlimited" }``).

    Raises:
        ConfigError: a name that is not a coordinate of the robot (the message lists them), or
            ``kind = "urdf"`` on joints without a URDF effort (the message names them and the
            URDF).
    """
    named = dict(spec)
    default = named.pop("default", UrdfLimit())
    base = {robot.coordinate_names[i] for i in robot.base_v_index}
    overrides = {n: default for n in robot.coordinate_names if n not in base}
    overrides.update(named)
    limits = ActuatorLimits.from_urdf(robot, overrides=overrides)
    urdf = robot.joint_limits
    effortless = [
        n
        for n, effort in zip(urdf.names, urdf.effort)
        if isinstance(overrides.get(n), UrdfLimit) and not (0.0 < float(effort) < float("inf"))
    ]
    if effortless:
        how = "named" if all(n in named for n in effortless) else "the default"
        raise ConfigError(
            f"{source}: actuators of kind 'urdf' ({how}) on joints whose URDF gives no effort "
            f"limit (0 or missing) in {robot.source_urdf}: {', '.join(effortless)}; give them a "
            f'limit (joint = {{ kind = "constant", max = ... }}) or ask for unlimited ones '
            f'(default = {{ kind = "unlimited" }} or per joint)'
        )
    return limits


def _numbers_by_name(tab: Table, key: str) -> dict[str, float]:
    table = tab.get(key, dict, {})
    for joint, x in table.items():
        if isinstance(x, bool) or not isinstance(x, (int, float)):
            raise ConfigError(f"{tab.source}: {tab.key(key)}.{joint} must be a number, got {x!r}")
    return {str(k): float(x) for k, x in table.items()}


def read_variant(tab: Table) -> ModelVariant:
    """A model variant (``[plant]`` or ``[nominal]``).

    Keys: mass scaling (``mass_scale``, ``joint_mass_scale`` by joint), a payload at the end
    effector (``payload_mass``, ``payload_radius``), ``passive = "urdf" | "none"`` (the URDF's
    joint damping and friction act on the plant / are known to the controller; default
    ``"urdf"``), ``friction_speed`` (the friction's regularisation speed v_s [rad/s or m/s])
    and ``armature`` (rotor inertia by joint name [kg m^2 or kg]).
    """
    scales = _numbers_by_name(tab, "joint_mass_scale")
    armature = _numbers_by_name(tab, "armature")
    passive = tab.get("passive", str, "urdf")
    if passive not in PASSIVE_MODES:
        raise ConfigError(
            f"{tab.source}: {tab.key('passive')} {passive!r} unknown; "
            f"valid: {', '.join(PASSIVE_MODES)}"
        )
    v = checked(
        tab.source,
        tab.path,
        lambda: ModelVariant(
            mass_scale=tab.get("mass_scale", float, 1.0),
            joint_mass_scale=scales,
            payload_mass=tab.get("payload_mass", float, 0.0),
            payload_radius=tab.get("payload_radius", float, 0.0),
            passive=passive,
            friction_speed=tab.get("friction_speed", float, DEFAULT_FRICTION_SPEED),
            armature=armature,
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


def _read_offset(tab: Table, name: str):
    """A table of numbers by coordinate name (``default`` allowed), or a positional list."""
    value = tab.get(name, (dict, list), {})
    if isinstance(value, list):
        return tab.floats(name)
    return read_offsets(tab.sub(name))


def read_initial(tab: Table):
    """``[initial]``: ``offset`` and ``rate_offset``, by coordinate name or positional lists."""
    offset = _read_offset(tab, "offset")
    rate = _read_offset(tab, "rate_offset")
    tab.finish()
    return offset, rate
