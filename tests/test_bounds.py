"""Nothing hangs, nothing asks for more memory than there is, every message names its problem.

- Every loop driven by user input has a bound: the payload bisection (a tolerance below float
  resolution is refused; a bracket that stops shrinking stops; the round count is bounded),
  IK Newton iterations, ``--workers``; the sweep's case count and grid sizes, the payload's
  candidates are estimated and refused before anything is allocated.
- A full disk names the file (``payload``'s folder marker, ``replay --html``, ``init --out``);
  a file in the way is "Not a directory"; a damaged output marker is called damaged.
"""

from __future__ import annotations

import errno
import math
import os
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
from sweep_files import paper_body
from test_payload import SCENARIO as PAYLOAD_SCENARIO
from test_payload import URDF as PAYLOAD_URDF

import smc_mm.sweep.payload as payload_mod
from smc_mm.cli import main
from smc_mm.errors import ConfigError
from smc_mm.ik.options import MAX_ITER, IKOptions
from smc_mm.output_dir import MARKER
from smc_mm.scenario import load_scenario
from smc_mm.scenario.payload import PayloadSpec


def _one_error_line(capsys) -> str:
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("error: "), err
    assert "Traceback" not in err[0]
    return err[0]


@pytest.fixture
def arm(tmp_path, monkeypatch):
    """The payload test's one-link arm scenario in tmp_path (the current folder)."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "arm1.urdf").write_text(PAYLOAD_URDF, encoding="utf-8")

    def write(text=PAYLOAD_SCENARIO, name="p.toml"):
        (tmp_path / name).write_text(text, encoding="utf-8")
        return tmp_path / name

    return write


# -- the payload bisection ---------------------------------------------------------------
@pytest.mark.parametrize(("max_mass", "candidates"), [(10.0, 8), (4.0, 1), (1e3, 31), (0.5, 3)])
def test_the_smallest_tolerance_still_separates_every_candidate(max_mass, candidates):
    """At the smallest valid tolerance a round's masses are distinct floats anywhere in range."""
    spec = PayloadSpec(max_mass=max_mass, candidates=candidates)
    tol = spec.smallest_tolerance
    PayloadSpec(max_mass=max_mass, candidates=candidates, tolerance=tol)  # accepted
    rng = np.random.default_rng(5)
    for lo in [0.0, max_mass - tol * 1.0001, *rng.uniform(0, max_mass - tol, 50)]:
        inside = np.linspace(lo, lo + tol * 1.0001, candidates + 2)
        assert np.unique(inside).size == candidates + 2, lo
    with pytest.raises(ConfigError, match="payload.tolerance = "):
        PayloadSpec(max_mass=max_mass, candidates=candidates, tolerance=tol / 2)


def test_a_tolerance_below_float_resolution_is_one_line(arm, capsys):
    """`tolerance = 1e-300` (it never ended before): refused naming key, value, smallest."""
    path = arm(PAYLOAD_SCENARIO.replace("tolerance = 0.002", "tolerance = 1e-300"))
    assert main(["payload", str(path), "--out", "out"]) == 1
    line = _one_error_line(capsys)
    smallest = PayloadSpec(max_mass=4.0, candidates=8).smallest_tolerance
    assert "payload.tolerance = 1e-300 kg" in line and f"{smallest:.3g} kg" in line, line
    assert not Path("out").exists()


class _Fake:
    """A stand-in for simulate_batch + admissible: mass m is admissible when m <= threshold."""

    def __init__(self, threshold):
        self.threshold = threshold
        self.calls = 0

    def simulate_batch(self, plant, reference, actuators, config, cases, collect):
        self.calls += 1
        return [(c.plant.payload_mass <= self.threshold, {}) for c in cases]


def test_the_rounds_are_bounded_and_a_stalled_bracket_stops(arm, monkeypatch):
    """A bracket that cannot shrink ends the search at once; the round count never passes
    max_rounds, which bounds the closed-form count of a bisection that does shrink."""
    scenario = load_scenario(arm())
    spec = scenario.payload
    fake = _Fake(threshold=math.pi / 2)
    monkeypatch.setattr(payload_mod, "simulate_batch", fake.simulate_batch)
    (row,) = payload_mod.search_payload(scenario)
    c = spec.candidates
    closed_form = 1 + math.ceil(
        math.log(spec.max_mass / (c - 1) / spec.tolerance) / math.log(c + 1)
    )
    assert row["rounds"] == closed_form <= payload_mod.max_rounds(spec)
    assert row["mass_lo_kg"] <= math.pi / 2 <= row["mass_hi_kg"]

    # a bracket() that never narrows: the search stops after the round that did not shrink
    monkeypatch.setattr(payload_mod, "bracket", lambda masses, ok: (0.0, spec.max_mass))
    (row,) = payload_mod.search_payload(scenario)
    assert row["rounds"] == 2
    # one that shrinks by a hair each round: stopped by the round bound
    shrink = {"w": spec.max_mass}

    def creeping(masses, ok):
        shrink["w"] *= 1 - 1e-6
        return 0.0, shrink["w"]

    monkeypatch.setattr(payload_mod, "bracket", creeping)
    (row,) = payload_mod.search_payload(scenario)
    assert row["rounds"] == payload_mod.max_rounds(spec)


@pytest.mark.parametrize("candidates", [1, 2, 8, 100])
@pytest.mark.parametrize("tolerance", [1.0, 1e-3, 1e-9])
def test_max_rounds_covers_every_bisection(candidates, tolerance):
    """Round 0 leaves max_mass / (c - 1) at most, each later round / (c + 1): inside bound."""
    spec = PayloadSpec(max_mass=10.0, tolerance=tolerance, candidates=candidates)
    width, rounds = spec.max_mass / max(candidates - 1, 1), 1
    while width > tolerance:
        width /= candidates + 1
        rounds += 1
    assert rounds <= payload_mod.max_rounds(spec)


def test_candidates_beyond_memory_are_refused_before_allocating(arm, capsys):
    """`candidates = 1e9`: the estimate and the key, not numpy's "Unable to allocate"."""
    path = arm(PAYLOAD_SCENARIO.replace("candidates = 8", "candidates = 1000000000"))
    tracemalloc.start()
    code = main(["payload", str(path), "--out", "out"])
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert code == 1
    line = _one_error_line(capsys)
    assert "payload.candidates = 1000000000" in line and "would need about" in line, line
    assert peak < 200e6, peak
    assert not Path("out").exists()


# -- sweep sizes -------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("sweep", "words"),
    [
        (
            "lambda = { linspace = [1.0, 2.0, 1000000000] }",
            ["sweep.lambda.linspace n = 1000000000", "would need about"],
        ),
        (
            "k = { logspace = [1.0, 100.0, 10000000000] }",
            ["sweep.k.logspace n = 10000000000", "would need about"],
        ),
        (
            "lambda = { linspace = [1.0, 2.0, 100000] }\nk = { linspace = [1.0, 2.0, 100000] }",
            ["[sweep] of 10000000000 cases (lambda x k)", "would need about"],
        ),
        (
            "k = [1.0]\nplant.mass_scale = { uniform = [0.9, 1.1] }\nsamples = 1000000000000"
            "\nseed = 1",
            ["[sweep] of 1000000000000 cases (k, samples = 1000000000000)", "would need about"],
        ),
    ],
)
def test_huge_sweeps_are_refused_before_allocating(tmp_path, capsys, sweep, words):
    """A 1e10-case grid, linspace n = 1e9, samples = 1e12: one line with key and estimate."""
    path = tmp_path / "s.toml"
    path.write_text(paper_body() + "\n[sweep]\n" + sweep + "\n", encoding="utf-8")
    tracemalloc.start()
    code = main(["sweep", str(path), "--out", str(tmp_path / "out")])
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert code == 1
    line = _one_error_line(capsys)
    for w in words:
        assert w in line, line
    assert "Unable to allocate" not in line and peak < 200e6
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]


# -- other user-driven loops and counts ---------------------------------------------------
def test_ik_iterations_are_bounded():
    """max_iter beyond MAX_ITER is refused (each sample's Newton loop stays bounded)."""
    assert IKOptions(max_iter=MAX_ITER).max_iter == MAX_ITER
    with pytest.raises(ConfigError, match=f"max_iter must be at most {MAX_ITER}, got 10{{12}}"):
        IKOptions(max_iter=10**12)


@pytest.mark.parametrize("value", ["99999999999999999999", "257", "0", "-3", "2.5"])
def test_workers_out_of_range_is_one_line_and_nothing_is_created(cli, tmp_path, value):
    """`--workers 99999999999999999999` was an OverflowError traceback and a partial folder."""
    path = tmp_path / "s.toml"
    path.write_text(paper_body() + "\n[sweep]\nk = [1.0, 2.0]\n", encoding="utf-8")
    proc = cli("sweep", path, "--out", tmp_path / "out", "--workers", value)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    last = proc.stderr.splitlines()[-1]
    assert f"argument --workers: must be an integer from 1 to 256, got '{value}'" in last
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]


# -- messages that name the file ---------------------------------------------------------
def _full_disk_at(monkeypatch, name: str):
    """Path.write_text of a file called ``name`` fails as write() on a full disk does: an
    OSError with errno ENOSPC and no file name."""
    real = Path.write_text
    fired = []

    def write_text(self, *a, **k):
        if self.name.startswith(f".{name}.") or self.name == name:
            fired.append(self)
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(self, *a, **k)

    monkeypatch.setattr(Path, "write_text", write_text)
    return fired


def test_a_full_disk_names_the_payload_folder_marker(arm, monkeypatch, capsys):
    """payload writing the folder marker on a full disk: the message names out/<marker>."""
    path = arm(PAYLOAD_SCENARIO.replace("tolerance = 0.002", "tolerance = 1.0"))
    fired = _full_disk_at(monkeypatch, MARKER)
    assert main(["payload", str(path), "--out", "out", "--quiet"]) == 1
    assert fired
    assert _one_error_line(capsys) == f"error: No space left on device: out/{MARKER}"
    assert not Path("out").exists() and not [p for p in Path().iterdir() if ".smc-mm-" in p.name]


def test_a_full_disk_names_the_init_file(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    fired = _full_disk_at(monkeypatch, "my.toml")
    assert main(["init", "--out", "my.toml"]) == 1 and fired
    assert _one_error_line(capsys) == "error: No space left on device: my.toml"
    assert list(tmp_path.iterdir()) == []


def test_a_full_disk_names_the_replay_page(tmp_path, monkeypatch, capsys, cli):
    scenario = tmp_path / "s.toml"
    scenario.write_text(paper_body(duration=0.1, transient=0.05), encoding="utf-8")
    assert (
        cli("run", scenario, "--out", tmp_path / "o", "--no-replay", "--no-figures").returncode == 0
    )
    monkeypatch.chdir(tmp_path)
    fired = _full_disk_at(monkeypatch, "page.html")
    (result,) = Path("o").glob("*/result.npz")
    assert main(["replay", str(result), "--html", "page.html"]) == 1 and fired
    assert _one_error_line(capsys) == "error: No space left on device: page.html"
    assert not Path("page.html").exists()


@pytest.mark.parametrize(
    "argv", [["init", "--out", "f.txt/my.toml"], ["init", "--out", "f.txt/a/b.toml"]]
)
def test_a_file_in_the_way_is_not_a_directory(tmp_path, monkeypatch, capsys, argv):
    """`init --out f.txt/my.toml` under a file: "Not a directory: f.txt" (was "File exists")."""
    monkeypatch.chdir(tmp_path)
    Path("f.txt").write_text("keep", encoding="utf-8")
    assert main(argv) == 1
    assert _one_error_line(capsys) == "error: Not a directory: f.txt"
    assert Path("f.txt").read_text(encoding="utf-8") == "keep"


def test_a_damaged_marker_is_reported_as_damaged_end_to_end(cli, tmp_path):
    """`run --out DIR` whose marker is not JSON: one line saying so, the folder untouched."""
    out = tmp_path / "out"
    out.mkdir()
    (out / MARKER).write_text('{"format": "smc_mm-out', encoding="utf-8")
    (out / "notes.txt").write_text("keep", encoding="utf-8")
    scenario = tmp_path / "s.toml"
    scenario.write_text(paper_body(duration=0.1, transient=0.05), encoding="utf-8")
    proc = cli("run", scenario, "--out", out)
    assert proc.returncode == 1
    assert proc.stderr.splitlines() == [
        f"error: --out {out} has a corrupted (not JSON) {MARKER}: it may not be a folder smc_mm "
        "wrote; refusing to replace it: check it, then remove the folder yourself or choose a "
        "new folder name"
    ]
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "notes.txt"]
