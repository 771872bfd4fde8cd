"""Closed-form base and end-effector paths against closed forms and central finite differences."""

from __future__ import annotations

import numpy as np
import pytest
from paths import TurningBase

import smc_mm.trajectories as trajectories
from smc_mm.errors import ConfigError
from smc_mm.trajectories import CirclePath, PathSample, StraightLinePath

H = 1e-5  # finite-difference step [s]


def central(f, t: np.ndarray) -> np.ndarray:
    """Central difference of f(t) -> (N, d) at times t."""
    return (f(t + H) - f(t - H)) / (2.0 * H)


def check_derivatives(evaluate, t: np.ndarray, atol: float = 1e-8) -> None:
    s = evaluate(t)
    np.testing.assert_allclose(s.v, central(lambda x: evaluate(x).p, t), atol=atol)
    np.testing.assert_allclose(s.a, central(lambda x: evaluate(x).v, t), atol=atol)


def test_exports_sorted():
    """The package exports the path types and their sample with a sorted __all__."""
    assert trajectories.__all__ == sorted(trajectories.__all__)
    assert set(trajectories.__all__) == {
        "ArcPath",
        "CirclePath",
        "EndEffectorPath",
        "FigureEightPath",
        "LineSegmentPath",
        "PathSample",
        "SCurvePath",
        "SplinePath",
        "StraightLinePath",
        "WaypointPath",
    }


def test_line_without_ramp_is_uniform_motion():
    """Without a ramp the base moves at constant speed along the heading and holds the yaw."""
    path = StraightLinePath(start=(1.0, -2.0), heading=np.pi / 3, speed=0.4)
    t = np.array([0.0, 0.5, 2.0, 7.25])
    s = path.evaluate(t)
    d = np.array([0.5, np.sqrt(3) / 2])
    np.testing.assert_allclose(s.p[:, :2], np.array([1.0, -2.0]) + 0.4 * t[:, None] * d, atol=1e-15)
    np.testing.assert_allclose(s.p[:, 2], np.pi / 3)
    np.testing.assert_allclose(s.v, np.tile(np.r_[0.4 * d, 0.0], (4, 1)), atol=1e-15)
    np.testing.assert_array_equal(s.a, 0.0)
    assert s.p.shape == s.v.shape == s.a.shape == (4, 3)


def test_line_ramp_derivatives_match_finite_differences():
    """Closed-form velocity and acceleration of the ramped line equal central differences."""
    path = StraightLinePath(start=(0.3, 0.1), heading=-0.7, speed=0.25, ramp_time=2.0)
    t = np.linspace(-0.5, 3.5, 161)
    check_derivatives(path.evaluate, t)


def test_line_ramp_is_c2_smoothstep():
    """Speed rises 0 -> V, acceleration is continuous and zero at both ends of the ramp."""
    V, T = 0.1, 1.5
    path = StraightLinePath(speed=V, ramp_time=T)
    eps = 1e-9
    s = path.evaluate(np.array([-eps, 0.0, eps, T - eps, T, T + eps, 10.0]))
    speed = s.v[:, 0]
    np.testing.assert_allclose(speed[:3], 0.0, atol=1e-12)
    np.testing.assert_allclose(speed[3:], V, atol=1e-10)
    np.testing.assert_allclose(s.a[:, 0], 0.0, atol=1e-9)
    mid = path.evaluate(np.array([T / 2]))
    assert mid.v[0, 0] == pytest.approx(V / 2)  # smoothstep(1/2) = 1/2
    assert mid.a[0, 0] == pytest.approx(V / T * 30 / 16)  # 30 u^2 (1 - u)^2 at u = 1/2


def test_line_ramp_position_integrates_its_velocity():
    """Position equals the trapezoid integral of the velocity; after the ramp s = V (t - T/2)."""
    path = StraightLinePath(speed=0.2, ramp_time=3.0)
    t = np.linspace(0.0, 5.0, 50001)
    s = path.evaluate(t)
    integral = np.concatenate([[0.0], np.cumsum(0.5 * (s.v[1:, 0] + s.v[:-1, 0]) * np.diff(t))])
    np.testing.assert_allclose(s.p[:, 0], integral, atol=1e-9)
    assert s.p[-1, 0] == pytest.approx(0.2 * (5.0 - 1.5), abs=1e-14)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"speed": -0.1}, "speed must be >= 0 m/s, got -0.1"),
        ({"ramp_time": -1.0}, "ramp_time must be >= 0 s, got -1.0"),
        ({"heading": float("nan")}, "heading must be finite [rad], got nan"),
        ({"start": (0.0, 1.0, 2.0)}, "start must be (x, y) [m], got (0.0, 1.0, 2.0)"),
        ({"speed": "fast"}, "speed must be a number [m/s], got 'fast'"),
    ],
)
def test_line_rejects_bad_parameters(kwargs, message):
    """Bad line parameters raise ConfigError naming the value."""
    with pytest.raises(ConfigError) as info:
        StraightLinePath(**kwargs)
    assert str(info.value) == message


def test_line_describe_is_plain_data():
    """describe() gives the kind and every parameter as plain data."""
    d = StraightLinePath(start=(1, 2), heading=0.5, speed=0.3, ramp_time=1).describe()
    expected = {"kind": "line", "start": [1.0, 2.0], "heading": 0.5, "speed": 0.3, "ramp_time": 1.0}
    assert d == expected


@pytest.mark.parametrize(
    "plane, normal", [("xy", [0, 0, 1]), ("xz", [0, -1, 0]), ("yz", [1, 0, 0])]
)
@pytest.mark.parametrize("direction", [1, -1])
def test_circle_local_geometry(plane, normal, direction):
    """The local circle keeps its radius, lies in its plane, turns as documented and repeats."""
    c0 = np.array([0.8, -0.2, 0.3])
    path = CirclePath(tuple(c0), 0.15, 4.0, plane=plane, phase=0.4, direction=direction)
    t = np.linspace(0.0, 4.0, 41)
    s = path.local(t)
    rel = s.p - c0
    np.testing.assert_allclose(np.linalg.norm(rel, axis=1), 0.15)
    np.testing.assert_allclose(rel @ np.asarray(normal, float), 0.0, atol=1e-15)
    spin = np.cross(rel, s.v) @ np.asarray(normal, float)
    assert np.all(np.sign(spin) == direction)
    np.testing.assert_allclose(np.linalg.norm(s.v, axis=1), 2 * np.pi * 0.15 / 4.0)
    np.testing.assert_allclose(s.p[0], s.p[-1], atol=1e-15)
    check_derivatives(path.local, t)


def test_circle_phase_is_angle_at_time_zero():
    """At t = 0 the point sits at angle phase from the plane's first axis."""
    s = CirclePath((0, 0, 0), 2.0, 1.0, plane="yz", phase=np.pi / 2).local(0.0)
    np.testing.assert_allclose(s.p, [[0.0, 0.0, 2.0]], atol=1e-15)


def test_world_circle_ignores_the_base():
    """A circle that does not move with the base is its local path whatever the base does."""
    path = CirclePath((1.0, 0.0, 0.3), 0.1, 2.0, moves_with_base=False)
    t = np.linspace(0, 2, 11)
    for a, b in zip(path.evaluate(t, TurningBase().evaluate(t)), path.local(t)):
        np.testing.assert_array_equal(a, b)
    for a, b in zip(path.evaluate(t, None), path.local(t)):
        np.testing.assert_array_equal(a, b)


def test_circle_on_turning_base_position():
    """Composed position equals b + Rz(yaw) c computed with explicit rotation matrices."""
    path = CirclePath((0.85, 0.05, 0.3), 0.15, 5.0, plane="xz", phase=0.2)
    t = np.linspace(0.0, 6.0, 13)
    base = TurningBase().evaluate(t)
    s = path.evaluate(t, base)
    c = path.local(t).p
    for k in range(t.size):
        x, y, psi = base.p[k]
        R = np.array([[np.cos(psi), -np.sin(psi), 0], [np.sin(psi), np.cos(psi), 0], [0, 0, 1]])
        np.testing.assert_allclose(s.p[k], np.array([x, y, 0.0]) + R @ c[k], atol=1e-15)


@pytest.mark.parametrize("plane", ["xy", "xz", "yz"])
def test_circle_on_turning_base_derivatives_match_finite_differences(plane):
    """Velocity and acceleration of a circle on a moving, turning base match central differences."""
    path = CirclePath((0.85, 0.05, 0.3), 0.15, 5.0, plane=plane, phase=0.2, direction=-1)
    base = TurningBase()
    t = np.linspace(0.0, 6.0, 61)
    check_derivatives(lambda x: path.evaluate(x, base.evaluate(x)), t)


def test_circle_with_base_needs_a_base_sample():
    """A circle moving with the base refuses to evaluate without a base sample."""
    with pytest.raises(ConfigError, match="moves_with_base=True"):
        CirclePath((0, 0, 0), 0.1, 1.0).evaluate(np.zeros(3), None)


def test_circle_rejects_a_base_of_the_wrong_shape():
    """A base sample of the wrong shape raises ConfigError naming the shapes."""
    t = np.zeros(4)
    bad = PathSample(np.zeros((3, 3)), np.zeros((3, 3)), np.zeros((3, 3)))
    with pytest.raises(ConfigError, match=r"must have shape \(4, 3\).*got \(3, 3\)"):
        CirclePath((0, 0, 0), 0.1, 1.0).evaluate(t, bad)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"radius": 0.0}, "radius must be > 0 m, got 0.0"),
        ({"period": -5.0}, "period must be > 0 s, got -5.0"),
        ({"plane": "xx"}, "unknown plane 'xx'; valid planes: xy, xz, yz"),
        ({"direction": 2}, "direction must be +1 or -1, got 2"),
        ({"center": (1.0, 2.0)}, "center must be (x, y, z) [m], got (1.0, 2.0)"),
        ({"phase": float("inf")}, "phase must be finite [rad], got inf"),
    ],
)
def test_circle_rejects_bad_parameters(kwargs, message):
    """Bad circle parameters raise ConfigError naming the value and what is valid."""
    args = {"center": (0.0, 0.0, 0.0), "radius": 0.1, "period": 1.0} | kwargs
    with pytest.raises(ConfigError) as info:
        CirclePath(**args)
    assert str(info.value) == message


def test_bad_times_raise_config_error():
    """Times must be finite and at most 1-D."""
    path = StraightLinePath()
    with pytest.raises(ConfigError, match="finite"):
        path.evaluate([0.0, np.nan])
    with pytest.raises(ConfigError, match=r"1-D array, got shape \(2, 2\)"):
        path.evaluate(np.zeros((2, 2)))


def test_circle_describe_is_plain_data():
    """describe() gives the kind and every parameter as plain data."""
    d = CirclePath((0.85, 0, 0.3), 0.15, 5, plane="xz", direction=-1).describe()
    assert d == {
        "kind": "circle",
        "center": [0.85, 0.0, 0.3],
        "radius": 0.15,
        "period": 5.0,
        "plane": "xz",
        "phase": 0.0,
        "direction": -1,
        "moves_with_base": True,
    }
