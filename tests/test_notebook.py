"""examples/notebooks/quickstart.ipynb runs headless in a fresh kernel and shows what it says."""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")

NOTEBOOK = Path(__file__).resolve().parents[1] / "examples" / "notebooks" / "quickstart.ipynb"


def _outputs(cell, mime: str) -> list[str]:
    return [o["data"][mime] for o in cell.get("outputs", []) if mime in o.get("data", {})]


KERNEL = "smc-mm-test-python"


def _register_kernel(tmp_path: Path, monkeypatch) -> None:
    """A kernel spec of THIS interpreter, first on JUPYTER_PATH (whatever python3 is here)."""
    spec = tmp_path / "jupyter" / "kernels" / KERNEL
    spec.mkdir(parents=True)
    argv = [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"]
    kernel = {"argv": argv, "display_name": "smc_mm tests", "language": "python"}
    (spec / "kernel.json").write_text(json.dumps(kernel), encoding="utf-8")
    monkeypatch.setenv("JUPYTER_PATH", str(tmp_path / "jupyter"))
    monkeypatch.setenv("MPLBACKEND", "Agg")  # as the suite sets it: the notebook must still plot


def test_quickstart_notebook_runs(tmp_path, monkeypatch):
    """Every cell runs in a kernel on this venv's python; each step shows its output."""
    nb = nbformat.read(NOTEBOOK, as_version=4)
    assert nb.metadata.kernelspec.name == "python3"  # what a user's Jupyter opens it with
    assert all(not c.get("outputs") for c in nb.cells if c.cell_type == "code"), "saved outputs"
    _register_kernel(tmp_path, monkeypatch)
    work = tmp_path / "work"
    work.mkdir()
    client = nbclient.NotebookClient(
        nb, timeout=300, kernel_name=KERNEL, resources={"metadata": {"path": str(work)}}
    )
    client.execute()  # raises CellExecutionError naming the cell on any error
    code = [c for c in nb.cells if c.cell_type == "code"]
    html = [h for c in code for h in _outputs(c, "text/html")]
    pngs = [p for c in code for p in _outputs(c, "image/png")]
    summary = next(h for h in html if "smc-mm-result" in h)
    assert "ee RMS error (t ≥ 0.5 s)" in summary and "smc (lambda=50" in summary
    assert any('class="smc-mm-replay"><iframe srcdoc=' in h for h in html)
    assert len(pngs) == 2  # the error plot and the heat maps
    sweep_table = next(h for h in html if "case_id" in h and "ee_rms_error_m" in h)
    assert sweep_table.count("<tr>") == 9  # the 3 x 3 grid (the header row has a style)
    assert sweep_table.count(">ok<") == 9
    shutil.rmtree(tmp_path, ignore_errors=True)
