"""Writing a set of runs to a folder: metrics.json, results, figures, replays, a table.

Layout of ``OUT``::

    OUT/metrics.json            {"scenario": {...}, "cases": [{...}, ...], ...}
    OUT/summary.png             one figure over all cases
    OUT/<case>/result.npz       the SimulationResult (smc-mm replay reads it)
    OUT/<case>/paths.png, torques.png, angles.png, errors.png
    OUT/<case>/replay.html      standalone meshcat replay (unless replay=False)
    OUT/report.html             every case in one page: replay, time series, tables
                                (unless report=False; see :mod:`smc_mm.report_html`)

The folder is one transaction (:class:`smc_mm.output_dir.OutputFolder`): everything is written
in a temporary sibling that replaces ``OUT`` only once complete, so a failure or a signal leaves
an earlier ``OUT`` as it was, and a folder smc_mm did not write is never touched.
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Sequence
from pathlib import Path

from . import strict_json
from .atomic import write_text_atomic
from .controllers import SmcGains
from .metrics import compute_metrics, limit_violations
from .output_dir import OutputFolder
from .result import SimulationResult
from .scenario import CaseSpec, Scenario

__all__ = [
    "TABLE_JOINTS",
    "WIDE_JOINTS",
    "case_record",
    "case_slug",
    "format_table",
    "scenario_text",
    "table_joints",
    "write_case_report",
    "write_report",
]


def case_slug(case: CaseSpec, index: int) -> str:
    """A folder name for a case, e.g. ``"01_lambda50_k10"``."""
    text = re.sub(r"[^A-Za-z0-9.]+", "_", case.label.replace("=", "")).strip("_")
    return f"{index + 1:02d}_{text or 'case'}"


def _scalar_or_list(x):
    if isinstance(x, (tuple, list)):
        return x[0] if len(set(x)) == 1 else list(x)
    return x


def case_record(case: CaseSpec, result: SimulationResult, transient: float) -> dict:
    """One entry of metrics.json: the case's gains and its metrics."""
    g = case.controller.gains
    rec: dict = {"label": case.label, "law": case.controller.law}
    values = {k: _scalar_or_list(v) for k, v in case.controller.gain_values().items()}
    if isinstance(g, SmcGains):
        rec.update(
            {
                "lambda": values["lambda"],
                "k": values["k"],
                "switching": g.switching,
                "boundary": values["boundary"],
            }
        )
    else:  # every gain by its scenario key, then the string options (switching, ...)
        rec.update(values)
        rec.update(
            {
                f.name: getattr(g, f.name)
                for f in dataclasses.fields(g)
                if isinstance(getattr(g, f.name), str)
            }
        )
    rec.update(compute_metrics(result, transient).to_dict())
    return rec


TABLE_JOINTS = 8
"""At most this many joints appear in :func:`format_table`; with more, the worst are shown."""

WIDE_JOINTS = 3
"""Up to this many joints (and a table at most 100 characters wide) get columns each."""

_GROUPS = (
    ("chattering [-]", "chattering", "chattering_index", lambda x, w: f"{x:>{w}.3g}"),
    ("margin [-]", "margin", "saturation_margin", lambda x, w: f"{x:>{w}.3f}"),
    ("saturated [%]", "saturated", "saturated_fraction", lambda x, w: f"{100 * x:>{w}.2f}"),
)


def table_joints(records: Sequence[dict], limit: int = TABLE_JOINTS) -> tuple[list[int], str]:
    """Indices (into ``joint_names``) of the joints the table shows, and a note when it picks.

    All joints when there are at most ``limit``; otherwise the ``limit`` worst over all cases,
    by saturated share, then chattering index (in the robot's order in the table).
    """
    names = list(records[0].get("joint_names", [])) if records else []
    n = len(names)
    if n <= limit:
        return list(range(n)), ""

    def worst(key: str, j: int) -> float:
        return max(float(r[key][j]) for r in records)

    score = sorted(
        range(n),
        key=lambda j: (-worst("saturated_fraction", j), -worst("chattering_index", j), j),
    )
    shown = sorted(score[:limit])
    note = (
        f"showing {limit} of {n} joints (the worst by saturated share, then chattering): "
        f"{', '.join(names[j] for j in shown)}; all joints are in metrics.json"
    )
    return shown, note


def _errors(r: dict, lw: int) -> str:
    return f"{r['label']:<{lw}} {1e3 * r['ee_rms_error_m']:>9.4f} {1e3 * r['ee_max_error_m']:>9.4f}"


def _wide(records: Sequence[dict], shown: list[int], lw: int) -> list[str]:
    """Columns per joint, grouped by metric (the paper's 2-joint table)."""
    names = [records[0]["joint_names"][j] for j in shown]
    # Columns wide enough for the joint names and for each group's title over them.
    w = max([8, *(len(n) for n in names)])
    w = max(w, -(-(len("saturated [%]") + 2 - len(names)) // len(names)))
    span = len(names) * (w + 1) - 1
    top = f"{'':<{lw}} {'':>9} {'':>9}" + "".join(f" {t:^{span}}" for t, _, _, _ in _GROUPS)
    head = f"{'case':<{lw}} {'ee RMS':>9} {'ee max':>9}" + "".join(
        f" {n:>{w}}" for _ in _GROUPS for n in names
    )
    lines = [top.rstrip(), head, f"{'':<{lw}} {'[mm]':>9} {'[mm]':>9}", "-" * len(head)]
    for r in records:
        cells = "".join(" " + fmt(float(r[key][j]), w) for _, _, key, fmt in _GROUPS for j in shown)
        lines.append(_errors(r, lw) + cells)
    return lines


def _long(records: Sequence[dict], shown: list[int], lw: int) -> list[str]:
    """One row per joint under each case: bounded width for any number of joints."""
    names = [records[0]["joint_names"][j] for j in shown]
    jw = max([5, *(len(n) for n in names)])
    head = f"{'case':<{lw}} {'ee RMS':>9} {'ee max':>9}  {'joint':<{jw}}" + "".join(
        f" {short:>10}" for _, short, _, _ in _GROUPS
    )
    units = f"{'':<{lw}} {'[mm]':>9} {'[mm]':>9}  {'':<{jw}}" + "".join(
        f" {t[t.index('[') :]:>10}" for t, _, _, _ in _GROUPS
    )
    lines = [head, units, "-" * len(head)]
    for r in records:
        for row, (j, name) in enumerate(zip(shown, names)):
            lead = _errors(r, lw) if row == 0 else " " * (lw + 20)
            cells = "".join(" " + fmt(float(r[key][j]), 10) for _, _, key, fmt in _GROUPS)
            lines.append(f"{lead}  {name:<{jw}}{cells}")
    return lines


def format_table(records: Sequence[dict], limit: int = TABLE_JOINTS, width: int = 100) -> str:
    """A fixed-width results table of the case records, joints named.

    Columns: ee RMS and max error [mm], then chattering index, saturation margin and saturated
    share [%] per joint.  Up to :data:`WIDE_JOINTS` joints, if the table stays within ``width``
    characters, each joint gets columns (the paper's table); otherwise each case takes one row
    per joint.  With more than ``limit`` joints a first line says which are shown
    (:func:`table_joints`); one line per URDF limit a case violated follows the table.
    """
    shown, note = table_joints(records, limit)
    lw = max([22, *(len(r["label"]) for r in records)])
    lines = _wide(records, shown, lw) if 0 < len(shown) <= WIDE_JOINTS else []
    if not lines or max(len(x) for x in lines) > width:
        lines = _long(records, shown, lw)
    violations = [f"limits ({r['label']}): {line}" for r in records for line in limit_violations(r)]
    return "\n".join(([note] if note else []) + lines + violations)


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
    report: bool = True,
    follow_base: bool = False,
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
        report: Write ``report.html`` (:func:`smc_mm.report_html.write_html_report`).
        command: Recorded in the folder's marker file when ``out_dir`` is a path.
        follow_base: Open ``report.html`` and the replays with "follow the base" ticked.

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
        scenes = _write_files(
            out, scenario, runs, slugs, records, figures, replay, replay_fps, extra, follow_base
        )
        if report:
            write_case_report(
                out / "report.html", scenario, runs, records, scenes, follow_base=follow_base
            )
    return records


def scenario_text(scenario: Scenario) -> str:
    """The scenario file's text (empty when it was not read from a file)."""
    try:
        return Path(str(scenario.source)).read_text(encoding="utf-8")
    except (OSError, ValueError):
        return ""


def write_case_report(
    path, scenario: Scenario, runs, records, scenes=None, follow_base: bool = False
) -> Path:
    """``report.html`` of a run or the paper: every case's replay, series and metrics.

    ``scenes`` are the cases' recorded replays (the ``replay.html`` ones), reused if given;
    ``follow_base`` opens the page with "follow the base" ticked.
    """
    from .report_html import ReportCase, write_html_report

    scenes = scenes or [None] * len(runs)
    cases = [
        ReportCase(rec["label"], result, rec, commands=None if w is None else w.packed_commands())
        for rec, (_, result), w in zip(records, runs, scenes)
    ]
    return write_html_report(
        path,
        cases,
        title=f"smc_mm report: {scenario.name}",
        scenario_text=scenario_text(scenario),
        follow_base=follow_base,
    )


def _write_files(
    out, scenario, runs, slugs, records, figures, replay, replay_fps, extra, follow_base=False
):
    """Write every file but report.html; returns the recorded replays (None without)."""
    scenes = []
    for slug, rec, (case, result) in zip(slugs, records, runs):
        rec["dir"] = slug
        rec["result_file"] = f"{slug}/result.npz"
        result.save(out / slug / "result.npz")
        if figures:
            from .plotting import plot_case, save_figures

            paths = save_figures(plot_case(result, title=f"({case.label})"), out / slug)
            rec["figures"] = [f"{slug}/{p.name}" for p in paths]
        window = None
        if replay:
            from .viewer import write_case_replay
            from .viewer.html import record_replay

            window = record_replay(result, fps=replay_fps)
            write_case_replay(
                result, out / slug / "replay.html", fps=replay_fps, window=window,
                follow_base=follow_base,
            )  # fmt: skip
            rec["replay"] = f"{slug}/replay.html"
        scenes.append(window)
    if figures:
        from .plotting import plot_summary, save_figures

        # The start-up correction is where the gain cases differ most; label with Greek letters.
        t_end = min(0.5, float(runs[0][1].t[-1])) if runs else 0.5
        shown = [{**r, "label": r["label"].replace("lambda", "λ")} for r in records]
        fig = plot_summary(shown, [r for _, r in runs], window=(0.0, t_end))
        save_figures({"summary": fig}, out)
    doc = {"scenario": scenario.describe(), "transient_s": scenario.transient, "cases": records}
    doc.update(extra or {})
    write_text_atomic(out / "metrics.json", strict_json.dumps(doc, indent=2) + "\n")
    return scenes
