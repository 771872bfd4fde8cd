"""From a ``[sweep]`` spec to its cases: a deterministic list, ids, and the batch case of each.

Case ``i`` (0-based) has id ``"c<i>"`` (e.g. ``c17``); its parameters depend only on the
spec and ``i`` (see :mod:`smc_mm.scenario.sweep`).  Chunk ``c`` holds cases
``[c B, (c + 1) B)`` for the spec's chunk size ``B``.
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass

import numpy as np

from ..batch import BatchCase
from ..errors import ConfigError
from ..robot import ModelVariant
from ..robustness import Disturbance, MeasurementNoise
from ..scenario import Scenario
from ..scenario.by_name import resolve_by_name
from ..scenario.controller import LAWS, gain_fields, option_fields
from ..scenario.sweep import LAW_PARAMETERS, SweepSpec

__all__ = [
    "SweepCase",
    "batch_case",
    "case_id",
    "case_index",
    "check_parameters",
    "chunk_cases",
    "n_chunks",
    "sweep_cases",
]

_VARIANT = ("mass_scale", "payload_mass", "payload_radius")


@dataclass(frozen=True)
class SweepCase:
    """One case of a sweep: its index, id and swept parameter values (by dotted name)."""

    index: int
    params: dict

    @property
    def id(self) -> str:
        """The case id, ``"c<index>"``."""
        return case_id(self.index)


def case_id(index: int) -> str:
    """The id of case ``index``: ``"c<index>"``."""
    return f"c{index}"


def case_index(text: str, n_cases: int) -> int:
    """The index of a case given as ``"c17"`` or ``"17"``.

    Raises:
        ConfigError: not a case id, or out of range.
    """
    m = re.fullmatch(r"c?(\d+)", str(text).strip())
    if m is None or int(m.group(1)) >= n_cases:
        raise ConfigError(f"case {text!r} is not a case of this sweep; valid: c0 .. c{n_cases - 1}")
    return int(m.group(1))


def n_chunks(spec: SweepSpec) -> int:
    """Number of chunks: ceil(n_cases / chunk)."""
    return -(-spec.n_cases // spec.chunk)


def chunk_cases(spec: SweepSpec, seed: int | None, chunk: int) -> list[SweepCase]:
    """The cases of chunk ``chunk``."""
    lo = chunk * spec.chunk
    return sweep_cases(spec, seed, range(lo, min(lo + spec.chunk, spec.n_cases)))


def sweep_cases(spec: SweepSpec, seed: int | None, indices=None) -> list[SweepCase]:
    """The cases with the given indices (default all), each built from the spec and its index.

    Args:
        spec: The sweep.
        seed: Seed of the random draws (the spec's, or the one a run recorded).
        indices: Case indices (default ``range(spec.n_cases)``).
    """
    idx = np.arange(spec.n_cases) if indices is None else np.asarray(list(indices), dtype=int)
    if spec.draws and seed is None:
        raise ConfigError("a sweep with random draws needs a seed")
    draws = [d.sample(seed, a, spec.samples) for a, d in enumerate(spec.draws)]
    g, s = np.divmod(idx, spec.samples)
    shape = spec.grid_shape
    sub = np.unravel_index(g, shape) if shape else ()
    out = []
    for j, i in enumerate(idx.tolist()):
        params = {a.name: a.values[int(sub[n][j])] for n, a in enumerate(spec.grid)}
        params.update({d.name: float(draws[n][s[j]]) for n, d in enumerate(spec.draws)})
        out.append(SweepCase(i, params))
    return out


def check_parameters(scenario: Scenario, spec: SweepSpec, coordinates, joints) -> None:
    """Refuse swept names that do not fit this scenario (law, coordinates, joints).

    Raises:
        ConfigError: one line naming the parameter and what would be valid.
    """
    law = scenario.controller.law
    mine = _law_parameters(law)
    for name in spec.names:
        if name in LAW_PARAMETERS and name not in mine:
            owners = [other for other in LAWS if name in _law_parameters(other)]
            raise ConfigError(
                f"{scenario.source}: sweep.{name} is a gain of another law "
                f"({', '.join(owners)}); the scenario's law {law!r} has gains {', '.join(mine)}"
            )
        parts = name.split(".")
        per_coord = parts[0] == "initial" or (
            parts[0] in ("disturbance", "noise") and len(parts) == 3
        )
        if per_coord and parts[-1] not in coordinates:
            raise ConfigError(
                f"{scenario.source}: sweep.{name}: unknown coordinate {parts[-1]!r}; "
                f"coordinates: {', '.join(coordinates)}"
            )
        if len(parts) == 3 and parts[1] == "joint_mass_scale" and parts[2] not in joints:
            raise ConfigError(
                f"{scenario.source}: sweep.{name}: unknown joint {parts[2]!r}; "
                f"joints: {', '.join(joints)}"
            )


def _law_parameters(law: str) -> dict[str, str]:
    """Sweep name -> gains field of every gain and option of ``law``."""
    return {**gain_fields(law), **option_fields(law)}


def _variant(base: ModelVariant, params: dict, prefix: str) -> ModelVariant:
    changes = {k: float(params[f"{prefix}.{k}"]) for k in _VARIANT if f"{prefix}.{k}" in params}
    scales = dict(base.joint_mass_scale)
    for name, value in params.items():
        if name.startswith(f"{prefix}.joint_mass_scale."):
            scales[name.rsplit(".", 1)[1]] = float(value)
    if not changes and scales == base.joint_mass_scale:
        return base
    return dataclasses.replace(base, joint_mass_scale=scales, **changes)


def _offsets(base, params: dict, prefix: str, names, what: str) -> np.ndarray:
    arr = np.array(resolve_by_name(base, names, 0.0, what), dtype=float, ndmin=1)
    if arr.size == 1:
        arr = np.full(len(names), float(arr[0]))
    for name, value in params.items():
        if name.startswith(prefix):
            arr[list(names).index(name[len(prefix) :])] += float(value)
    return arr


_INT_FIELDS = ("seed",)


def _robustness(base, kind, params: dict, prefix: str, names):
    """The scenario's disturbance or noise with the swept fields replaced (None if neither)."""
    mine = {k[len(prefix) :]: v for k, v in params.items() if k.startswith(prefix)}
    if not mine:
        return base
    spec = base if base is not None else kind()
    changes: dict = {}
    for key, value in mine.items():
        field_name, _, coord = key.partition(".")
        if coord:
            current = changes.get(field_name, getattr(spec, field_name))
            table = (
                dict(current) if isinstance(current, dict) else {n: float(current) for n in names}
            )
            table[coord] = float(value)
            changes[field_name] = table
        elif field_name in _INT_FIELDS:
            if isinstance(value, bool) or not float(value).is_integer() or value < 0:
                raise ConfigError(f"{prefix}{key} must be an integer >= 0 (a seed), got {value!r}")
            changes[field_name] = int(value)
        else:
            changes[field_name] = float(value)
    return dataclasses.replace(spec, **changes)


def batch_case(scenario: Scenario, case: SweepCase, coordinates) -> BatchCase:
    """The batch case that runs ``case`` on ``scenario`` (its controller, plant, offsets).

    Raises:
        ConfigError: a drawn value out of its parameter's range (a negative mass, ...).
    """
    p = case.params
    spec = scenario.controller.resolved(coordinates)
    fields = _law_parameters(spec.law)
    changes = {fields[k]: v for k, v in p.items() if k in fields}
    gains = dataclasses.replace(spec.gains, **changes) if changes else spec.gains
    return BatchCase(
        law=spec.law,
        gains=gains,
        plant=_variant(scenario.plant, p, "plant"),
        nominal=_variant(scenario.nominal, p, "nominal"),
        z_offset=_offsets(
            scenario.initial_offset, p, "initial.offset.", coordinates, "initial.offset"
        ),
        zd_offset=_offsets(
            scenario.initial_rate_offset,
            p,
            "initial.rate_offset.",
            coordinates,
            "initial.rate_offset",
        ),
        disturbance=_robustness(scenario.disturbance, Disturbance, p, "disturbance.", coordinates),
        noise=_robustness(scenario.noise, MeasurementNoise, p, "noise.", coordinates),
        label=case.id,
    )
