r"""Scenario section ``[compare]``: controllers raced on one robot under the same draws.

Keys::

    [compare]
    samples = 50                                  # Monte Carlo draws (the sweep's option)
    seed = 2024                                   # seed of the draws (required)
    chunk = 25                                    # cases per sweep chunk
    plant.mass_scale = { uniform = [0.8, 1.2] }   # draws: the [sweep] syntax, draws only
    confidence = 0.95                             # level of every interval
    tune = false                                  # pick each controller's gains (see below)
    max_ee_rms = 0.005                            # [m] the tuning bound on the nominal case

    [[compare.controllers]]
    name = "classic"                              # optional; default "<i>:<law>"
    law = "smc"                                   # any law of smc_mm.laws.LAWS
    lambda = 50.0                                 # its gains, as in [controller]
    k = 10.0
    tune_grid = { k = [2.0, 5.0, 10.0, 20.0] }    # optional: the grid tune searches

Every controller runs the same cases: the draws are those of a ``[sweep]`` with the same
``samples``, ``seed`` and draw keys (:mod:`smc_mm.scenario.sweep`), so draw :math:`s` of
axis :math:`a` is value :math:`s` of ``default_rng([seed, a])`` for every controller.
Grid axes and controller gains are refused among the draws (gains belong to a controller).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..errors import ConfigError
from .controller import LAWS, ControllerSpec, gain_fields, option_fields, read_controller
from .sweep import LAW_PARAMETERS, SweepSpec, read_sweep
from .table import Table

__all__ = ["DEFAULT_TUNE_GRIDS", "CompareController", "CompareSpec", "read_compare"]

#: The grid ``tune = true`` searches when a controller gives no ``tune_grid`` (9 to 15 points
#: per law): smc and fuzzy_smc lambda or k by k (fuzzy: k by the adaptation rate gamma),
#: integral_smc kp by k, terminal_smc beta by its exponent gamma, super_twisting lambda by L,
#: adaptive_smc its gain bound k_max by its rate gamma, computed_torque kp by kd.
DEFAULT_TUNE_GRIDS: dict[str, dict[str, tuple]] = {
    "smc": {"lambda": (25.0, 50.0, 100.0), "k": (1.0, 2.5, 5.0, 10.0, 20.0)},
    "integral_smc": {"kp": (100.0, 400.0, 1600.0), "k": (1.0, 2.5, 5.0, 10.0, 20.0)},
    "terminal_smc": {"beta": (5.0, 20.0, 50.0), "gamma": (1.2, 1.4, 5.0 / 3.0)},
    "super_twisting": {"lambda": (25.0, 50.0, 100.0), "L": (10.0, 30.0, 100.0, 300.0)},
    "adaptive_smc": {"k_max": (10.0, 20.0, 50.0), "gamma": (50.0, 500.0, 2000.0)},
    "fuzzy_smc": {"k": (2.5, 5.0, 10.0, 20.0), "gamma": (10.0, 100.0, 1000.0)},
    "computed_torque": {"kp": (100.0, 400.0, 1600.0), "kd": (20.0, 40.0, 80.0)},
}

_OWN = ("controllers", "confidence", "tune", "max_ee_rms")
_CTRL_OWN = ("name", "tune_grid")


@dataclass(frozen=True)
class CompareController:
    """One raced controller.

    Attributes:
        name: Its name in the league table (unique).
        spec: Its law and gains, read like ``[controller]``.
        table: The controller's scenario keys as written (``law`` and gains), what the
            per-controller sweep scenario gets as its ``[controller]``.
        tune_grid: Scenario gain key -> values searched by ``tune = true``.
    """

    name: str
    spec: ControllerSpec
    table: dict
    tune_grid: dict = field(default_factory=dict)


@dataclass(frozen=True)
class CompareSpec:
    """A validated ``[compare]`` section (see the module docs).

    Attributes:
        controllers: The raced controllers, in file order.
        draws: The draws, as a draw-only sweep spec.
        draws_table: The draw keys and sweep options as written (each controller's ``[sweep]``).
        confidence: Level of the confidence intervals, in (0, 1).
        tune: Whether to pick each controller's gains first.
        max_ee_rms: [m] The ee RMS bound of the tuning (required with ``tune``).
    """

    controllers: tuple[CompareController, ...]
    draws: SweepSpec
    draws_table: dict
    confidence: float = 0.95
    tune: bool = False
    max_ee_rms: float | None = None


def _controller(tab: Table, i: int) -> CompareController:
    data = dict(tab.data)
    law = data.get("law", "smc")
    name = tab.get("name", str, f"{i}:{law}")
    grid_raw = tab.get("tune_grid", dict, None)
    body = {k: v for k, v in data.items() if k not in _CTRL_OWN}
    ctab = Table(body, tab.path, tab.source)
    spec = read_controller(ctab, None)
    ctab.finish()
    keys = {*gain_fields(spec.law), *option_fields(spec.law)}
    grid = {}
    for key, values in (grid_raw if grid_raw is not None else {}).items():
        if key not in keys:
            raise ConfigError(
                f"{tab.source}: {tab.key('tune_grid')}.{key} is not a gain of law {spec.law!r}; "
                f"its gains: {', '.join(sorted(keys))}"
            )
        ok = (
            isinstance(values, list)
            and values
            and all(
                isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)
                for x in values
            )
        )
        if not ok:
            raise ConfigError(
                f"{tab.source}: {tab.key('tune_grid')}.{key} must be a non-empty list of "
                f"finite numbers, got {values!r}"
            )
        grid[key] = tuple(float(x) for x in values)
    if grid_raw is None:
        grid = dict(DEFAULT_TUNE_GRIDS[spec.law])
    return CompareController(name, spec, body, grid)


def read_compare(tab: Table) -> CompareSpec | None:
    """The ``[compare]`` section (``None`` when absent).

    Raises:
        ConfigError: one line naming the bad key or value and what is valid.
    """
    if not tab.data:
        tab.finish()
        return None
    src = tab.source
    entries = tab.get("controllers", list, None)
    if not entries:
        raise ConfigError(
            f"{src}: [compare] needs a non-empty [[compare.controllers]] list, each with a law "
            f"({', '.join(LAWS)}) and its gains"
        )
    controllers = [
        _controller(Table(e, f"compare.controllers[{i}]", src), i) for i, e in enumerate(entries)
    ]
    names = [c.name for c in controllers]
    for n in names:
        if names.count(n) > 1:
            raise ConfigError(f"{src}: compare.controllers name {n!r} is used twice; names: unique")
    confidence = tab.get("confidence", float, 0.95)
    if not 0.0 < confidence < 1.0:
        raise ConfigError(f"{src}: compare.confidence must be in (0, 1), got {confidence!r}")
    tune = tab.get("tune", bool, False)
    bound = tab.get("max_ee_rms", float, None)
    if bound is not None and not bound > 0:
        raise ConfigError(f"{src}: compare.max_ee_rms must be > 0 [m], got {bound!r}")
    if tune and bound is None:
        raise ConfigError(f"{src}: compare.tune = true needs compare.max_ee_rms [m], e.g. 0.005")
    draws_table = {k: v for k, v in tab.data.items() if k not in _OWN}
    tab.seen.update(tab.data)
    for key in draws_table:
        if key in LAW_PARAMETERS:
            raise ConfigError(
                f"{src}: compare.{key} is a controller gain; give it in [[compare.controllers]]"
            )
    if "keep" in draws_table:
        raise ConfigError(f"{src}: compare.keep is not a compare key; the median draw is kept")
    try:
        draws = read_sweep(Table(draws_table, "compare", src))
    except ConfigError as exc:
        raise ConfigError(str(exc).replace("sweep.", "compare.").replace("[sweep]", "[compare]"))
    if draws is None or not draws.draws:
        raise ConfigError(
            f"{src}: [compare] names no random draw; give at least one, e.g. "
            "plant.mass_scale = { uniform = [0.8, 1.2] }"
        )
    if draws.grid:
        raise ConfigError(
            f"{src}: compare.{draws.grid[0].name} is a grid; [compare] takes random draws only "
            "(uniform, normal, loguniform)"
        )
    if draws.seed is None:
        raise ConfigError(
            f"{src}: [compare] needs compare.seed (e.g. seed = 1): the same draws hit "
            "every controller"
        )
    tab.finish()
    return CompareSpec(tuple(controllers), draws, draws_table, confidence, tune, bound)
