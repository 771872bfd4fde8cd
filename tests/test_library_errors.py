"""Library calls with bad arguments raise the package's own errors, each also a builtin.

Every case calls one public entry point with one bad argument and checks three things: the
error is the named smc_mm class (so ``except SmcMmError`` works), it is also the builtin a
caller would expect (``TypeError`` for a wrong type, ``ValueError`` for a bad value, ``OSError``
for a file), and its one-line message names the argument or value and what would be valid.
No Boost ``ArgumentError`` (with its C++ signature), ``AttributeError`` or numpy error escapes.
The good calls these are derived from run in ``test_the_good_calls_work``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from smc_mm import (
    ActuatorLimits,
    CirclePath,
    ComputedTorqueController,
    ConfigError,
    ModelVariant,
    PDGains,
    ResultFileError,
    RobotModel,
    SimulationConfig,
    SimulationDivergedError,
    SimulationResult,
    SlidingModeController,
    SmcGains,
    SmcMmError,
    StraightLinePath,
    TorqueSpeedLimit,
    compute_metrics,
    initial_state,
    joint_reference,
    load_scenario,
    simulate,
)
from smc_mm.errors import ArgumentTypeError
from smc_mm.ik import PinocchioIK

ROBOT = RobotModel()
CONFIG = SimulationConfig(duration=0.02)
LINE = StraightLinePath(speed=0.1)
CIRCLE = CirclePath(center=(0.85, 0.0, 0.3), radius=0.15, period=5.0)
REF = joint_reference(ROBOT, CONFIG.time_grid(), LINE, CIRCLE)
SMC = SlidingModeController(ROBOT, SmcGains())
LIMITS = ActuatorLimits.unlimited(ROBOT.coordinate_names)
Q0, V0 = initial_state(ROBOT, REF)
NAN, INF = math.nan, math.inf
T = ArgumentTypeError  # also a TypeError (and a ConfigError, so a ValueError)
C = ConfigError  # also a ValueError


def _sim(**kw):
    args = dict(
        plant=ROBOT, controller=SMC, reference=REF, actuators=LIMITS, config=CONFIG, q0=Q0, v0=V0
    )
    args.update(kw)
    return lambda: simulate(**args)


def _planar_q(c, s):
    q = Q0.copy()
    q[2:4] = (c, s)
    return q


# (id, call, our error, builtin, words the message must contain)
CASES = [
    # RobotModel and its methods
    ("robot_urdf_int", lambda: RobotModel(123), T, TypeError, ["urdf", "123", "str or Path"]),
    ("robot_urdf_empty", lambda: RobotModel(""), C, ValueError, ["urdf", "empty"]),
    ("robot_ee_none", lambda: RobotModel(ee_frame=None), T, TypeError, ["ee_frame", "None"]),
    ("robot_ee_int", lambda: RobotModel(ee_frame=3), T, TypeError, ["ee_frame", "3"]),
    ("robot_base_none", lambda: RobotModel(base=None), T, TypeError, ["base", "'planar'"]),
    ("robot_base_unknown", lambda: RobotModel(base="omni"), C, ValueError, ["'omni'", "planar"]),
    ("robot_variant", lambda: RobotModel(variant={}), T, TypeError, ["variant", "ModelVariant"]),
    ("mass_matrix_short", lambda: ROBOT.mass_matrix(np.zeros(3)), C, ValueError, ["q", "6"]),
    ("mass_matrix_text", lambda: ROBOT.mass_matrix("abc"), T, TypeError, ["q", "'abc'"]),
    ("fk_none", lambda: ROBOT.frame_position(None), T, TypeError, ["q", "None", "6 numbers"]),
    ("fk_frame_int", lambda: ROBOT.frame_position(Q0, 7), T, TypeError, ["frame", "7"]),
    ("fk_batch_1d", lambda: ROBOT.frame_positions(Q0), C, ValueError, ["qs", "(N, nq = 6)"]),
    ("integrate_dv", lambda: ROBOT.integrate(Q0, np.zeros(2)), C, ValueError, ["dv", "5"]),
    ("aba_tau", lambda: ROBOT.forward_dynamics(Q0, V0, [1, 2]), C, ValueError, ["tau", "5"]),
    ("rnea_a_text", lambda: ROBOT.inverse_dynamics(Q0, V0, ["a"] * 5), T, TypeError, ["'a'"]),
    ("jacobian_frame", lambda: ROBOT.frame_jacobian(Q0, ["ee"]), T, TypeError, ["frame"]),
    ("joint_index", lambda: ROBOT.joint_v_index(None), T, TypeError, ["name", "None"]),
    # ModelVariant, every field
    ("variant_scale_str", lambda: ModelVariant(mass_scale="2"), T, TypeError, ["mass_scale"]),
    ("variant_payload_bool", lambda: ModelVariant(payload_mass=True), T, TypeError, ["True"]),
    ("variant_radius_none", lambda: ModelVariant(payload_radius=None), T, TypeError, ["radius"]),
    ("variant_joints_list", lambda: ModelVariant(joint_mass_scale=[1]), T, TypeError, ["mapping"]),
    (
        "variant_joint_value",
        lambda: ModelVariant(joint_mass_scale={"joint_1": "x"}),
        T,
        TypeError,
        ["joint_mass_scale['joint_1']", "'x'"],
    ),
    ("variant_scale_nan", lambda: ModelVariant(mass_scale=NAN), C, ValueError, ["mass_scale"]),
    # SimulationConfig, every field
    ("config_duration_str", lambda: SimulationConfig(duration="10"), T, TypeError, ["duration"]),
    ("config_duration_bool", lambda: SimulationConfig(duration=True), T, TypeError, ["True"]),
    ("config_duration_inf", lambda: SimulationConfig(duration=INF), C, ValueError, ["duration"]),
    ("config_rate_none", lambda: SimulationConfig(control_rate=None), T, TypeError, ["rate"]),
    ("config_rate_nan", lambda: SimulationConfig(control_rate=NAN), C, ValueError, ["rate"]),
    ("config_integrator", lambda: SimulationConfig(integrator=4), T, TypeError, ["rk4"]),
    ("config_substeps", lambda: SimulationConfig(substeps=2.0), T, TypeError, ["substeps", ">= 1"]),
    ("config_max_speed", lambda: SimulationConfig(max_speed="x"), T, TypeError, ["max_speed"]),
    (
        "config_limit_factor",
        lambda: SimulationConfig(velocity_limit_factor=[10]),
        T,
        TypeError,
        ["velocity_limit_factor"],
    ),
    # actuators
    ("limit_stall_str", lambda: TorqueSpeedLimit("a", 1), T, TypeError, ["stall", "'a'"]),
    ("limit_slope_bool", lambda: TorqueSpeedLimit(5.0, True), T, TypeError, ["slope", "True"]),
    ("limit_constant", lambda: TorqueSpeedLimit.constant("5"), T, TypeError, ["tau_max"]),
    ("limits_ints", lambda: ActuatorLimits([1, 2]), T, TypeError, ["limits[0]", "TorqueSpeed"]),
    ("limits_str", lambda: ActuatorLimits("ab"), T, TypeError, ["limits", "sequence"]),
    (
        "limits_names",
        lambda: ActuatorLimits([TorqueSpeedLimit()], [3]),
        T,
        TypeError,
        ["names[0]", "3"],
    ),
    (
        "limits_repeated_name",
        lambda: ActuatorLimits([TorqueSpeedLimit()] * 2, ["a", "a"]),
        C,
        ValueError,
        ["repeats", "'a'"],
    ),
    (
        "limits_mapping_value",
        lambda: ActuatorLimits.from_mapping(ROBOT.coordinate_names, {"joint_1": 3}),
        T,
        TypeError,
        ["limits['joint_1']", "TorqueSpeedLimit"],
    ),
    ("limits_unlimited", lambda: ActuatorLimits.unlimited(5), T, TypeError, ["names", "5"]),
    # gains, every field
    ("smc_lam_bool", lambda: SmcGains(lam=True), T, TypeError, ["lambda", "True"]),
    ("smc_k_bool_list", lambda: SmcGains(k=[1.0, False]), T, TypeError, ["k", "False"]),
    ("smc_boundary_str", lambda: SmcGains(boundary="0.05"), T, TypeError, ["boundary"]),
    ("smc_switching_int", lambda: SmcGains(switching=1), T, TypeError, ["switching", "1"]),
    ("smc_lam_nan", lambda: SmcGains(lam=NAN), C, ValueError, ["lambda", "finite"]),
    ("pd_kp_bool", lambda: PDGains(kp=True), T, TypeError, ["kp", "True"]),
    ("pd_kd_none", lambda: PDGains(kd=None), T, TypeError, ["kd", "None"]),
    ("pd_omega_str", lambda: PDGains.critically_damped("fast"), T, TypeError, ["omega"]),
    # controllers
    (
        "smc_model_none",
        lambda: SlidingModeController(None, SmcGains()),
        T,
        TypeError,
        ["model", "RobotModel", "None"],
    ),
    (
        "ct_model_none",
        lambda: ComputedTorqueController(None, PDGains()),
        T,
        TypeError,
        ["model", "RobotModel"],
    ),
    ("smc_gains_type", lambda: SlidingModeController(ROBOT, PDGains()), T, TypeError, ["SmcGains"]),
    # paths
    ("line_speed_str", lambda: StraightLinePath(speed="1"), T, TypeError, ["speed", "m/s"]),
    ("line_heading_bool", lambda: StraightLinePath(heading=True), T, TypeError, ["heading"]),
    ("line_start_nan", lambda: StraightLinePath(start=(0, NAN)), C, ValueError, ["start"]),
    ("line_ramp_inf", lambda: StraightLinePath(ramp_time=INF), C, ValueError, ["ramp_time"]),
    ("circle_radius_str", lambda: CirclePath((0, 0, 0), "1", 1), T, TypeError, ["radius"]),
    ("circle_center_inf", lambda: CirclePath((0, INF, 0), 1, 1), C, ValueError, ["center"]),
    ("circle_period_nan", lambda: CirclePath((0, 0, 0), 1, NAN), C, ValueError, ["period"]),
    ("circle_plane_dict", lambda: CirclePath((0, 0, 0), 1, 1, plane={}), T, TypeError, ["plane"]),
    (
        "circle_moves_str",
        lambda: CirclePath((0, 0, 0), 1, 1, moves_with_base="yes"),
        T,
        TypeError,
        ["moves_with_base", "'yes'"],
    ),
    # joint_reference
    (
        "reference_times_decrease",
        lambda: joint_reference(ROBOT, [0.0, 0.2, 0.1], LINE, CIRCLE),
        C,
        ValueError,
        ["t must not decrease", "0.2", "0.1"],
    ),
    (
        "reference_times_nan",
        lambda: joint_reference(ROBOT, [0.0, NAN], LINE, CIRCLE),
        C,
        ValueError,
        ["t must be finite", "nan"],
    ),
    (
        "reference_times_text",
        lambda: joint_reference(ROBOT, ["0", "1"], LINE, CIRCLE),
        T,
        TypeError,
        ["t", "'0'"],
    ),
    (
        "reference_robot_none",
        lambda: joint_reference(None, [0.0], LINE, CIRCLE),
        T,
        TypeError,
        ["robot", "RobotModel"],
    ),
    (
        "reference_ee_path_none",
        lambda: joint_reference(ROBOT, [0.0], LINE, None),
        T,
        TypeError,
        ["ee_path", "evaluate"],
    ),
    (
        "reference_base_path_str",
        lambda: joint_reference(ROBOT, [0.0], "line", CIRCLE),
        T,
        TypeError,
        ["base_path", "'line'"],
    ),
    # initial_state
    (
        "initial_offset_length",
        lambda: initial_state(ROBOT, REF, z_offset=[0.1, 0.1]),
        C,
        ValueError,
        ["z_offset", "5 numbers", "joint_1", "(2,)"],
    ),
    (
        "initial_offset_text",
        lambda: initial_state(ROBOT, REF, zd_offset=["a"] * 5),
        T,
        TypeError,
        ["zd_offset", "'a'"],
    ),
    ("initial_robot", lambda: initial_state(None, REF), T, TypeError, ["robot", "None"]),
    ("initial_reference", lambda: initial_state(ROBOT, None), T, TypeError, ["reference"]),
    # simulate
    ("simulate_plant_none", _sim(plant=None), T, TypeError, ["plant", "RobotModel", "None"]),
    ("simulate_controller", _sim(controller="smc"), T, TypeError, ["controller", "'smc'"]),
    ("simulate_reference_none", _sim(reference=None), T, TypeError, ["reference", "None"]),
    (
        "simulate_actuators_list",
        _sim(actuators=[TorqueSpeedLimit()] * 5),
        T,
        TypeError,
        ["actuators", "ActuatorLimits"],
    ),
    ("simulate_config_dict", _sim(config={"duration": 1}), T, TypeError, ["config"]),
    ("simulate_metadata", _sim(metadata=["x"]), T, TypeError, ["metadata", "dict"]),
    ("simulate_q0_text", _sim(q0=["a"] * 6), T, TypeError, ["q0", "'a'", "6 numbers"]),
    ("simulate_disturbance", _sim(disturbance=3), T, TypeError, ["disturbance", "Disturbance"]),
    ("simulate_noise", _sim(noise="x"), T, TypeError, ["noise", "MeasurementNoise", "'x'"]),
    ("ik_robot_none", lambda: PinocchioIK(None), T, TypeError, ["robot", "RobotModel", "None"]),
    (
        "ik_target_short",
        lambda: PinocchioIK(ROBOT).solve_configuration([1.0, 2.0], [0.0, 0.0, 0.0]),
        C,
        ValueError,
        ["p_target", "3 numbers", "(2,)"],
    ),
    ("simulate_q0_none_entries", _sim(q0=[None] * 6), T, TypeError, ["q0", "None"]),
    ("simulate_q0_short", _sim(q0=np.zeros(5)), C, ValueError, ["q0", "6 numbers", "(5,)"]),
    ("simulate_v0_2d", _sim(v0=np.zeros((1, 5))), C, ValueError, ["v0", "5 numbers", "(1, 5)"]),
    ("simulate_v0_nan", _sim(v0=[0, 0, NAN, 0, 0]), C, ValueError, ["v0", "finite", "index 2"]),
    (
        "simulate_planar_not_unit",
        _sim(q0=_planar_q(5.0, 5.0)),
        C,
        ValueError,
        ["q0[2], q0[3] = (5, 5)", "norm 7.07107", "norm 1"],
    ),
    (
        "simulate_planar_slightly_off",
        _sim(q0=_planar_q(1.0 + 1e-6, 0.0)),
        C,
        ValueError,
        ["q0[2], q0[3]", "norm 1"],
    ),
    (
        "simulate_too_long",
        _sim(config=SimulationConfig(duration=1.0e9)),
        C,
        ValueError,
        ["would run out of memory", "needs about", "available"],
    ),
    # metrics, results, scenarios
    ("metrics_none", lambda: compute_metrics(None), T, TypeError, ["result", "SimulationResult"]),
    ("load_int", lambda: SimulationResult.load(123), T, TypeError, ["result path", "123"]),
    ("scenario_int", lambda: load_scenario(1), T, TypeError, ["scenario path", "1"]),
]


@pytest.mark.parametrize(
    ("call", "error", "builtin", "words"), [c[1:] for c in CASES], ids=[c[0] for c in CASES]
)
def test_bad_argument_raises_our_error_and_the_builtin(call, error, builtin, words):
    """The call raises our error class, also the builtin; one line naming the value."""
    with pytest.raises(SmcMmError) as info:
        call()
    exc = info.value
    assert type(exc) is error, (type(exc), exc)
    assert isinstance(exc, builtin)
    msg = str(exc)
    assert msg and "\n" not in msg and "C++" not in msg and "did not match" not in msg
    for word in words:
        assert word in msg, (word, msg)


def test_the_good_calls_work():
    """The calls the cases are derived from succeed (so each failure is its bad argument's)."""
    res = simulate(ROBOT, SMC, REF, LIMITS, CONFIG, Q0, V0)
    assert res.q.shape == (21, 6)
    assert ROBOT.mass_matrix([0, 0, 1, 0, 0, 0]).shape == (5, 5)  # a list is accepted
    assert ROBOT.frame_positions(res.q.tolist()).shape == (21, 3)
    assert initial_state(ROBOT, REF, z_offset=[0, 0, 0, 0.1, 0.1])[0].shape == (6,)
    assert SimulationConfig(max_speed=INF).max_speed == INF
    assert TorqueSpeedLimit(INF).kind == "unlimited"
    assert joint_reference(ROBOT, [0.0, 0.0, 0.1], LINE, CIRCLE).n == 3  # repeated instant
    q = _planar_q(math.cos(0.3), math.sin(0.3))
    assert simulate(ROBOT, SMC, REF, LIMITS, CONFIG, q, V0).q.shape == (21, 6)


def test_save_to_an_unwritable_place_names_the_users_path(tmp_path):
    """result.save into /proc raises ResultFileError (an OSError) naming that path, no temp file."""
    res = simulate(ROBOT, SMC, REF, LIMITS, CONFIG, Q0, V0)
    target = "/proc/smc_mm_result.npz"
    with pytest.raises(ResultFileError) as info:
        res.save(target)
    assert isinstance(info.value, OSError)
    msg = str(info.value)
    assert target in msg and ".tmp" not in msg
    with pytest.raises(ResultFileError, match="is a directory"):
        res.save(tmp_path)
    with pytest.raises(ArgumentTypeError, match="result path"):
        res.save(None)


def test_runaway_with_unlimited_max_speed_names_the_overflow():
    """With max_speed = inf the runaway message names the overflow, not 'inf exceeds inf'."""
    from smc_mm.engine.outcome import Runaway

    config = SimulationConfig(duration=0.01, max_speed=INF, velocity_limit_factor=INF)
    runaway = Runaway(ROBOT, config)
    V = np.zeros((3, 5))
    V[1, 3] = 1e200
    V[1, 4] = 1e200
    with pytest.raises(SimulationDivergedError) as info:
        runaway.raise_at(np.arange(3) * 0.001, np.zeros((3, 6)), V)
    msg = str(info.value)
    assert "inf exceeds inf" not in msg and "|v| = 1.41e+200" in msg and "overflows" in msg
    assert "t = 0.0010 s" in msg


def test_continuous_joint_cos_sin_must_be_unit(tmp_path):
    """A continuous joint's (cos, sin) of norm 2 in q0 is refused up front, naming the entries."""
    from bad_files import joint, urdf

    path = tmp_path / "continuous.urdf"
    path.write_text(
        urdf(joints={"joint_2": joint("joint_2", "link_1", "link_2", "continuous")}),
        encoding="utf-8",
    )
    robot = RobotModel(path, base="fixed")
    assert robot.nq == 3 and robot.nv == 2  # joint_2 takes (cos, sin) at q[1], q[2]
    config = SimulationConfig(duration=0.01)
    ref = joint_reference(
        robot,
        config.time_grid(),
        None,
        CirclePath((0.6, 0.3, 0.0), 0.1, 5.0, moves_with_base=False),
    )
    ctrl = SlidingModeController(robot, SmcGains())
    q0, v0 = initial_state(robot, ref)
    assert simulate(robot, ctrl, ref, config=config, q0=q0, v0=v0).q.shape == (11, 3)
    bad = q0.copy()
    bad[1:3] = (0.0, 2.0)
    with pytest.raises(ConfigError, match=r"q0\[1\], q0\[2\] = \(0, 2\) .* norm 2"):
        simulate(robot, ctrl, ref, config=config, q0=bad, v0=v0)
