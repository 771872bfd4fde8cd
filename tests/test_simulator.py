"""Closed-loop ground truths on the paper robot: surface decay, clipping, order, divergence."""

from __future__ import annotations

import copy
import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import smc_mm
from smc_mm import runner
from smc_mm.controllers import (
    ComputedTorqueController,
    Controller,
    PDGains,
    SlidingModeController,
    SmcGains,
)
from smc_mm.errors import ConfigError, SimulationDivergedError
from smc_mm.metrics import compute_metrics
from smc_mm.reference import joint_reference
from smc_mm.robot import RobotModel
from smc_mm.scenario import load_scenario, scenario_from_dict
from smc_mm.simulator import SimulationConfig, initial_state, simulate
from smc_mm.trajectories import CirclePath, StraightLinePath

# The spec's scenario paths (robot_spec.md "Scenario").
LINE = StraightLinePath(speed=0.1)
CIRCLE = CirclePath(center=(0.85, 0.0, 0.3), radius=0.15, period=5.0)
E0 = np.array([0.02, -0.03, 0.05, 0.1, -0.08])  # initial error on every coordinate [m, rad]
PAPER_TOML = Path(smc_mm.__file__).parent / "scenarios" / "paper.toml"


@pytest.fixture(scope="module")
def robot() -> RobotModel:
    return RobotModel()


def _reference(robot, config):
    return joint_reference(robot, config.time_grid(), LINE, CIRCLE)


def _paper_scenario(duration: float, limits: bool = True, sweep: bool = True, **sections):
    """paper.toml cut to ``duration`` [s], its tables updated by ``sections``."""
    data = copy.deepcopy(dict(load_scenario(PAPER_TOML).raw))
    data["simulation"]["duration"] = duration
    if not limits:
        data["actuators"] = {"default": {"kind": "unlimited"}}
    if not sweep:
        data["cases"] = []
    for name, value in sections.items():
        data[name] = {**data[name], **value}
    return scenario_from_dict(data, base_dir=PAPER_TOML.parent)


def _decay_rates(t, e, t0, t1):
    """Least-squares slope of -log|e_i| over t0 <= t <= t1, per coordinate [1/s]."""
    m = (t >= t0) & (t <= t1)
    return np.array([-np.polyfit(t[m], np.log(np.abs(e[m, i])), 1)[0] for i in range(e.shape[1])])


# -- (a) on the surface, e(t) = e0 exp(-lambda t) ------------------------------------------------
@pytest.mark.parametrize(
    ("lam", "integrator"), [(20.0, "semi_implicit_euler"), (50.0, "rk4"), (100.0, "rk4")]
)
def test_error_decays_like_exp_minus_lambda_on_the_surface(robot, lam, integrator):
    """Starting on s = 0 (edot0 = -lam e0), every error decays at rate lambda within 3 %."""
    config = SimulationConfig(duration=4.0 / lam, control_rate=2000.0, integrator=integrator)
    ref = _reference(robot, config)
    q0, v0 = initial_state(robot, ref, E0, -lam * E0)
    ctrl = SlidingModeController(robot, SmcGains(lam, 50.0, 0.05))
    res = simulate(robot, ctrl, ref, config=config, q0=q0, v0=v0)
    np.testing.assert_allclose(res.error[0], E0, atol=1e-12)
    np.testing.assert_allclose(res.s[0], 0.0, atol=1e-12)
    rates = _decay_rates(res.t, res.error, 0.0, 3.0 / lam)
    np.testing.assert_allclose(rates, lam, rtol=0.03)
    # The law keeps s near 0: a few % of the size of lam * e0.
    assert np.abs(res.s).max() < 0.05 * lam * np.abs(E0).max()
    # And the error keeps its sign (no overshoot on the surface).
    assert np.all(np.sign(res.error) == np.sign(E0))


def test_start_off_the_surface_reaches_it_then_decays_at_lambda(robot):
    """From edot0 = 0 (s0 = lam e0) s reaches ~0 within 2|s0|/k, then e ~ exp(-lam t)."""
    lam, k = 20.0, 100.0
    config = SimulationConfig(duration=0.4, control_rate=2000.0, integrator="rk4")
    ref = _reference(robot, config)
    q0, v0 = initial_state(robot, ref, E0)
    res = simulate(
        robot,
        SlidingModeController(robot, SmcGains(lam, k, 0.05)),
        ref,
        config=config,
        q0=q0,
        v0=v0,
    )
    s0 = lam * E0
    np.testing.assert_allclose(res.s[0], s0, atol=1e-12)
    on = np.all(np.abs(res.s) <= 0.01 * lam * np.abs(res.error), axis=1)
    k_on = int(np.argmax(on))
    assert on[k_on] and np.all(on[k_on:]), "the surface is reached and never left"
    t_on = res.t[k_on]
    assert 0.0 < t_on < 2.0 * np.abs(s0).max() / k
    rates = _decay_rates(res.t, res.error, t_on, t_on + 3.0 / lam)
    np.testing.assert_allclose(rates, lam, rtol=0.01)


# -- (b) the envelope holds on the paper's (100, 100) case --------------------------------------
def test_applied_torque_respects_envelope_on_chattering_case():
    """(100, 100): |tau_applied| <= envelope, tau_applied = clip(tau_cmd), and the plant used it."""
    sc = _paper_scenario(1.5)
    case = next(c for c in sc.cases if c.label == "lambda=100, k=100")
    prepared = runner.prepare(sc)
    res = runner.run_case(sc, case, prepared)
    lim = res.tau_limit
    # Envelope = max(0, K1 - K2 |qd|) on the arm joints, unlimited on the base.
    speed = np.abs(res.v[:, 3:])
    np.testing.assert_allclose(
        lim[:, 3:],
        np.maximum(0.0, np.array([34.67, 6.45]) - np.array([12.21, 2.4]) * speed),
        rtol=1e-14,
        atol=1e-12,
    )
    assert np.all(np.isinf(lim[:, :3]))
    assert np.all(np.abs(res.tau_applied) <= lim + 1e-12)
    np.testing.assert_array_equal(res.tau_applied, np.clip(res.tau_cmd, -lim, lim))
    saturated = np.abs(res.tau_cmd[:, 3:]) > lim[:, 3:]
    assert saturated.any(), "the case must actually saturate for this test to mean anything"
    # The plant was driven by the clipped torque: v_{k+1} = v_k + Tc ABA(q_k, v_k, tau_applied_k).
    model, data, h = prepared.plant.model, prepared.plant.model.createData(), res.dt
    for kk in np.flatnonzero(saturated.any(axis=1))[:200]:
        if kk + 1 < len(res.t):
            a = pin.aba(model, data, res.q[kk], res.v[kk], res.tau_applied[kk])
            np.testing.assert_allclose(res.v[kk + 1], res.v[kk] + h * a, rtol=1e-12, atol=1e-12)


# -- (c) convergence order of the plant integrators on a turning base --------------------------
def test_rk4_is_fourth_order_and_euler_first_order_while_the_base_turns(robot):
    """100 Hz closed loop, 0.5 s, yaw sweeps > 0.5 rad: RK4 order in [3.5, 4.5], Euler ~1."""
    base = SimulationConfig(duration=0.5, control_rate=100.0)
    ref = _reference(robot, base)
    # Large yaw-rate, lateral and joint-rate offsets, soft gains: the base really turns.
    q0, v0 = initial_state(robot, ref, [0.05, 0.0, 0.2, 0.3, -0.3], [0.3, 0.5, 4.0, 2.0, -3.0])
    ctrl = SlidingModeController(robot, SmcGains(2.0, 1.0, 1.0))

    def run(integrator, substeps):
        cfg = SimulationConfig(
            duration=0.5, control_rate=100.0, integrator=integrator, substeps=substeps
        )
        return simulate(robot, ctrl, ref, config=cfg, q0=q0, v0=v0)

    truth = run("rk4", 64)
    assert np.ptp(truth.z[:, 2]) > 0.5

    def error(res):
        dq = [np.linalg.norm(pin.difference(robot.model, a, b)) for a, b in zip(res.q, truth.q)]
        return max(dq)

    rk = np.array([error(run("rk4", n)) for n in (1, 2, 4, 8)])
    rk_order = np.log2(rk[:-1] / rk[1:])
    assert np.all((rk_order > 3.5) & (rk_order < 4.5)), rk_order
    eu = np.array([error(run("semi_implicit_euler", n)) for n in (2, 4, 8, 16)])
    eu_order = np.log2(eu[:-1] / eu[1:])
    assert np.all((eu_order > 0.8) & (eu_order < 1.2)), eu_order


# -- (d) divergence --------------------------------------------------------------------------
def _divergent_run(robot, duration, max_speed=1.0e3):
    # lambda * Tc = 5 > 2: the sampled loop amplifies edot by about (1 - lambda Tc) = -4 a step.
    # The joint-speed check (10 x the URDF's velocity limit) is off: this test is about |v|.
    cfg = SimulationConfig(
        duration=duration, control_rate=20.0, max_speed=max_speed, velocity_limit_factor=np.inf
    )
    ref = _reference(robot, cfg)
    q0, v0 = initial_state(robot, ref, [0.0, 0.0, 0.0, 0.1, 0.1])
    ctrl = SlidingModeController(robot, SmcGains(100.0, 100.0, 0.05))
    return simulate(robot, ctrl, ref, config=cfg, q0=q0, v0=v0)


@pytest.mark.parametrize("max_speed", [1.0e3, 10.0])
def test_divergence_names_the_first_bad_sample(robot, max_speed):
    """A 20 Hz loop with lambda = 100 diverges; the error names t of the first |v| >= max_speed."""
    with pytest.raises(SimulationDivergedError) as info:
        _divergent_run(robot, 20.0, max_speed)
    msg = str(info.value)
    assert "\n" not in msg and "max_speed" in msg
    t_bad = float(re.search(r"t = ([0-9.]+) s", msg).group(1))
    # One sample earlier the run completes, every recorded speed below the threshold ...
    ok = _divergent_run(robot, t_bad - 0.05, max_speed)
    speeds = np.linalg.norm(ok.v, axis=1)
    assert np.all(speeds < max_speed)
    assert speeds[-1] > 10.0 * speeds[0], "it truly diverges"
    # ... and the run that ends at t_bad stops there, with the same time.
    with pytest.raises(SimulationDivergedError, match=rf"t = {t_bad:.4f} s"):
        _divergent_run(robot, t_bad, max_speed)


class _NanAfter(Controller):
    """Test controller: gravity-free hold (tau = 0), then NaN torque from control step 7 on."""

    name = "nan_after"

    def __init__(self, model):
        super().__init__(model)
        self.calls = 0

    def compute(self, q, v, z_ref, zd_ref, zdd_ref):
        self.calls += 1
        return np.full(self.model.nv, np.nan if self.calls > 7 else 0.0)

    def describe(self):
        return {"law": self.name}


def test_non_finite_state_names_its_first_sample(robot):
    """A NaN torque at step 7 makes v NaN from sample 8: the error says t = 8 Tc, not finite."""
    cfg = SimulationConfig(duration=0.1, control_rate=1000.0)
    with pytest.raises(SimulationDivergedError, match=r"t = 0\.0080 s: state is not finite"):
        simulate(robot, _NanAfter(robot), _reference(robot, cfg), config=cfg)


# -- (e) model error --------------------------------------------------------------------------
def _ee_rms(sc):
    res = runner.run_case(sc, sc.case_list()[0])
    return compute_metrics(res, 1.0).ee_rms_error_m, res


def test_smc_tracks_a_heavier_plant_and_k_buys_the_error_back():
    """A 1 kg payload unknown to the controller raises the ee error but SMC keeps it < 1 mm.

    Inside the boundary layer s settles where k phi(s/Phi) balances the model error d, so the
    residual s (and the error) falls like 1/k: k = 40 leaves about a quarter of k = 10's.
    """
    rms = {}
    s_max = {}
    for payload in (0.0, 1.0):
        for k in (10.0, 40.0):
            sc = _paper_scenario(
                2.0, limits=False, sweep=False, plant={"payload_mass": payload}, controller={"k": k}
            )
            rms[payload, k], res = _ee_rms(sc)
            s_max[payload, k] = np.abs(res.s[res.t >= 1.0][:, 3:]).max()
    assert rms[1.0, 10.0] < 1e-3 and rms[1.0, 40.0] < 1e-3
    assert rms[1.0, 10.0] > 3.0 * rms[0.0, 10.0]
    assert not np.isfinite(res.tau_limit).any()
    assert 2.5 < s_max[1.0, 10.0] / s_max[1.0, 40.0] < 6.0
    # The same payload with the paper's torque limits still tracks.
    limited, _ = _ee_rms(_paper_scenario(2.0, sweep=False, plant={"payload_mass": 1.0}))
    assert limited < 1e-3


# -- (f) computed torque: e'' + kd e' + kp e = 0 ------------------------------------------------
def test_computed_torque_matches_critically_damped_closed_form(robot):
    """Perfect model, no limits: e(t) = (e0 + (ed0 + w e0) t) exp(-w t) on every coordinate."""
    w = 10.0
    cfg = SimulationConfig(duration=0.6, control_rate=2000.0, integrator="rk4")
    ref = _reference(robot, cfg)
    ed0 = np.array([0.1, 0.2, -0.3, 0.5, 0.4])
    q0, v0 = initial_state(robot, ref, E0, ed0)
    res = simulate(
        robot,
        ComputedTorqueController(robot, PDGains.critically_damped(w)),
        ref,
        config=cfg,
        q0=q0,
        v0=v0,
    )
    t = res.t[:, None]
    e_exact = (E0 + (ed0 + w * E0) * t) * np.exp(-w * t)
    ed_exact = (ed0 - w * (ed0 + w * E0) * t) * np.exp(-w * t)
    scale = np.abs(e_exact).max(axis=0)
    assert np.all(np.abs(res.error - e_exact).max(axis=0) < 5e-3 * scale)
    ed = res.zd - res.zd_ref
    assert np.all(np.abs(ed - ed_exact).max(axis=0) < 5e-3 * np.abs(ed_exact).max(axis=0))


# -- configuration -----------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"duration": 0.0}, "duration must be a positive number of seconds"),
        ({"duration": float("nan")}, "duration must be"),
        ({"control_rate": -1.0}, "control_rate must be > 0 Hz"),
        ({"integrator": "euler"}, "unknown integrator 'euler'; valid: rk4, semi_implicit_euler"),
        ({"substeps": 0}, "substeps must be an integer >= 1"),
        ({"substeps": 2.0}, "substeps must be an integer >= 1"),
        ({"max_speed": 0.0}, "max_speed must be > 0"),
        ({"duration": 1e-4}, "shorter than one control period"),
    ],
)
def test_simulation_config_validation(kwargs, fragment):
    """Bad timing or integrator settings raise a one-line ConfigError naming the value."""
    with pytest.raises(ConfigError, match=fragment):
        SimulationConfig(**kwargs)


def test_reference_must_match_the_control_grid(robot):
    """A reference sampled on another grid is rejected before the run starts."""
    ref = _reference(robot, SimulationConfig(duration=1.0, control_rate=500.0))
    ctrl = SlidingModeController(robot, SmcGains())
    with pytest.raises(ConfigError, match="the control grid needs 1001 samples"):
        simulate(robot, ctrl, ref, config=SimulationConfig(duration=1.0))
