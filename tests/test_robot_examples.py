"""The TIAGo, UR5 and Panda examples, run short: outputs, tracking, torques in the URDF envelope."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from smc_mm import RobotModel, SimulationResult, load_scenario

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
ROBOTS = {  # example file -> (preset, actuator model of its [actuators] default)
    "tiago_arc.toml": ("tiago", "constant"),
    "ur5_figure_eight.toml": ("ur5", "constant"),
    "panda_tilted_circle.toml": ("panda", "dc_motor"),
}
FIGURES = ("paths.png", "torques.png", "angles.png", "errors.png")


@pytest.fixture(scope="module")
def short_runs(cli, tmp_path_factory):
    """Each robot example cut to 0.6 s (metrics from 0.3 s), run by `smc-mm run` with replays."""
    runs = {}
    for name in ROBOTS:
        text = (EXAMPLES / name).read_text(encoding="utf-8")
        text = re.sub(r"(?m)^duration = .*$", "duration = 0.6", text, count=1)
        text = re.sub(r"(?m)^transient = .*$", "transient = 0.3", text, count=1)
        folder = tmp_path_factory.mktemp(Path(name).stem)
        path = folder / name
        path.write_text(text, encoding="utf-8")
        short = load_scenario(path)
        assert (short.simulation.duration, short.transient) == (0.6, 0.3)
        out = folder / "out"
        runs[name] = (cli("run", path, "--out", out), out)
    return runs


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_robot_example_writes_what_paper_writes(name, short_runs):
    """Exit 0; metrics.json, summary, per case a result, four figures and a mesh replay."""
    proc, out = short_runs[name]
    assert proc.returncode == 0, proc.stderr
    assert "Warning" not in proc.stderr, proc.stderr  # issue 14: no warnings
    doc = json.loads((out / "metrics.json").read_text(encoding="utf-8"))
    assert (out / "summary.png").is_file()
    for rec in doc["cases"]:
        folder = out / rec["dir"]
        for fig in FIGURES:
            assert (folder / fig).read_bytes()[:4] == b"\x89PNG", fig
        html = (folder / "replay.html").read_text(encoding="utf-8")
        assert "_meshfile_geometry" in html  # the robot's own meshes, not boxes
        assert rec["label"] in proc.stdout


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_robot_example_tracks_inside_the_urdf_envelope(name, short_runs):
    """Applied torques inside the URDF envelope at every sample; ee error reported, < 1 mm."""
    preset, model = ROBOTS[name]
    proc, out = short_runs[name]
    assert proc.returncode == 0, proc.stderr
    robot = RobotModel.from_name(preset)
    lim = robot.joint_limits
    doc = json.loads((out / "metrics.json").read_text(encoding="utf-8"))
    for rec in doc["cases"]:
        result = SimulationResult.load(out / rec["result_file"])
        assert tuple(result.coordinate_names) == robot.coordinate_names
        arm = robot.arm_v_index
        tau = np.abs(result.tau_applied[:, arm])
        effort = lim.effort[arm]
        if model == "dc_motor":  # effort (1 - |v| / velocity), from the URDF's two numbers
            bound = np.maximum(0.0, effort * (1.0 - np.abs(result.v[:, arm]) / lim.velocity[arm]))
        else:
            bound = np.broadcast_to(effort, tau.shape)
        assert np.all(np.isfinite(effort))
        assert np.all(tau <= bound * (1 + 1e-12) + 1e-12)
        assert rec["joint_names"] == [robot.coordinate_names[i] for i in arm]
        assert 0.0 < rec["ee_rms_error_m"] < 1e-3
        assert rec["ee_rms_error_m"] <= rec["ee_max_error_m"]
        for key in ("time_above_velocity_limit_s", "time_outside_position_limits_s"):
            assert set(rec["by_joint"]) == set(rec["joint_names"])
            assert len(rec[key]) == len(arm)
