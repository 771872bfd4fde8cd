"""Scenario texts of the sweep tests (not a test module itself)."""

from __future__ import annotations

from pathlib import Path

from smc_mm.paper import paper_scenario_path

_PAPER = paper_scenario_path().read_text(encoding="utf-8")
_BODY = _PAPER[_PAPER.index("[robot]") : _PAPER.index("# The paper's four cases")]


def paper_body(duration: float = 0.2, transient: float = 0.1) -> str:
    """The packaged paper scenario without its [[cases]], shortened to ``duration`` seconds."""
    body = _BODY.replace("duration = 10.0", f"duration = {duration!r}")
    return body.replace("transient = 1.0", f"transient = {transient!r}")


TINY_SWEEP = """
[sweep]
lambda = [20.0, 50.0]
k = { logspace = [10.0, 100.0, 3] }
plant.mass_scale = { uniform = [0.9, 1.1] }
samples = 2
seed = 7
chunk = 3
"""


def write(folder: Path, text: str, name: str = "sweep") -> Path:
    """Write a scenario text as ``folder/<name>.toml``; returns its path."""
    path = folder / f"{name}.toml"
    path.write_text(text, encoding="utf-8")
    return path
