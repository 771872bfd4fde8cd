"""The league table as text: what ``smc-mm compare`` prints (a Markdown table).

Each cell is ``mean [lo, hi]``: the mean over the controller's non-failed draws with its
bootstrap interval (three significant digits; ee errors in mm), and the failures as
``failed/draws [lo, hi]`` with the Wilson interval of the failure rate (two digits).  The
columns are padded so that the table reads in a terminal and pastes into Markdown as it is.
"""

from __future__ import annotations

from collections.abc import Sequence

__all__ = ["LEAGUE_COLUMNS", "format_league", "league_cells"]

#: Printed columns: league metric -> (header, scale of the value).
LEAGUE_COLUMNS = {
    "ee_rms_m": ("ee RMS [mm]", 1e3),
    "ee_max_m": ("ee max [mm]", 1e3),
    "chattering": ("chattering [-]", 1.0),
    "energy": ("energy [N^2 m^2 s]", 1.0),
    "saturated": ("saturated share [-]", 1.0),
}


def _g(x: float, digits: int, scale: float = 1.0) -> str:
    return "nan" if x != x else f"{scale * x:.{digits}g}"


def league_cells(row: dict) -> list[str]:
    """One league row (:func:`smc_mm.compare.stats.league_row`) as its printed cells."""
    cells = [str(row["controller"])]
    for m, (_, scale) in LEAGUE_COLUMNS.items():
        lo, hi = _g(row[f"{m}_lo"], 3, scale), _g(row[f"{m}_hi"], 3, scale)
        cells.append(f"{_g(row[f'{m}_mean'], 3, scale)} [{lo}, {hi}]")
    lo, hi = _g(row["failure_rate_lo"], 2), _g(row["failure_rate_hi"], 2)
    cells.append(f"{row['failed']}/{row['draws']} [{lo}, {hi}]")
    return cells


def format_league(league: Sequence[dict]) -> str:
    """The league as a padded Markdown table (header, rule, one line per controller)."""
    head = ["controller", *(h for h, _ in LEAGUE_COLUMNS.values()), "failures"]
    rows = [league_cells(r) for r in league]
    width = [max(len(x) for x in col) for col in zip(head, *rows)]

    def line(cells):
        first = cells[0].ljust(width[0])
        rest = (c.rjust(w) for c, w in zip(cells[1:], width[1:]))
        return "| " + " | ".join([first, *rest]) + " |"

    rule = "|" + "|".join(["-" * (width[0] + 2)] + ["-" * (w + 1) + ":" for w in width[1:]])
    return "\n".join([line(head), rule + "|", *(line(r) for r in rows)])
