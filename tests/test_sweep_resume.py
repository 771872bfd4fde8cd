"""A sweep resume trusts nothing it cannot verify: seeded fault injection on chunks and markers.

Set-up of every case: a finished 6-case sweep (3 chunks of 2) is copied into a fresh
``.out.sweep-partial/`` (marker and chunks), damaged one way, and the same command is run
again in this process.  The truth each case is checked against is the uninterrupted run's
table (bit for bit), the SHA-256 the marker recorded for each chunk, and the count of chunks
the spec has: a damaged chunk is re-run (one ``note:`` line naming it), never merged.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import random
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
from sweep_files import paper_body, write

from smc_mm.cli import main
from smc_mm.scenario import load_scenario
from smc_mm.sweep.cases import sweep_cases
from smc_mm.sweep.lock import process_start
from smc_mm.sweep.store import seal

SPEC = """
[sweep]
lambda = {lams}
k = {{ uniform = [10.0, 50.0] }}
samples = 2
{seed}
chunk = 2
keep = []
"""
NAMES = [f"chunk_{c:06d}.json" for c in range(3)]
SEEDS = range(2)  # seeds of the randomized choices (which chunk, record, metric, byte)
SEED = range(1)  # for the slower cases (every chunk re-run)


def spec_text(lams="[20.0, 50.0, 80.0]", seed="seed = 3") -> str:
    """A 6-case sweep of the paper scenario cut to 0.05 s."""
    return paper_body(duration=0.05, transient=0.02) + SPEC.format(lams=lams, seed=seed)


def sweep(path: Path, out: Path, capsys, *args) -> tuple[int, list[str]]:
    """Run ``smc-mm sweep`` in this process; returns the exit code and the stderr lines."""
    capsys.readouterr()
    code = main(["sweep", str(path), "--out", str(out), "--no-figures", *map(str, args)])
    err = capsys.readouterr().err
    assert "Traceback" not in err, err
    return code, err.splitlines()


def notes(lines: list[str]) -> list[str]:
    return [ln for ln in lines if ln.startswith("note: ")]


def table(out: Path) -> pd.DataFrame:
    return pd.read_parquet(out / "results.parquet")


def sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def tree_sha(folder: Path) -> dict:
    """SHA-256 of every file under ``folder``, by relative path."""
    return {str(p.relative_to(folder)): sha(p) for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def ref(tmp_path_factory):
    """Two finished sweeps of the same shape: A (lambda 20, 50, 80) and B (30, 60, 90)."""
    root = tmp_path_factory.mktemp("resume")
    a = write(root, spec_text(), "a")
    b = write(root, spec_text("[30.0, 60.0, 90.0]"), "b")
    for path in (a, b):
        code = main(["sweep", str(path), "--out", str(root / path.stem), "--no-figures", "--quiet"])
        assert code == 0
    return {"root": root, "a": a, "b": b, "A": root / "a", "B": root / "b"}


def partial(ref, tmp_path, source: str = "A") -> tuple[Path, Path]:
    """``out`` and its work folder holding a finished sweep's marker and chunks."""
    out = tmp_path / "out"
    work = tmp_path / ".out.sweep-partial"
    (work / "chunks").mkdir(parents=True)
    shutil.copy(ref[source] / "sweep.json", work / "sweep.json")
    for name in NAMES:
        shutil.copy(ref[source] / "chunks" / name, work / "chunks" / name)
    return out, work


def load(path: Path):
    return json.loads(path.read_text())


def dump(path: Path, doc) -> None:
    path.write_text(json.dumps(doc, allow_nan=True))


def check_out(ref, out: Path, reference: str = "A") -> dict:
    """``out`` equals the uninterrupted run: the table, only the spec's chunks, their sums."""
    pd.testing.assert_frame_equal(table(out), table(ref[reference]))
    assert sorted(p.name for p in (out / "chunks").iterdir()) == NAMES
    marker = load(out / "sweep.json")
    assert marker == seal(marker)
    assert [sha(out / "chunks" / n) for n in NAMES] == marker["sums"]
    for name in NAMES:  # what the store writes is what the uninterrupted run wrote
        assert sha(out / "chunks" / name) == sha(ref[reference] / "chunks" / name)
    assert not (out.parent / f".{out.name}.sweep-partial").exists()
    return load(out / "summary.json")


# -- damaged chunks: each is re-run, never merged -----------------------------------------------
def _metric(rng, rec) -> str:
    return rng.choice(sorted(k for k in rec if k.startswith(("ee_", "chattering_index."))))


def _relabel(rng, doc, c, ref):
    other = rng.choice([d for d in range(3) if d != c])
    doc["records"] = load(ref["A"] / "chunks" / NAMES[other])["records"]
    return doc


def _set_metric(value):
    def tamper(rng, doc, c, ref):
        rec = rng.choice(doc["records"])
        rec[_metric(rng, rec)] = value
        return doc

    return tamper


def _drop_key(key):
    def tamper(rng, doc, c, ref):
        del rng.choice(doc["records"])[key]
        return doc

    return tamper


def _extra_key(rng, doc, c, ref):
    rng.choice(doc["records"])[rng.choice(["extra", "note", "ee_rms_error_mm"])] = 1.0
    return doc


def _foreign(rng, doc, c, ref):
    return load(ref["B"] / "chunks" / NAMES[c])


def _records(value):
    def tamper(rng, doc, c, ref):
        doc["records"] = value
        return doc

    return tamper


def _drop_record(rng, doc, c, ref):
    doc["records"].pop(rng.randrange(2))
    return doc


def _extra_record(rng, doc, c, ref):
    doc["records"].append(dict(rng.choice(doc["records"])))
    return doc


def _param(rng, doc, c, ref):
    rec = rng.choice(doc["records"])
    rec[rng.choice(["lambda", "k"])] *= 1.0 + 1e-15 * rng.choice([-4, 4])
    return doc


def _field(key, value):
    def tamper(rng, doc, c, ref):
        rng.choice(doc["records"])[key] = value
        return doc

    return tamper


def _label(rng, doc, c, ref):
    doc["chunk"] = rng.choice([d for d in range(3) if d != c] + [99, "0", None])
    return doc


TAMPER = {
    "relabelled records of another chunk": _relabel,
    "a metric changed to 123": _set_metric(123),
    "a metric changed to NaN": _set_metric(math.nan),
    "a metric changed to 'abc'": _set_metric("abc"),
    "a metric changed to infinity": _set_metric(math.inf),
    "a metric changed to true": _set_metric(True),
    "a record without case": _drop_key("case"),
    "a record without a metric": _drop_key("ee_rms_error_m"),
    "a record with an extra key": _extra_key,
    "the chunk of another spec": _foreign,
    "records [1, 2]": _records([1, 2]),
    "records not a list": _records({"0": 1}),
    "one record too few": _drop_record,
    "one record too many": _extra_record,
    "a parameter changed in its last digits": _param,
    "a case_id changed": _field("case_id", "c99"),
    "a status changed": _field("status", "fine"),
    "a case index as float": _field("case", 0.0),
    "a wrong chunk label": _label,
}


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("kind", sorted(TAMPER))
def test_a_damaged_chunk_is_re_run_never_merged(ref, tmp_path, capsys, kind, seed):
    """Each tampered chunk: exit 0, one note naming it, only it re-run, the reference table."""
    rng = random.Random(f"{kind}/{seed}")
    out, work = partial(ref, tmp_path)
    c = rng.randrange(3)
    path = work / "chunks" / NAMES[c]
    dump(path, TAMPER[kind](rng, load(path), c, ref))
    code, lines = sweep(ref["a"], out, capsys)
    assert code == 0, lines
    (line,) = notes(lines)
    assert line.startswith(f"note: re-running chunk {c}: {path}: ")
    s = check_out(ref, out)
    assert s["timings"]["chunks_run"] == 1 and s["timings"]["chunks_resumed"] == 2


@pytest.mark.parametrize("seed", SEED)
@pytest.mark.parametrize("kind", ["bit flip", "truncated", "a JSON list", "empty", "deleted"])
def test_a_chunk_damaged_on_disk_is_re_run(ref, tmp_path, capsys, kind, seed):
    """A flipped bit, a cut file, a JSON list, an empty or deleted file: that chunk is re-run."""
    rng = random.Random(f"{kind}/{seed}")
    out, work = partial(ref, tmp_path)
    c = rng.randrange(3)
    path = work / "chunks" / NAMES[c]
    data = bytearray(path.read_bytes())
    if kind == "bit flip":
        i = rng.randrange(len(data) - 1)
        data[i] ^= 1 << rng.randrange(7)
    elif kind == "truncated":
        data = data[: rng.randrange(1, len(data) - 2)]
    elif kind == "a JSON list":
        data = b"[1, 2, 3]"
    elif kind == "empty":
        data = b""
    path.write_bytes(bytes(data))
    if kind == "deleted":
        path.unlink()
    code, lines = sweep(ref["a"], out, capsys)
    assert code == 0, lines
    if kind == "deleted":  # simply missing: run, no note
        assert notes(lines) == []
    else:
        (line,) = notes(lines)
        assert line.startswith(f"note: re-running chunk {c}: {path}: ")
    assert check_out(ref, out)["timings"]["chunks_run"] == 1


# -- the marker: chunks without a valid one are never reused ------------------------------------
@pytest.mark.parametrize("seed", SEED)
@pytest.mark.parametrize(
    "kind", ["deleted", "garbage", "seed edited", "a sum edited", "not a dict", "sums dropped"]
)
@pytest.mark.parametrize("then", ["same file", "changed file"])
def test_chunks_without_a_valid_marker_are_discarded(ref, tmp_path, capsys, kind, seed, then):
    """Marker deleted or damaged, then the same or a changed scenario: chunks discarded, said."""
    rng = random.Random(f"{kind}/{seed}/{then}")
    out, work = partial(ref, tmp_path)
    marker = work / "sweep.json"
    doc = load(marker)
    if kind == "deleted":
        marker.unlink()
    elif kind == "garbage":
        marker.write_bytes(bytes(rng.randrange(256) for _ in range(rng.randrange(0, 64))))
    elif kind == "seed edited":
        dump(marker, doc | {"seed": doc["seed"] + rng.randrange(1, 9)})
    elif kind == "a sum edited":
        sums = list(doc["sums"])
        sums[rng.randrange(3)] = hashlib.sha256(b"x").hexdigest()
        dump(marker, doc | {"sums": sums})
    elif kind == "not a dict":
        dump(marker, [doc])
    else:
        dump(marker, {k: v for k, v in doc.items() if k != "sums"})
    source, reference = (ref["a"], "A") if then == "same file" else (ref["b"], "B")
    code, lines = sweep(source, out, capsys)
    assert code == 0, lines
    (line,) = notes(lines)
    assert line.startswith(f"note: discarded 3 chunk file(s) in {work}: its marker sweep.json is")
    assert check_out(ref, out, reference)["timings"]["chunks_run"] == 3


@pytest.mark.parametrize("seed", SEED)
def test_a_resealed_marker_with_a_changed_sum_re_runs_that_chunk(ref, tmp_path, capsys, seed):
    """A marker whose seal was redone over another sum: the chunk fails its checksum, re-run."""
    rng = random.Random(seed)
    out, work = partial(ref, tmp_path)
    doc = load(work / "sweep.json")
    c = rng.randrange(3)
    doc["sums"][c] = hashlib.sha256(rng.randbytes(8)).hexdigest()
    dump(work / "sweep.json", seal(doc))
    code, lines = sweep(ref["a"], out, capsys)
    assert code == 0 and notes(lines) == [
        f"note: re-running chunk {c}: {work / 'chunks' / NAMES[c]}: changed since it was "
        "written (its SHA-256 is not the marker's)"
    ]
    assert check_out(ref, out)["timings"]["chunks_run"] == 1


@pytest.mark.parametrize("seed", SEED)
def test_stray_chunks_are_ignored_and_never_copied(ref, tmp_path, capsys, seed):
    """chunk_000099.json (or another chunk of another sweep) in chunks/: a note, not in out."""
    rng = random.Random(seed)
    out, work = partial(ref, tmp_path)
    n = rng.choice([3, 99, 123456])
    stray = work / "chunks" / f"chunk_{n:06d}.json"
    shutil.copy(ref["A"] / "chunks" / NAMES[rng.randrange(3)], stray)
    code, lines = sweep(ref["a"], out, capsys)
    assert code == 0
    assert notes(lines) == [f"note: ignored {stray}: not a chunk of this sweep (chunks 0 .. 2)"]
    assert check_out(ref, out)["timings"]["chunks_run"] == 0


# -- a finished output with files deleted: rebuilt from its verified chunks ---------------------
@pytest.mark.parametrize(
    ("lost", "damaged_chunk"),
    [
        (["results.csv"], False),
        (["summary.json"], False),
        (["results.parquet"], False),
        (["summary.json", "results.csv", "results.parquet"], False),
        (["results.csv"], True),
        (["summary.json"], True),
    ],
)
def test_a_finished_output_missing_files_is_rebuilt(ref, tmp_path, capsys, lost, damaged_chunk):
    """results.csv / summary.json deleted: a note, rebuilt from the chunks (a bad one re-run)."""
    out = tmp_path / "out"
    shutil.copytree(ref["A"], out)
    for name in lost:
        (out / name).unlink()
    if damaged_chunk:
        path = out / "chunks" / NAMES[1]
        doc = load(path)
        doc["records"][0]["ee_rms_error_m"] = 123
        dump(path, doc)
    code, lines = sweep(ref["a"], out, capsys)
    assert code == 0, lines
    assert notes(lines)[0].startswith(f"note: {out} lacks {lost[0]}")
    assert len(notes(lines)) == 1 + damaged_chunk
    s = check_out(ref, out)
    assert s["timings"]["chunks_run"] == int(damaged_chunk)
    for name in ("results.csv", "results.parquet", "summary.json"):
        assert (out / name).is_file()
    assert not s.get("already_complete")
    again = tree_sha(out)
    code, lines = sweep(ref["a"], out, capsys)  # now whole: already complete, untouched
    assert code == 0 and notes(lines) == [] and tree_sha(out) == again


# -- the owner lock: a live sweep is never displaced, a dead one's lock is taken over -----------
@pytest.fixture
def sleeper():
    """A live process that is not a sweep (its pid stands for a live owner)."""
    proc = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    yield proc
    proc.kill()
    proc.wait()


def _owner(work: Path, pid: int, start) -> None:
    (work / ".lock").write_text(json.dumps({"pid": pid, "start": start}))


@pytest.mark.parametrize("spec", ["a", "b"])
def test_a_live_owner_without_flock_is_refused_in_one_line(ref, tmp_path, capsys, sleeper, spec):
    """A lock naming a running process (right start time): refused, pid named, work untouched."""
    out, work = partial(ref, tmp_path)
    _owner(work, sleeper.pid, process_start(sleeper.pid))
    before = tree_sha(work)
    code, lines = sweep(ref[spec], out, capsys)
    assert code == 1 and len(lines) == 1, lines
    assert lines[0].startswith("error: ") and f"a live sweep (pid {sleeper.pid})" in lines[0]
    assert "delete" not in lines[0]
    assert ("of another spec" in lines[0]) == (spec == "b")
    assert tree_sha(work) == before and not out.exists()


@pytest.mark.parametrize("how", ["dead pid", "recycled pid", "zombie", "garbage", "empty"])
def test_a_dead_owners_lock_is_taken_over(ref, tmp_path, capsys, sleeper, how):
    """A lock of a process gone (or a pid now another process's): taken over, sweep finishes."""
    out, work = partial(ref, tmp_path)
    if how == "dead pid":
        gone = subprocess.Popen([sys.executable, "-c", "pass"])
        gone.wait()
        _owner(work, gone.pid, 1)
    elif how == "recycled pid":
        _owner(work, sleeper.pid, process_start(sleeper.pid) - 1)
    elif how == "zombie":
        zombie = subprocess.Popen([sys.executable, "-c", "pass"])
        while process_start(zombie.pid) is not None:
            time.sleep(0.01)
        _owner(work, zombie.pid, None)
    elif how == "garbage":
        (work / ".lock").write_bytes(b"\x00{not json")
    else:
        (work / ".lock").write_bytes(b"")
    code, lines = sweep(ref["a"], out, capsys)
    assert code == 0, lines
    assert check_out(ref, out)["timings"]["chunks_run"] == 0
    if how == "zombie":
        zombie.wait()


def test_a_lock_held_by_flock_is_refused_whatever_pid_it_names(ref, tmp_path, capsys):
    """The flock held (a live owner) while the file names a dead pid: refused all the same."""
    import fcntl

    out, work = partial(ref, tmp_path)
    _owner(work, 2**22 + 12345, None)
    fd = os.open(work / ".lock", os.O_RDWR)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        code, lines = sweep(ref["b"], out, capsys)
    finally:
        os.close(fd)
    assert code == 1 and len(lines) == 1 and "a live sweep" in lines[0], lines
    assert "delete" not in lines[0]


def test_a_second_sweep_into_a_live_sweeps_folder_is_told_it_is_live(ref, tmp_path, capsys):
    """A real sweep running (another spec): one line naming its pid; its work is left alone."""
    slow = write(tmp_path, paper_body(duration=0.6) + "\n[sweep]\nk = { linspace = [10.0, "
                 "100.0, 40] }\nchunk = 2\nkeep = []\n", "slow")  # fmt: skip
    out = tmp_path / "out"
    chunks = tmp_path / ".out.sweep-partial" / "chunks"
    exe = str(Path(sys.executable).parent / "smc-mm")
    live = subprocess.Popen(
        [exe, "sweep", str(slow), "--out", str(out), "--quiet", "--no-figures"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 120
        while not (chunks.is_dir() and any(chunks.glob("chunk_*"))) and live.poll() is None:
            assert time.monotonic() < deadline
            time.sleep(0.01)
        assert live.poll() is None, "the first sweep ended before the test could join it"
        code, lines = sweep(ref["a"], out, capsys)
        alive = live.poll() is None
    finally:
        live.kill()
        live.wait()
    assert alive and code == 1 and len(lines) == 1, lines
    assert f"belongs to a live sweep (pid {live.pid}) of another spec" in lines[0]
    assert "delete" not in lines[0]


# -- seeds: the recorded one is reused; two seedless sweeps never share a context ---------------
def test_two_seedless_sweeps_in_one_process_each_get_their_own_draws(tmp_path, capsys):
    """Two seedless random-draw sweeps of one file, one process: each table has its own seed's k."""
    path = write(tmp_path, spec_text(seed=""))
    spec = load_scenario(path).sweep
    seeds = []
    for name in ("one", "two"):
        code, _ = sweep(path, tmp_path / name, capsys, "--quiet")
        assert code == 0
        seed = load(tmp_path / name / "summary.json")["seed"]
        ks = [c.params["k"] for c in sweep_cases(spec, seed)]
        assert table(tmp_path / name)["k"].tolist() == ks
        seeds.append(seed)
    assert seeds[0] != seeds[1]


def test_a_seedless_sweep_resumed_in_a_new_process_reuses_its_seed(tmp_path, cli):
    """Interrupted seedless sweep, resumed by a new process: its seed, the uninterrupted table."""
    path = write(tmp_path, spec_text(seed=""))
    proc = cli("sweep", path, "--out", tmp_path / "whole", "--no-figures", "--quiet")
    assert proc.returncode == 0, proc.stderr
    whole = tmp_path / "whole"
    seed = load(whole / "summary.json")["seed"]
    work = tmp_path / ".resumed.sweep-partial"
    (work / "chunks").mkdir(parents=True)
    shutil.copy(whole / "sweep.json", work / "sweep.json")
    shutil.copy(whole / "chunks" / NAMES[0], work / "chunks" / NAMES[0])  # killed after chunk 0
    proc = cli("sweep", path, "--out", tmp_path / "resumed", "--no-figures", "--quiet")
    assert proc.returncode == 0, proc.stderr
    s = load(tmp_path / "resumed" / "summary.json")
    assert s["seed"] == seed and s["timings"]["chunks_resumed"] == 1
    pd.testing.assert_frame_equal(table(tmp_path / "resumed"), table(whole))
    ks = [c.params["k"] for c in sweep_cases(load_scenario(path).sweep, seed)]
    assert table(tmp_path / "resumed")["k"].tolist() == ks


def test_a_released_lock_names_nobody_so_a_new_process_takes_it(tmp_path):
    """A sweep that ended (its process living on) empties its lock: another process takes it."""
    from smc_mm.sweep.lock import OwnerLock

    path = tmp_path / ".lock"
    lock = OwnerLock(path, "work")
    lock.acquire(same_sweep=True)
    assert json.loads(path.read_text())["pid"] == os.getpid()
    lock.release()
    assert path.read_text() == ""
    code = "import sys; from smc_mm.sweep.lock import OwnerLock; "
    code += "OwnerLock(sys.argv[1], 'work').acquire(same_sweep=False)"
    proc = subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr


def test_invalid_cases_records_are_verified_and_reused(tmp_path, capsys):
    """Records of invalid cases (a negative drawn mass, seed 6) pass verification: all reused."""
    text = spec_text(seed="seed = 6").replace(
        "k = { uniform", "plant.payload_mass = { uniform = [-1.0, 1.0] }\nk = { uniform"
    )
    path = write(tmp_path, text)
    code, _ = sweep(path, tmp_path / "whole", capsys, "--quiet")
    assert code == 0
    df = table(tmp_path / "whole")
    assert set(df["status"]) == {"ok", "invalid"}
    out, work = tmp_path / "out", tmp_path / ".out.sweep-partial"
    shutil.copytree(tmp_path / "whole" / "chunks", work / "chunks")
    shutil.copy(tmp_path / "whole" / "sweep.json", work / "sweep.json")
    code, lines = sweep(path, out, capsys)
    assert code == 0 and notes(lines) == []
    assert load(out / "summary.json")["timings"]["chunks_resumed"] == 3
    pd.testing.assert_frame_equal(table(out), df)
