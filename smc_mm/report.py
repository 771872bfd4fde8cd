"""Writing a set of runs to a folder: metrics.json, results, figures, replays, a table.

Layout of ``OUT``::

    OUT/metrics.json            {"scenario": {...}, "cases": [{...}, ...], ...}
    OUT/summary.png             one figure over all cases
    OUT/<case>/result.npz       the SimulationResult (smc-mm replay reads it)
    OUT/<case>/paths.png, torques.png, angles.png, errors.png
    OUT/<case>/replay.html      standalone meshcat replay (unless replay=False)

The folder is one transaction (:class:`smc_mm.output_dir.OutputFolder`): everything is written
in a temporary sibling that replaces ``OUT`` only once complete, so a failure or a signal leaves
an earlier ``OUT`` as it was, and a folder smc_mm did not write is never touched.
"""

from __future__ import annotations

import json
import re
from collections.abc import Sequence
from pathlib import Path

from .atomic import write_text_atomic
from .controllers import SmcGains
from .metrics import compute_metrics
from .output_dir import OutputFolder
from .result import SimulationResult
from .scenario import CaseSpec, Scenario

__all__ = ["case_record", "case_slug", "format_table", "write_report"]


def case_slug(case: CaseSpec, index: int) -> str:
    """A folder name for a case, e.g. ``"01_lambda50_k10"``."""
    text = re.sub(r"[^A-Za-z0-9.]+", "_", case.label.replace("=", "")).strip("_")
    return f"{index + 1:02d}_{text or 'case'}"


def _scalar_or_list(x):
    if isinstance(x, tuple):
        return x[0] if len(set(x)) == 1 else list(x)
    return x


def case_record(case: CaseSpec, result: SimulationResult, transient: float) -> dict:
    """One entry of metrics.json: the case's gains and its metrics."""
    g = case.controller.gains
    rec: dict = {"label": case.label, "law": case.controller.law}
    if isinstance(g, SmcGains):
        rec.update(
            {
                "lambda": _scalar_or_list(g.lam),
                "k": _scalar_or_list(g.k),
                "switching": g.switching,
                "boundary": _scalar_or_list(g.boundary),
            }
        )
    else:
        rec.update({"kp": _scalar_or_list(g.kp), "kd": _scalar_or_list(g.kd)})
    rec.update(compute_metrics(result, transient).to_dict())
    return rec


def format_table(records: Sequence[dict]) -> str:
    """A fixed-width results table (errors in mm, chattering, margins, saturated share in %)."""
    head = (
        f"{'case':<22} {'ee RMS':>9} {'ee max':>9} {'chat j1':>8} {'chat j2':>8} "
        f"{'margin j1':>9} {'margin j2':>9} {'sat% j1':>8} {'sat% j2':>8}"
    )
    units = (
        f"{'':<22} {'[mm]':>9} {'[mm]':>9} {'[-]':>8} {'[-]':>8} {'[-]':>9} {'[-]':>9} "
        f"{'':>8} {'':>8}"
    )
    lines = [head, units, "-" * len(head)]
    for r in records:
        ch = list(r["chattering_index"]) + [float("nan")] * 2
        mg = list(r["saturation_margin"]) + [float("nan")] * 2
        sf = list(r["saturated_fraction"]) + [float("nan")] * 2
        lines.append(
            f"{r['label']:<22} {1e3 * r['ee_rms_error_m']:>9.4f} {1e3 * r['ee_max_error_m']:>9.4f} "
            f"{ch[0]:>8.3g} {ch[1]:>8.3g} {mg[0]:>9.3f} {mg[1]:>9.3f} "
            f"{100 * sf[0]:>8.2f} {100 * sf[1]:>8.2f}"
        )
    return "\n".join(lines)


def write_report(
    out_dir: str | Path | OutputFolder,
    scenario: Scenario,
    runs: Sequence[tuple[CaseSpec, SimulationResult]],
    *,
    figures: bool = True,
    replay: bool = True,
    replay_fps: float = 30.0,
    extra: dict | None = None,
    command: str = "report",
) -> list[dict]:
    """Write metrics.json, per-case results, figures and replays; return the case records.

    Args:
        out_dir: The output folder, or an :class:`~smc_mm.output_dir.OutputFolder` already
            prepared for it (the CLI prepares one before simulating, to refuse early).
        scenario: The scenario the runs come from.
        runs: (case, result) pairs, in case order.
        figures: Write the per-case figures and ``summary.png``.
        replay: Write a standalone HTML replay per case.
        replay_fps: Frames per second of simulated time in the replays [1/s].
        extra: More top-level entries for metrics.json (e.g. the paper's claims).
        command: Recorded in the folder's marker file when ``out_dir`` is a path.

    Raises:
        OutputFolderError: ``out_dir`` is a file or a folder smc_mm did not write.
        ResultFileError, ViewerError, OSError: a file could not be written; an earlier
            folder at ``out_dir`` is then left as it was.
    """
    folder = out_dir if isinstance(out_dir, OutputFolder) else OutputFolder(out_dir, command)
    # Every number first: a failure here writes nothing at all.
    slugs = [case_slug(case, i) for i, (case, _) in enumerate(runs)]
    records = [case_record(case, result, scenario.transient) for case, result in runs]
    with folder as out:
        _write_files(out, scenario, runs, slugs, records, figures, replay, replay_fps, extra)
    return records


def _write_files(out, scenario, runs, slugs, records, figures, replay, replay_fps, extra):
    for slug, rec, (case, result) in zip(slugs, records, runs):
        rec["dir"] = slug
        rec["result_file"] = f"{slug}/result.npz"
        result.save(out / slug / "result.npz")
        if figures:
            from .plotting import plot_case, save_figures

            paths = save_figures(plot_case(result, title=f"({case.label})"), out / slug)
            rec["figures"] = [f"{slug}/{p.name}" for p in paths]
        if replay:
            from .viewer import write_case_replay

            write_case_replay(result, out / slug / "replay.html", fps=replay_fps)
            rec["replay"] = f"{slug}/replay.html"
    if figures:
        from .plotting import plot_summary, save_figures

        # The start-up correction is where the gain cases differ most; label with Greek letters.
        t_end = min(0.5, float(runs[0][1].t[-1])) if runs else 0.5
        shown = [{**r, "label": r["label"].replace("lambda", "λ")} for r in records]
        fig = plot_summary(shown, [r for _, r in runs], window=(0.0, t_end))
        save_figures({"summary": fig}, out)
    doc = {"scenario": scenario.describe(), "transient_s": scenario.transient, "cases": records}
    doc.update(extra or {})
    write_text_atomic(out / "metrics.json", json.dumps(doc, indent=2, allow_nan=True) + "\n")
