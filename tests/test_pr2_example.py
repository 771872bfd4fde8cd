"""examples/pr2_circle.toml run short: its shoulder is flagged above its URDF effort."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from smc_mm import SimulationResult, load_scenario

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "pr2_circle.toml"
SHOULDER = "r_shoulder_lift_joint"


@pytest.fixture(scope="module")
def short_run(cli, tmp_path_factory):
    """The example cut to 0.6 s (metrics from 0.3 s), run by `smc-mm run` without replays."""
    text = EXAMPLE.read_text(encoding="utf-8")
    text = re.sub(r"(?m)^duration = .*$", "duration = 0.6", text, count=1)
    text = re.sub(r"(?m)^transient = .*$", "transient = 0.3", text, count=1)
    folder = tmp_path_factory.mktemp("pr2")
    path = folder / EXAMPLE.name
    path.write_text(text, encoding="utf-8")
    out = folder / "out"
    return cli("run", path, "--out", out, "--no-replay"), out


def test_pr2_tracks_and_its_shoulder_is_flagged_above_the_urdf_effort(short_run):
    """The gripper tracks to < 1 mm; the shoulder holds its static gravity load, above 30 N m.

    The truth: Pinocchio's generalized gravity at the first sample (independent of the run),
    which the shoulder must carry within the controller's small dynamic share.
    """
    proc, out = short_run
    assert proc.returncode == 0, proc.stderr
    rec = json.loads((out / "metrics.json").read_text(encoding="utf-8"))["cases"][0]
    result = SimulationResult.load(out / rec["result_file"])
    robot = result.rebuild_robot()
    j = rec["joint_names"].index(SHOULDER)
    i = robot.coordinate_names.index(SHOULDER)
    gravity = pin.computeGeneralizedGravity(robot.model, robot.model.createData(), result.q[0])
    assert abs(gravity[i]) > 30.0  # why the real robot needs its counterbalance
    assert rec["effort_limit"][j] == 30.0
    assert rec["peak_effort_ratio"][j] == pytest.approx(abs(gravity[i]) / 30.0, rel=0.05)
    assert rec["time_above_effort_s"][j] > 0.5
    assert f"{SHOULDER} above its URDF effort 30" in proc.stdout
    # The [actuators] override lets it through; every other joint stays inside its URDF effort.
    others = [n for n in rec["joint_names"] if n != SHOULDER]
    assert all(rec["time_above_effort_s"][rec["joint_names"].index(n)] == 0.0 for n in others)
    assert 0.0 < rec["ee_rms_error_m"] < 1e-3
    # The URDF's damping is in the plant and known to the controller.
    assert result.metadata["robot"]["variant"]["passive"] == "urdf"
    assert robot.passive.damping[i] == 10.0


def test_pr2_example_reads_as_written():
    """The scenario: PR2's URDF, base + right arm (10 coordinates), passive dynamics on."""
    sc = load_scenario(EXAMPLE)
    assert sc.plant.passive == "urdf" and sc.nominal.passive == "urdf"
    robot = sc.robot_spec().model(sc.plant)
    assert robot.nv == 10 and robot.coordinate_names[3] == "r_shoulder_pan_joint"
    assert np.isclose(robot.locked_joints["torso_lift_joint"], 0.1)
