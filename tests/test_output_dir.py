"""OutputFolder: a folder is replaced whole or not at all, and never one smc_mm did not write.

Each test builds a folder tree by hand, runs one transaction (or makes one step of it fail) and
compares every file of the tree, by content hash, with what it was before.
"""

from __future__ import annotations

import errno
import hashlib
import json
import os
import signal
import stat
import subprocess
import sys
from pathlib import Path

import pytest

import smc_mm.output_dir as od
from smc_mm.errors import ConfigError, OutputFolderError, ResultFileError
from smc_mm.output_dir import MARKER, OutputFolder, is_output_folder
from smc_mm.signals import Interrupted, signals_as_exceptions


def tree(root: Path) -> dict[str, str]:
    """Every entry under ``root``: relative path -> sha256 of a file's bytes, or 'dir'."""
    out = {}
    for p in sorted(root.rglob("*")):
        rel = p.relative_to(root).as_posix()
        out[rel] = hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else "dir"
    return out


def siblings(path: Path) -> list[str]:
    """Names of smc_mm's temporary or set-aside siblings of ``path``."""
    return sorted(p.name for p in path.parent.iterdir() if ".smc-mm-" in p.name)


def write_output(path: Path, files: dict[str, str], command: str = "test") -> None:
    with OutputFolder(path, command) as tmp:
        for rel, text in files.items():
            (tmp / rel).parent.mkdir(parents=True, exist_ok=True)
            (tmp / rel).write_text(text, encoding="utf-8")


@pytest.fixture
def old(tmp_path) -> Path:
    """An smc_mm output folder with two case folders (written through OutputFolder)."""
    out = tmp_path / "out"
    write_output(out, {"metrics.json": "{}", "01_a/result.npz": "a", "02_b/result.npz": "b"})
    return out


@pytest.fixture
def dead_pid() -> int:
    """The pid of a process that has ended."""
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def test_new_folder_carries_the_marker_and_usual_modes(tmp_path):
    """A new folder holds the files and the marker (format, command), with umask-honoured modes."""
    out = tmp_path / "deep" / "out"
    write_output(out, {"a.txt": "x"}, command="run")
    marker = json.loads((out / MARKER).read_text(encoding="utf-8"))
    assert marker["format"] == "smc_mm-output" and marker["command"] == "run"
    assert is_output_folder(out)
    assert (out / "a.txt").read_text(encoding="utf-8") == "x"
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(out.stat().st_mode) == 0o777 & ~umask
    assert stat.S_IMODE((out / MARKER).stat().st_mode) == 0o666 & ~umask
    assert siblings(out) == []


def test_replacing_leaves_no_stale_file(old):
    """A 1-case output into a 2-case folder: only the new files remain (no 02_b, no mixing)."""
    write_output(old, {"metrics.json": "{1}", "01_a/result.npz": "new"})
    assert set(tree(old)) == {MARKER, "metrics.json", "01_a", "01_a/result.npz"}
    assert (old / "01_a/result.npz").read_text(encoding="utf-8") == "new"
    assert siblings(old) == []


@pytest.mark.parametrize("exchange", [True, False], ids=["renameat2", "two_renames"])
def test_replacing_works_with_and_without_atomic_exchange(old, monkeypatch, exchange):
    """Both swap strategies put the new folder in place and delete the old one."""
    if not exchange:
        monkeypatch.setattr(od, "_exchange", lambda a, b: False)
    write_output(old, {"x": "1"})
    assert set(tree(old)) == {MARKER, "x"}
    assert siblings(old) == []


def test_an_empty_existing_folder_is_accepted(tmp_path):
    """An empty folder counts as free: it is replaced by the output."""
    out = tmp_path / "empty"
    out.mkdir()
    write_output(out, {"x": "1"})
    assert set(tree(out)) == {MARKER, "x"}


def test_a_folder_smc_mm_did_not_write_is_refused_untouched(tmp_path):
    """A non-empty folder without the marker: OutputFolderError naming it, nothing changed."""
    out = tmp_path / "mine"
    (out / "sub").mkdir(parents=True)
    (out / "notes.txt").write_text("precious", encoding="utf-8")
    (out / "sub" / "data.csv").write_text("1,2", encoding="utf-8")
    before = tree(out)
    folder = OutputFolder(out, "run")
    with pytest.raises(OutputFolderError, match=rf"{out} is a folder smc_mm did not write"):
        folder.prepare()
    with pytest.raises(OutputFolderError, match=MARKER):
        with folder:
            pytest.fail("the body must not run")
    assert tree(out) == before and siblings(out) == []


@pytest.mark.parametrize(
    ("content", "why"),
    [
        (b'{"format": "other"}', "corrupted (not a 'smc_mm-output' marker)"),
        (b'{"format": "smc_mm-out', "corrupted (not JSON)"),
        (b"\xff\xfe\x00", "corrupted (not JSON)"),
        (b"[1, 2]", "corrupted (not a 'smc_mm-output' marker)"),
    ],
)
def test_a_damaged_marker_does_not_count_and_is_named_damaged(tmp_path, content, why):
    """A marker that is not smc_mm's JSON: refused, reported as damaged (never as missing)."""
    out = tmp_path / "fake"
    out.mkdir()
    (out / MARKER).write_bytes(content)
    with pytest.raises(OutputFolderError) as err:
        OutputFolder(out, "run").prepare()
    assert f"has a {why} {MARKER}" in str(err.value)
    assert "no " + MARKER not in str(err.value)
    assert (out / MARKER).read_bytes() == content


def test_a_file_at_the_path_is_refused(tmp_path):
    """A file where the folder should go is refused and left as it was."""
    out = tmp_path / "taken"
    out.write_text("keep", encoding="utf-8")
    with pytest.raises(OutputFolderError, match="exists and is not a folder"):
        OutputFolder(out, "run", what="--out").prepare()
    assert out.read_text(encoding="utf-8") == "keep"


@pytest.mark.parametrize("path", ["", "  ", "/"])
def test_a_path_that_names_no_folder_is_a_config_error(path):
    """'' (and '/') name no folder: ConfigError quoting the value."""
    with pytest.raises(ConfigError, match="must name a folder"):
        OutputFolder(path, "run")


def test_the_current_folder_is_refused(old, monkeypatch):
    """Replacing the folder the process stands in (or one holding it) is refused."""
    monkeypatch.chdir(old / "01_a")
    before = tree(old)
    with pytest.raises(OutputFolderError, match="current folder"):
        OutputFolder(old, "run").prepare()
    assert tree(old) == before


def test_a_symbolic_link_keeps_pointing_at_the_new_output(old, tmp_path):
    """--out a link to an output folder: the folder it points at is replaced, the link stays."""
    link = tmp_path / "link"
    link.symlink_to(old)
    write_output(link, {"y": "2"})
    assert link.is_symlink() and link.resolve() == old.resolve()
    assert set(tree(old)) == {MARKER, "y"}


@pytest.mark.parametrize(
    "failure",
    [RuntimeError("boom"), OSError(errno.ENOSPC, "No space left on device"), Interrupted(15)],
    ids=["exception", "enospc", "sigterm"],
)
def test_a_failure_while_writing_leaves_the_old_folder(old, failure):
    """An exception, a full disk or a signal inside the block: old folder byte-identical."""
    before = tree(old)
    with pytest.raises(type(failure)):
        with OutputFolder(old, "run") as tmp:
            (tmp / "metrics.json").write_text("half", encoding="utf-8")
            raise failure
    assert tree(old) == before and siblings(old) == []


def test_a_failure_in_a_new_folder_leaves_nothing(tmp_path):
    """A failing first write: no folder under the name, and the parents it created are gone."""
    out = tmp_path / "a" / "b" / "out"
    with pytest.raises(RuntimeError):
        with OutputFolder(out, "run") as tmp:
            (tmp / "x").write_text("half", encoding="utf-8")
            raise RuntimeError("boom")
    assert list(tmp_path.iterdir()) == []


def test_errors_name_the_given_path_not_the_temporary_folder(old):
    """An OSError about a file in the temporary folder is re-raised naming the user's path."""
    with pytest.raises(OSError) as err:
        with OutputFolder(old, "run") as tmp:
            raise OSError(errno.ENOSPC, "No space left on device", str(tmp / "01_a" / "x.png"))
    assert err.value.errno == errno.ENOSPC
    assert err.value.filename == str(old / "01_a" / "x.png")
    with pytest.raises(ResultFileError) as err2:
        with OutputFolder(old, "run") as tmp:
            raise ResultFileError(f"cannot write figure file {tmp / 'y.png'}: disk full")
    assert str(err2.value) == f"cannot write figure file {old / 'y.png'}: disk full"
    assert ".smc-mm-tmp" not in str(err2.value)


def _fail(*_a, **_k):
    raise OSError(errno.EIO, "Input/output error", "injected")


# (id, attribute of smc_mm.output_dir to replace, replacement factory, exchange available)
COMMIT_STEPS = [
    ("marker", "write_text_atomic", lambda real: _fail, True),
    ("fsync_tree", "_fsync_tree", lambda real: _fail, True),
    ("exchange", "_exchange", lambda real: _fail, True),
    ("fsync_parent_after_exchange", "fsync_directory", lambda real: _fail, True),
    ("rename_aside", "os.rename", lambda real: _nth_fails(real, 1), False),
    ("rename_into_place", "os.rename", lambda real: _nth_fails(real, 2), False),
    ("fsync_parent_after_renames", "fsync_directory", lambda real: _fail, False),
]


def _nth_fails(real, n):
    calls = []

    def rename(src, dst, *a, **k):
        calls.append(src)
        if len(calls) == n:
            raise OSError(errno.EACCES, "Permission denied", str(dst))
        return real(src, dst, *a, **k)

    return rename


@pytest.mark.parametrize(
    ("attr", "factory", "exchange"), [s[1:] for s in COMMIT_STEPS], ids=[s[0] for s in COMMIT_STEPS]
)
def test_a_failure_at_each_commit_step_restores_the_old_folder(
    old, monkeypatch, attr, factory, exchange
):
    """Marker, flush, exchange or either rename failing: the old folder is back, byte-identical."""
    before = tree(old)
    if not exchange:
        monkeypatch.setattr(od, "_exchange", lambda a, b: False)
    if attr == "os.rename":
        monkeypatch.setattr(od.os, "rename", factory(os.rename))
    else:
        monkeypatch.setattr(od, attr, factory(getattr(od, attr)))
    with pytest.raises(OSError):
        write_output(old, {"metrics.json": "new"})
    monkeypatch.undo()
    assert tree(old) == before and siblings(old) == []


def test_a_replaced_folder_that_cannot_be_deleted_goes_with_the_next_run(old, monkeypatch):
    """If the old folder cannot be deleted, the new one is in place and the next run removes it."""
    monkeypatch.setattr(od.shutil, "rmtree", lambda *a, **k: None)
    folder = OutputFolder(old, "run")
    with folder as tmp:
        (tmp / "x").write_text("1", encoding="utf-8")
    assert set(tree(old)) == {MARKER, "x"}
    assert len(siblings(old)) == 1 and "could not delete" in folder.notes[0]
    monkeypatch.undo()
    folder = OutputFolder(old, "run")
    assert any("removed" in n for n in folder.prepare())
    assert siblings(old) == [] and set(tree(old)) == {MARKER, "x"}


def test_stale_temporary_siblings_of_dead_processes_are_removed(old, dead_pid):
    """A temporary sibling left by a killed process goes; one of a live process stays, noted."""
    before = tree(old)
    dead = old.parent / f".out.smc-mm-tmp-{dead_pid}-abcd1234"
    (dead / "01_a").mkdir(parents=True)
    (dead / "01_a" / "result.npz").write_text("half", encoding="utf-8")
    live = old.parent / f".out.smc-mm-tmp-{os.getppid()}-00ff00ff"
    live.mkdir()
    notes = OutputFolder(old, "run").prepare()
    assert not dead.exists() and live.exists()
    assert any(dead.name in n for n in notes) and any("alone" in n for n in notes)
    assert tree(old) == before
    live.rmdir()


def test_a_folder_set_aside_by_a_killed_run_is_restored(old, dead_pid):
    """Killed between 'rename old aside' and 'rename new in': the next run puts the old one back."""
    before = tree(old)
    aside = old.parent / f".out.smc-mm-old-{dead_pid}-12345678"
    half = old.parent / f".out.smc-mm-tmp-{dead_pid}-87654321"
    os.rename(old, aside)
    half.mkdir()
    notes = OutputFolder(old, "run").prepare()
    assert tree(old) == before and siblings(old) == []
    assert any("restored" in n for n in notes)


def test_a_signal_during_the_swap_is_held_until_it_is_done(old, monkeypatch):
    """SIGTERM sent in the middle of the swap: the swap completes, then Interrupted is raised."""
    real = od._exchange

    def exchange_with_a_signal(a, b):
        os.kill(os.getpid(), signal.SIGTERM)
        return real(a, b)

    monkeypatch.setattr(od, "_exchange", exchange_with_a_signal)
    with pytest.raises(Interrupted) as err:
        with signals_as_exceptions():
            write_output(old, {"new": "1"})
    assert err.value.exit_code == 143
    assert set(tree(old)) == {MARKER, "new"} and siblings(old) == []


def test_a_folder_made_while_we_computed_is_still_refused(tmp_path):
    """The check is repeated at commit: a user folder created meanwhile is not replaced."""
    out = tmp_path / "out"
    with pytest.raises(OutputFolderError, match="did not write"):
        with OutputFolder(out, "run") as tmp:
            (tmp / "x").write_text("1", encoding="utf-8")
            out.mkdir()
            (out / "theirs.txt").write_text("theirs", encoding="utf-8")
    assert tree(out) == {"theirs.txt": hashlib.sha256(b"theirs").hexdigest()}
    assert siblings(out) == []
