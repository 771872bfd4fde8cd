"""`smc-mm payload`: the batched bisection brackets a payload known in closed form."""

from __future__ import annotations

import json

import numpy as np
import pytest

from smc_mm.sweep.payload import bracket

G = 9.81
L, M_LINK, TAU_MAX = 0.5, 1.0, 10.0

# A planar base carrying one link on a joint about y, in gravity: holding the link level
# takes tau = (m_link l/2 + m_payload l) g, so a constant limit tau_max is reached at
# m* = (tau_max / g - m_link l / 2) / l.
URDF = f"""<?xml version="1.0"?>
<robot name="arm1">
  <link name="base_link">
    <inertial><origin xyz="0 0 0"/><mass value="10.0"/>
      <inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/><child link="link_1"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-3.14" upper="3.14" effort="100" velocity="10"/>
  </joint>
  <link name="link_1">
    <inertial><origin xyz="{L / 2} 0 0"/><mass value="{M_LINK}"/>
      <inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="ee_joint" type="fixed">
    <parent link="link_1"/><child link="ee"/><origin xyz="{L} 0 0"/>
  </joint>
  <link name="ee"/>
</robot>
"""

SCENARIO = f"""
[robot]
urdf = "arm1.urdf"
base = "planar"
[base_path]
speed = 0.0
[ee_path]
center = [0.0, 0.0, 0.3]
radius = {L}
period = 10000.0       # [s] so slow that the link is held level
plane = "xz"
[ik]
method = "pinocchio"
posture = {{ joint_1 = 0.0 }}   # rest level (the default posture fails this 1-joint arm at t = 0)
[controller]
lambda = 20.0
k = 200.0
boundary = 0.2
[actuators]
joint_1 = {{ kind = "constant", max = {TAU_MAX} }}
[simulation]
duration = 0.6
[metrics]
transient = 0.3
[payload]
max_ee_rms = 1.0       # [m] only the torque decides
startup = 0.3
max_mass = 4.0
tolerance = 0.002
candidates = 8
nominal_knows = true
"""


def test_bracket_is_last_admissible_before_first_failure():
    """bracket: sorted masses, the last admissible one before the first inadmissible one."""
    assert bracket([2.0, 0.0, 1.0, 3.0], [False, True, True, False]) == (1.0, 2.0)
    assert bracket([0.0, 1.0], [True, True]) == (1.0, np.inf)
    lo, hi = bracket([0.0, 1.0], [False, True])
    assert np.isnan(lo) and hi == 0.0


def test_payload_bisection_brackets_the_closed_form_mass(tmp_path, cli):
    """The reported bracket [lo, hi], at most `tolerance` wide, contains m* of the static torque."""
    (tmp_path / "arm1.urdf").write_text(URDF)
    (tmp_path / "p.toml").write_text(SCENARIO)
    proc = cli("payload", tmp_path / "p.toml", "--out", tmp_path / "out")
    assert proc.returncode == 0, proc.stderr
    from test_strict_json import assert_strict_files

    assert assert_strict_files(tmp_path / "out") >= 1  # payload.json: no NaN / Infinity tokens
    doc = json.loads((tmp_path / "out" / "payload.json").read_text())
    (case,) = doc["cases"]
    m_star = (TAU_MAX / G - M_LINK * L / 2) / L
    assert case["status"] == "bracketed"
    assert case["mass_lo_kg"] <= m_star <= case["mass_hi_kg"]
    assert case["mass_hi_kg"] - case["mass_lo_kg"] <= 0.002
    assert case["payload_kg"] == case["mass_lo_kg"]
    # 8 masses per round: [0, 4] in 7 steps, then 9x narrower per round until <= 2 g.
    assert case["rounds"] == 1 + int(np.ceil(np.log(4.0 / 7 / 0.002) / np.log(9)))
    assert len(case["evaluations"]) == 8 * case["rounds"]
    assert (tmp_path / "out" / "payload.csv").is_file()


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (("tolerance = 0.002", "tolerance = 0.0"), "payload.tolerance must be finite and > 0"),
        (("[payload]", "[payloadx]"), "no [payload] section"),
        (
            ("startup = 0.3", "startup = 5"),
            "payload.startup = 5 s leaves fewer than 2 samples of the 0.6 s run for the torque "
            "check; use a startup <= 0.599 s",
        ),
        (("startup = 0.3", "startup = 0.6"), "payload.startup = 0.6 s leaves fewer than 2"),
        (
            (
                "duration = 0.6\n[metrics]\ntransient = 0.3\n[payload]\n"
                "max_ee_rms = 1.0       # [m] only the torque decides\nstartup = 0.3\n",
                "duration = 0.2\n[metrics]\ntransient = 0.1\n[payload]\nmax_ee_rms = 1.0\n",
            ),
            "payload.startup = 0.5 s (the default) leaves fewer than 2 samples of the 0.2 s run",
        ),
    ],
)
def test_bad_payload_input_is_one_line(tmp_path, cli, edit, message):
    """A bad [payload] is one error line; nothing is written."""
    (tmp_path / "arm1.urdf").write_text(URDF)
    text = SCENARIO.replace(*edit)
    if edit[1] == "[payloadx]":
        text = text[: text.index("[payloadx]")]
    (tmp_path / "p.toml").write_text(text)
    proc = cli("payload", tmp_path / "p.toml", "--out", tmp_path / "out")
    assert proc.returncode == 1 and proc.stderr.count("\n") == 1
    assert message in proc.stderr and not (tmp_path / "out").exists()
