"""Metrics on hand-built results whose answers are known: chattering, margin, saturation, errors."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from smc_mm.errors import ConfigError
from smc_mm.metrics import compute_metrics
from smc_mm.result import SimulationResult

NAMES = ("base_x", "base_y", "base_yaw", "joint_1", "joint_2")
K1 = (34.67, 6.45)
DT = 1e-3
N = 2001  # t = 0 .. 2 s


def make_result(
    tau_applied=None, tau_cmd=None, tau_limit=None, ee_offset=None, z_offset=None, stalls=K1
) -> SimulationResult:
    """A 2 s result at 1 kHz, reference at rest, signals as given (default: zeros, paper limits)."""
    t = np.arange(N) * DT
    zeros = np.zeros((N, 5))
    applied = zeros.copy() if tau_applied is None else np.asarray(tau_applied, dtype=float)
    cmd = applied.copy() if tau_cmd is None else np.asarray(tau_cmd, dtype=float)
    if tau_limit is None:
        tau_limit = np.full((N, 5), np.inf)
        tau_limit[:, 3:] = [s if s is not None else np.inf for s in stalls]
    z_ref = np.tile([0.1, 0.2, 0.3, 0.4, 0.5], (N, 1))
    z = z_ref + (0.0 if z_offset is None else np.asarray(z_offset, dtype=float))
    ee_ref = np.tile([1.0, 0.0, 0.3], (N, 1))
    ee_pos = ee_ref + (0.0 if ee_offset is None else np.asarray(ee_offset, dtype=float))
    actuators = {n: {"kind": "unlimited", "stall": None, "slope": 0.0} for n in NAMES[:3]}
    for name, stall in zip(NAMES[3:], stalls):
        actuators[name] = {"kind": "constant", "stall": stall, "slope": 0.0}
    return SimulationResult(
        t=t,
        q=np.zeros((N, 6)),
        v=zeros.copy(),
        z=z,
        zd=zeros.copy(),
        z_ref=z_ref,
        zd_ref=zeros.copy(),
        zdd_ref=zeros.copy(),
        tau_cmd=cmd,
        tau_applied=applied,
        tau_limit=np.asarray(tau_limit, dtype=float),
        s=np.full((N, 5), np.nan),
        ee_pos=ee_pos,
        ee_ref=ee_ref,
        base_pose=z[:, :3],
        base_ref=z_ref[:, :3],
        coordinate_names=NAMES,
        arm_index=np.array([3, 4]),
        metadata={"actuators": actuators, "angular": [False, False, True, False, False]},
    )


def square_wave(amplitude: float, half_period: int) -> np.ndarray:
    """+A for samples 0..h-1, -A for h..2h-1, ...: it flips at k = h, 2h, ..."""
    k = np.arange(N)
    return np.where((k // half_period) % 2 == 0, amplitude, -amplitude)


def test_chattering_index_of_a_square_wave():
    """+-5 N m flipping every 10 ms: 200 flips of 10 N m in 2 s -> 1000 N m/s / K11."""
    tau = np.zeros((N, 5))
    tau[:, 3] = square_wave(5.0, 10)
    tau[:, 4] = np.linspace(0.0, 6.45, N)  # one monotone ramp: total variation K21 in 2 s
    m = compute_metrics(make_result(tau_applied=tau), transient=1.0)
    assert m.joint_names == ["joint_1", "joint_2"]
    assert m.chattering_index[0] == pytest.approx(1000.0 / 34.67, rel=1e-12)
    assert m.chattering_index[1] == pytest.approx(0.5, rel=1e-12)
    # Steady window t >= 1 s: flips at k = 1010 .. 2000, i.e. 100 flips of 10 N m in 1 s.
    assert m.chattering_index_steady[0] == pytest.approx(1000.0 / 34.67, rel=1e-12)
    assert m.chattering_index_steady[1] == pytest.approx(0.5, rel=1e-12)


def test_chattering_only_at_start_shows_in_the_whole_run_not_the_steady_window():
    """Flipping during the first 0.5 s only: the whole-run index counts it, steady is 0."""
    tau = np.zeros((N, 5))
    tau[:500, 3] = square_wave(2.0, 5)[:500]  # flips at k = 5 .. 495: 99 flips of 4 N m
    m = compute_metrics(make_result(tau_applied=tau), transient=1.0)
    assert m.chattering_index[0] == pytest.approx((99 * 4.0 + 2.0) / 2.0 / 34.67, rel=1e-12)
    assert m.chattering_index_steady == [0.0, 0.0]


def test_unlimited_joint_is_normalised_by_its_peak_torque():
    """Without a finite stall torque, C_i uses the run's peak |tau_i| (here 4 N m)."""
    tau = np.zeros((N, 5))
    tau[:, 3] = square_wave(4.0, 100)  # 20 flips of 8 N m in 2 s = 80 N m/s
    m = compute_metrics(make_result(tau_applied=tau, stalls=(None, 6.45)), transient=0.0)
    assert m.chattering_index[0] == pytest.approx(80.0 / 4.0, rel=1e-12)
    assert m.saturation_margin[0] == 1.0  # never near an infinite limit


def test_saturation_margin_and_fraction_by_hand():
    """Applied 0.5 of the limit, one sample at 0.9: margin 0.1; 3 of N commands beyond: 3/N."""
    tau = np.zeros((N, 5))
    tau[:, 3] = 0.5 * K1[0]
    tau[777, 3] = -0.9 * K1[0]
    tau[:, 4] = -0.25 * K1[1]
    cmd = tau.copy()
    cmd[[10, 20, 30], 4] = [7.0, -100.0, 6.4501]
    cmd[5, 3] = K1[0]  # exactly at the limit is not beyond it
    m = compute_metrics(make_result(tau_applied=tau, tau_cmd=cmd), transient=1.0)
    assert m.saturation_margin[0] == pytest.approx(0.1, abs=1e-12)
    assert m.saturation_margin[1] == pytest.approx(0.75, abs=1e-12)
    assert m.saturated_fraction == [0.0, pytest.approx(3 / N, rel=1e-12)]


def test_zero_envelope_counts_as_no_margin():
    """Where the envelope is 0 (joint above its zero-torque speed) the margin is 0."""
    limit = np.full((N, 5), np.inf)
    limit[:, 3:] = K1
    limit[1234, 4] = 0.0
    m = compute_metrics(make_result(tau_limit=limit), transient=1.0)
    assert m.saturation_margin == [1.0, 0.0]
    assert m.saturated_fraction == [0.0, 0.0]


def test_varying_envelope_margin():
    """Margin = min_k (1 - |tau_k| / env_k) with a speed-dependent envelope, worked by hand."""
    limit = np.full((N, 5), np.inf)
    limit[:, 3] = np.linspace(34.67, 10.0, N)
    limit[:, 4] = 6.45
    tau = np.zeros((N, 5))
    tau[:, 3] = 8.0  # worst at the last sample: 1 - 8 / 10 = 0.2
    m = compute_metrics(make_result(tau_applied=tau, tau_limit=limit), transient=1.0)
    assert m.saturation_margin[0] == pytest.approx(0.2, abs=1e-12)


def test_end_effector_error_after_the_transient():
    """Ee offset 1 m before t = 1 s and (3, 4, 0) mm after: RMS and max are 5 mm from t = 1 s."""
    off = np.zeros((N, 3))
    off[:1000] = [1.0, 0.0, 0.0]
    off[1000:] = [0.003, 0.004, 0.0]
    m = compute_metrics(make_result(ee_offset=off), transient=1.0)
    assert m.ee_rms_error_m == pytest.approx(0.005, rel=1e-12)
    assert m.ee_max_error_m == pytest.approx(0.005, rel=1e-12)
    assert m.transient == 1.0
    # Over the whole run: 1000 samples of 1 m and 1001 of 5 mm.
    whole = compute_metrics(make_result(ee_offset=off), transient=0.0)
    assert whole.ee_rms_error_m == pytest.approx(math.sqrt((1000 + 1001 * 0.005**2) / N), rel=1e-12)
    assert whole.ee_max_error_m == 1.0


def test_joint_errors_wrap_angles():
    """A yaw error of 2 pi - 0.1 counts as 0.1 rad; linear errors are taken as they are."""
    z_off = np.zeros((N, 5))
    z_off[:, 2] = 2 * np.pi - 0.1
    z_off[:, 3] = 0.02
    z_off[1500:, 4] = -0.03  # half the window
    m = compute_metrics(make_result(z_offset=z_off), transient=1.0)
    assert m.coordinate_names == list(NAMES)
    np.testing.assert_allclose(
        m.coordinate_rms_error, [0.0, 0.0, 0.1, 0.02, 0.03 * math.sqrt(501 / 1001)], atol=1e-12
    )
    np.testing.assert_allclose(m.coordinate_max_error, [0.0, 0.0, 0.1, 0.02, 0.03], atol=1e-12)
    # The per-joint lists follow joint_names (the arm), like every list beside them.
    assert m.joint_names == ["joint_1", "joint_2"]
    np.testing.assert_allclose(m.joint_max_error, [0.02, 0.03], atol=1e-12)


def test_control_effort_is_rms_of_applied_torque():
    """Square wave +-5 gives RMS 5; a constant 2 gives 2; zero elsewhere."""
    tau = np.zeros((N, 5))
    tau[:, 0] = 2.0
    tau[:, 3] = square_wave(5.0, 7)
    m = compute_metrics(make_result(tau_applied=tau), transient=1.0)
    np.testing.assert_allclose(m.coordinate_effort_rms, [2.0, 0.0, 0.0, 5.0, 0.0], rtol=1e-12)
    np.testing.assert_allclose(m.control_effort_rms, [5.0, 0.0], rtol=1e-12)


def test_metrics_are_plain_json():
    """to_dict() survives a JSON round trip unchanged."""
    m = compute_metrics(make_result(), transient=1.0)
    assert json.loads(json.dumps(m.to_dict())) == m.to_dict()


@pytest.mark.parametrize(
    ("transient", "fragment"),
    [
        (-0.5, "transient window must be >= 0 s, got -0.5"),
        (float("nan"), "transient window must be >= 0 s"),
        (2.0, "leaves fewer than 2 samples of a run ending at 2.000 s"),
        (5.0, "leaves fewer than 2 samples"),
    ],
)
def test_bad_transient_window(transient, fragment):
    """A negative, NaN or too-late transient raises a one-line ConfigError."""
    with pytest.raises(ConfigError, match=fragment) as info:
        compute_metrics(make_result(), transient=transient)
    assert "\n" not in str(info.value)
