"""The command line a user expects: --version, python -m smc_mm, smc-mm init, --out checks."""

from __future__ import annotations

import subprocess
import sys

import pytest

import smc_mm
from smc_mm.cli import main
from smc_mm.paper import paper_scenario_path
from smc_mm.scenario import load_scenario
from smc_mm.templates import scenario_names


def test_version(cli):
    """`smc-mm --version` prints 'smc-mm <version>' (the package's) and exits 0."""
    proc = cli("--version")
    assert proc.returncode == 0
    assert proc.stdout == f"smc-mm {smc_mm.__version__}\n"


def test_version_matches_the_installed_distribution():
    """The version printed is the one pip installed (pyproject.toml), not a stale copy."""
    from importlib.metadata import version

    assert smc_mm.__version__ == version("smc_mm")


def test_python_dash_m(tmp_path):
    """`python -m smc_mm --help` works from any folder and lists every command."""
    proc = subprocess.run(
        [sys.executable, "-m", "smc_mm", "--help"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    for command in ("paper", "run", "replay", "init"):
        assert command in proc.stdout


def test_python_dash_m_reports_errors_like_the_script(tmp_path):
    """`python -m smc_mm run missing.toml` is one error line and exit 1, as with smc-mm."""
    proc = subprocess.run(
        [sys.executable, "-m", "smc_mm", "run", "missing.toml", "--out", "o"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 1
    assert proc.stderr.splitlines() == ["error: scenario file not found: missing.toml"]


def test_init_paper_is_the_packaged_file_and_loads(cli, tmp_path):
    """`smc-mm init paper > my.toml` is the packaged file byte for byte and loads the same."""
    proc = cli("init", "paper")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == paper_scenario_path().read_text(encoding="utf-8")
    mine = tmp_path / "my.toml"
    mine.write_text(proc.stdout, encoding="utf-8")
    got, packaged = (load_scenario(p).describe() for p in (mine, paper_scenario_path()))
    assert got.pop("source") == str(mine)
    packaged.pop("source")
    assert got == packaged


def test_init_default_is_paper(capsys):
    """`smc-mm init` with no name writes the paper scenario."""
    assert main(["init"]) == 0
    assert capsys.readouterr().out == paper_scenario_path().read_text(encoding="utf-8")


def test_init_out_writes_the_file_and_refuses_to_overwrite(tmp_path, capsys):
    """--out FILE writes it; a second time it refuses (and keeps the file) unless --force."""
    target = tmp_path / "mine.toml"
    assert main(["init", "paper", "--out", str(target)]) == 0
    assert target.read_text(encoding="utf-8") == paper_scenario_path().read_text(encoding="utf-8")
    target.write_text("# edited", encoding="utf-8")
    capsys.readouterr()
    assert main(["init", "--out", str(target)]) == 1
    err = capsys.readouterr().err
    assert (
        err == f"error: --out {target} exists; choose another name, or add --force to replace it\n"
    )
    assert target.read_text(encoding="utf-8") == "# edited"
    assert main(["init", "--out", str(target), "--force"]) == 0
    assert target.read_text(encoding="utf-8") == paper_scenario_path().read_text(encoding="utf-8")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine.toml"]


def test_init_unknown_name_lists_the_available_ones(capsys):
    """A bad name: one error line naming it and every packaged scenario."""
    assert main(["init", "tiago_dance"]) == 1
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and "'tiago_dance'" in err[0]
    assert all(name in err[0] for name in scenario_names()) and "paper" in err[0]


@pytest.mark.parametrize("command", ["run", "paper"])
def test_out_empty_string_is_an_error(command, tmp_path, capsys, monkeypatch):
    """`--out ""` is refused with one line before anything runs; nothing is written."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.toml").write_text(paper_scenario_path().read_text(encoding="utf-8"))
    argv = [command, "s.toml", "--out", ""] if command == "run" else [command, "--out", ""]
    assert main(argv) == 1
    assert capsys.readouterr().err.splitlines() == ["error: --out must name a folder, got ''"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]


def test_out_folder_not_written_by_smc_mm_is_refused(cli, tmp_path):
    """`--out` an existing folder with files of its own: refused in one line, left untouched."""
    mine = tmp_path / "thesis"
    mine.mkdir()
    (mine / "chapter1.tex").write_text("keep", encoding="utf-8")
    proc = cli("paper", "--out", mine)
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    lines = proc.stderr.splitlines()
    assert lines == [
        f"error: --out {mine} is a folder smc_mm did not write (it has no .smc_mm-output.json); "
        "refusing to replace it: choose a new folder name, or empty or remove it yourself"
    ]
    assert [p.name for p in mine.iterdir()] == ["chapter1.tex"]
    assert (mine / "chapter1.tex").read_text(encoding="utf-8") == "keep"
