"""An output never overwrites an input, for every command and every way of naming the input.

``smc-mm replay r.npz --html r.npz`` used to replace the result with HTML and exit 0.  Each
case below names, as the output, one of the command's inputs (result file, scenario file,
URDF, packaged template) or a folder holding one, spelled directly, through ``./`` or
``sub/..``, through a symbolic link to the file or to a folder, or as a hard link.  Each must be
refused with exit 1 and one line naming the output and the input, before anything is written:
every input keeps its SHA-256, and nothing new appears.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest
from faults import tree
from sweep_files import TINY_SWEEP
from test_payload import SCENARIO as PAYLOAD_SCENARIO
from test_payload import URDF as PAYLOAD_URDF

from smc_mm.cli import main
from smc_mm.resources import packaged_scenario


@pytest.fixture(scope="module")
def made(tmp_path_factory, cli):
    """A run output whose result's robot is a local URDF (arm1.urdf), and its scenario."""
    root = tmp_path_factory.mktemp("onto")
    (root / "arm1.urdf").write_text(PAYLOAD_URDF, encoding="utf-8")
    (root / "p.toml").write_text(
        PAYLOAD_SCENARIO.replace("duration = 0.6", "duration = 0.05")
        .replace("transient = 0.3", "transient = 0.01")
        .replace("startup = 0.3", "startup = 0.01"),
        encoding="utf-8",
    )
    proc = cli("run", "p.toml", "--out", "out", "--no-replay", "--no-figures", cwd=root)
    assert proc.returncode == 0, proc.stderr
    return root


@pytest.fixture
def here(made, tmp_path, monkeypatch):
    """A fresh copy of the inputs and the output as the current folder."""
    for p in made.iterdir():
        (shutil.copytree if p.is_dir() else shutil.copy2)(p, tmp_path / p.name)
    monkeypatch.chdir(tmp_path)
    (result,) = Path("out").glob("*/result.npz")
    return tmp_path, result


def _setup(kind: str, target: Path, tmp: Path) -> str:
    """Another name for ``target``: 'same', 'dot', 'updown', 'symlink', 'hardlink'."""
    if kind == "same":
        return str(target)
    if kind == "dot":
        return f"./{target}"
    if kind == "updown":
        (tmp / "sub").mkdir(exist_ok=True)
        return f"sub/../{target}"
    if kind == "symlink":
        os.symlink(target.resolve(), tmp / "alias")
        return "alias"
    if kind == "hardlink":
        os.link(target, tmp / "alias")
        return "alias"
    if kind == "dirlink":
        os.symlink(target.parent.resolve(), tmp / "dirlink")
        return f"dirlink/{target.name}"
    raise AssertionError(kind)


def _refused(capsys, argv, out: str, names: list[str], root: Path, keep: dict) -> None:
    code = main(argv)
    err = capsys.readouterr().err.splitlines()
    assert code == 1, err
    assert len(err) == 1 and err[0].startswith("error: ") and "Traceback" not in err[0], err
    assert str(Path(out)) in err[0] and any(n in err[0] for n in names), err
    assert "an input of this command" in err[0], err
    assert tree(root) == keep  # every input and earlier output byte for byte, nothing new


FORMS = ["same", "dot", "updown", "symlink", "hardlink", "dirlink"]


@pytest.mark.parametrize("form", FORMS)
def test_replay_html_onto_its_result_file(here, capsys, form):
    root, result = here
    out = _setup(form, result, root)
    keep = tree(root)
    _refused(capsys, ["replay", str(result), "--html", out], out, [str(result)], root, keep)


@pytest.mark.parametrize("form", ["same", "symlink", "hardlink"])
def test_replay_html_onto_the_results_urdf(here, capsys, form):
    """The URDF the result's robot is rebuilt from (the one it was run with) is an input."""
    from smc_mm.result import SimulationResult

    root, result = here
    urdf = Path(SimulationResult.load(result).rebuild_robot().source_urdf)
    before = urdf.read_bytes()
    out = _setup(form, urdf, root)
    keep = tree(root)
    _refused(capsys, ["replay", str(result), "--html", out], out, [str(urdf)], root, keep)
    assert urdf.read_bytes() == before


@pytest.mark.parametrize("out", ["out", "out/", "sub/../out", "outlink"])
def test_run_out_folder_holding_its_scenario(here, capsys, out):
    """The scenario file inside the (smc_mm-written) --out folder: the swap would delete it."""
    root, _ = here
    shutil.copy2("p.toml", "out/p.toml")
    Path("sub").mkdir()
    os.symlink((root / "out").resolve(), root / "outlink")
    keep = tree(root)
    argv = ["run", "out/p.toml", "--out", out, "--no-figures", "--no-replay"]
    _refused(capsys, argv, out, ["out/p.toml"], root, keep)


def test_run_out_folder_holding_its_urdf(here, capsys):
    root, _ = here
    shutil.copy2("arm1.urdf", "out/arm1.urdf")
    Path("q.toml").write_text(
        Path("p.toml").read_text(encoding="utf-8").replace('"arm1.urdf"', '"out/arm1.urdf"'),
        encoding="utf-8",
    )
    keep = tree(root)
    _refused(capsys, ["run", "q.toml", "--out", "out"], "out", ["out/arm1.urdf"], root, keep)


@pytest.mark.parametrize("command", ["run", "sweep", "payload"])
def test_out_is_the_scenario_file_itself(here, capsys, command):
    root, _ = here
    if command == "sweep":
        Path("p.toml").write_text(
            Path("p.toml").read_text(encoding="utf-8").split("[payload]")[0] + TINY_SWEEP,
            encoding="utf-8",
        )
    keep = tree(root)
    _refused(capsys, [command, "p.toml", "--out", "p.toml"], "p.toml", ["p.toml"], root, keep)


@pytest.mark.parametrize("command", ["sweep", "payload"])
def test_sweep_and_payload_out_folder_holding_an_input(here, capsys, command):
    root, _ = here
    text = Path("p.toml").read_text(encoding="utf-8")
    if command == "sweep":
        text = text.split("[payload]")[0] + TINY_SWEEP.replace("lambda = [20.0, 50.0]", "")
    Path("out/s.toml").write_text(text.replace('"arm1.urdf"', '"../arm1.urdf"'), encoding="utf-8")
    keep = tree(root)
    _refused(capsys, [command, "out/s.toml", "--out", "out"], "out", ["out/s.toml"], root, keep)


def test_paper_out_the_packaged_scenarios_folder(here, capsys):
    """`paper --out <package>/scenarios`: the folder holds its scenario file."""
    root, _ = here
    folder = str(packaged_scenario("paper.toml").parent)
    before = tree(Path(folder))
    keep = tree(root)
    _refused(capsys, ["paper", "--out", folder], folder, ["paper.toml"], root, keep)
    assert tree(Path(folder)) == before


@pytest.mark.parametrize("form", ["same", "symlink"])
def test_init_out_the_packaged_template(here, capsys, form):
    """`init --out <package>/scenarios/paper.toml --force` would replace the template."""
    root, _ = here
    template = packaged_scenario("paper.toml")
    before = template.read_bytes()
    out = _setup(form, template, root)
    keep = tree(root)
    _refused(capsys, ["init", "paper", "--out", out, "--force"], out, [str(template)], root, keep)
    assert template.read_bytes() == before
