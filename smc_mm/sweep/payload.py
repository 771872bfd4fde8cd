r"""``smc-mm payload``: the largest payload per gain case, by batched bisection.

For each gain case, a mass :math:`m` [kg] hung at the end effector (the plant's
``payload_mass``; the controller's nominal model keeps the scenario's, or carries the same
mass with ``nominal_knows = true``) is *admissible*
when the run does not diverge, its end-effector RMS error is at most
``[payload] max_ee_rms``, and :math:`|\tau^{cmd}_{i,k}| \le \bar\tau_i` for every joint and
every :math:`t_k \ge` ``startup`` (see :mod:`smc_mm.scenario.payload`).

Search, assuming admissibility is monotone in :math:`m`: round 0 simulates ``candidates``
masses evenly spread on :math:`[0, m_{max}]`; the bracket :math:`[m_{lo}, m_{hi}]` is the
last admissible mass before the first inadmissible one, and that one.  Each later round
simulates ``candidates`` masses evenly inside the bracket, narrowing it
``candidates + 1`` times, until :math:`m_{hi} - m_{lo} \le` ``tolerance``.  Every round
is one batch over all gain cases still open.  The answer is :math:`m_{lo}` (admissible),
with tolerance :math:`m_{hi} - m_{lo}`.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from .. import strict_json
from ..atomic import write_text_atomic
from ..batch import BatchCase, simulate_batch
from ..errors import ConfigError
from ..memory import check_fits
from ..metrics import compute_metrics
from ..runner import prepare
from ..scenario import Scenario
from .cases import SweepCase, batch_case, check_parameters, sweep_cases

__all__ = ["admissible", "bracket", "gain_cases", "run_payload", "search_payload"]

#: Largest number of runs simulated together (one lockstep batch).
BATCH = 64

#: Estimated bytes per mass of a round (its batch case and its evaluation record).
BYTES_PER_CANDIDATE = 2048


def max_rounds(spec) -> int:
    """Rounds after which every bracket is narrower than ``tolerance`` (plus two spare).

    Round 0 leaves a bracket of ``max_mass / (c - 1)`` at most, each later one divides it by
    ``c + 1``; :meth:`~smc_mm.scenario.payload.PayloadSpec.smallest_tolerance` keeps the count
    finite.  The search also closes a bracket that stopped shrinking.
    """
    c = spec.candidates
    ratio = spec.max_mass / spec.tolerance
    return 2 + max(1, math.ceil(math.log(max(ratio, 1.0)) / math.log(c + 1)))


def admissible(result, transient: float, max_ee_rms: float, startup: float) -> tuple[bool, dict]:
    """Whether a run meets the payload criteria, with the numbers that decided it."""
    if isinstance(result, Exception):
        return False, {"diverged": str(result)}
    ee = compute_metrics(result, transient).ee_rms_error_m
    window = result.t >= startup - 1e-12
    with np.errstate(invalid="ignore"):
        excess = np.abs(result.tau_cmd[window]) - result.tau_limit[window]
    worst = float(np.max(excess)) if excess.size else -np.inf
    ok = ee <= max_ee_rms and worst <= 0.0
    return bool(ok), {"ee_rms_error_m": float(ee), "torque_excess_nm": worst}


def bracket(masses, ok) -> tuple[float, float]:
    """(last admissible mass before the first inadmissible one, that one); inf if none fails.

    Returns ``(nan, smallest mass)`` when the smallest mass already fails.
    """
    order = np.argsort(masses)
    m = np.asarray(masses, dtype=float)[order]
    a = np.asarray(ok, dtype=bool)[order]
    if a.all():
        return float(m[-1]), np.inf
    first_bad = int(np.argmin(a))
    lo = float(m[first_bad - 1]) if first_bad > 0 else float("nan")
    return lo, float(m[first_bad])


def gain_cases(scenario: Scenario, coordinates, joints) -> list[tuple[str, dict, BatchCase]]:
    """(label, parameters, batch case) per gain case: the [sweep] cases, or [[cases]]."""
    spec = scenario.sweep
    if spec is not None:
        if "plant.payload_mass" in spec.names:
            raise ConfigError(
                f"{scenario.source}: sweep.plant.payload_mass is what smc-mm payload searches; "
                "remove it from [sweep]"
            )
        if spec.draws and spec.seed is None:
            raise ConfigError(f"{scenario.source}: smc-mm payload needs sweep.seed for draws")
        check_parameters(scenario, spec, coordinates, joints)
        out = []
        for c in sweep_cases(spec, spec.seed):
            label = c.id + " " + ", ".join(f"{k}={v}" for k, v in c.params.items())
            out.append((label, c.params, batch_case(scenario, c, coordinates)))
        return out
    out = []
    for case in scenario.case_list():
        sub = scenario.with_controller(case.controller)
        out.append((case.label, {}, batch_case(sub, SweepCase(0, {}), coordinates)))
    return out


def search_payload(scenario: Scenario, progress=None) -> list[dict]:
    """Run the batched bisection for every gain case (see the module docs)."""
    spec = scenario.payload
    if spec is None:
        raise ConfigError(f"{scenario.source} has no [payload] section; see smc-mm payload -h")
    p = prepare(scenario)
    coords = list(p.plant.coordinate_names)
    joints = [str(n) for n in p.plant.model.names[1:]]
    cases = gain_cases(scenario, coords, joints)
    check_fits(
        f"{scenario.source}: payload.candidates = {spec.candidates} x {len(cases)} gain case(s)",
        BYTES_PER_CANDIDATE * max(spec.candidates, 2) * len(cases),
        "use fewer candidates",
    )
    limit = max_rounds(spec)
    state = [
        {"label": lab, "params": par, "case": bc, "evals": [], "lo": 0.0, "hi": spec.max_mass}
        for lab, par, bc in cases
    ]
    open_cases = list(range(len(state)))
    rounds = 0
    while open_cases:
        batch, owners = [], []
        for j in open_cases:
            st = state[j]
            if rounds == 0:
                masses = np.linspace(0.0, spec.max_mass, max(spec.candidates, 2))
            else:
                masses = np.linspace(st["lo"], st["hi"], spec.candidates + 2)[1:-1]
            for m in masses:
                case = st["case"]
                plant = dataclasses.replace(case.plant, payload_mass=float(m))
                nominal = case.nominal
                if spec.nominal_knows:
                    nominal = dataclasses.replace(nominal, payload_mass=float(m))
                batch.append(dataclasses.replace(case, plant=plant, nominal=nominal))
                owners.append((j, float(m)))

        def judge(i, res, base=0):
            return admissible(res, scenario.transient, spec.max_ee_rms, spec.startup)

        verdicts = []
        for lo in range(0, len(batch), BATCH):  # bounded batches: memory stays flat
            verdicts += simulate_batch(
                p.plant, p.reference, p.actuators, scenario.simulation, batch[lo : lo + BATCH],
                collect=judge,
            )  # fmt: skip
        for (j, m), (ok, info) in zip(owners, verdicts):
            state[j]["evals"].append({"mass_kg": m, "admissible": ok, **info})
        rounds += 1
        still = []
        for j in open_cases:
            st = state[j]
            lo, hi = bracket(
                [e["mass_kg"] for e in st["evals"]], [e["admissible"] for e in st["evals"]]
            )
            shrank = not (hi - lo >= st["hi"] - st["lo"]) or rounds == 1
            st["lo"], st["hi"], st["rounds"] = lo, hi, rounds
            wide = np.isfinite(lo) and np.isfinite(hi) and hi - lo > spec.tolerance
            if wide and shrank and rounds < limit:  # a bracket that stopped shrinking stops
                still.append(j)
        open_cases = still
        if progress is not None:
            progress(rounds, len(batch), len(open_cases))
    rows = []
    for st in state:
        lo, hi = st["lo"], st["hi"]
        status = "bracketed"
        if not np.isfinite(lo):
            status = "inadmissible without payload"
        elif not np.isfinite(hi):
            status = "admissible up to max_mass"
        rows.append(
            {
                "label": st["label"],
                "params": st["params"],
                "status": status,
                "payload_kg": lo if np.isfinite(lo) else 0.0,
                "mass_lo_kg": lo,
                "mass_hi_kg": hi,
                "tolerance_kg": hi - lo if np.isfinite(hi - lo) else None,
                "rounds": st["rounds"],
                "evaluations": sorted(st["evals"], key=lambda e: e["mass_kg"]),
            }
        )
    return rows


def run_payload(scenario: Scenario, out: Path, stream=None) -> dict:
    """Search and write ``out/payload.json`` and ``out/payload.csv``; returns the document.

    The folder is one transaction (:class:`~smc_mm.output_dir.OutputFolder`): a folder smc_mm
    did not write is refused before any simulation, and ``out`` is replaced whole or not at all.
    """
    from ..output_dir import OutputFolder

    folder = OutputFolder(out, "payload", what="--out", info={"scenario": scenario.name})
    for note in folder.prepare():
        if stream is not None:
            print(f"note: {note}", file=stream, flush=True)

    def progress(r, n, left):
        if stream is not None:
            print(f"payload: round {r}: {n} runs, {left} case(s) open", file=stream, flush=True)

    rows = search_payload(scenario, progress)
    doc = {
        "scenario": scenario.describe(),
        "criteria": dataclasses.asdict(scenario.payload),
        "transient_s": scenario.transient,
        "cases": rows,
    }
    import pandas as pd

    table = pd.DataFrame(
        [
            {k: v for k, v in r.items() if k not in ("evaluations", "params")} | r["params"]
            for r in rows
        ]
    )
    with folder as tmp:
        write_text_atomic(tmp / "payload.json", strict_json.dumps(doc, indent=2) + "\n")
        table.to_csv(tmp / "payload.csv", index=False, float_format="%.17g")
    return doc
