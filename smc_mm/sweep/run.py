"""``smc-mm sweep``: run every missing chunk of a sweep, then assemble its output folder.

Output folder (complete, or as it was before; see :mod:`.store` for how it is built)::

    OUT/sweep.json                  marker: spec hash, seed, case and chunk counts
    OUT/chunks/chunk_*.json         the records, chunk by chunk (what a resume reads)
    OUT/results.csv, results.parquet  one row per case (see :mod:`.summary`)
    OUT/summary.json                counts, failure rate, best/worst, spec hash, timings
    OUT/*.png                       heat maps, Pareto front, Monte Carlo distributions
    OUT/cases/<id>/result.npz       full time series of the kept cases (best, worst, named)
    OUT/report.html                 interactive heat maps, Pareto front, sortable table and
                                    the kept cases' replays (:mod:`smc_mm.report_html`)
"""

from __future__ import annotations

import json
import secrets
import sys
import time
from pathlib import Path

from .. import strict_json
from ..atomic import write_text_atomic
from ..errors import ConfigError
from ..output_dir import OutputFolder
from ..scenario import Scenario
from .cases import case_index, chunk_cases, n_chunks, sweep_cases
from .engine import context_for, flatten_metrics, metric_columns, run_full, shared_payload
from .executors import Embedded
from .progress import Progress
from .store import KIND, SweepStore, spec_hash
from .summary import best_worst, build_table, summarise, write_table
from .verify import RecordRules

__all__ = ["check_sweep", "keep_indices", "run_sweep"]


def check_sweep(scenario: Scenario, reproducible: bool = False):
    """The scenario's sweep spec, refused when absent or not reproducible as asked.

    Raises:
        ConfigError: no ``[sweep]``, or random draws without a seed under ``reproducible``.
    """
    spec = scenario.sweep
    if spec is None:
        raise ConfigError(f"{scenario.source} has no [sweep] section; nothing to sweep")
    if reproducible and spec.draws and spec.seed is None:
        raise ConfigError(
            f"{scenario.source}: sweep draws {', '.join(d.name for d in spec.draws)} at random "
            "but gives no sweep.seed; --reproducible needs one (e.g. seed = 1)"
        )
    return spec


def keep_indices(keep, n_cases: int, best: int | None, worst: int | None) -> list[int]:
    """Case indices to keep in full: ``best``, ``worst`` and case ids, without repeats."""
    out: list[int] = []
    for k in keep:
        if k in ("best", "worst"):
            i = best if k == "best" else worst
            if i is None:
                continue
        else:
            i = case_index(k, n_cases)
        if i not in out:
            out.append(i)
    return out


def payload_of(scenario: Scenario, digest: str, seed) -> dict:
    """Plain data a worker rebuilds the sweep from (see :func:`.engine.context_for`)."""
    from ..scenario.table import jsonable

    base = scenario.base_dir
    return {
        "raw": jsonable(scenario.raw),
        "base_dir": str(Path(base).resolve()) if base is not None else None,
        "source": scenario.source,
        "seed": seed,
        "hash": digest,
    }


def run_sweep(
    scenario: Scenario,
    out: Path,
    *,
    executor=None,
    keep=None,
    reproducible: bool = False,
    figures: bool = True,
    stream=None,
    quiet: bool = False,
    report: bool = True,
) -> dict:
    """Run (or resume) the sweep of ``scenario`` into ``out``; returns the summary.

    Raises:
        ConfigError: see :func:`check_sweep`, a bad ``keep`` id, or an output or work folder
            holding another sweep.
        ExecutorError: the executor could not start or lost its workers.
    """
    t_start = time.perf_counter()
    spec = check_sweep(scenario, reproducible)
    executor = executor or Embedded()
    keep = tuple(spec.keep if keep is None else keep)
    for k in keep:
        if k not in ("best", "worst"):
            case_index(k, spec.n_cases)
    out = Path(out)
    stream = stream or sys.stderr
    notes: list[str] = []

    def say() -> None:
        for note in notes if not quiet else ():
            print(f"note: {note}", file=stream, flush=True)
        notes.clear()

    digest = spec_hash(scenario)
    template, sizes, seed_free = _template(scenario, digest)
    store = SweepStore(out)
    try:
        store.claim(digest)  # a live owner of the work folder: refused, whatever it holds
        work_marker = store.check(digest, scenario.source, template, seed_free)
        final = store.complete(template, seed_free)
        adopt = None
        if final is not None:  # this very sweep, finished
            lacking = store.lacking()
            if not lacking:
                if store.lock.held:
                    store.remove()  # a work folder left by a kill after the output was in place
                summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
                return summary | {"already_complete": True}
            notes.append(f"{out} lacks {', '.join(lacking)}; rebuilding it from its chunks")
            adopt = final
        return _run(scenario, store, template, sizes, work_marker, adopt, executor, keep,
                    figures, notes, say, stream, quiet, t_start, report)  # fmt: skip
    finally:
        store.close()


def _template(scenario: Scenario, digest: str) -> tuple[dict, list[int], bool]:
    """The marker every run of this sweep writes (seed as in the file), chunk sizes, seedless?"""
    spec = scenario.sweep
    sizes = [min(spec.chunk, spec.n_cases - c * spec.chunk) for c in range(n_chunks(spec))]
    template = {
        "kind": KIND,
        "hash": digest,
        "seed": spec.seed,
        "cases": spec.n_cases,
        "chunk": spec.chunk,
        "chunks": len(sizes),
        "scenario": scenario.source,
    }
    return template, sizes, bool(spec.draws) and spec.seed is None


def _run(scenario, store, template, sizes, work_marker, adopt, executor, keep, figures, notes,
         say, stream, quiet, t_start, report=True) -> dict:  # fmt: skip
    spec, out, digest = scenario.sweep, store.out, template["hash"]
    folder = OutputFolder(out, "sweep", what="--out", info={"sweep_hash": digest})
    notes += folder.prepare()  # refuses a folder smc_mm did not write, before any work
    say()
    if work_marker is not None:
        seed = work_marker["seed"]
    elif adopt is not None:
        seed = adopt["seed"]
    else:
        seed = secrets.randbits(63) if spec.draws and spec.seed is None else spec.seed
    # Validate everything (models, names, every case's parameters) before writing anything.
    payload = payload_of(scenario, digest, seed)
    ctx = context_for(payload)  # the very context the embedded executor then runs chunks in
    payload = shared_payload(payload)  # the reference, solved once, goes to every chunk
    sweep_cases(spec, seed)
    marker = template | {"seed": seed, "sums": [None] * len(sizes)}
    rules = RecordRules(tuple(spec.names), tuple(metric_columns(ctx.coordinates, ctx.joints)))

    def cases_of(chunk: int):
        return chunk_cases(spec, seed, chunk)

    executor.start()  # a scheduler that does not answer: refused before anything is written
    try:
        store.open(marker, notes, reuse=work_marker, adopt=adopt)
        missing = store.missing(sizes, cases_of, rules, notes)
        say()
        todo = sum(sizes[c] for c in missing)
        progress = Progress(spec.n_cases, spec.n_cases - todo, stream, enabled=not quiet)
        compute = [0.0]

        def done(chunk: int, records: list, seconds: float) -> None:
            store.write_chunk(chunk, records)
            compute[0] += seconds
            progress.update(len(records))

        t_run = time.perf_counter()
        try:
            if missing:
                executor.run(payload, missing, done)
        finally:
            progress.close()
        run_s = time.perf_counter() - t_run
        # The workers end before the table is assembled, as --workers' pool does at the end of
        # its run: a LocalCluster's idle workers held about 280 MB each (more on long runs)
        # through the table, figures and report.  close() again below does nothing.
        executor.close()
        with folder as tmp:
            store.copy_into(tmp, len(sizes))
            records = store.records(sizes, cases_of, rules)
            summary = _assemble(ctx, records, tmp, keep, figures, digest, seed, executor, report)
            summary["timings"] = {
                "wall_s": time.perf_counter() - t_start,
                "chunks_s": run_s,
                "chunk_compute_s": compute[0],
                "chunks_run": len(missing),
                "chunks_resumed": len(sizes) - len(missing),
                "cases_per_s": todo / run_s if run_s > 0 and todo else None,
            }
            write_text_atomic(tmp / "summary.json", strict_json.dumps(summary, indent=2) + "\n")
        store.remove()
    finally:
        executor.close()
    return summary


def _assemble(ctx, records, folder, keep, figures, digest, seed, executor, report) -> dict:
    spec = ctx.scenario.sweep
    df = build_table(records, spec.names, metric_columns(ctx.coordinates, ctx.joints))
    files = write_table(df, folder)
    best, worst = best_worst(df)
    kept, shown = [], []
    for case, outcome in run_full(ctx, keep_indices(keep, spec.n_cases, best, worst)):
        entry = {"case": case.index, "case_id": case.id, "params": case.params}
        if isinstance(outcome, Exception):
            entry["error"] = str(outcome)
        else:
            outcome.save(folder / "cases" / case.id / "result.npz")
            from ..metrics import compute_metrics

            flat = flatten_metrics(compute_metrics(outcome, ctx.scenario.transient).to_dict())
            row = df[df["case"] == case.index].iloc[0]
            entry["result_file"] = f"cases/{case.id}/result.npz"
            shown.append((case, outcome, flat))
            entry["reproduced"] = all(
                float(row[k]) == v or (v != v and row[k] != row[k]) for k, v in flat.items()
            )
        kept.append(entry)
    if figures:
        from ..plotting.sweep import save_sweep_figures

        files += save_sweep_figures(df, spec, folder, failure_col="status")
    if report:
        from .report import write_sweep_report

        files.append(write_sweep_report(folder / "report.html", ctx.scenario, df, kept, shown).name)
    return summarise(
        df,
        spec.names,
        digest=digest,
        seed=seed,
        executor=executor.name,
        timings={},
        kept=kept,
    ) | {"files": files}
