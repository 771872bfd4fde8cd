"""The README's API example runs, and its results table is what the code produces today."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from smc_mm.paper import paper_scenario_path
from smc_mm.report import case_record, format_table
from smc_mm.runner import run_cases
from smc_mm.scenario import load_scenario

README = Path(__file__).resolve().parents[1] / "README.md"


def _blocks(lang: str) -> list[str]:
    """Fenced code blocks of the README whose info string is exactly ``lang``."""
    blocks, current, info = [], None, ""
    for line in README.read_text(encoding="utf-8").splitlines():
        if line.startswith("```"):
            if current is None:
                current, info = [], line[3:].strip()
            else:
                if info == lang:
                    blocks.append("\n".join(current) + "\n")
                current = None
        elif current is not None:
            current.append(line)
    return blocks


def test_readme_api_example_runs(tmp_path):
    """The README's python block runs as written and prints a sub-millimetre RMS error."""
    (code,) = _blocks("python")
    proc = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    rms = float(re.search(r"ee RMS ([0-9.e+-]+) m", proc.stdout).group(1))
    assert rms < 1e-3
    assert (tmp_path / "run.npz").is_file()


@pytest.fixture(scope="module")
def paper_records():
    scenario = load_scenario(paper_scenario_path())
    return [case_record(c, r, scenario.transient) for c, r in run_cases(scenario)]


def _rows(table: str) -> dict[str, list[float]]:
    rows = {}
    for line in table.splitlines():
        if line.startswith("lambda="):
            label, numbers = line[:22].strip(), line[22:].split()
            rows[label] = [float(x) for x in numbers]
    return rows


def test_readme_table_matches_a_fresh_run(paper_records):
    """The README's results table is a fresh paper run's, to its printed digits (2 % on chaos)."""
    table = next(b for b in _blocks("") if "ee RMS" in b)
    shown = _rows(table)
    fresh = _rows(format_table(paper_records))
    assert list(shown) == list(fresh)
    for label in fresh:
        # errors [mm] and margins to the printed digit; the saturated start-up is chaotic, so
        # chattering and saturated share (columns 2, 3, 6, 7) agree to 2 %.
        for col, (a, b) in enumerate(zip(shown[label], fresh[label])):
            tol = 0.02 * abs(b) + 0.01 if col in (2, 3, 6, 7) else 1.5e-3
            assert abs(a - b) <= tol, (label, col, a, b)
