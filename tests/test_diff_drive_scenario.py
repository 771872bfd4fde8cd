"""Scenario files and the CLI with a differential-drive base: keys, runs and one-line errors."""

from __future__ import annotations

import pytest

from smc_mm.errors import ConfigError
from smc_mm.runner import prepare
from smc_mm.scenario import scenario_from_dict


@pytest.fixture
def dd_scenario(short_scenario) -> dict:
    """The short paper scenario on the diff-drive robot, base on an S-curve."""
    data = short_scenario
    data["robot"] = {
        "urdf": "package://smc_mm/urdf/mm2link_diffdrive.urdf",
        "base": "diff_drive",
        "ee_frame": "ee",
        "wheels": ["wheel_left_joint", "wheel_right_joint"],
        "tracking": {"kx": 4.0, "ky": 64.0, "ktheta": 16.0},
    }
    data["base_path"] = {"kind": "s_curve", "speed": 0.1, "amplitude": 0.2, "wavelength": 1.0}
    return data


def test_diff_drive_keys_build_the_base(dd_scenario):
    """[robot] wheels, tracking (and a given radius) reach the model's rolling constraint."""
    dd_scenario["robot"]["wheel_radius"] = 0.12
    prepared = prepare(scenario_from_dict(dd_scenario))
    proj = prepared.plant.rolling
    assert proj.radius == 0.12 and proj.half_track == pytest.approx(0.3)
    assert (proj.law.kx, proj.law.ky, proj.law.ktheta) == (4.0, 64.0, 16.0)
    assert prepared.nominal.rolling is not None


@pytest.mark.parametrize(
    "change, match",
    [
        ({"base": "planar"}, "robot.wheels is a key of a diff_drive base; robot.base is 'planar'"),
        ({"wheels": ["wheel_left_joint"]}, "robot.wheels must be \\[left, right\\] wheel joint"),
        ({"half_track": 0.0}, "half_track must be > 0 m, got 0.0"),
        ({"tracking": {"kx": 0.0}}, "tracking gain kx must be > 0 1/s, got 0.0"),
        ({"tracking": {"kz": 1.0}}, "kz"),
    ],
)
def test_bad_diff_drive_keys_are_named(dd_scenario, change, match):
    """Each bad diff-drive key is a ConfigError naming the key or value."""
    dd_scenario["robot"].update(change)
    with pytest.raises(ConfigError, match=match):
        scenario_from_dict(dd_scenario)


def test_cli_runs_a_diff_drive_scenario(cli, dd_scenario, write_scenario, tmp_path):
    """`smc-mm run` accepts base = "diff_drive" and tracks (ee RMS < 1 mm)."""
    import json

    dd_scenario["simulation"]["duration"] = 2.0
    dd_scenario["metrics"]["transient"] = 1.0  # after the arm's start-up correction
    out = tmp_path / "out"
    proc = cli("run", write_scenario(dd_scenario), "--out", out, "--no-replay")
    assert proc.returncode == 0, proc.stderr
    doc = json.loads((out / "metrics.json").read_text(encoding="utf-8"))
    assert doc["cases"][0]["ee_rms_error_m"] < 1e-3


@pytest.mark.parametrize(
    "robot_change, needle",
    [
        ({"wheels": ["wheel_x", "wheel_right_joint"]}, "unknown wheel joint 'wheel_x'"),
        ({"wheels": ["joint_2", "wheel_right_joint"]}, "wheel joint 'joint_2' is not attached"),
        ({"wheel_radius": 0.0}, "wheel radius must be > 0 m, got 0.0"),
    ],
)
def test_cli_bad_wheel_is_one_error_line(
    cli, dd_scenario, write_scenario, tmp_path, robot_change, needle
):
    """A bad wheel in a scenario: `error: ...` on one line, exit non-zero, no output folder."""
    dd_scenario["robot"].update(robot_change)
    out = tmp_path / "out"
    proc = cli("run", write_scenario(dd_scenario), "--out", out)
    assert proc.returncode != 0
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and needle in lines[0]
    assert "Traceback" not in proc.stderr and not out.exists()
