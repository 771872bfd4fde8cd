"""Batched lockstep simulation: each case equals its single run and does not depend on the batch."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from smc_mm.actuators import PAPER_ARM_LIMITS, ActuatorLimits
from smc_mm.batch import BatchCase, simulate_batch
from smc_mm.controllers import PDGains, SmcGains
from smc_mm.errors import ConfigError, SimulationDivergedError
from smc_mm.metrics import compute_metrics
from smc_mm.reference import joint_reference
from smc_mm.robot import ModelVariant, RobotModel
from smc_mm.robustness import Disturbance, MeasurementNoise
from smc_mm.simulator import SimulationConfig, initial_state, simulate
from smc_mm.trajectories import CirclePath, StraightLinePath

LINE = StraightLinePath(speed=0.1)
CIRCLE = CirclePath(center=(0.85, 0.0, 0.3), radius=0.15, period=5.0)
PAPER_OFFSET = (0.0, 0.0, 0.0, 0.1, 0.1)
CONFIG = SimulationConfig(duration=0.4)


@pytest.fixture(scope="module")
def paper():
    """The paper robot, its 0.4 s reference and Eq. 23's limits."""
    robot = RobotModel()
    ref = joint_reference(robot, CONFIG.time_grid(), LINE, CIRCLE)
    limits = ActuatorLimits.from_mapping(
        robot.coordinate_names, dict(zip(robot.arm_joint_names, PAPER_ARM_LIMITS))
    )
    return robot, ref, limits


def single(robot, ref, limits, config, case: BatchCase):
    """The same case through simulate(): the truth a batched case must reproduce."""
    plant = robot.with_variant(case.plant)
    nominal = robot.with_variant(case.nominal)
    q0, v0 = initial_state(plant, ref, case.z_offset, case.zd_offset)
    return simulate(
        plant,
        case.controller(nominal),
        ref,
        limits,
        config,
        q0,
        v0,
        disturbance=case.disturbance,
        noise=case.noise,
    )


def assert_same_run(a, b, atol):
    """States, sliding variables and the ee path agree to atol; torques to atol per unit of torque.

    Torques are compared relative to their scale: the sliding-mode law's gain on the state is
    about k (2/pi) lambda / Phi * M ~ 4e5 N/m on the 60 kg base, so a 1e-14 m difference in
    the state (the batched ABA's WORLD convention versus the single run's LOCAL one) shows as
    ~4e-9 N of command.
    """
    for name in ("q", "v", "ee_pos", "s", "tau_cmd", "tau_applied"):
        x, y = getattr(a, name), getattr(b, name)
        tol = atol * max(1.0, float(np.abs(y).max())) if name.startswith("tau") else atol
        np.testing.assert_allclose(x, y, rtol=0, atol=tol, err_msg=name)


def assert_bitwise(a, b):
    """Every recorded signal is the same array, bit for bit."""
    for name in ("q", "v", "tau_cmd", "tau_applied", "tau_limit", "z", "s", "ee_pos"):
        assert np.array_equal(getattr(a, name), getattr(b, name), equal_nan=True), name


STATISTICS_TOLERANCE = {
    "ee_rms": ("rel", 0.05),
    "chattering_index": ("rel", 0.05),
    "saturated_share": ("abs", 0.05),
    "torque_rms": ("rel", 0.03),
}
"""Tolerances of two runs of one chaotic case whose last bits differ.

Measured on the 0.4 s paper cases (20, 50), (50, 100) and (100, 100): moving the start by
random 1e-12 rad (8 seeded draws, far below any physical meaning) spreads the ee RMS by
+-1 %, the chattering index by +-1.2 %, the saturated share by +-0.014 and the torque RMS
by +-0.5 %.  The tolerances are 3-5 times those spreads.
"""


def run_statistics(res) -> dict[str, np.ndarray]:
    """ee RMS after 0.1 s [m]; per arm joint: chattering index, saturated share, torque RMS."""
    metrics = compute_metrics(res, 0.1)
    arm = [res.coordinate_names.index(n) for n in metrics.joint_names]
    clipped = res.tau_cmd[:, arm] != res.tau_applied[:, arm]
    return {
        "ee_rms": np.array([metrics.ee_rms_error_m]),
        "chattering_index": np.array(metrics.chattering_index),
        "saturated_share": clipped.mean(axis=0),
        "torque_rms": np.sqrt(np.mean(res.tau_applied[:, arm] ** 2, axis=0)),
    }


def assert_same_statistics(a, b, label: str) -> None:
    """Two runs of one chaotic case agree in every statistic to STATISTICS_TOLERANCE."""
    sa, sb = run_statistics(a), run_statistics(b)
    for name, (kind, tol) in STATISTICS_TOLERANCE.items():
        rtol, atol = (tol, 0.0) if kind == "rel" else (0.0, tol)
        np.testing.assert_allclose(sa[name], sb[name], rtol=rtol, atol=atol, err_msg=(label, name))


SMOOTH_CASES = [
    BatchCase("smc", SmcGains(50.0, 10.0, 0.05), z_offset=PAPER_OFFSET, label="paper (50, 10)"),
    BatchCase("computed_torque", PDGains.critically_damped(20.0), z_offset=PAPER_OFFSET),
    BatchCase("computed_torque", PDGains(100.0, 20.0), zd_offset=(0.0, 0.0, 0.1, 0.2, -0.2)),
    BatchCase(
        "smc",
        SmcGains(30.0, 5.0, 0.1, "tanh"),
        plant=ModelVariant(mass_scale=1.2, payload_mass=0.5),
        z_offset=(0.01, -0.02, 0.03, 0.05, 0.02),
        label="mass error",
    ),
    BatchCase(
        "smc",
        SmcGains(50.0, 10.0, 0.05, "sat"),
        disturbance=Disturbance(constant={"joint_1": 0.5}, amplitude=0.3, frequency=3.0),
        noise=MeasurementNoise(q_std=1e-4, v_std=1e-3, seed=5),
        label="disturbed",
    ),
]


def test_smooth_cases_equal_their_single_runs(paper):
    """Unsaturated SMC, computed torque, a mass/payload error and a disturbed noisy case: 1e-9.

    This tight tolerance does not rest on last-bit rounding: these loops have no chattering
    (the switching function stays inside its boundary layer, or there is none), so they
    contract and a rounding difference decays instead of growing.  Measured between the two
    engines: at most 1e-13 in q and v (up to 2e-13 with sub-steps), 4 orders of magnitude
    inside 1e-9, however the last bits of the two paths round.
    """
    robot, ref, limits = paper
    batch = simulate_batch(robot, ref, limits, CONFIG, SMOOTH_CASES)
    for case, res in zip(SMOOTH_CASES, batch):
        truth = single(robot, ref, limits, CONFIG, case)
        assert_same_run(res, truth, atol=1e-9)
        assert res.metadata["case"]["label"] == case.label
        assert res.metadata["controller"] == truth.metadata["controller"]
        assert res.metadata["robot"] == truth.metadata["robot"]
        assert res.metadata["disturbance"] == truth.metadata["disturbance"]
        assert res.metadata["noise"] == truth.metadata["noise"]


@pytest.mark.parametrize(
    "config",
    [
        SimulationConfig(duration=0.2, integrator="rk4"),
        SimulationConfig(duration=0.2, substeps=3),
    ],
    ids=["rk4", "euler-3-substeps"],
)
def test_rk4_and_substeps_equal_their_single_runs(paper, config):
    """The batched RK4 and sub-stepped Euler follow the single run's integrator to 1e-9."""
    robot, _, limits = paper
    ref = joint_reference(robot, config.time_grid(), LINE, CIRCLE)
    cases = SMOOTH_CASES[:2] + SMOOTH_CASES[4:]
    for case, res in zip(cases, simulate_batch(robot, ref, limits, config, cases)):
        assert_same_run(res, single(robot, ref, limits, config, case), atol=1e-9)


def test_fixed_base_cases_equal_their_single_runs():
    """On a fixed-base arm (no planar joint) batched cases equal their single runs to 1e-9."""
    robot = RobotModel(base="fixed")
    config = SimulationConfig(duration=0.3)
    ref = joint_reference(robot, config.time_grid(), None, CirclePath((0.6, 0.0, 0.3), 0.15, 5.0))
    cases = [
        BatchCase("smc", SmcGains(20.0, 5.0), z_offset=(0.1, -0.1)),
        BatchCase("computed_torque", PDGains(400.0, 40.0), nominal=ModelVariant(mass_scale=0.8)),
    ]
    for case, res in zip(cases, simulate_batch(robot, ref, None, config, cases)):
        assert_same_run(res, single(robot, ref, None, config, case), atol=1e-9)


def test_a_case_alone_reproduces_its_batched_run_bit_for_bit(paper):
    """Any case re-run alone (N = 1) gives the very bits it had in a mixed batch of 12.

    The batch mixes laws, switching functions, plant and nominal variants, disturbances and
    noise, and includes the chaotic saturated paper case (100, 100), where any change in the
    float operations would grow into visible differences.  Bit equality here does not
    depend on the machine: both sides run the same code, so the same float operations in
    the same order, on the same machine; it fails only if an operation mixes lanes or
    depends on the batch size.
    """
    robot, ref, limits = paper
    cases = list(SMOOTH_CASES) + [
        BatchCase("smc", SmcGains(100.0, 100.0, 0.05), z_offset=PAPER_OFFSET, label="(100, 100)"),
        BatchCase("smc", SmcGains(20.0, 50.0, 0.05, "sign"), z_offset=PAPER_OFFSET),
        BatchCase("smc", SmcGains(50.0, 100.0, 0.05, "sigmoid"), z_offset=PAPER_OFFSET),
        BatchCase(
            "smc",
            SmcGains(100.0, 100.0, 0.05),
            plant=ModelVariant(payload_mass=1.0),
            nominal=ModelVariant(mass_scale=1.1),
            z_offset=PAPER_OFFSET,
        ),
        BatchCase("computed_torque", PDGains(900.0, 60.0), plant=ModelVariant(payload_mass=1.0)),
        BatchCase(
            "smc",
            SmcGains(100.0, 100.0, 0.05),
            z_offset=PAPER_OFFSET,
            noise=MeasurementNoise(q_std={"base_yaw": 1e-3, "joint_2": 1e-3}, seed=1),
        ),
        BatchCase(
            "smc",
            SmcGains(70.0, 40.0, 0.05),
            disturbance=Disturbance(noise_std=2.0, bandwidth=20.0, seed=4),
        ),
    ]
    batch = simulate_batch(robot, ref, limits, CONFIG, cases)
    for i in (5, 6, 8, 10, 11, 3, 0):
        alone = simulate_batch(robot, ref, limits, CONFIG, [cases[i]])[0]
        assert_bitwise(alone, batch[i])
    # Order in the batch does not matter either.
    flipped = simulate_batch(robot, ref, limits, CONFIG, cases[::-1])[::-1]
    for a, b in zip(flipped, batch):
        assert_bitwise(a, b)


SATURATED_CASES = [
    BatchCase("smc", SmcGains(20.0, 50.0, 0.05), z_offset=PAPER_OFFSET, label="paper (20, 50)"),
    BatchCase("smc", SmcGains(50.0, 100.0, 0.05), z_offset=PAPER_OFFSET, label="paper (50, 100)"),
    BatchCase("smc", SmcGains(100.0, 100.0, 0.05), z_offset=PAPER_OFFSET, label="paper (100, 100)"),
    BatchCase("smc", SmcGains(20.0, 50.0, 0.05, "sign"), z_offset=PAPER_OFFSET, label="sign"),
    BatchCase(
        "smc",
        SmcGains(100.0, 100.0, 0.05),
        plant=ModelVariant(payload_mass=1.0),
        nominal=ModelVariant(mass_scale=1.1),
        z_offset=PAPER_OFFSET,
        label="payload",
    ),
]


def test_saturated_cases_agree_with_their_single_runs_in_statistics(paper):
    """Saturated, chattering cases: batched and single runs give the same run statistics.

    Their trajectories are not compared: a chattering saturated start-up amplifies a last-bit
    difference (on one machine the (50, 100) case parts by 1.7e-8 in v within 35 ms, the
    (100, 100) case by 1e-2 in q by t = 0.1 s), and the last bits depend on the machine.
    The tolerances of :func:`assert_same_statistics` hold whatever those bits are. The cases
    of a slightly different law (lambda 10 % lower) must fail them, so they discriminate.
    """
    robot, ref, limits = paper
    batch = simulate_batch(robot, ref, limits, CONFIG, SATURATED_CASES)
    for case, res in zip(SATURATED_CASES, batch):
        truth = single(robot, ref, limits, CONFIG, case)
        assert max(run_statistics(truth)["saturated_share"]) > 0.1, case.label
        assert_same_statistics(res, truth, case.label)
    for case, res in zip(SATURATED_CASES[1:3], batch[1:3]):
        near = dataclasses.replace(
            case, gains=dataclasses.replace(case.gains, lam=0.9 * case.gains.lam)
        )
        with pytest.raises(AssertionError):
            assert_same_statistics(res, single(robot, ref, limits, CONFIG, near), near.label)


@pytest.mark.parametrize(
    ("config", "reason"),
    [
        (
            SimulationConfig(duration=0.4, max_speed=50.0, velocity_limit_factor=math.inf),
            "exceeds max_speed = 50",
        ),
        (SimulationConfig(duration=0.4), "exceeds 10 x its URDF velocity limit 2.6875"),
    ],
    ids=["max_speed", "joint_speed_limit"],
)
def test_a_diverging_case_is_dropped_and_the_others_go_on(paper, config, reason):
    """A runaway case gets simulate's error (same time, same words); the others equal N = 1 runs."""
    robot, ref, limits = paper
    boom = BatchCase(
        "smc",
        SmcGains(50.0, 10.0),
        disturbance=Disturbance(constant={"joint_2": 2000.0}),
        label="boom",
    )
    cases = [SMOOTH_CASES[0], boom, SMOOTH_CASES[1], SMOOTH_CASES[4]]
    batch = simulate_batch(robot, ref, limits, config, cases)
    assert isinstance(batch[1], SimulationDivergedError)
    with pytest.raises(SimulationDivergedError) as single_error:
        single(robot, ref, limits, config, boom)
    assert str(batch[1]) == str(single_error.value)
    assert reason in str(batch[1])
    for i in (0, 2, 3):
        assert_bitwise(batch[i], simulate_batch(robot, ref, limits, config, [cases[i]])[0])


def test_collect_receives_each_outcome_in_order(paper):
    """collect(i, outcome) is called once per case, in order, and its returns are the list."""
    robot, ref, limits = paper
    config = SimulationConfig(duration=0.05)
    short = joint_reference(robot, config.time_grid(), LINE, CIRCLE)
    seen = []
    out = simulate_batch(
        robot,
        short,
        limits,
        config,
        SMOOTH_CASES[:3],
        collect=lambda i, r: seen.append(i) or float(r.q[-1, 0]),
    )
    assert seen == [0, 1, 2]
    assert all(isinstance(x, float) for x in out)


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"law": "pid"}, r"unknown control law 'pid'; valid: (\w+, )*computed_torque, (\w+, )*smc"),
        ({"law": "smc", "gains": PDGains()}, "law 'smc' needs SmcGains, got PDGains"),
        ({"plant": 2.0}, "plant must be a ModelVariant"),
        ({"z_offset": [0.0, float("nan")]}, "z_offset must be a list of finite numbers"),
        ({"noise": 0.1}, "noise must be a MeasurementNoise"),
    ],
)
def test_bad_batch_case_is_a_config_error(kwargs, fragment):
    """A malformed BatchCase raises ConfigError naming the bad value."""
    with pytest.raises(ConfigError, match=fragment):
        BatchCase(**kwargs)


def test_bad_batch_arguments_are_config_errors(paper):
    """No cases, a bad thread count or an offset of the wrong length: ConfigError, no run."""
    robot, ref, limits = paper
    with pytest.raises(ConfigError, match="non-empty list of BatchCase"):
        simulate_batch(robot, ref, limits, CONFIG, [])
    with pytest.raises(ConfigError, match="num_threads must be an integer >= 1, got 0"):
        simulate_batch(robot, ref, limits, CONFIG, SMOOTH_CASES[:1], num_threads=0)
    with pytest.raises(ConfigError, match="case 0: z_offset has 2 entries, the robot nv=5"):
        simulate_batch(robot, ref, limits, CONFIG, [BatchCase(z_offset=(0.1, 0.1))])


def test_diff_drive_cases_run_batched_as_their_single_runs():
    """A differential-drive robot runs batched (per-lane path) as simulate runs it.

    The smooth (50, 10) and computed-torque cases agree to 1e-9; the saturated (100, 100)
    case with a payload and a disturbance (saturated share 0.8 and 0.96 on the arm joints)
    in its statistics (1e-12 m changes of its start move them by < 1e-5 relative here).
    """
    from smc_mm.resources import packaged_urdf

    robot = RobotModel(packaged_urdf("mm2link_diffdrive.urdf"), "diff_drive")
    config = SimulationConfig(duration=0.3)
    ref = joint_reference(robot, config.time_grid(), LINE, CIRCLE)
    limits = ActuatorLimits.from_mapping(
        robot.coordinate_names, dict(zip(robot.arm_joint_names, PAPER_ARM_LIMITS))
    )
    offset = np.zeros(robot.nv)
    offset[robot.arm_v_index] = 0.1
    cases = [
        BatchCase("smc", SmcGains(50.0, 10.0, 0.05), z_offset=offset),
        BatchCase("computed_torque", PDGains.critically_damped(20.0), z_offset=offset),
        BatchCase(
            "smc",
            SmcGains(100.0, 100.0, 0.05),
            plant=ModelVariant(payload_mass=0.5),
            z_offset=offset,
            disturbance=Disturbance(amplitude={"joint_1": 0.5}, frequency=2.0),
        ),
    ]
    batch = simulate_batch(robot, ref, limits, config, cases)
    for case, res in zip(cases[:2], batch):
        assert_same_run(res, single(robot, ref, limits, config, case), atol=1e-9)
    assert_same_statistics(batch[2], single(robot, ref, limits, config, cases[2]), "(100, 100)")


@pytest.mark.parametrize("check", ["max_speed", "velocity_limit_factor"])
def test_a_runaway_in_the_last_steps_is_caught_at_the_final_check(paper, check):
    """Divergence first visible after the last multiple-of-16 check: both engines stop at it.

    The runs check every 16 steps and at the end; here the 0.2 s run (201 samples, the last
    at 200 = 12 x 16 + 8) exceeds the limit only after sample 192, so only the final check
    sees it.  The limit is set between the largest checked speed and the final one of the
    unchecked run; the batch must raise simulate's very error (same time, same words).
    """
    robot, _, limits = paper
    free = SimulationConfig(duration=0.2, max_speed=math.inf, velocity_limit_factor=math.inf)
    ref = joint_reference(robot, free.time_grid(), LINE, CIRCLE)
    case = BatchCase(
        "smc", SmcGains(50.0, 10.0), disturbance=Disturbance(constant={"joint_2": 40.0})
    )
    run = single(robot, ref, limits, free, case)
    n = len(run.t)
    assert (n - 1) % 16 != 0
    j2 = robot.coordinate_names.index("joint_2")
    speed = np.linalg.norm(run.v, axis=1) if check == "max_speed" else np.abs(run.v[:, j2])
    checked, final = speed[: n - 1 : 16].max(), speed[-1]
    assert final > 1.05 * checked  # only the final check can see the runaway
    bound = 0.5 * (checked + final)
    if check == "max_speed":
        config = dataclasses.replace(free, max_speed=bound)
        words = f"exceeds max_speed = {bound:g}"
    else:
        config = dataclasses.replace(free, velocity_limit_factor=bound / 2.6875)
        words = "joint_2 speed"
    with pytest.raises(SimulationDivergedError) as truth:
        single(robot, ref, limits, config, case)
    (res,) = simulate_batch(robot, ref, limits, config, [case])
    assert isinstance(res, SimulationDivergedError), "the batch missed the final check"
    assert str(res) == str(truth.value) and words in str(res)
    first = int(np.argmax(speed >= bound))
    assert 192 < first and f"t = {run.t[first]:.4f} s" in str(res)
