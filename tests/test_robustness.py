"""Robustness inputs: closed-form steady state under a constant disturbance, seeded noise
statistics, measurement noise on the manifold, bit-identical zero inputs, scenario sections."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import smc_mm
from smc_mm import runner
from smc_mm.batch import BatchCase, simulate_batch
from smc_mm.controllers import (
    ComputedTorqueController,
    Controller,
    PDGains,
    SlidingModeController,
    SmcGains,
)
from smc_mm.errors import ConfigError
from smc_mm.reference import JointReference, joint_reference
from smc_mm.robot import RobotModel
from smc_mm.robustness import Disturbance, MeasurementNoise
from smc_mm.scenario import load_scenario, scenario_from_dict
from smc_mm.simulator import SimulationConfig, initial_state, simulate
from smc_mm.trajectories import CirclePath, PathSample, StraightLinePath

PAPER_TOML = Path(smc_mm.__file__).parent / "scenarios" / "paper.toml"
LINE = StraightLinePath(speed=0.1)
CIRCLE = CirclePath((0.85, 0.0, 0.3), 0.15, 5.0)
NAMES = ("base_x", "base_y", "base_yaw", "joint_1", "joint_2")


def _constant_reference(t, z):
    """Hold the posture z (nv,) for every t: zero rates and accelerations."""
    n, nv = len(t), len(z)
    zeros3 = np.zeros((n, 3))
    return JointReference(
        t=t,
        z=np.tile(z, (n, 1)),
        zd=np.zeros((n, nv)),
        zdd=np.zeros((n, nv)),
        ee=PathSample(zeros3, zeros3, zeros3),
        base=PathSample(zeros3, zeros3, zeros3),
    )


@pytest.mark.parametrize("engine", ["simulate", "simulate_batch"])
def test_constant_disturbance_under_computed_torque_settles_at_minus_m_inverse_d_over_kp(engine):
    r"""Fixed-base arm holding a posture under a constant torque d: e_ss = M(q_ss)^-1 d / K_p.

    Plant :math:`M\ddot q + h = \tau + d`, law :math:`\tau = M(\ddot q_d - K_d\dot e - K_p e) + h`
    with a perfect model give :math:`M(\ddot e + K_d \dot e + K_p e) = d`; at rest
    (:math:`\dot e = \ddot e = 0`) :math:`K_p e = M(q_d + e)^{-1} d` (the sampled loop has the same
    rest point: the hold is exact at rest).  Solved here by fixed-point iteration.
    """
    robot = RobotModel(base="fixed")
    kp, kd = 400.0, 40.0  # critically damped at 20 rad/s: settled to 1e-10 within 1.5 s
    config = SimulationConfig(duration=1.5)
    q_d = np.array([0.4, 0.9])
    ref = _constant_reference(config.time_grid(), q_d)
    d = np.array([0.8, -0.3])  # [N m]
    dist = Disturbance(constant={"joint_1": d[0], "joint_2": d[1]})
    if engine == "simulate":
        ctrl = ComputedTorqueController(robot, PDGains(kp, kd))
        res = simulate(robot, ctrl, ref, None, config, q_d, np.zeros(2), disturbance=dist)
    else:
        case = BatchCase("computed_torque", PDGains(kp, kd), disturbance=dist)
        res = simulate_batch(robot, ref, None, config, [case])[0]
    e = np.linalg.solve(robot.mass_matrix(q_d), d) / kp
    for _ in range(50):
        e = np.linalg.solve(robot.mass_matrix(q_d + e), d) / kp
    assert np.abs(e).min() > 1e-4  # a visible offset
    np.testing.assert_allclose(res.z[-1] - q_d, e, rtol=1e-8, atol=0)
    np.testing.assert_allclose(res.v[-1], 0.0, atol=1e-9)
    assert res.metadata["disturbance"] == dist.describe()


def test_sinusoid_and_constant_by_hand():
    """D = c + A sin(2 pi f t + phi) per coordinate, named coordinates only, others 0."""
    t = np.linspace(0.0, 1.0, 1001)
    dist = Disturbance(constant={"joint_1": 0.5}, amplitude=0.2, frequency=3.0, phase=0.4)
    d = dist.sample(t, NAMES)
    wave = 0.2 * np.sin(2.0 * math.pi * 3.0 * t + 0.4)
    np.testing.assert_allclose(d[:, 3], 0.5 + wave, rtol=0, atol=1e-15)
    for i in (0, 1, 2, 4):
        np.testing.assert_allclose(d[:, i], wave, rtol=0, atol=1e-15)


def test_band_limited_noise_statistics_and_seed():
    """Band-limited noise: mean 0, std sigma, lag-one correlation exp(-2 pi fc T); seeded.

    Tolerances are five standard errors for 2e5 samples correlated over 1/(2 pi fc) = 16 ms
    (about 6300 independent samples).
    """
    sigma, fc, dt = 0.7, 10.0, 1e-3
    n = 200_000
    t = np.arange(n) * dt
    dist = Disturbance(noise_std={"joint_2": sigma}, bandwidth=fc, seed=9)
    d = dist.sample(t, NAMES)
    np.testing.assert_array_equal(d[:, :4], 0.0)
    x = d[:, 4]
    alpha = math.exp(-2.0 * math.pi * fc * dt)
    n_eff = n * (1.0 - alpha) / (1.0 + alpha)
    assert abs(x.mean()) < 5.0 * sigma / math.sqrt(n_eff)
    assert abs(x.std() / sigma - 1.0) < 5.0 / math.sqrt(2.0 * n_eff) * math.sqrt(2.0)
    lag1 = np.corrcoef(x[:-1], x[1:])[0, 1]
    assert abs(lag1 - alpha) < 5.0 * (1.0 - alpha * alpha) / math.sqrt(n)
    np.testing.assert_array_equal(dist.sample(t, NAMES), d)  # reproducible
    other = Disturbance(noise_std={"joint_2": sigma}, bandwidth=fc, seed=10).sample(t, NAMES)
    assert np.abs(other - d).max() > 0.1


def test_band_limited_noise_is_stationary_from_its_first_sample():
    """Over 4000 seeds, Var n_k = 1 at every sample and Cov(n_k, n_k+1) = alpha (closed form).

    The filter n_0 = w_0, n_k = alpha n_k-1 + sqrt(1 - alpha^2) w_k keeps the unit variance of
    its start; a draw used twice (n_0 and the first innovation) would give Var n_1 =
    (alpha + beta)^2 = 1.8 here.  Over M independent seeds the sample variance of a unit
    Gaussian has standard error sqrt(2 / M) and the sample covariance of two with correlation
    rho sqrt((1 + rho^2) / M); each check allows 5 standard errors.
    """
    fc, dt, n, seeds = 20.0, 1e-3, 60, 4000
    alpha = math.exp(-2.0 * math.pi * fc * dt)
    x = np.array(
        [
            Disturbance(noise_std=1.0, bandwidth=fc, seed=s).unit_noise(n, 1, dt)[:, 0]
            for s in range(seeds)
        ]
    )
    var = (x**2).mean(axis=0)  # the mean is 0 by construction
    assert np.all(np.abs(var - 1.0) < 5.0 * math.sqrt(2.0 / seeds)), var[[0, 1, 2, 5, 50]]
    cov = (x[:, :-1] * x[:, 1:]).mean(axis=0)
    se = math.sqrt((1.0 + alpha**2) / seeds)
    assert np.all(np.abs(cov - alpha) < 5.0 * se), cov[[0, 1, 2, 5]]


def test_measurement_noise_statistics_and_seed():
    """White measurement noise: mean 0 and the asked std per coordinate (5 standard errors)."""
    n = 50_000
    q_std = {"base_x": 0.01, "joint_1": 0.002}
    noise = MeasurementNoise(q_std=q_std, v_std=0.05, seed=3)
    dq, dv = noise.sample(n, NAMES)
    expected_q = np.array([0.01, 0.0, 0.0, 0.002, 0.0])
    np.testing.assert_allclose(dq.std(axis=0), expected_q, rtol=5.0 / math.sqrt(2 * n))
    np.testing.assert_allclose(dv.std(axis=0), 0.05, rtol=5.0 / math.sqrt(2 * n))
    assert np.all(np.abs(dv.mean(axis=0)) < 5.0 * 0.05 / math.sqrt(n))
    again = MeasurementNoise(q_std=q_std, v_std=0.05, seed=3).sample(n, NAMES)
    np.testing.assert_array_equal(again[0], dq)
    np.testing.assert_array_equal(again[1], dv)
    # The v stream does not depend on whether q is noisy.
    q_free, dv_only = MeasurementNoise(v_std=0.05, seed=3).sample(n, NAMES)
    assert q_free is None
    np.testing.assert_array_equal(dv_only, dv)
    assert MeasurementNoise().sample(10, NAMES) == (None, None)


class _Recorder(Controller):
    """Commands zero torque and keeps the state it was shown."""

    name = "recorder"

    def __init__(self, model):
        super().__init__(model)
        self.seen = []

    def compute(self, q, v, z_ref, zd_ref, zdd_ref):
        self.seen.append((np.array(q), np.array(v)))
        return np.zeros(self.model.nv)

    def describe(self):
        return {"law": self.name}


def test_measured_configuration_is_perturbed_in_the_tangent_space():
    """The controller sees q (+) dq on the manifold (unit yaw complex) and v + dv."""
    robot = RobotModel()
    config = SimulationConfig(duration=0.05)
    ref = joint_reference(
        robot,
        config.time_grid(),
        StraightLinePath(speed=0.1),
        CirclePath((0.85, 0.0, 0.3), 0.15, 5.0),
    )
    noise = MeasurementNoise(q_std={"base_yaw": 0.3, "joint_2": 0.1}, v_std=0.2, seed=2)
    ctrl = _Recorder(robot)
    q0, v0 = initial_state(robot, ref)
    res = simulate(robot, ctrl, ref, None, config, q0, v0 + 0.5, noise=noise)
    dq, dv = noise.sample(len(res.t), robot.coordinate_names)
    # The draw is real and lands on the coordinates asked for (base_yaw, joint_2) only.
    np.testing.assert_array_equal(dq[:, [0, 1, 3]], 0.0)
    np.testing.assert_allclose(dq.std(axis=0)[[2, 4]], [0.3, 0.1], rtol=0.5)
    for k, (q_seen, v_seen) in enumerate(ctrl.seen):
        np.testing.assert_allclose(pin.difference(robot.model, res.q[k], q_seen), dq[k], atol=1e-12)
        assert abs(q_seen[2] ** 2 + q_seen[3] ** 2 - 1.0) < 1e-15
        np.testing.assert_array_equal(v_seen, res.v[k] + dv[k])
    assert res.metadata["noise"] == noise.describe()


@pytest.mark.parametrize("engine", ["simulate", "simulate_batch"])
def test_zero_disturbance_and_noise_leave_the_run_bit_identical(engine):
    """Disturbance() and MeasurementNoise() (all zero) give the very same arrays as none."""
    robot = RobotModel()
    config = SimulationConfig(duration=0.2)
    ref = joint_reference(
        robot,
        config.time_grid(),
        StraightLinePath(speed=0.1),
        CirclePath((0.85, 0.0, 0.3), 0.15, 5.0),
    )
    offset = (0.0, 0.0, 0.0, 0.1, 0.1)
    gains = SmcGains(100.0, 100.0, 0.05)  # a chaotic case: any change would show

    def run(dist, noise):
        if engine == "simulate":
            q0, v0 = initial_state(robot, ref, offset)
            ctrl = SlidingModeController(robot, gains)
            return simulate(robot, ctrl, ref, None, config, q0, v0, disturbance=dist, noise=noise)
        case = BatchCase("smc", gains, z_offset=offset, disturbance=dist, noise=noise)
        return simulate_batch(robot, ref, None, config, [case])[0]

    plain, zero = run(None, None), run(Disturbance(), MeasurementNoise())
    for name in ("q", "v", "tau_cmd", "tau_applied"):
        np.testing.assert_array_equal(getattr(zero, name), getattr(plain, name))


def _paper_data(**sections):
    data = copy.deepcopy(dict(load_scenario(PAPER_TOML).raw))
    data["simulation"]["duration"] = 0.1
    data["metrics"]["transient"] = 0.0
    data["cases"] = []
    data.update(sections)
    return data


def test_scenario_sections_reach_the_run_and_its_metadata():
    """[disturbance] and [noise] are read into the Scenario and recorded in the result."""
    sc = scenario_from_dict(
        _paper_data(
            disturbance={"constant": {"joint_1": 0.5}, "noise_std": 0.1, "seed": 4},
            noise={"q_std": {"joint_2": 1e-4}, "v_std": 1e-3, "seed": 1},
        )
    )
    assert sc.disturbance == Disturbance(constant={"joint_1": 0.5}, noise_std=0.1, seed=4)
    assert sc.noise == MeasurementNoise(q_std={"joint_2": 1e-4}, v_std=1e-3, seed=1)
    res = runner.run_case(sc, sc.case_list()[0])
    assert res.metadata["disturbance"] == sc.disturbance.describe()
    assert res.metadata["noise"] == sc.noise.describe()
    plain = scenario_from_dict(_paper_data())
    assert plain.disturbance is None and plain.noise is None


@pytest.mark.parametrize(
    ("sections", "fragment"),
    [
        ({"noise": {"q_std": -1.0}}, r"noise q_std must be >= 0, got -1.0"),
        ({"noise": {"v_sd": 1.0}}, "unknown key 'noise.v_sd'"),
        ({"noise": {"seed": 1.5}}, "noise.seed must be an integer"),
        ({"disturbance": {"bandwidth": 0.0}}, "disturbance bandwidth must be > 0 Hz"),
        ({"disturbance": {"constant": {"joint_1": "x"}}}, "disturbance.constant.joint_1 must be"),
    ],
)
def test_bad_robustness_sections_are_config_errors(sections, fragment):
    """A bad [disturbance] or [noise] entry is a ConfigError naming the key and the value."""
    with pytest.raises(ConfigError, match=fragment):
        scenario_from_dict(_paper_data(**sections))


def test_unknown_coordinate_is_refused_before_any_run():
    """A disturbance naming a coordinate the robot lacks fails in prepare(), listing them."""
    sc = scenario_from_dict(_paper_data(disturbance={"constant": {"elbow": 1.0}}))
    with pytest.raises(
        ConfigError, match=r"names unknown coordinate\(s\) \['elbow'\]; coordinates"
    ):
        runner.prepare(sc)


@pytest.mark.parametrize(
    ("build", "fragment"),
    [
        (lambda: Disturbance(seed=-1), "seed must be an integer >= 0, got -1"),
        (lambda: Disturbance(noise_std={"joint_1": -0.1}), r"noise_std\['joint_1'\] must be >= 0"),
        (lambda: Disturbance(constant=float("inf")), "constant must be a finite number"),
        (lambda: MeasurementNoise(v_std=True), "v_std must be a finite number, got True"),
    ],
)
def test_bad_specs_are_config_errors(build, fragment):
    """Spec constructors validate every field and name the bad value."""
    with pytest.raises(ConfigError, match=fragment):
        build()
