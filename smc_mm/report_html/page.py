"""``report.html``: one self-contained page with the replays, time series and tables of a run.

The page needs no network: meshcat's viewer script is inlined as is; plotly's bundled
JavaScript (``plotly.min.js`` of the ``plotly`` package, 4.8 MB) and the report's data (the
meshcat scene commands of every case, the decimated time series of :mod:`.series`, the sweep
table) are inlined gzip-compressed and base64-encoded, and inflated in the page with the
browser's ``DecompressionStream`` (Chromium 80+, Firefox 113+, Safari 16.4+).  Scene commands
that several cases share (the robot's meshes) are stored once.
"""

from __future__ import annotations

import base64
import functools
import gzip
import html
import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from ..atomic import atomic_path
from ..errors import ViewerError
from ..viewer.follow import follow_script
from .series import case_panels
from .tables import case_tables

__all__ = ["ReportCase", "render_html_report", "write_html_report"]

REPORT_FPS = 20.0
"""Frames per second of simulated time of the replays inside the report [1/s]."""


@dataclass
class ReportCase:
    """One case of a report.

    Attributes:
        label: Shown in the case selector and the tables.
        result: Its :class:`smc_mm.result.SimulationResult`.
        record: Its metrics record (:func:`smc_mm.report.case_record`, or
            ``compute_metrics(...).to_dict()`` plus a ``label``).
        case_id: Identifier a sweep's plots use to open the case (``None`` outside sweeps).
        commands: The recorded scene (:meth:`SceneRecorder.packed_commands`); recorded
            here at :data:`REPORT_FPS` when ``None``.
    """

    label: str
    result: object
    record: dict
    case_id: str | None = None
    commands: list[bytes] | None = field(default=None, repr=False)


def _asset(name: str) -> str:
    return resources.files(__package__).joinpath(name).read_text(encoding="utf-8")


def _packed(obj: bytes | str) -> str:
    raw = obj.encode("utf-8") if isinstance(obj, str) else obj
    return base64.b64encode(gzip.compress(raw, compresslevel=9, mtime=0)).decode("ascii")


@functools.lru_cache(maxsize=1)
def _plotly_packed() -> str:
    """plotly.min.js gzip-compressed and base64-encoded (once per process: about 1 s)."""
    return _packed(_plotly_script())


def _plotly_script() -> bytes:
    try:
        import plotly
    except ImportError:
        raise ViewerError("plotly is missing: pip install plotly (report.html needs it)") from None
    path = Path(plotly.__file__).parent / "package_data" / "plotly.min.js"
    return path.read_bytes()


def _meshcat_script() -> str:
    from ..viewer.backend import require_meshcat

    path = Path(require_meshcat().__file__).parent / "viewer" / "dist" / "main.min.js"
    return path.read_text(encoding="utf-8")


def _scene(case: ReportCase) -> tuple[list[bytes], str | None]:
    from ..viewer.html import record_replay

    robot = case.result.rebuild_robot()
    commands = case.commands
    if commands is None:
        commands = record_replay(case.result, fps=REPORT_FPS, robot=robot).packed_commands()
    from ..viewer.follow import base_nodes

    return commands, base_nodes(case.result, robot)


def render_html_report(
    cases: Sequence[ReportCase],
    *,
    title: str,
    scenario_text: str = "",
    sweep: dict | None = None,
    follow_base: bool = False,
) -> str:
    """The page as a string (see :func:`write_html_report`)."""
    table: list[str] = []
    index: dict[str, int] = {}
    entries = []
    for case in cases:
        commands, base_node = _scene(case)
        ids = []
        for c in commands:
            key = base64.b64encode(c).decode("ascii")
            if key not in index:
                index[key] = len(table)
                table.append(key)
            ids.append(index[key])
        t = case.result.t
        entries.append(
            {
                "label": case.label,
                "case_id": case.case_id,
                "t0": float(t[0]),
                "duration": float(t[-1] - t[0]),
                "fps": REPORT_FPS,
                "commands": ids,
                "panels": case_panels(case.result),
                "base_node": base_node,
            }
        )
    data = {"commands": table, "cases": entries, "sweep": (sweep or {}).get("data")}
    sections = case_tables([c.record for c in cases])
    if sweep:
        sections += sweep["html"]
    sections += (
        '<section><h2>Scenario file</h2><pre id="scenario">'
        + html.escape(scenario_text)
        + "</pre></section>"
    )
    legend = (
        '<div id="legend3d"><div><span style="background:#2ca02c"></span>ee reference</div>'
        '<div><span style="background:#d62728"></span>ee path</div>'
        '<div><span style="background:#7b3fb0"></span>base path</div>'
        "<div>red ball: the joint at its torque limit</div></div>"
    )
    page = _asset("page.html")
    return page.format(
        title=html.escape(title),
        style=_asset("report.css"),
        legend=legend,
        sections=sections,
        meshcat=_meshcat_script(),
        plotly=_plotly_packed(),
        data=_packed(json.dumps(data, separators=(",", ":"), allow_nan=False)),
        follow=follow_script(),
        follow_checked=" checked" if follow_base else "",
        script=_asset("report.js"),
    )


def write_html_report(
    path: str | Path,
    cases: Sequence[ReportCase],
    *,
    title: str,
    scenario_text: str = "",
    sweep: dict | None = None,
    follow_base: bool = False,
) -> Path:
    """Write ``report.html``: replays, time series and tables of ``cases``, atomically.

    Args:
        path: Output file (in an output folder: the transaction's temporary folder).
        cases: The cases, in the selector's order (the first is shown first).
        title: Page title.
        scenario_text: The scenario file, shown verbatim.
        sweep: The sweep section (:func:`smc_mm.report_html.sweep.sweep_section`), if any.
        follow_base: Open with "follow the base" ticked (the camera moves with a moving base).

    Returns:
        The path written.

    Raises:
        ViewerError: meshcat or plotly is missing, or a URDF visual cannot be drawn.
        ResultFileError: a case's robot cannot be rebuilt.
    """
    text = render_html_report(
        cases, title=title, scenario_text=scenario_text, sweep=sweep, follow_base=follow_base
    )
    path = Path(path)
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return path
