"""Result files: exact round trip, atomic writes, clear errors, rebuilding the robot."""

from __future__ import annotations

import dataclasses
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from smc_mm.controllers import SlidingModeController, SmcGains
from smc_mm.errors import ResultFileError
from smc_mm.reference import joint_reference
from smc_mm.resources import packaged_urdf
from smc_mm.result import FORMAT_VERSION, SimulationResult
from smc_mm.robot import ModelVariant, RobotModel
from smc_mm.simulator import SimulationConfig, initial_state, simulate
from smc_mm.trajectories import CirclePath, StraightLinePath

# Every array field of the dataclass (read off the class, not the module's own save list).
ARRAYS = [
    f.name
    for f in dataclasses.fields(SimulationResult)
    if f.name not in ("coordinate_names", "arm_index", "metadata", "controller_state")
]


def _run(robot: RobotModel) -> SimulationResult:
    """A 50 ms closed-loop run of the paper's scenario on ``robot`` (extra metadata included)."""
    cfg = SimulationConfig(duration=0.05)
    ref = joint_reference(
        robot,
        cfg.time_grid(),
        StraightLinePath(speed=0.1),
        CirclePath(center=(0.85, 0.0, 0.3), radius=0.15, period=5.0),
    )
    q0, v0 = initial_state(robot, ref, [0.0, 0.0, 0.0, 0.1, 0.1])
    ctrl = SlidingModeController(robot, SmcGains(50.0, 10.0, 0.05))
    meta = {"case": {"label": "lambda=50, k=10", "lambda": [50.0] * 5}, "note": "héllo"}
    return simulate(robot, ctrl, ref, config=cfg, q0=q0, v0=v0, metadata=meta)


@pytest.fixture(scope="module")
def result() -> SimulationResult:
    return _run(RobotModel(variant=ModelVariant(payload_mass=0.5)))


def _assert_same(a: SimulationResult, b: SimulationResult) -> None:
    for name in ARRAYS:
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and x.shape == y.shape, name
        np.testing.assert_array_equal(x, y, err_msg=name)  # NaN == NaN here (s, limits)
    np.testing.assert_array_equal(a.arm_index, b.arm_index)
    assert a.coordinate_names == b.coordinate_names
    assert a.metadata == b.metadata


def test_round_trip_is_exact(result, tmp_path):
    """save() then load() gives back every array bit for bit, the names and the metadata."""
    path = result.save(tmp_path / "run.npz")
    assert path == tmp_path / "run.npz"
    loaded = SimulationResult.load(path)
    _assert_same(result, loaded)
    assert isinstance(loaded.coordinate_names, tuple)
    assert loaded.dt == pytest.approx(1e-3)
    assert np.isinf(loaded.tau_limit).all()  # unlimited run: inf survives the file
    assert loaded.metadata["note"] == "héllo"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.npz"]  # no temp file left


def test_save_creates_missing_folders(result, tmp_path):
    """Saving into a folder that does not exist yet creates it."""
    path = result.save(tmp_path / "a" / "b" / "run.npz")
    _assert_same(result, SimulationResult.load(path))


def _failing_savez(fh, **arrays):
    fh.write(b"PK\x03\x04 half a zip file")  # something reaches the disk before the failure
    raise OSError("disk full (simulated)")


def test_failed_write_leaves_no_file(result, tmp_path, monkeypatch):
    """A failure mid-write leaves neither the target file nor a temporary file behind."""
    monkeypatch.setattr(np, "savez_compressed", _failing_savez)
    with pytest.raises(OSError, match="disk full"):
        result.save(tmp_path / "run.npz")
    assert list(tmp_path.iterdir()) == []


def test_failed_write_keeps_the_existing_file(result, tmp_path, monkeypatch):
    """A failed overwrite keeps the previous file byte for byte (and it still loads)."""
    path = result.save(tmp_path / "run.npz")
    before = path.read_bytes()
    monkeypatch.setattr(np, "savez_compressed", _failing_savez)
    with pytest.raises(OSError):
        result.save(path)
    monkeypatch.undo()
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["run.npz"]
    _assert_same(result, SimulationResult.load(path))


def _one_line_error(path: Path) -> str:
    with pytest.raises(ResultFileError) as info:
        SimulationResult.load(path)
    msg = str(info.value)
    assert "\n" not in msg
    assert str(path) in msg
    assert isinstance(info.value, ResultFileError)
    return msg


def test_missing_file(tmp_path):
    """Loading a file that does not exist: ResultFileError 'result file not found: PATH'."""
    msg = _one_line_error(tmp_path / "nope.npz")
    assert msg.startswith("result file not found")


@pytest.mark.parametrize(
    "content", [b"hello, I am a text file\n", b"", b"PK\x03\x04 truncated zip"]
)
def test_non_npz_file(tmp_path, content):
    """A text, empty or damaged file is a one-line ResultFileError naming the path."""
    path = tmp_path / "bad.npz"
    path.write_bytes(content)
    _one_line_error(path)


def test_npy_file_under_an_npz_name(tmp_path):
    """A plain .npy array saved under a .npz name is a ResultFileError, not a TypeError."""
    path = tmp_path / "array.npz"
    with open(path, "wb") as fh:
        np.save(fh, np.zeros(3))
    _one_line_error(path)


def test_header_that_is_not_an_object(tmp_path):
    """An .npz whose header is a JSON list is 'not an smc_mm result', a ResultFileError."""
    _one_line_error(_npz_with_header(tmp_path / "list.npz", [1, 2, 3]))


def _npz_with_header(path: Path, header, **arrays) -> Path:
    raw = json.dumps(header).encode("utf-8")
    np.savez(path, header=np.frombuffer(raw, dtype=np.uint8), **arrays)
    return path


def test_npz_of_another_program(tmp_path):
    """An .npz without our header, or with another format name, is 'not an smc_mm result'."""
    np.savez(tmp_path / "other.npz", x=np.zeros(3))
    _one_line_error(tmp_path / "other.npz")
    path = _npz_with_header(tmp_path / "foreign.npz", {"format": "something.else"})
    assert "is not an smc_mm result file" in _one_line_error(path)


def test_other_format_version(tmp_path):
    """A future format version names both versions."""
    header = {"format": "smc_mm.SimulationResult", "format_version": FORMAT_VERSION + 1}
    msg = _one_line_error(_npz_with_header(tmp_path / "future.npz", header))
    assert f"version {FORMAT_VERSION + 1}" in msg and f"reads version {FORMAT_VERSION}" in msg


def test_missing_arrays(result, tmp_path):
    """A right header but missing arrays is a ResultFileError (damaged file)."""
    header = {
        "format": "smc_mm.SimulationResult",
        "format_version": FORMAT_VERSION,
        "coordinate_names": list(result.coordinate_names),
        "metadata": {},
    }
    path = _npz_with_header(tmp_path / "partial.npz", header, t=result.t)
    _one_line_error(path)


def test_rebuild_robot_gives_the_simulated_plant(result, tmp_path):
    """rebuild_robot() after a round trip has the plant's sizes, variant and mass matrix."""
    loaded = SimulationResult.load(result.save(tmp_path / "run.npz"))
    robot = loaded.rebuild_robot()
    plant = RobotModel(variant=ModelVariant(payload_mass=0.5))
    assert (robot.nq, robot.nv) == (plant.nq, plant.nv)
    assert robot.variant == plant.variant
    q = loaded.q[-1]
    np.testing.assert_allclose(robot.mass_matrix(q), plant.mass_matrix(q), rtol=1e-15)
    np.testing.assert_allclose(robot.frame_positions(loaded.q), loaded.ee_pos, atol=1e-15)


def test_rebuild_robot_fails_clearly_when_the_urdf_is_gone(tmp_path):
    """A result whose URDF was deleted: ResultFileError naming the missing path, one line."""
    urdf = tmp_path / "copy_of_mm2link.urdf"
    shutil.copy(packaged_urdf(), urdf)
    res = _run(RobotModel(urdf))
    path = res.save(tmp_path / "run.npz")
    urdf.unlink()
    loaded = SimulationResult.load(path)  # loading itself needs no URDF
    with pytest.raises(ResultFileError) as info:
        loaded.rebuild_robot()
    msg = str(info.value)
    assert "\n" not in msg and str(urdf) in msg and "not found" in msg


def test_rebuild_robot_without_description(result):
    """Metadata without a robot entry: ResultFileError saying so."""
    bare = SimulationResult(
        **{n: getattr(result, n) for n in ARRAYS},
        coordinate_names=result.coordinate_names,
        arm_index=result.arm_index,
        metadata={},
    )
    with pytest.raises(ResultFileError, match="holds no robot description"):
        bare.rebuild_robot()
