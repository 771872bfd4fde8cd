r"""Scenario section ``[payload]``: the question ``smc-mm payload`` answers.

The largest payload mass [kg] at the end effector for which, on the scenario's path,

- the end-effector RMS error (after ``[metrics] transient``) stays at most ``max_ee_rms``, and
- the commanded torque of every arm joint stays within its envelope,
  :math:`|\tau^{cmd}_{i,k}| \le \bar\tau_i(\dot q_{i,k})` for all
  :math:`t_k \ge` ``startup``.

It is found per gain case by a batched bisection in ``[0, max_mass]``: each round simulates
``candidates`` masses spread inside the bracket, which narrows it ``candidates + 1`` times,
until the bracket is at most ``tolerance`` wide.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ConfigError
from .table import Table

__all__ = ["PayloadSpec", "read_payload"]


@dataclass(frozen=True)
class PayloadSpec:
    """A validated ``[payload]`` section (see the module docs).

    Attributes:
        max_ee_rms: Largest admissible end-effector RMS error [m], > 0.
        startup: Start-up window [s] in which the torque may leave the envelope, >= 0.
        max_mass: Upper end of the search [kg], > 0.
        tolerance: Width of the final bracket [kg], > 0.
        candidates: Masses simulated per bisection round (one batch), >= 1.
        nominal_knows: True when the controller's nominal model carries the same payload
            (a known load); False (default) when only the plant does (an unmodelled load).
    """

    max_ee_rms: float = 5e-3
    startup: float = 0.5
    max_mass: float = 10.0
    tolerance: float = 0.01
    candidates: int = 8
    nominal_knows: bool = False

    def __post_init__(self) -> None:
        checks = (
            ("max_ee_rms", self.max_ee_rms > 0, "> 0 m"),
            ("startup", self.startup >= 0, ">= 0 s"),
            ("max_mass", self.max_mass > 0, "> 0 kg"),
            ("tolerance", self.tolerance > 0, "> 0 kg"),
        )
        for name, ok, want in checks:
            value = getattr(self, name)
            if not (math.isfinite(value) and ok):
                raise ConfigError(f"payload.{name} must be finite and {want}, got {value!r}")
        if not (isinstance(self.candidates, int) and self.candidates >= 1):
            raise ConfigError(
                f"payload.candidates must be an integer >= 1, got {self.candidates!r}"
            )
        smallest = self.smallest_tolerance
        if self.tolerance < smallest:
            raise ConfigError(
                f"payload.tolerance = {self.tolerance!r} kg is finer than the search on "
                f"[0, {self.max_mass:g}] kg with {self.candidates} candidates can resolve in "
                f"floating point; the smallest valid is {smallest:.3g} kg"
            )

    @property
    def smallest_tolerance(self) -> float:
        r"""The finest bracket [kg] the search resolves, :math:`4 (c + 1)\, \mathrm{ulp}(m_{max})`.

        A round spreads ``candidates`` masses inside the bracket, :math:`(c + 1)` steps; below
        a few float spacings of ``max_mass`` per step they would coincide and the bracket
        could not shrink.
        """
        return 4.0 * (self.candidates + 1) * math.ulp(self.max_mass)


def read_payload(tab: Table, simulation=None) -> PayloadSpec | None:
    """The ``[payload]`` section (``None`` when absent).

    Args:
        tab: The section.
        simulation: The scenario's :class:`~smc_mm.simulator.SimulationConfig`; when given,
            ``startup`` (given or default) must leave at least 2 samples of the run for the
            torque check, as ``[metrics] transient`` must for the error metrics.
    """
    if not tab.data:
        tab.finish()
        return None
    d = PayloadSpec()
    try:
        spec = PayloadSpec(
            max_ee_rms=tab.get("max_ee_rms", float, d.max_ee_rms),
            startup=tab.get("startup", float, d.startup),
            max_mass=tab.get("max_mass", float, d.max_mass),
            tolerance=tab.get("tolerance", float, d.tolerance),
            candidates=tab.get("candidates", int, d.candidates),
            nominal_knows=tab.get("nominal_knows", bool, d.nominal_knows),
        )
    except ConfigError as exc:
        if str(exc).startswith(tab.source):
            raise
        raise ConfigError(f"{tab.source}: {exc}") from None
    if simulation is not None:
        last_but_one = (simulation.n_steps - 1) * simulation.dt
        if last_but_one < spec.startup - 1e-12:
            given = "" if "startup" in tab.data else " (the default)"
            raise ConfigError(
                f"{tab.source}: payload.startup = {spec.startup:g} s{given} leaves fewer than 2 "
                f"samples of the {simulation.duration:g} s run for the torque check; use a "
                f"startup <= {last_but_one:g} s or a longer simulation.duration"
            )
    tab.finish()
    return spec
