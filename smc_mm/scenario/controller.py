"""Scenario sections ``[controller]`` and ``[[cases]]``: the control law and its gains."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from ..controllers import PDGains, SmcGains
from ..errors import ConfigError
from .table import Table, checked

__all__ = ["LAWS", "CaseSpec", "ControllerSpec", "default_label", "read_cases", "read_controller"]

LAWS = ("computed_torque", "smc")


@dataclass(frozen=True)
class ControllerSpec:
    """Which control law, with which gains.

    Attributes:
        law: ``"smc"`` or ``"computed_torque"``.
        gains: :class:`~smc_mm.controllers.SmcGains` or :class:`~smc_mm.controllers.PDGains`.
    """

    law: str
    gains: SmcGains | PDGains

    def describe(self) -> dict:
        """Plain data."""
        return {"law": self.law, **dataclasses.asdict(self.gains)}


@dataclass(frozen=True)
class CaseSpec:
    """One entry of a gain sweep: a label and the controller it runs."""

    label: str
    controller: ControllerSpec


def read_controller(tab: Table, defaults: ControllerSpec | None) -> ControllerSpec:
    """A controller table; keys it leaves out come from ``defaults`` (same law) or the law's."""
    law = tab.get("law", str, defaults.law if defaults else "smc")
    if law not in LAWS:
        raise ConfigError(
            f"{tab.source}: {tab.key('law')} {law!r} unknown; valid: {', '.join(LAWS)}"
        )
    base = defaults.gains if defaults is not None and defaults.law == law else None
    if law == "smc":
        d = base if isinstance(base, SmcGains) else SmcGains()
        gains = checked(
            tab.source,
            tab.path,
            lambda: SmcGains(
                lam=tab.floats("lambda", default=d.lam),
                k=tab.floats("k", default=d.k),
                boundary=tab.floats("boundary", default=d.boundary),
                switching=tab.get("switching", str, d.switching),
            ),
        )
    else:
        d = base if isinstance(base, PDGains) else PDGains()
        gains = checked(
            tab.source,
            tab.path,
            lambda: PDGains(kp=tab.floats("kp", default=d.kp), kd=tab.floats("kd", default=d.kd)),
        )
    return ControllerSpec(law, gains)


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
    g = spec.gains
    if isinstance(g, SmcGains):
        return f"lambda={_fmt(g.lam)}, k={_fmt(g.k)}"
    return f"kp={_fmt(g.kp)}, kd={_fmt(g.kd)}"


def _fmt(x) -> str:
    if isinstance(x, tuple):
        return "[" + ", ".join(f"{v:g}" for v in x) + "]"
    return f"{x:g}"
