"""Actuator limits: the envelope max(0, K1 - K2 |qd|) by hand, clipping, kinds and validation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from smc_mm.actuators import PAPER_ARM_LIMITS, ActuatorLimits, TorqueSpeedLimit
from smc_mm.errors import ConfigError

NAMES = ("base_x", "base_y", "base_yaw", "joint_1", "joint_2")


def paper_limits() -> ActuatorLimits:
    return ActuatorLimits.from_mapping(
        NAMES, {"joint_1": PAPER_ARM_LIMITS[0], "joint_2": PAPER_ARM_LIMITS[1]}
    )


def test_paper_coefficients_are_table_one():
    """PAPER_ARM_LIMITS holds Eq. 23's K11, K12, K21, K22 = 34.67, 12.21, 6.45, 2.4."""
    (j1, j2) = PAPER_ARM_LIMITS
    assert (j1.stall, j1.slope, j2.stall, j2.slope) == (34.67, 12.21, 6.45, 2.4)
    assert j1.kind == j2.kind == "torque_speed"


def test_zero_torque_speed_of_the_paper_joints():
    """The envelope reaches zero at K1/K2 = 2.84 rad/s (joint 1) and 2.69 rad/s (joint 2)."""
    j1, j2 = PAPER_ARM_LIMITS
    assert j1.zero_torque_speed == pytest.approx(34.67 / 12.21, rel=1e-15)
    assert round(j1.zero_torque_speed, 2) == 2.84
    assert round(j2.zero_torque_speed, 2) == 2.69


def test_envelope_values_by_hand():
    """Envelope at chosen speeds equals max(0, K1 - K2 |qd|) worked out by hand."""
    lim = paper_limits()
    speed = np.array(
        [
            [5.0, -3.0, 1.0, 0.0, 0.0],  # at rest: the stall torques
            [0.0, 0.0, 0.0, 1.0, -1.0],  # 34.67 - 12.21 = 22.46; 6.45 - 2.4 = 4.05
            [0.0, 0.0, 0.0, -2.0, 2.5],  # 34.67 - 24.42 = 10.25; 6.45 - 6.0 = 0.45
            [0.0, 0.0, 0.0, 3.0, -2.7],  # beyond the zero-torque speeds: nothing left
        ]
    )
    env = lim.envelope(speed)
    assert np.all(np.isinf(env[:, :3]))
    np.testing.assert_allclose(
        env[:, 3:],
        [[34.67, 6.45], [22.46, 4.05], [10.25, 0.45], [0.0, 0.0]],
        rtol=1e-13,
        atol=1e-13,
    )


def test_envelope_is_zero_exactly_at_and_above_the_zero_torque_speed():
    """Envelope(K1/K2) is 0 (up to rounding) and stays 0 above it: no braking torque left."""
    j1 = PAPER_ARM_LIMITS[0]
    lim = ActuatorLimits([j1], ["joint_1"])
    w0 = j1.zero_torque_speed
    assert abs(lim.envelope(np.array([w0]))[0]) < 1e-13
    np.testing.assert_array_equal(lim.envelope(np.array([[w0 * 1.01], [-10.0], [1e6]])), 0.0)
    np.testing.assert_array_equal(lim.apply(np.array([-50.0]), np.array([5.0])), [0.0])


def test_apply_never_exceeds_the_envelope():
    """|apply(tau, qd)| <= envelope(qd) and apply = tau wherever |tau| is within it (random)."""
    rng = np.random.default_rng(7)
    lim = paper_limits()
    tau = rng.normal(0.0, 30.0, size=(2000, 5))
    speed = rng.normal(0.0, 2.0, size=(2000, 5))
    out = lim.apply(tau, speed)
    env = lim.envelope(speed)
    assert np.all(np.abs(out) <= env)
    inside = np.abs(tau) <= env
    np.testing.assert_array_equal(out[inside], tau[inside])
    # Outside, the command keeps its sign and sits on the bound.
    outside = ~inside
    assert outside[:, 3:].mean() > 0.2
    np.testing.assert_array_equal(out[outside], np.sign(tau[outside]) * env[outside])
    # Unlimited base coordinates pass through untouched.
    np.testing.assert_array_equal(out[:, :3], tau[:, :3])


def test_apply_equals_clip():
    """Apply(tau, qd) == clip(tau, -env, env) for a single state too (1-D arrays)."""
    lim = paper_limits()
    tau = np.array([100.0, -100.0, 3.0, -40.0, 5.0])
    speed = np.array([0.0, 0.0, 0.0, 0.5, -1.5])
    env = np.array([np.inf, np.inf, np.inf, 34.67 - 12.21 * 0.5, 6.45 - 2.4 * 1.5])
    np.testing.assert_allclose(lim.apply(tau, speed), np.clip(tau, -env, env), rtol=1e-15)


def test_unlimited_and_constant_kinds():
    """Unlimited: inf envelope, kind 'unlimited'; constant: speed-independent bound."""
    un = TorqueSpeedLimit.unlimited()
    assert un.kind == "unlimited" and math.isinf(un.stall) and un.slope == 0.0
    assert math.isinf(un.zero_torque_speed)
    assert un.describe() == {"kind": "unlimited", "stall": None, "slope": 0.0}
    const = TorqueSpeedLimit.constant(12.5)
    assert const.kind == "constant" and const.stall == 12.5 and const.slope == 0.0
    assert math.isinf(const.zero_torque_speed)
    lim = ActuatorLimits([un, const], ["a", "b"])
    speed = np.array([[0.0, 0.0], [100.0, -1e3]])
    env = lim.envelope(speed)
    assert np.all(np.isinf(env[:, 0]))
    np.testing.assert_array_equal(env[:, 1], [12.5, 12.5])
    np.testing.assert_array_equal(
        lim.apply(np.array([1e9, -20.0]), np.array([1e3, 1e3])), [1e9, -12.5]
    )
    assert lim.limited.tolist() == [False, True]


def test_unlimited_set_and_from_mapping_defaults():
    """ActuatorLimits.unlimited and unnamed coordinates of from_mapping are all unlimited."""
    assert not ActuatorLimits.unlimited(NAMES).limited.any()
    lim = paper_limits()
    assert lim.limited.tolist() == [False, False, False, True, True]
    assert lim.names == NAMES
    desc = lim.describe()
    assert desc["base_x"]["kind"] == "unlimited"
    assert desc["joint_2"] == {"kind": "torque_speed", "stall": 6.45, "slope": 2.4}


@pytest.mark.parametrize(
    ("stall", "slope", "fragment"),
    [
        (0.0, 0.0, "stall torque must be > 0"),
        (-1.0, 0.0, "stall torque must be > 0"),
        (float("nan"), 0.0, "stall torque must be > 0"),
        (-math.inf, 0.0, "stall torque must be > 0"),
        (10.0, -0.1, "slope must be >= 0"),
        (10.0, math.inf, "slope must be >= 0"),
        (10.0, float("nan"), "slope must be >= 0"),
        (math.inf, 1.0, "cannot have a slope"),
    ],
)
def test_invalid_limit_is_a_config_error(stall, slope, fragment):
    """A non-positive stall, a negative or non-finite slope, or a sloped infinite stall raise."""
    with pytest.raises(ConfigError, match=fragment) as info:
        TorqueSpeedLimit(stall, slope)
    assert "\n" not in str(info.value)


def test_constant_limit_must_be_positive():
    """TorqueSpeedLimit.constant(0) raises ConfigError naming the value."""
    with pytest.raises(ConfigError, match="got 0.0"):
        TorqueSpeedLimit.constant(0)


def test_names_and_limits_must_match():
    """ActuatorLimits with 2 limits for 3 names raises ConfigError stating both counts."""
    with pytest.raises(ConfigError, match="2 limits for 3 coordinates"):
        ActuatorLimits(PAPER_ARM_LIMITS, ["a", "b", "c"])


def test_unknown_coordinate_in_mapping_lists_the_coordinates():
    """from_mapping with an unknown name raises ConfigError naming it and every coordinate."""
    with pytest.raises(ConfigError) as info:
        ActuatorLimits.from_mapping(NAMES, {"joint_3": PAPER_ARM_LIMITS[0]})
    msg = str(info.value)
    assert "joint_3" in msg
    for n in NAMES:
        assert n in msg


def test_limits_are_frozen():
    """TorqueSpeedLimit is immutable."""
    with pytest.raises(AttributeError):
        PAPER_ARM_LIMITS[0].stall = 1.0  # type: ignore[misc]
