"""Read a finished sweep's output folder back: its results table as a DataFrame.

``smc-mm sweep`` (and :func:`~smc_mm.sweep.run.run_sweep`) write ``summary.json`` and the
results table (``results.parquet`` and ``results.csv``, one row per case; columns in
:mod:`~smc_mm.sweep.summary`) at the top of the output folder.  :func:`load` reads the
table, prefers the parquet file (exact dtypes) and checks it against the summary.
"""

from __future__ import annotations

import json

from .._validate import check_path
from ..errors import OutputFolderError, ResultFileError

__all__ = ["load"]

_REQUIRED = ("case", "case_id", "status")


def load(folder):
    """The results table of the sweep written into ``folder``, one row per case, in case order.

    Args:
        folder: The sweep's output folder (``smc-mm sweep SCENARIO --out FOLDER``).

    Returns:
        A pandas DataFrame: ``case``, ``case_id``, the swept parameters, ``status``,
        ``diverged_at_s``, ``message`` and the flattened metrics; ``df.attrs["summary"]``
        holds ``summary.json``.

    Raises:
        ArgumentTypeError: ``folder`` is not a str or a path.
        OutputFolderError: ``folder`` is missing, not a folder, or holds no finished sweep.
        ResultFileError: ``summary.json`` or the table is damaged or they disagree.
    """
    import pandas as pd

    folder = check_path("sweep folder", folder)
    if not folder.exists():
        raise OutputFolderError(f"sweep folder not found: {folder}")
    if not folder.is_dir():
        raise OutputFolderError(f"sweep folder {folder} is not a folder")
    summary_file = folder / "summary.json"
    tables = [folder / "results.parquet", folder / "results.csv"]
    if not summary_file.is_file() or not any(p.is_file() for p in tables):
        raise OutputFolderError(
            f"{folder} holds no finished sweep (expected summary.json and results.parquet "
            f"or results.csv, as smc-mm sweep writes them)"
        )
    try:
        summary = json.loads(summary_file.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise ResultFileError(f"cannot read {summary_file}: {exc}") from None
    if not isinstance(summary, dict) or not isinstance(summary.get("cases"), int):
        raise ResultFileError(f"{summary_file} is not a sweep summary (no integer 'cases')")
    table = next(p for p in tables if p.is_file())
    try:
        df = pd.read_parquet(table) if table.suffix == ".parquet" else pd.read_csv(table)
    except Exception as exc:  # pyarrow and pandas raise many kinds; any means a damaged table
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ResultFileError(f"cannot read {table}: {reason}") from None
    missing = [c for c in _REQUIRED if c not in df.columns]
    if missing:
        raise ResultFileError(f"{table} is not a sweep results table (no column {missing[0]!r})")
    if len(df) != summary["cases"]:
        raise ResultFileError(
            f"{table} has {len(df)} rows but {summary_file} counts {summary['cases']} cases"
        )
    df = df.sort_values("case", kind="stable").reset_index(drop=True)
    df.attrs["summary"] = summary
    return df
