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


def test_readme_table_matches_a_fresh_run(paper_records):
    """Every data row of the README's results table equals the table of a fresh paper run."""
    table = next(b for b in _blocks("") if "ee RMS" in b)
    shown = [ln.rstrip() for ln in table.splitlines() if ln.startswith("lambda=")]
    fresh = [
        ln.rstrip() for ln in format_table(paper_records).splitlines() if ln.startswith("lambda=")
    ]
    assert shown == fresh
