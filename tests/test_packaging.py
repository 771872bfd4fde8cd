"""The package data travels with the package: a built wheel holds the URDFs and scenarios."""

from __future__ import annotations

import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    proc = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(out), str(ROOT)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    (whl,) = out.glob("smc_mm-*.whl")
    return whl


def test_wheel_contains_package_data(wheel):
    """The wheel ships the paper URDF, the paper scenario and the console script (its entry
    module smc_mm_entry, which installs the signal handlers before importing smc_mm)."""
    names = set(zipfile.ZipFile(wheel).namelist())
    assert "smc_mm/urdf/mm2link.urdf" in names
    assert "smc_mm/scenarios/paper.toml" in names
    assert "smc_mm_entry/__init__.py" in names
    entry = next(n for n in names if n.endswith("entry_points.txt"))
    assert "smc-mm = smc_mm_entry:main" in zipfile.ZipFile(wheel).read(entry).decode()


def test_wheel_maps_the_top_level_urdf_folder_and_every_subpackage(wheel):
    """Every URDF of the top-level urdf/ folder and every smc_mm subpackage is in the wheel."""
    names = set(zipfile.ZipFile(wheel).namelist())
    urdfs = sorted(p.name for p in (ROOT / "urdf").glob("*.urdf"))
    assert urdfs and not (ROOT / "smc_mm" / "urdf").exists()
    for name in urdfs:
        assert f"smc_mm/urdf/{name}" in names
    for init in (ROOT / "smc_mm").rglob("__init__.py"):
        rel = init.relative_to(ROOT).as_posix()
        assert rel in names, f"{rel} is missing from the wheel"


def test_installed_wheel_finds_its_urdf(wheel, tmp_path):
    """Outside the source tree, packaged_urdf(), package://smc_mm/urdf/... and the paper
    scenario resolve to real files, and a result's package:// reference round-trips."""
    target = tmp_path / "site"
    zipfile.ZipFile(wheel).extractall(target)
    code = (
        "import smc_mm, sys; from smc_mm.resources import packaged_urdf, packaged_scenario,"
        " resolve_packaged, packaged_reference;"
        "assert 'site' in smc_mm.__file__, smc_mm.__file__;"
        "p = resolve_packaged('package://smc_mm/urdf/mm2link.urdf');"
        "assert 'site' in str(p) and p == packaged_urdf(), p;"
        "assert packaged_reference(p) == 'package://smc_mm/urdf/mm2link.urdf';"
        "print(packaged_urdf().is_file(), packaged_scenario().is_file())"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env={"PYTHONPATH": str(target), "PATH": "/usr/bin:/bin"},
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.split() == ["True", "True"]


def test_installed_wheel_starts_a_scenario_of_ones_own(wheel, tmp_path):
    """From the wheel alone, `python -m smc_mm init paper` prints the packaged scenario."""
    target = tmp_path / "site"
    zipfile.ZipFile(wheel).extractall(target)
    proc = subprocess.run(
        [sys.executable, "-m", "smc_mm", "init", "paper"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env={"PYTHONPATH": str(target), "PATH": "/usr/bin:/bin"},
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout == zipfile.ZipFile(wheel).read("smc_mm/scenarios/paper.toml").decode()
