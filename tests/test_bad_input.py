"""Bad input: a non-zero exit, one ``error:`` line naming the problem, no traceback, no output.

Every case runs the installed ``smc-mm`` console script (so a traceback or a message printed by a
C++ library would show) on a scenario derived from the packaged paper scenario, shortened to
0.5 s; the unmodified scenario runs cleanly (``test_the_base_scenario_runs``).
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from bad_files import good_result, joint, link, urdf, write_result

BROKEN_URDF = '<robot name="broken"><link name="base_link"></robot'


def _set(section: str, key: str, value):
    def mutate(d, tmp_path):
        d[section][key] = value

    return mutate


def _missing_urdf(d, tmp_path):
    d["robot"]["urdf"] = "no_such_robot.urdf"


def _malformed_urdf(d, tmp_path):
    (tmp_path / "broken.urdf").write_text(BROKEN_URDF, encoding="utf-8")
    d["robot"]["urdf"] = "broken.urdf"


def _no_limits(d):
    d["actuators"] = {"default": {"kind": "unlimited"}}


def _diverging_low_rate(d, tmp_path):
    # 10 Hz control of lambda = 50 1/s: lambda * Tc = 5 > 2, the sampled loop is unstable.
    d["simulation"].update(control_rate=10.0, duration=3.0)
    _no_limits(d)


def _diverging_sign(d, tmp_path):
    # sign switching with k = 1e6 rad/s^2 and no torque limit: 1000 rad/s after one period.
    d["controller"].update(switching="sign", k=1.0e6)
    _no_limits(d)


def _second_case_diverges(d, tmp_path):
    _no_limits(d)
    d["cases"] = [{"label": "fine"}, {"label": "runaway", "switching": "sign", "k": 1.0e6}]


def _unknown_key(path: str):
    def mutate(d, tmp_path):
        *tables, key = path.split(".")
        target = d
        for t in tables:
            target = target[t]
        target[key] = 1.0

    return mutate


def _unknown_case_key(d, tmp_path):
    d["cases"] = [{"label": "a", "lambda": 20.0}, {"label": "b", "kk": 5.0}]


# (id, mutation of the scenario dict, words the error line must contain)
BAD_SCENARIOS = [
    ("missing_urdf", _missing_urdf, ["URDF file not found", "no_such_robot.urdf"]),
    (
        "unknown_ee_frame",
        _set("robot", "ee_frame", "tool0"),
        ["unknown frame 'tool0'", "frames:", "ee", "link_2"],
    ),
    ("lambda_zero", _set("controller", "lambda", 0.0), ["lambda must be > 0", "0.0"]),
    ("lambda_negative", _set("controller", "lambda", -5.0), ["lambda must be > 0", "-5.0"]),
    (
        "lambda_one_coordinate_zero",
        _set("controller", "lambda", [50.0, 50.0, 50.0, 0.0, 50.0]),
        ["lambda must be > 0"],
    ),
    ("k_negative", _set("controller", "k", -1.0), ["k must be >= 0", "-1.0"]),
    ("boundary_zero", _set("controller", "boundary", 0.0), ["boundary (Phi) must be > 0", "0.0"]),
    ("boundary_negative", _set("controller", "boundary", -0.05), ["boundary (Phi) must be > 0"]),
    (
        "control_rate_zero",
        _set("simulation", "control_rate", 0.0),
        ["control_rate must be > 0", "0.0"],
    ),
    (
        "control_rate_negative",
        _set("simulation", "control_rate", -1000.0),
        ["control_rate must be > 0", "-1000.0"],
    ),
    ("duration_zero", _set("simulation", "duration", 0.0), ["duration must be a positive", "0.0"]),
    (
        "duration_negative",
        _set("simulation", "duration", -1.0),
        ["duration must be a positive", "-1.0"],
    ),
    (
        "unknown_switching",
        _set("controller", "switching", "signum"),
        ["unknown switching function 'signum'", "arctan, sat, sigmoid, sign, tanh"],
    ),
    ("unknown_key", _unknown_key("controller.lamda"), ["unknown key 'controller.lamda'", "lambda"]),
    (
        "unknown_key_simulation",
        _unknown_key("simulation.durration"),
        ["unknown key 'simulation.durration'", "duration"],
    ),
    ("unknown_key_top_level", _unknown_key("nmae"), ["unknown key 'nmae'", "name"]),
    ("unknown_key_in_case", _unknown_case_key, ["unknown key 'cases[1].kk'", "lambda"]),
    (
        "unknown_law",
        _set("controller", "law", "pid"),
        ["'pid'", "adaptive_smc, computed_torque, fuzzy_smc, integral_smc, smc, super_twisting"],
    ),
    (
        "unreachable_circle",
        _set("ee_path", "radius", 0.6),
        ["out of reach at t = 0.000 s", "distance 1.2000 m"],
    ),
    (
        "transient_longer_than_run",
        _set("metrics", "transient", 1.0),
        ["metrics.transient", "fewer than 2 samples"],
    ),
    (
        "radius_not_a_number",
        _set("ee_path", "radius", "big"),
        ["ee_path.radius must be a number", "'big'"],
    ),
    (
        "joint_mass_scale_not_a_number",
        _set("plant", "joint_mass_scale", {"joint_1": "x"}),
        ["plant.joint_mass_scale.joint_1 must be a number", "'x'"],
    ),
    # 1e15 samples of 8 bytes exceed any 64-bit address space: allocation fails at once.
    ("duration_too_long_to_sample", _set("simulation", "duration", 1.0e12), ["out of memory"]),
    ("diverging_low_rate", _diverging_low_rate, ["simulation diverged at t = "]),
    ("diverging_sign", _diverging_sign, ["simulation diverged at t = 0.0010 s"]),
    ("second_case_diverges", _second_case_diverges, ["simulation diverged at t = "]),
]


def assert_clean_failure(proc, tmp_path, out, *words):
    """Exit != 0, stderr is one line `error: ...` with `words`, no traceback, nothing written."""
    assert proc.returncode != 0
    assert "Traceback" not in proc.stdout + proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("error: ")
    for word in words:
        assert word in lines[0], (word, lines[0])
    assert not out.exists() or not [p for p in out.rglob("*") if p.is_file()]
    assert not list(tmp_path.rglob("*.tmp*"))
    assert not list(tmp_path.rglob("*.smc-mm-*"))  # no temporary or set-aside output folder
    return lines[0]


def _run_bad(cli, short_scenario, write_scenario, tmp_path, mutate, *extra):
    mutate(short_scenario, tmp_path)
    path = write_scenario(short_scenario, "bad")
    out = tmp_path / "out"
    return cli("run", path, "--out", out, "--no-replay", "--quiet", *extra), out


def test_the_base_scenario_runs(cli, short_scenario, write_scenario, tmp_path):
    """The unmodified short scenario exits 0 (so each failure below is its mutation's)."""
    path = write_scenario(short_scenario, "good")
    proc = cli("run", path, "--out", tmp_path / "out", "--no-replay", "--no-figures", "--quiet")
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "out" / "metrics.json").is_file()


@pytest.mark.parametrize(
    ("mutate", "words"), [c[1:] for c in BAD_SCENARIOS], ids=[c[0] for c in BAD_SCENARIOS]
)
def test_bad_scenario(cli, short_scenario, write_scenario, tmp_path, mutate, words):
    """A bad scenario fails cleanly with a message naming the bad value and what is valid."""
    proc, out = _run_bad(cli, short_scenario, write_scenario, tmp_path, mutate)
    assert_clean_failure(proc, tmp_path, out, *words)


def test_diverging_run_names_a_time_within_the_run(cli, short_scenario, write_scenario, tmp_path):
    """The 10 Hz run blows up: the message's time is a control instant inside (0, 3] s."""
    proc, out = _run_bad(cli, short_scenario, write_scenario, tmp_path, _diverging_low_rate)
    line = assert_clean_failure(proc, tmp_path, out, "diverged")
    t = float(re.search(r"t = (\d+\.\d+) s", line).group(1))
    assert 0 < t <= 3.0 and t * 10 == pytest.approx(round(t * 10))


def test_unreachable_later_names_the_time(cli, short_scenario, write_scenario, tmp_path):
    """A world-fixed circle left behind by the base: the time and distance of the first miss.

    Truth: joint 1 is at (0.25 + V t, 0) in the world (base on the x axis, yaw 0), the target at
    c + r (cos 2 pi t / T, sin 2 pi t / T); the arm reaches L1 + L2 = 1.0 m.
    """
    v, c, r, period = 0.3, 0.55, 0.15, 5.0
    short_scenario["base_path"]["speed"] = v
    short_scenario["ee_path"].update(center=[c, 0.0, 0.3], moves_with_base=False)
    short_scenario["simulation"]["duration"] = 6.0
    path = write_scenario(short_scenario, "left_behind")
    out = tmp_path / "out"
    proc = cli("run", path, "--out", out, "--no-replay", "--quiet")
    line = assert_clean_failure(proc, tmp_path, out, "out of reach at t = ", "distance")

    t = np.arange(6001) * 1e-3
    theta = 2 * math.pi * t / period
    dist = np.hypot(c + r * np.cos(theta) - (0.25 + v * t), r * np.sin(theta))
    first = int(np.argmax(dist > 1.0))
    got_t, got_d = map(float, re.search(r"t = (\d+\.\d+) s: distance (\d+\.\d+) m", line).groups())
    assert got_t == pytest.approx(t[first], abs=1e-3)
    assert got_d == pytest.approx(dist[first], abs=1e-4)


def test_progress_lines_then_one_error_line(cli, short_scenario, write_scenario, tmp_path):
    """Without --quiet stderr holds only the progress lines and, last, the one error line."""
    _second_case_diverges(short_scenario, tmp_path)
    path = write_scenario(short_scenario, "bad")
    proc = cli("run", path, "--out", tmp_path / "out", "--no-replay")
    assert proc.returncode == 1
    lines = proc.stderr.splitlines()
    assert [x for x in lines if x.startswith("error: ")] == lines[-1:]
    assert all(re.fullmatch(r"\[\d/2\] simulating .*", x) for x in lines[:-1])
    assert not (tmp_path / "out").exists()


def test_malformed_urdf(cli, short_scenario, write_scenario, tmp_path):
    """A malformed URDF: one line naming the file (urdfdom's own stderr report folded in)."""
    proc, out = _run_bad(cli, short_scenario, write_scenario, tmp_path, _malformed_urdf)
    assert_clean_failure(proc, tmp_path, out, "cannot parse URDF", "broken.urdf")


def test_malformed_toml(cli, tmp_path):
    """Malformed TOML: the message names the file and the line."""
    path = tmp_path / "broken.toml"
    path.write_text('name = "broken"\n[robot\nbase = "planar"\n', encoding="utf-8")
    out = tmp_path / "out"
    proc = cli("run", path, "--out", out)
    assert_clean_failure(proc, tmp_path, out, "broken.toml", "malformed TOML", "line 2")


def test_missing_scenario_file(cli, tmp_path):
    """A scenario path that does not exist."""
    out = tmp_path / "out"
    proc = cli("run", tmp_path / "missing.toml", "--out", out)
    assert_clean_failure(proc, tmp_path, out, "scenario file not found", "missing.toml")


def test_missing_result_file_for_replay(cli, tmp_path):
    """`smc-mm replay` of a result file that does not exist writes no HTML."""
    out = tmp_path / "out"
    proc = cli("replay", tmp_path / "missing.npz", "--html", out / "replay.html")
    assert_clean_failure(proc, tmp_path, out, "result file not found", "missing.npz")


def test_damaged_result_file_for_replay(cli, tmp_path):
    """`smc-mm replay` of a file that is not a result names the file."""
    bad = tmp_path / "damaged.npz"
    bad.write_bytes(bytes(range(256)) * 4)
    out = tmp_path / "out"
    proc = cli("replay", bad, "--html", out / "replay.html")
    assert_clean_failure(proc, tmp_path, out, "damaged.npz", "result file")


def test_out_is_an_existing_file(cli, tmp_path):
    """`--out` naming a file: refused before any run, the file is left as it was."""
    target = tmp_path / "taken"
    target.write_text("keep me", encoding="utf-8")
    proc = cli("paper", "--out", target)
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    assert proc.stderr.splitlines()[-1] == f"error: --out {target} exists and is not a folder"
    assert target.read_text(encoding="utf-8") == "keep me"


@pytest.mark.parametrize(
    ("option", "words"),
    [
        (["replay", "RESULT", "--html", "OUT/replay.html", "--fps", "0"], ["--fps", "positive"]),
        (
            ["replay", "RESULT", "--html", "OUT/replay.html", "--speed", "-1"],
            ["--speed", "positive"],
        ),
        (["paper", "--out", "OUT", "--replay-fps", "0"], ["--replay-fps must be > 0"]),
    ],
    ids=["replay_fps", "replay_speed", "paper_replay_fps"],
)
def test_bad_option_value(cli, tmp_path, option, words):
    """A non-positive frame rate or speed is refused before anything is simulated or written."""
    (tmp_path / "result.npz").write_bytes(b"")  # never read: the options are checked first
    out = tmp_path / "out"
    args = [
        a.replace("RESULT", str(tmp_path / "result.npz")).replace("OUT", str(out)) for a in option
    ]
    assert_clean_failure(cli(*args), tmp_path, out, *words)


# -- issue 6 section 2: the inputs that escaped, as classes (one CLI run per class member) --
def _urdf_file(text: str):
    def mutate(d, tmp_path):
        (tmp_path / "robot.urdf").write_text(text, encoding="utf-8")
        d["robot"].update(urdf="robot.urdf", base="fixed", ee_frame="ee")
        d.pop("base_path")
        d["ee_path"].update(center=[0.6, 0.3, 0.0], moves_with_base=False)
        d["actuators"] = {"default": {"kind": "unlimited"}}

    return mutate


def _urdf_dir(d, tmp_path):
    (tmp_path / "robot.urdf").mkdir()
    d["robot"]["urdf"] = "robot.urdf"


def _nested(section: str, key: str, sub: str, value):
    def mutate(d, tmp_path):
        d[section][key] = {sub: value}

    return mutate


def _actuator(joint: str, **values):
    def mutate(d, tmp_path):
        d["actuators"][joint] = {"kind": "torque_speed", "stall": 5.0, "slope": 1.0, **values}

    return mutate


def _fixed_with_base_path(d, tmp_path):
    d["robot"]["base"] = "fixed"


ESCAPED_SCENARIOS = [
    (
        "offset_nan",
        _nested("initial", "offset", "joint_1", math.nan),
        ["initial.offset.joint_1 must be a finite number, got nan"],
    ),
    (
        "rate_offset_inf",
        _nested("initial", "rate_offset", "joint_1", math.inf),
        ["initial.rate_offset.joint_1 must be a finite number, got inf"],
    ),
    (
        "actuator_stall_nan",
        _actuator("joint_2", stall=math.nan),
        ["actuators.joint_2.stall must be a finite number, got nan"],
    ),
    (
        "ee_center_minus_inf",
        _set("ee_path", "center", [0.85, -math.inf, 0.3]),
        ["ee_path.center[1] must be a finite number, got -inf"],
    ),
    (
        "disturbance_amplitude_nan",
        lambda d, tmp_path: d.update(disturbance={"amplitude": math.nan}),
        ["disturbance.amplitude must be a finite number, got nan"],
    ),
    (
        "fixed_base_with_base_path",
        _fixed_with_base_path,
        ["robot.base is 'fixed'", "a fixed base takes no base path"],
    ),
    (
        # 2e7 s at 1 kHz needs terabytes on any machine: refused at once, with the estimate
        "duration_cannot_fit",
        _set("simulation", "duration", 2.0e7),
        ["simulation.duration = 2e+07 s", "would run out of memory", "needs about", "available"],
    ),
    ("urdf_is_a_directory", _urdf_dir, ["robot.urdf is a directory"]),
    (
        "urdf_closed_loop",
        _urdf_file(urdf(extra=joint("joint_3", "base", "link_2"))),
        ["closed kinematic loop", "'link_2' has two parents"],
    ),
    (
        "urdf_negative_izz",
        _urdf_file(urdf(links={"link_1": link("link_1", izz="-0.02")})),
        ["link 'link_1'", "izz=-0.02"],
    ),
    (
        "urdf_massless_leaf",
        _urdf_file(urdf(links={"link_2": link("link_2", None)})),
        ["joint 'joint_2' moves link 'link_2'", "singular"],
    ),
    (
        "urdf_zero_axis",
        _urdf_file(urdf(joints={"joint_1": joint("joint_1", "base", "link_1", axis="0 0 0")})),
        ["joint 'joint_1' has a zero axis"],
    ),
]


@pytest.mark.parametrize(
    ("mutate", "words"),
    [c[1:] for c in ESCAPED_SCENARIOS],
    ids=[c[0] for c in ESCAPED_SCENARIOS],
)
def test_escaped_scenario(cli, short_scenario, write_scenario, tmp_path, mutate, words):
    """Inputs that used to escape (NaN, loops, bad physics, ...) fail with one clean line."""
    proc, out = _run_bad(cli, short_scenario, write_scenario, tmp_path, mutate)
    assert_clean_failure(proc, tmp_path, out, *words)


def test_inline_urdf_base_scenario_runs(cli, short_scenario, write_scenario, tmp_path):
    """The fixed-arm scenario of the URDF cases runs with the unchanged inline URDF."""
    _urdf_file(urdf())(short_scenario, tmp_path)
    path = write_scenario(short_scenario, "good")
    proc = cli("run", path, "--out", tmp_path / "out", "--no-replay", "--no-figures", "--quiet")
    assert proc.returncode == 0, proc.stderr


@pytest.mark.parametrize("kind", ["arrays", "inline_tables"])
def test_toml_nested_1000_deep(cli, tmp_path, kind):
    """A scenario nested 1000 deep: one line naming the file and line, no RecursionError."""
    path = tmp_path / "deep.toml"
    n = 1000
    deep = "[" * n + "]" * n if kind == "arrays" else "{ a = " * n + "1" + " }" * n
    path.write_text(f'name = "deep"\nx = {deep}\n', encoding="utf-8")
    out = tmp_path / "out"
    line = assert_clean_failure(cli("run", path, "--out", out), tmp_path, out, "deep.toml")
    assert "line 2" in line and "deeper than 32 levels" in line


@pytest.mark.parametrize("command", ["run", "replay"])
def test_a_directory_as_the_input_file(cli, tmp_path, command):
    """A directory given as the scenario or the replay file: one line saying it is a directory."""
    given = tmp_path / ("scenario.toml" if command == "run" else "result.npz")
    given.mkdir()
    out = tmp_path / "out"
    args = ["--out", out] if command == "run" else ["--html", out / "replay.html"]
    proc = cli(command, given, *args)
    assert_clean_failure(proc, tmp_path, out, str(given), "is a directory")


@pytest.fixture(scope="module")
def good_result_file(tmp_path_factory):
    """A valid result file to damage."""
    path = tmp_path_factory.mktemp("result") / "good.npz"
    good_result().save(path)
    return path


def _drop_variant(arr, hdr):
    del hdr["metadata"]["robot"]["variant"]


def _robot_string(arr, hdr):
    hdr["metadata"]["robot"] = "mm2link"


def _variant_unknown_key(arr, hdr):
    hdr["metadata"]["robot"]["variant"]["colour"] = "red"


def _all_nan(name):
    def mutate(arr, hdr):
        arr[name][:] = np.nan

    return mutate


def _one_coordinate(arr, hdr):
    hdr["coordinate_names"] = ["x"]


BAD_RESULTS = [
    ("no_variant", _drop_variant, ["header lacks the field metadata.robot.variant"]),
    ("robot_is_a_string", _robot_string, ["metadata.robot must be a table", "'mm2link'"]),
    ("unknown_variant_key", _variant_unknown_key, ["metadata.robot.variant.colour", "valid:"]),
    ("q_all_nan", _all_nan("q"), ["array q must hold finite numbers", "sample 0"]),
    ("ee_pos_all_nan", _all_nan("ee_pos"), ["array ee_pos must hold finite numbers"]),
    ("one_coordinate_name", _one_coordinate, ["must have shape (N, nv = 1)"]),
]


@pytest.mark.parametrize(
    "mutate, words", [c[1:] for c in BAD_RESULTS], ids=[c[0] for c in BAD_RESULTS]
)
def test_replay_of_a_bad_result(cli, good_result_file, tmp_path, mutate, words):
    """`smc-mm replay` of a damaged result names the field; no HTML is written."""
    bad = write_result(good_result_file, tmp_path / "bad.npz", mutate)
    out = tmp_path / "out"
    proc = cli("replay", bad, "--html", out / "replay.html")
    assert_clean_failure(proc, tmp_path, out, "bad.npz", *words)


def test_replay_of_the_undamaged_copy(cli, good_result_file, tmp_path):
    """The copy the bad results derive from replays (so each failure is its damage's)."""
    copy = write_result(good_result_file, tmp_path / "copy.npz", lambda arr, hdr: None)
    proc = cli("replay", copy, "--html", tmp_path / "replay.html")
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "replay.html").is_file()
