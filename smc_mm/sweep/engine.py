"""Running cases of a sweep: a chunk of cases -> one flat record per case.

A record holds the case's index and id, its swept parameters, its status (``ok``,
``diverged`` with the time, or ``invalid`` when a drawn value is out of range, with the
message) and every metric of :func:`~smc_mm.metrics.compute_metrics`, flattened per
coordinate name (``chattering_index.joint_1``).  Records are plain JSON data: a float
written by :mod:`json` reads back bit for bit.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import re
import time
from dataclasses import dataclass, field
from pathlib import Path

from ..batch import run_batch, simulate_batch
from ..batch_metrics import batch_metrics
from ..errors import ConfigError, SimulationDivergedError
from ..metrics import TrackingMetrics, compute_metrics
from ..runner import Prepared, prepare
from ..scenario import Scenario, scenario_from_dict
from .cases import SweepCase, batch_case, check_parameters, chunk_cases, sweep_cases

__all__ = [
    "PER_COORDINATE",
    "SweepContext",
    "context_for",
    "flatten_metrics",
    "metric_columns",
    "payload_key",
    "run_chunk",
    "run_full",
    "shared_payload",
]

#: TrackingMetrics lists given per tracked coordinate; the other lists are per arm joint.
PER_COORDINATE = ("coordinate_rms_error", "coordinate_max_error", "coordinate_effort_rms")
_NAMES = ("joint_names", "coordinate_names")
#: Regroupings of the lists above (not new numbers): left out of the table.
_REGROUPED = ("by_joint",)


@dataclass
class SweepContext:
    """What every chunk of one sweep shares in a process: the scenario and its models.

    ``reference``: the sweep's reference when already computed (by the process that started
    the sweep, shipped in the payload), so no worker solves the inverse kinematics again.
    """

    scenario: Scenario
    seed: int | None
    reference: object = None
    prepared: Prepared = field(init=False)

    def __post_init__(self) -> None:
        self.prepared = prepare(self.scenario, self.reference)
        plant = self.prepared.plant
        joints = [str(n) for n in plant.model.names[1:]]
        check_parameters(self.scenario, self.scenario.sweep, plant.coordinate_names, joints)

    @property
    def coordinates(self) -> list[str]:
        """Tracked coordinate names."""
        return list(self.prepared.plant.coordinate_names)

    @property
    def joints(self) -> list[str]:
        """Actuated joint names (those the per-joint metrics use: a diff drive's wheels too)."""
        names, plant = self.coordinates, self.prepared.plant
        index = plant.actuated_v_index if plant.rolling is not None else plant.arm_v_index
        return [names[i] for i in index]

    @property
    def orientation(self):
        """The held ``[ik] orientation`` (``"initial"`` or [roll, pitch, yaw]), or ``None``."""
        held = (self.scenario.describe().get("ik") or {}).get("orientation", "none")
        return None if held in (None, "none") else held

    def _batch(self, cases: list[SweepCase], invalid) -> tuple[list, list[int], list]:
        """The batch cases, their slots in ``cases``, and the output list.

        A case the scenario refuses (a ConfigError) takes ``invalid(case, exc)`` in its slot.
        """
        batch, slots, out = [], [], [None] * len(cases)
        for j, case in enumerate(cases):
            try:
                batch.append(batch_case(self.scenario, case, self.coordinates))
                slots.append(j)
            except ConfigError as exc:
                out[j] = invalid(case, exc)
        return batch, slots, out

    def records(self, cases: list[SweepCase]) -> list[dict]:
        """The flat record of every case, simulated as one batch.

        No case becomes a result: the metrics are computed on the batch's histories
        (:func:`~smc_mm.batch_metrics.batch_metrics`), equal to ``compute_metrics`` of the
        case's result bit for bit.
        """
        batch, slots, out = self._batch(cases, lambda case, exc: record(self, case, exc))
        if not batch:
            return out
        p = self.prepared
        br = run_batch(p.plant, p.reference, p.actuators, self.scenario.simulation, batch)
        metrics = batch_metrics(br, p.reference, self.scenario.transient, self.orientation)
        for i, j in enumerate(slots):
            outcome = br.failed[i] if i in br.failed else metrics_dict(*metrics.pop(i))
            out[j] = record(self, cases[j], outcome)
        return out

    def run(self, cases: list[SweepCase], collect=None) -> list:
        """Simulate the cases as one batch; per case a result, a divergence or a ConfigError.

        ``collect(case, outcome)`` (optional) turns each outcome into what is kept, as soon
        as it is assembled, so a chunk does not hold every time series at once.
        """
        invalid = (lambda case, exc: exc) if collect is None else collect
        batch, slots, out = self._batch(cases, invalid)
        if not batch:
            return out
        p = self.prepared
        sim = self.scenario.simulation
        keep = None
        if collect is not None:

            def keep(i, outcome):
                return collect(cases[slots[i]], outcome)

        results = simulate_batch(p.plant, p.reference, p.actuators, sim, batch, collect=keep)
        for j, res in zip(slots, results):
            out[j] = res
        return out


_CONTEXTS: dict[str, SweepContext] = {}


def payload_key(payload: dict) -> str:
    """SHA-256 of the whole payload: everything that determines a sweep's cases.

    The spec hash alone is not enough: two seedless random-draw sweeps of one file share it
    but draw from different seeds.
    """
    plain = {k: v for k, v in payload.items() if k != "reference"}  # derived from the rest
    text = json.dumps(plain, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def context_for(payload: dict) -> SweepContext:
    """The process's context of a sweep (built once per process and payload).

    ``payload`` is plain data that crosses process and machine boundaries: the scenario's
    parsed table (``raw``), its ``base_dir`` and ``source``, the ``seed`` and the ``hash``,
    and (:func:`shared_payload`) the sweep's ``reference``, computed once for the sweep.
    The context is cached under :func:`payload_key` (spec hash, seed, paths together).
    """
    key = payload_key(payload)
    if key not in _CONTEXTS:
        base = payload.get("base_dir")
        scenario = scenario_from_dict(
            payload["raw"], Path(base) if base else None, payload["source"]
        )
        _CONTEXTS.clear()  # one sweep at a time per process
        _CONTEXTS[key] = SweepContext(scenario, payload["seed"], payload.get("reference"))
    return _CONTEXTS[key]


def shared_payload(payload: dict) -> dict:
    """``payload`` with the sweep's reference (IK solved once, here) for every worker and chunk.

    The reference is copied without its cached float rows (they are rebuilt where used), so
    what crosses to a worker is its arrays only.
    """
    ref = context_for(payload).prepared.reference
    return payload | {"reference": dataclasses.replace(ref)}


def metric_columns(coordinates, joints) -> list[str]:
    """Column names of the flattened metrics, in TrackingMetrics field order."""
    cols = []
    for f in dataclasses.fields(TrackingMetrics):
        if f.name in _NAMES or f.name in _REGROUPED or "dict" in str(f.type):
            continue
        if "list" in str(f.type):
            names = coordinates if f.name in PER_COORDINATE else joints
            cols += [f"{f.name}.{n}" for n in names]
        else:
            cols.append(f.name)
    return cols


def flatten_metrics(metrics: dict) -> dict:
    """``compute_metrics(...).to_dict()`` with every list spread over its coordinate names."""
    flat = {}
    for key, value in metrics.items():
        if key in _NAMES or key in _REGROUPED:
            continue
        if isinstance(value, dict):
            flat.update({f"{key}.{k}": v for k, v in value.items() if isinstance(v, (int, float))})
        elif isinstance(value, list):
            first, second = ("coordinate_names", "joint_names")[
                :: 1 if key in PER_COORDINATE else -1
            ]
            a, b = metrics.get(first, []), metrics.get(second, [])
            names = a if len(a) == len(value) else b
            if len(names) != len(value):
                names = [str(i) for i in range(len(value))]
            flat.update(
                {
                    f"{key}.{n}": float("nan") if x is None else float(x)
                    for n, x in zip(names, value)
                }
            )
        else:
            flat[key] = float("nan") if value is None else value  # no orientation held
    return flat


def _diverged_at(exc: Exception) -> float:
    m = re.search(r"t = ([-+0-9.eE]+) s", str(exc))  # every divergence message names its time
    return float(m.group(1)) if m else float("nan")


def metrics_dict(fields: dict, joints, coordinates) -> dict:
    """``compute_metrics(...).to_dict()`` of a lane of :func:`.batch_metrics.batch_metrics`."""
    d = fields | {"joint_names": joints, "coordinate_names": coordinates, "by_joint": {}}
    return {f.name: d[f.name] for f in dataclasses.fields(TrackingMetrics)}


def record(ctx: SweepContext, case: SweepCase, outcome) -> dict:
    """The flat record of one case's outcome (a result, its metrics dict, or an error)."""
    rec = {"case": case.index, "case_id": case.id, **case.params}
    if isinstance(outcome, SimulationDivergedError):
        rec.update(status="diverged", diverged_at_s=_diverged_at(outcome), message=str(outcome))
    elif isinstance(outcome, Exception):
        rec.update(status="invalid", diverged_at_s=float("nan"), message=str(outcome))
    else:
        rec.update(status="ok", diverged_at_s=float("nan"), message="")
        if isinstance(outcome, dict):
            metrics = outcome
        else:
            metrics = compute_metrics(outcome, ctx.scenario.transient).to_dict()
        rec.update(flatten_metrics(metrics))
    return rec


def run_chunk(payload: dict, chunk: int) -> tuple[int, list[dict], float]:
    """Run chunk ``chunk`` of a sweep; returns (chunk, records, compute seconds).

    A plain function of plain data, so it runs the same in this process, in a worker
    process and on a Dask worker.
    """
    start = time.perf_counter()
    ctx = context_for(payload)
    cases = chunk_cases(ctx.scenario.sweep, ctx.seed, chunk)
    records = ctx.records(cases)
    return chunk, records, time.perf_counter() - start


def run_full(ctx: SweepContext, indices) -> list[tuple[SweepCase, object]]:
    """Re-run cases alone (one batch each) and return their full outcomes with metadata."""
    out = []
    for case in sweep_cases(ctx.scenario.sweep, ctx.seed, indices):
        (outcome,) = ctx.run([case])
        if not isinstance(outcome, Exception):
            outcome.metadata["scenario"] = ctx.scenario.describe()
            outcome.metadata["case"] = {"label": case.id, "index": case.index, **case.params}
        out.append((case, outcome))
    return out
