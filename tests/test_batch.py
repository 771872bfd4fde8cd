"""Batched lockstep simulation: each case equals its single run and does not depend on the batch."""

from __future__ import annotations

import math

import numpy as np
import pytest

from smc_mm.actuators import PAPER_ARM_LIMITS, ActuatorLimits
from smc_mm.batch import BatchCase, simulate_batch
from smc_mm.controllers import PDGains, SmcGains
from smc_mm.errors import ConfigError, SimulationDivergedError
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
    """Unsaturated SMC, computed torque, a mass/payload error and a disturbed noisy case: 1e-9."""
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
    float operations would grow into visible differences.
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


def test_saturated_paper_cases_agree_with_their_single_runs_where_measured(paper):
    """Saturated paper cases: (20, 50), (50, 100) to 1e-9 throughout; (100, 100) for 70 ms.

    (100, 100)'s chattering start-up is chaotic: its states part from the single run's beyond
    1e-9 at t = 0.076 s (README, Speed), so only its first 70 ms are held to 1e-9.
    """
    robot, ref, limits = paper
    gains = [(20.0, 50.0), (50.0, 100.0), (100.0, 100.0)]
    cases = [BatchCase("smc", SmcGains(lam, k, 0.05), z_offset=PAPER_OFFSET) for lam, k in gains]
    batch = simulate_batch(robot, ref, limits, CONFIG, cases)
    for case, res, n in zip(cases, batch, (None, None, 70)):
        truth = single(robot, ref, limits, CONFIG, case)
        np.testing.assert_allclose(res.q[:n], truth.q[:n], rtol=0, atol=1e-9)
        np.testing.assert_allclose(res.v[:n], truth.v[:n], rtol=0, atol=1e-9)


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
        ({"law": "pid"}, "unknown control law 'pid'; valid: computed_torque, smc"),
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


def test_per_lane_path_is_the_single_run_bit_for_bit(paper, monkeypatch):
    """The per-lane path (for base kinds with no vectorised law) reproduces simulate exactly.

    Forced on the paper robot: a chaotic saturated case, a disturbed noisy one, a variant and a
    runaway lane all give simulate's very bits (or its very error).
    """
    import smc_mm.batch as batch_module

    monkeypatch.setattr(batch_module, "_vectorised", lambda robot: False)
    robot, ref, limits = paper
    config = SimulationConfig(duration=0.4, max_speed=50.0, velocity_limit_factor=math.inf)
    boom = BatchCase("smc", SmcGains(50.0, 10.0), disturbance=Disturbance(constant=2000.0))
    cases = [
        BatchCase("smc", SmcGains(100.0, 100.0, 0.05), z_offset=PAPER_OFFSET),
        SMOOTH_CASES[4],
        boom,
        SMOOTH_CASES[3],
    ]
    batch = simulate_batch(robot, ref, limits, config, cases)
    for case, res in zip(cases, batch):
        try:
            truth = single(robot, ref, limits, config, case)
        except SimulationDivergedError as exc:
            assert str(res) == str(exc)
            continue
        assert_bitwise(res, truth)
    assert isinstance(batch[2], SimulationDivergedError)


def test_diff_drive_cases_run_batched_as_their_single_runs():
    """A differential-drive robot runs batched (per-lane path): each case is simulate's, bitwise."""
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
    for case, res in zip(cases, simulate_batch(robot, ref, limits, config, cases)):
        assert_bitwise(res, single(robot, ref, limits, config, case))
