"""Curved base paths (arc, S-curve): closed-form derivatives and a yaw along the travel."""

from __future__ import annotations

import numpy as np
import pytest

from smc_mm.errors import ConfigError
from smc_mm.trajectories import ArcPath, SCurvePath

H = 1e-5
T = np.linspace(0.05, 9.95, 397)
PATHS = (
    ArcPath(center=(0.5, 1.0), radius=0.8, speed=0.3, start_angle=0.4, direction=-1),
    ArcPath(),
    SCurvePath(start=(1.0, -1.0), heading=0.7, speed=0.2, amplitude=-0.3, wavelength=1.7),
)


def _central(f, t):
    return (f(t + H) - f(t - H)) / (2.0 * H)


@pytest.mark.parametrize("path", PATHS, ids=lambda p: type(p).__name__)
def test_derivatives_match_central_differences(path):
    """Returned velocity and acceleration are the time derivatives of the pose (off the kinks)."""
    t = T[np.abs(T * getattr(path, "speed", 0) - getattr(path, "wavelength", -1.0)) > 1e-3]
    s = path.evaluate(t)
    np.testing.assert_allclose(s.v, _central(lambda x: path.evaluate(x).p, t), atol=1e-8)
    np.testing.assert_allclose(s.a, _central(lambda x: path.evaluate(x).v, t), atol=1e-7)


@pytest.mark.parametrize("path", PATHS, ids=lambda p: type(p).__name__)
def test_yaw_follows_the_direction_of_travel(path):
    """The velocity has no component across the yaw (a differential drive can follow it)."""
    s = path.evaluate(T)
    lateral = -np.sin(s.p[:, 2]) * s.v[:, 0] + np.cos(s.p[:, 2]) * s.v[:, 1]
    forward = np.cos(s.p[:, 2]) * s.v[:, 0] + np.sin(s.p[:, 2]) * s.v[:, 1]
    assert np.abs(lateral).max() < 1e-12
    assert forward.min() > 0


def test_arc_stays_on_its_circle_at_its_speed():
    """Every arc point is at the radius from the centre and moves at the given speed."""
    path = PATHS[0]
    s = path.evaluate(T)
    assert np.allclose(np.hypot(s.p[:, 0] - 0.5, s.p[:, 1] - 1.0), 0.8, atol=1e-12)
    assert np.allclose(np.hypot(s.v[:, 0], s.v[:, 1]), 0.3, atol=1e-12)
    assert np.allclose(s.v[:, 2], -0.3 / 0.8)


def test_s_curve_changes_lane_by_its_amplitude_smoothly():
    """The S leaves one line and joins the parallel line A to its left, yaw and yaw rate smooth."""
    path = SCurvePath(heading=0.3, speed=0.25, amplitude=0.2, wavelength=1.0)
    s = path.evaluate(np.array([0.0, 4.0, 6.0]))
    normal = np.array([-np.sin(0.3), np.cos(0.3)])
    assert np.allclose(s.p[:, :2] @ normal, [0.0, 0.2, 0.2], atol=1e-12)
    assert np.allclose(s.p[:, 2], 0.3, atol=1e-12) and np.allclose(s.v[:, 2], 0.0, atol=1e-12)
    mid = path.evaluate(np.array([2.0]))
    assert np.arctan(2 * 0.2 / 1.0) == pytest.approx(mid.p[0, 2] - 0.3)  # max slope 2A/lambda


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: ArcPath(radius=0.0), "radius must be > 0 m, got 0.0"),
        (lambda: ArcPath(direction=2), r"direction must be \+1 or -1, got 2"),
        (lambda: SCurvePath(wavelength=-1.0), "wavelength must be > 0 m, got -1.0"),
        (lambda: SCurvePath(speed=-0.1), "speed must be >= 0 m/s, got -0.1"),
    ],
)
def test_bad_path_parameters_are_one_line_errors(make, match):
    """Bad arc/S-curve parameters raise ConfigError naming the value."""
    with pytest.raises(ConfigError, match=match):
        make()
