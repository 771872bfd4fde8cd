"""Fault injection through ``smc_mm.cli.main``: a failure at any write step loses nothing.

An earlier output of a 3-case scenario (real figures and replays) is copied to ``out``; a 2-case
scenario is then run into it with one failure injected at one step of writing: each result.npz,
figure, replay.html, summary.png, metrics.json, the marker, the temporary folder, its flush and
each rename.  The failure is an ``OSError`` (no space left, permission denied, I/O error), a
real SIGINT or SIGTERM sent to the process at that moment, an exception, or a missing mesh.
Afterwards every file under ``out`` has the bytes it had (sha256), no temporary or set-aside
sibling is left, and the one error line names ``out`` as the user gave it, never a temporary
name.  To keep this fast, the simulations are run once per module and figures are drawn small
(the figure-drawing code is not under test here; the writing is).
"""

from __future__ import annotations

import errno
import hashlib
import json
import os
import re
import shutil
import signal
import sys

import pytest

import smc_mm.output_dir as od
import smc_mm.plotting as plotting
import smc_mm.runner as runner
from smc_mm.cli import main
from smc_mm.output_dir import MARKER
from smc_mm.scenario import load_scenario

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from conftest import EXAMPLES, to_toml

NEW_CASES = ("01_sat", "02_tanh")
CASE_FILES = ("result.npz", "paths.png", "torques.png", "angles.png", "errors.png", "replay.html")
FILE_STEPS = [f"{c}/{f}" for c in NEW_CASES for f in CASE_FILES] + [
    "summary.png",
    "metrics.json",
    "report.html",
    MARKER,
]
REAL_RUN_CASES = runner.run_cases
TEMP_NAME = re.compile(r"\.smc-mm-|\.tmp")


def tree(root):
    """Relative path -> sha256 of every file (and 'dir' for every folder) under root."""
    out = {}
    for p in sorted(root.rglob("*")):
        rel = p.relative_to(root).as_posix()
        out[rel] = hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else "dir"
    return out


def leftovers(folder):
    """Entries next to ``folder`` that smc_mm or atomic writes would leave half-written."""
    return sorted(p.name for p in folder.parent.iterdir() if TEMP_NAME.search(p.name))


def _scenario_text(cases: list[dict], name: str) -> str:
    data = tomllib.loads((EXAMPLES / "fast_circle.toml").read_text(encoding="utf-8"))
    data.update(name=name, cases=cases)
    data["simulation"]["duration"] = 0.2
    data["metrics"]["transient"] = 0.05
    return to_toml(data)


@pytest.fixture(scope="module")
def scenarios(tmp_path_factory):
    """(old.toml with 3 cases, new.toml with 2): a new run that mixed in would show."""
    folder = tmp_path_factory.mktemp("faults_scenarios")
    old = folder / "old.toml"
    old.write_text(
        _scenario_text(
            [{"label": "sat"}, {"label": "tanh"}, {"label": "arctan", "switching": "arctan"}],
            "old_three",
        )
    )
    new = folder / "new.toml"
    new.write_text(
        _scenario_text([{"label": "sat"}, {"label": "tanh", "switching": "tanh"}], "new")
    )
    return old, new


@pytest.fixture(scope="module")
def old_output(scenarios, tmp_path_factory):
    """A real 3-case output (figures, replays) written by `smc-mm run`."""
    out = tmp_path_factory.mktemp("faults_old") / "out"
    assert main(["run", str(scenarios[0]), "--out", str(out), "--quiet"]) == 0
    assert {"01_sat", "02_tanh", "03_arctan", MARKER}.issubset(p.name for p in out.iterdir())
    return out


@pytest.fixture(scope="module")
def new_runs(scenarios):
    """The 2-case simulations, run once."""
    return runner.run_cases(load_scenario(scenarios[1]))


def _small_figures(result, title=""):
    import matplotlib.pyplot as plt

    figs = {}
    for name in ("paths", "torques", "angles", "errors"):
        figs[name] = plt.figure(figsize=(1, 1))
        figs[name].text(0.1, 0.5, f"{title} {name}")
    return figs


def _small_summary(records, results, window=None):
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(1, 1))
    fig.text(0.1, 0.5, " ".join(r["label"] for r in records))
    return fig


@pytest.fixture
def out(old_output, new_runs, tmp_path, monkeypatch):
    """A copy of the old output at tmp_path/out; cwd is tmp_path; cached runs, small figures."""
    target = tmp_path / "out"
    shutil.copytree(old_output, target)
    assert tree(target) == tree(old_output)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(runner, "run_cases", lambda scenario, progress=None: new_runs)
    monkeypatch.setattr(plotting, "plot_case", _small_figures)
    monkeypatch.setattr(plotting, "plot_summary", _small_summary)
    return target


class Fault:
    """Fail (or signal) once, when the watched call reaches ``step``; remembers whether it did."""

    def __init__(self, kind: str):
        self.kind = kind
        self.fired = False

    def strike(self, filename: str):
        self.fired = True
        if self.kind in ("SIGINT", "SIGTERM"):
            os.kill(os.getpid(), getattr(signal, self.kind))
            return
        if self.kind == "exception":
            raise RuntimeError("injected bug")
        code = {"ENOSPC": errno.ENOSPC, "EACCES": errno.EACCES, "EIO": errno.EIO}[self.kind]
        raise OSError(code, os.strerror(code), filename)


def inject_at_file(monkeypatch, rel: str, fault: Fault) -> None:
    """The atomic rename of ``<temp folder>/<rel>`` (the moment the file is complete) fails."""
    real = os.replace

    def replace(src, dst, *a, **k):
        parts = os.fspath(dst).split(os.sep)
        inside = next((i for i, p in enumerate(parts) if ".out.smc-mm-tmp-" in p), None)
        if not fault.fired and inside is not None and "/".join(parts[inside + 1 :]) == rel:
            fault.strike(os.fspath(src))
        return real(src, dst, *a, **k)

    monkeypatch.setattr(os, "replace", replace)


def run_new(scenarios, *extra) -> list[str]:
    return ["run", str(scenarios[1]), "--out", "out", "--quiet", *extra]


EXIT = {"ENOSPC": 1, "EACCES": 1, "EIO": 1, "SIGINT": 130, "SIGTERM": 143}


def assert_nothing_lost(out, old_output, capsys, code, expected_code, *words):
    """Exit code, one error line naming 'out' (no temp name), old tree intact, no leftovers."""
    err = capsys.readouterr().err
    assert code == expected_code, err
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert not TEMP_NAME.search(lines[0]), lines[0]
    for word in words:
        assert word in lines[0], (word, lines[0])
    assert tree(out) == tree(old_output)
    assert leftovers(out) == []


@pytest.mark.parametrize("step", FILE_STEPS)
def test_a_full_disk_at_each_file_leaves_the_old_output(
    scenarios, old_output, out, monkeypatch, capsys, step
):
    """No space left while writing each file: exit 1, the old output byte-identical."""
    fault = Fault("ENOSPC")
    inject_at_file(monkeypatch, step, fault)
    code = main(run_new(scenarios))
    assert fault.fired, f"the run never wrote {step}"
    assert_nothing_lost(out, old_output, capsys, code, 1, "No space left", f"out/{step}")


@pytest.mark.parametrize("step", FILE_STEPS)
def test_a_signal_at_each_file_leaves_the_old_output(
    scenarios, old_output, out, monkeypatch, capsys, step
):
    """SIGINT or SIGTERM (alternating by step) while writing each file: 130/143, old output kept."""
    kind = ("SIGINT", "SIGTERM")[FILE_STEPS.index(step) % 2]
    fault = Fault(kind)
    inject_at_file(monkeypatch, step, fault)
    code = main(run_new(scenarios))
    assert fault.fired
    assert_nothing_lost(out, old_output, capsys, code, EXIT[kind], f"interrupted ({kind})")


@pytest.mark.parametrize("step", ["01_sat/torques.png", "metrics.json"])
def test_an_unexpected_exception_leaves_the_old_output(
    scenarios, old_output, out, monkeypatch, step
):
    """A bug (an exception smc_mm does not expect) propagates; the old output is still intact."""
    fault = Fault("exception")
    inject_at_file(monkeypatch, step, fault)
    with pytest.raises(RuntimeError, match="injected bug"):
        main(run_new(scenarios))
    assert tree(out) == tree(old_output) and leftovers(out) == []


def _fail_with(fault, real=None):
    def call(*args, **kwargs):
        fault.strike(os.fspath(args[-1]) if args else "")
        return real(*args, **kwargs) if real is not None else None

    return call


def _nth_rename_fails(fault, n):
    real, calls = os.rename, []

    def rename(src, dst, *a, **k):
        calls.append(src)
        if len(calls) == n:
            fault.strike(os.fspath(dst))
        return real(src, dst, *a, **k)

    return rename


# (id, fault kind, how to inject, exit code): the folder-level steps of the transaction
FOLDER_STEPS = [
    ("mkdir_temp", "EACCES", "mkdir", 1),
    ("mkdir_temp_sigterm", "SIGTERM", "mkdir", 143),
    ("flush_tree", "EIO", "_fsync_tree", 1),
    ("flush_tree_sigint", "SIGINT", "_fsync_tree", 130),
    ("exchange", "EIO", "_exchange", 1),
    ("flush_parent", "EIO", "fsync_directory", 1),
    ("rename_aside", "EACCES", "rename1", 1),
    ("rename_into_place", "EACCES", "rename2", 1),
]


@pytest.mark.parametrize(
    ("kind", "where", "expected"), [s[1:] for s in FOLDER_STEPS], ids=[s[0] for s in FOLDER_STEPS]
)
def test_a_failure_at_each_folder_step_leaves_the_old_output(
    scenarios, old_output, out, monkeypatch, capsys, kind, where, expected
):
    """Making, flushing or swapping the temporary folder fails: the old output is back whole."""
    fault = Fault(kind)
    if where == "mkdir":
        real_mkdir = os.mkdir

        def mkdir(path, *a, **k):
            if ".smc-mm-tmp-" in os.fspath(path) and not fault.fired:
                fault.strike(os.fspath(path))
            return real_mkdir(path, *a, **k)

        monkeypatch.setattr(od.os, "mkdir", mkdir)
    elif where.startswith("rename"):
        monkeypatch.setattr(od, "_exchange", lambda a, b: False)  # the two-rename fallback
        monkeypatch.setattr(od.os, "rename", _nth_rename_fails(fault, int(where[-1])))
    else:
        monkeypatch.setattr(od, where, _fail_with(fault, getattr(od, where)))
    code = main(run_new(scenarios))
    assert fault.fired
    assert_nothing_lost(out, old_output, capsys, code, expected)


def test_a_signal_during_the_swap_waits_for_it(scenarios, out, monkeypatch, capsys):
    """SIGTERM during the swap is held until the new folder is whole in place, then exits 143."""
    fault = Fault("SIGTERM")
    monkeypatch.setattr(od, "_exchange", _fail_with(fault, od._exchange))
    code = main(run_new(scenarios))
    assert fault.fired and code == 143
    assert capsys.readouterr().err.splitlines() == ["error: interrupted (SIGTERM)"]
    assert sorted(p.name for p in out.iterdir()) == sorted(
        [*NEW_CASES, MARKER, "metrics.json", "summary.png", "report.html"]
    )
    assert leftovers(out) == []


def test_a_successful_run_replaces_the_whole_folder(scenarios, out, capsys):
    """2 cases into a 3-case folder: exactly the new files, no stale 03_ folder, marker says run."""
    assert main(run_new(scenarios)) == 0
    names = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    expected = {f"{c}/{f}" for c in NEW_CASES for f in CASE_FILES}
    assert names == expected | {"summary.png", "metrics.json", "report.html", MARKER}
    doc = json.loads((out / "metrics.json").read_text(encoding="utf-8"))
    assert [c["dir"] for c in doc["cases"]] == list(NEW_CASES)
    assert json.loads((out / MARKER).read_text(encoding="utf-8"))["command"] == "run"
    assert leftovers(out) == []


def test_a_missing_mesh_while_writing_the_replay(
    scenarios, old_output, out, tmp_path, monkeypatch, capsys
):
    """A URDF whose visual mesh is gone fails at the first replay: the old output is intact."""
    from smc_mm.resources import packaged_urdf

    urdf = packaged_urdf().read_text(encoding="utf-8")
    urdf = urdf.replace('<box size="0.7 0.5 0.2"/>', '<mesh filename="gone_base.stl"/>', 1)
    assert "gone_base.stl" in urdf
    (tmp_path / "robot.urdf").write_text(urdf, encoding="utf-8")
    text = scenarios[1].read_text(encoding="utf-8")
    assert "package://smc_mm/urdf/mm2link.urdf" in text
    text = text.replace("package://smc_mm/urdf/mm2link.urdf", "robot.urdf")
    (tmp_path / "mesh.toml").write_text(text, encoding="utf-8")
    monkeypatch.setattr(runner, "run_cases", REAL_RUN_CASES)  # simulate this robot for real
    code = main(["run", "mesh.toml", "--out", "out", "--quiet"])
    assert_nothing_lost(out, old_output, capsys, code, 1, "mesh file not found", "gone_base.stl")


def test_paper_uses_the_same_transaction(scenarios, old_output, out, monkeypatch, capsys):
    """`smc-mm paper` with a full disk at metrics.json leaves the old output byte-identical.

    (Its packaged scenario is swapped for the short one whose runs are cached.)
    """
    import smc_mm.paper

    monkeypatch.setattr(smc_mm.paper, "paper_scenario_path", lambda: scenarios[1])
    fault = Fault("ENOSPC")
    inject_at_file(monkeypatch, "metrics.json", fault)
    code = main(["paper", "--out", "out", "--quiet", "--no-replay"])
    assert fault.fired
    assert_nothing_lost(out, old_output, capsys, code, 1, "out/metrics.json")


@pytest.mark.parametrize("kind", ["ENOSPC", "SIGTERM"])
def test_replay_html_keeps_an_earlier_file(old_output, tmp_path, monkeypatch, capsys, kind):
    """`replay --html FILE` failing at its write: FILE keeps its bytes, the message names FILE."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "keep").mkdir()
    page = tmp_path / "keep" / "page.html"
    page.write_text("<html>earlier</html>", encoding="utf-8")
    fault = Fault(kind)
    real = os.replace

    def replace(src, dst, *a, **k):
        if os.fspath(dst).endswith("page.html"):
            fault.strike(os.fspath(src))
        return real(src, dst, *a, **k)

    monkeypatch.setattr(os, "replace", replace)
    code = main(["replay", str(old_output / "01_sat" / "result.npz"), "--html", "keep/page.html"])
    assert fault.fired
    err = capsys.readouterr().err.splitlines()
    assert code == EXIT[kind] and len(err) == 1, err
    assert not TEMP_NAME.search(err[0])
    if kind == "ENOSPC":
        assert err[0] == "error: No space left on device: keep/page.html"
    assert page.read_text(encoding="utf-8") == "<html>earlier</html>"
    assert sorted(p.name for p in page.parent.iterdir()) == ["page.html"]
