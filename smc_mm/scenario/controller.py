"""Scenario sections ``[controller]`` and ``[[cases]]``: the control law and its gains.

``law`` names one of :data:`smc_mm.laws.LAWS` (``smc``, ``integral_smc``, ``terminal_smc``,
``super_twisting``, ``adaptive_smc``, ``fuzzy_smc``, ``computed_torque``); the law's
:attr:`~smc_mm.laws.Law.gain_keys` are its gain keys, and the string fields of its gains
dataclass (``switching``, ``membership``) its option keys, so one registry serves the scenario,
the sweep and the law itself.  A key of no law, or of another law, is refused with the valid list.

Each gain (``lambda``, ``k``, ``boundary``; ``kp``, ``kd``; ...) is a number, a positional list (one
per coordinate), or a table by coordinate name with an optional ``default``
(``lambda = { torso_lift_joint = 20, default = 50 }``, see :mod:`.by_name`).  A table by name is
kept in :attr:`ControllerSpec.named` and resolved against the robot's coordinates by
:meth:`ControllerSpec.resolved` when the scenario is prepared; coordinates it neither names nor
covers by ``default`` keep the value the gain would have without it (the ``[controller]`` value
for a ``[[cases]]`` entry, else the law's default).  A ``[[cases]]`` table by name extends the
``[controller]`` one.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from ..errors import ConfigError
from ..laws import LAWS as _REGISTRY
from .by_name import DEFAULT, read_named_numbers, resolve_by_name
from .table import Table, checked

__all__ = [
    "LAWS",
    "CaseSpec",
    "ControllerSpec",
    "default_label",
    "gain_fields",
    "option_fields",
    "read_cases",
    "read_controller",
]

LAWS = tuple(sorted(_REGISTRY))
"""The names ``[controller] law`` accepts (:data:`smc_mm.laws.LAWS`)."""


def gain_fields(law: str) -> dict[str, str]:
    """Scenario key -> gains field of the numeric gains of ``law`` (its ``gain_keys``)."""
    return dict(_REGISTRY[law].gain_keys)


def option_fields(law: str) -> dict[str, str]:
    """Scenario key -> gains field of the string options of ``law`` (``switching``, ...)."""
    kind = _REGISTRY[law].gains_type
    return {
        f.name: f.name
        for f in dataclasses.fields(kind)
        if isinstance(f.default, str) and f.name not in _REGISTRY[law].gain_keys.values()
    }


def _all_keys() -> dict[str, tuple[str, ...]]:
    """Every gain or option key -> the laws that have it."""
    out: dict[str, list[str]] = {}
    for law in LAWS:
        for key in (*gain_fields(law), *option_fields(law)):
            out.setdefault(key, []).append(law)
    return {k: tuple(v) for k, v in out.items()}


@dataclass(frozen=True)
class ControllerSpec:
    """Which control law, with which gains.

    Attributes:
        law: A name of :data:`LAWS`.
        gains: That law's gains dataclass (``smc_mm.laws.LAWS[law].gains_type``); a gain
            given by name holds its fallback here until :meth:`resolved`.
        named: Gains given by coordinate name: scenario key (``"lambda"``) -> {name: value},
            ``default`` included.
    """

    law: str
    gains: Any
    named: Mapping[str, Mapping[str, float]] = field(default_factory=dict)

    def gain_values(self) -> dict:
        """Each gain by its scenario key: a number, a list, or the table by name as given."""
        out = {}
        for key, attr in gain_fields(self.law).items():
            if key in self.named:
                out[key] = dict(self.named[key])
            else:
                x = getattr(self.gains, attr)
                out[key] = list(x) if isinstance(x, tuple) else x
        return out

    def resolved(self, names: Sequence[str]) -> ControllerSpec:
        """The same spec with every gain by name turned into one value per coordinate.

        Raises:
            ConfigError: a name that is not one of ``names`` (the message lists them).
        """
        if not self.named:
            return self
        changes = {}
        for key, attr in gain_fields(self.law).items():
            if key in self.named:
                fallback = getattr(self.gains, attr)
                changes[attr] = resolve_by_name(
                    self.named[key], names, fallback, f"controller.{key}"
                )
        return ControllerSpec(self.law, dataclasses.replace(self.gains, **changes))

    def describe(self) -> dict:
        """Plain data."""
        named = {
            attr: dict(self.named[key])
            for key, attr in gain_fields(self.law).items()
            if key in self.named
        }
        return {"law": self.law, **dataclasses.asdict(self.gains), **named}


@dataclass(frozen=True)
class CaseSpec:
    """One entry of a gain sweep: a label and the controller it runs."""

    label: str
    controller: ControllerSpec


def _read_gain(tab: Table, key: str, inherited, inherited_named: Mapping | None, named: dict):
    """A gain's value (the fallback for a table by name); records a table by name in ``named``."""
    value = tab.get(key, (list, float, int, dict), None)
    if value is None:
        if inherited_named is not None:
            named[key] = dict(inherited_named)
        return inherited
    if isinstance(value, dict):
        table = {**(inherited_named or {}), **read_named_numbers(tab, key)}
        named[key] = table
        return table.get(DEFAULT, inherited)
    return tab.floats(key)


def read_controller(tab: Table, defaults: ControllerSpec | None) -> ControllerSpec:
    """A controller table; keys it leaves out come from ``defaults`` (same law) or the law's.

    Raises:
        ConfigError: an unknown law, or a key of another law (both name the valid keys).
    """
    law = tab.get("law", str, defaults.law if defaults else "smc")
    if law not in LAWS:
        raise ConfigError(
            f"{tab.source}: {tab.key('law')} {law!r} unknown; valid: {', '.join(LAWS)}"
        )
    gains_keys, options = gain_fields(law), option_fields(law)
    owners = _all_keys()
    for key in tab.data:
        if key in owners and key not in gains_keys and key not in options:
            raise ConfigError(
                f"{tab.source}: {tab.key(key)} is a gain of {', '.join(owners[key])}, not of law "
                f"{law!r}; its keys: {', '.join((*gains_keys, *options))}"
            )
    same = defaults is not None and defaults.law == law
    build = _REGISTRY[law].gains_type
    base = defaults.gains if same else build()
    base_named = defaults.named if same else {}
    named: dict[str, dict[str, float]] = {}
    values = {
        attr: _read_gain(tab, key, getattr(base, attr), base_named.get(key), named)
        for key, attr in gains_keys.items()
    }
    for key, attr in options.items():
        values[attr] = tab.get(key, str, getattr(base, attr))
    gains = checked(tab.source, tab.path, lambda: build(**values))
    for key, table in named.items():  # every number of a table by name is a valid gain too
        attr = gains_keys[key]
        checked(tab.source, tab.path, lambda: build(**{**values, attr: tuple(table.values())}))
    return ControllerSpec(law, gains, named)


def read_cases(top: Table, controller: ControllerSpec) -> tuple[CaseSpec, ...]:
    """The ``[[cases]]`` array: each entry overrides the scenario's controller."""
    cases = []
    for i, entry in enumerate(top.get("cases", list, [])):
        ctab = Table(entry, f"cases[{i}]", top.source)
        label = ctab.get("label", str, "")
        spec = read_controller(ctab, controller)
        ctab.finish()
        cases.append(CaseSpec(label or default_label(spec), spec))
    return tuple(cases)


def default_label(spec: ControllerSpec) -> str:
    """A case label from its gains, e.g. ``"lambda=50, k=10"``."""
    v = spec.gain_values()
    keys = list(v)[:2] if spec.law != "smc" else ["lambda", "k"]
    return ", ".join(f"{key}={_fmt(v[key])}" for key in keys)


def _fmt(x) -> str:
    if isinstance(x, Mapping):
        return "{" + ", ".join(f"{n}={v:g}" for n, v in x.items()) + "}"
    if isinstance(x, (tuple, list)):
        return "[" + ", ".join(f"{v:g}" for v in x) + "]"
    return f"{x:g}"
