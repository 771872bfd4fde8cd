r"""``smc-mm compare``: every controller of ``[compare]`` on the same robot, paths and draws.

Each controller becomes a sweep of the scenario: its ``[controller]`` is the controller's
table and its ``[sweep]`` the compare section's draws (same ``samples``, ``seed``, draw
keys), so draw :math:`s` is the same parameter values for every controller (the records
carry them; see :mod:`smc_mm.scenario.compare`).  The cases run through the sweep engine's
executors (:mod:`smc_mm.sweep.executors`: in process, ``--workers``, ``--dask``) chunk by
chunk; nothing here simulates on its own.

``tune = true`` first runs, per controller, a grid sweep of its ``tune_grid`` on the
*nominal* case (the scenario as written, no draws) and keeps the admissible point
(status ``ok`` and ee RMS :math:`\le` ``max_ee_rms``) of least ``chattering``
(:mod:`.stats`), the first in grid order on a tie; no admissible point is an error.

The *median draw* is the draw :math:`s` whose rank sum :math:`\sum_i r_i(s)` over the
controllers is the lower median, where :math:`r_i(s)` is the rank of draw :math:`s` by ee
RMS under controller :math:`i` (a failed draw ranks last; ties by draw index).  It is re-run
for every controller to keep its time series.

Output folder (one transaction, :class:`~smc_mm.output_dir.OutputFolder`)::

    OUT/league.csv, league.parquet    one row per controller (see :mod:`.stats`)
    OUT/draws.csv, draws.parquet      one row per (controller, draw): parameters, status, metrics
    OUT/compare.json                  spec, executor, intervals, gains (tuning), league,
                                      median draw
    OUT/compare_metrics.png           box plots of each metric per controller
    OUT/compare_traces.png            torque and sliding variable of each law, median draw
    OUT/median/<i>/result.npz         the median draw's run of controller i
    OUT/report.html                   the league and each median-draw run (:mod:`.report`)
"""

from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np

from .. import strict_json
from ..atomic import write_text_atomic
from ..errors import ConfigError
from ..output_dir import OutputFolder
from ..scenario import Scenario, scenario_from_dict
from ..scenario.table import jsonable
from ..sweep.cases import batch_case, n_chunks, sweep_cases
from ..sweep.engine import context_for, run_full, shared_payload
from ..sweep.executors import Embedded
from ..sweep.run import payload_of
from ..sweep.store import spec_hash
from .stats import BOOTSTRAP, METRICS, draw_metrics, league_row

__all__ = ["controller_scenario", "median_draw", "run_compare", "run_controller", "tune"]

_DROP = ("compare", "cases", "sweep", "payload")


def controller_scenario(scenario: Scenario, table: dict, sweep: dict) -> Scenario:
    """The scenario with ``[controller]`` = ``table``, ``[sweep]`` = ``sweep`` and no compare."""
    raw = {k: copy.deepcopy(v) for k, v in jsonable(scenario.raw).items() if k not in _DROP}
    raw["controller"] = copy.deepcopy(table)
    raw["sweep"] = copy.deepcopy(sweep)
    return scenario_from_dict(raw, scenario.base_dir, scenario.source)


def _payload(sub: Scenario) -> dict:
    payload = payload_of(sub, spec_hash(sub), sub.sweep.seed)
    ctx = context_for(payload)  # validates names, models and every case before any run
    for case in sweep_cases(sub.sweep, sub.sweep.seed):
        try:
            batch_case(sub, case, ctx.coordinates)
        except ConfigError:
            pass  # a drawn value out of range: that draw is recorded as failed
    return shared_payload(payload)


def run_controller(sub: Scenario, executor) -> tuple[list[dict], object]:
    """Every case of ``sub``'s sweep through ``executor``; (records in case order, context)."""
    payload = _payload(sub)
    got: dict[int, list] = {}
    executor.run(payload, list(range(n_chunks(sub.sweep))), lambda c, r, s: got.update({c: r}))
    records = [r for c in sorted(got) for r in got[c]]
    return sorted(records, key=lambda r: r["case"]), context_for(payload)


def tune(scenario: Scenario, ctrl, bound: float, executor) -> dict:
    """The tuning of one controller (see the module docs): grid, evaluations, choice."""
    grid = {k: list(v) for k, v in ctrl.tune_grid.items()}
    if not grid:
        raise ConfigError(f"{scenario.source}: controller {ctrl.name!r} has an empty tune_grid")
    sweep = {**grid, "chunk": 64}
    sub = controller_scenario(scenario, ctrl.table, sweep)
    records, ctx = run_controller(sub, executor)
    joints, duration = ctx.joints, scenario.simulation.duration
    evals = []
    for r in records:
        m = draw_metrics(r, joints, duration)
        ok = r["status"] == "ok" and m["ee_rms_m"] <= bound
        evals.append({"gains": {k: r[k] for k in grid}, "status": r["status"], **m,
                      "admissible": bool(ok)})  # fmt: skip
    good = [e for e in evals if e["admissible"]]
    if not good:
        best = min((e["ee_rms_m"] for e in evals if e["status"] == "ok"), default=math.nan)
        raise ConfigError(
            f"{scenario.source}: tune: no gains of controller {ctrl.name!r} in its tune_grid "
            f"keep the nominal ee RMS <= max_ee_rms = {bound:g} m (smallest: {best:.4g} m); "
            "widen tune_grid or raise max_ee_rms"
        )
    chosen = min(good, key=lambda e: e["chattering"])  # min keeps the first on a tie
    return {"grid": grid, "max_ee_rms_m": bound, "evaluations": evals, "chosen": chosen["gains"]}


def median_draw(ee: np.ndarray) -> int:
    """The median draw of an (controllers, draws) ee-RMS array (NaN = failed; module docs)."""
    x = np.where(np.isfinite(ee), ee, np.inf)
    ranks = np.argsort(np.argsort(x, axis=1, kind="stable"), axis=1, kind="stable")
    total = ranks.sum(axis=0)
    order = np.argsort(total, kind="stable")
    return int(order[(len(order) - 1) // 2])


def run_compare(
    scenario: Scenario, out: Path, *, executor=None, figures=True, stream=None, report=True
):
    """Run the comparison of ``scenario`` into ``out``; returns the ``compare.json`` document.

    Raises:
        ConfigError: no ``[compare]``, bad output folder, a tuning without admissible gains.
        ExecutorError: the executor could not start or lost its workers.
    """
    spec = scenario.compare
    if spec is None:
        raise ConfigError(f"{scenario.source} has no [compare] section; nothing to compare")
    folder = OutputFolder(out, "compare", what="--out", info={"scenario": scenario.name})
    notes = folder.prepare()
    subs = []  # every controller's scenario, validated before anything runs
    for c in spec.controllers:
        subs.append(controller_scenario(scenario, c.table, spec.draws_table))
        _payload(subs[-1])
    executor = executor or Embedded()

    def say(text):
        if stream is not None:
            print(text, file=stream, flush=True)

    for note in notes:
        say(f"note: {note}")
    executor.start()
    try:
        tuning, tables = {}, []
        for c in spec.controllers:
            table = dict(c.table)
            if spec.tune:
                say(f"compare: tuning {c.name} over {', '.join(c.tune_grid)} (nominal case)")
                tuning[c.name] = tune(scenario, c, spec.max_ee_rms, executor)
                table.update(tuning[c.name]["chosen"])
            tables.append(table)
        draws, ctxs = [], []
        for i, (c, table) in enumerate(zip(spec.controllers, tables)):
            say(f"compare: {c.name}: {spec.draws.n_cases} draws")
            sub = controller_scenario(scenario, table, spec.draws_table)
            records, ctx = run_controller(sub, executor)
            ctxs.append(sub)
            for r in records:
                m = draw_metrics(r, ctx.joints, scenario.simulation.duration)
                params = {d.name: r[d.name] for d in spec.draws.draws}
                head = {"controller": c.name, "law": c.spec.law, "draw": r["case"], **params}
                draws.append(head | {"status": r["status"], "message": r["message"], **m})
    finally:
        executor.close()
    seed = spec.draws.seed
    league = [
        league_row(
            c.name,
            c.spec.law,
            [d for d in draws if d["controller"] == c.name],
            spec.confidence,
            seed,
            i,
        )  # fmt: skip
        for i, c in enumerate(spec.controllers)
    ]
    n = spec.draws.n_cases
    ee = np.array([[d["ee_rms_m"] for d in draws if d["controller"] == c.name]
                   for c in spec.controllers])  # fmt: skip
    median = median_draw(ee)
    traces = []
    for sub in ctxs:
        ctx = context_for(payload_of(sub, spec_hash(sub), seed))
        ((case, outcome),) = run_full(ctx, [median])
        traces.append(outcome)
    doc = {
        "scenario": scenario.describe(),
        "executor": executor.name,
        "confidence": spec.confidence,
        "intervals": {
            "mean": f"seeded percentile bootstrap, {BOOTSTRAP} resamples "
            "(rng default_rng([seed, controller, metric]))",
            "failure_rate": "Wilson score interval",
        },
        "metrics": {k: {"label": a, "unit": u} for k, (a, u) in METRICS.items()},
        "draws": {
            "samples": n,
            "seed": seed,
            "axes": [
                {"name": d.name, "dist": d.dist, "a": d.a, "b": d.b} for d in spec.draws.draws
            ],  # fmt: skip
        },
        "controllers": [
            {"name": c.name, "law": c.spec.law, "gains": t, "tuning": tuning.get(c.name)}
            for c, t in zip(spec.controllers, tables)
        ],
        "league": league,
        "median_draw": {
            "draw": median,
            "params": {d.name: draws[median][d.name] for d in spec.draws.draws},
        },
    }
    import pandas as pd

    with folder as tmp:
        files = []
        for name, rows in (("league", league), ("draws", draws)):
            df = pd.DataFrame(rows)
            df.to_csv(tmp / f"{name}.csv", index=False, float_format="%.17g")
            df.to_parquet(tmp / f"{name}.parquet", index=False)
            files += [f"{name}.csv", f"{name}.parquet"]
        for i, res in enumerate(traces):
            if not isinstance(res, Exception):
                res.save(tmp / "median" / str(i) / "result.npz")
                files.append(f"median/{i}/result.npz")
        if figures:
            from ..plotting.compare import save_compare_figures

            names = [c.name for c in spec.controllers]
            files += save_compare_figures(pd.DataFrame(draws), names, traces, median, tmp)
        if report:
            from .report import write_compare_report

            names = [c.name for c in spec.controllers]
            files.append(
                write_compare_report(tmp / "report.html", scenario, doc, names, traces).name
            )
        doc["files"] = files + ["compare.json"]
        write_text_atomic(tmp / "compare.json", strict_json.dumps(doc, indent=2) + "\n")
    return doc
