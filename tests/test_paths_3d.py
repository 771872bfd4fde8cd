"""3D end-effector paths and the arc and waypoint base paths: closed forms and differences."""

from __future__ import annotations

import numpy as np
import pytest
from paths import TurningBase

from smc_mm.errors import ConfigError
from smc_mm.trajectories import (
    ArcPath,
    CirclePath,
    FigureEightPath,
    LineSegmentPath,
    SplinePath,
    WaypointPath,
)

H = 1e-5  # finite-difference step [s]


def check_derivatives(evaluate, t: np.ndarray, atol: float = 1e-8) -> None:
    s = evaluate(t)
    dp = (evaluate(t + H).p - evaluate(t - H).p) / (2 * H)
    dv = (evaluate(t + H).v - evaluate(t - H).v) / (2 * H)
    np.testing.assert_allclose(s.v, dp, atol=atol)
    np.testing.assert_allclose(s.a, dv, atol=atol)


NORMALS = [(0.0, 0.0, 1.0), (1.0, 2.0, -0.5), (0.95, 0.3, 0.1), (0.0, -3.0, 0.0)]


@pytest.mark.parametrize("normal", NORMALS)
@pytest.mark.parametrize("direction", [1, -1])
def test_circle_with_a_normal_lies_in_its_plane(normal, direction):
    """A circle given by a normal keeps its radius, lies in the plane and turns about n."""
    c0 = np.array([0.6, -0.1, 0.5])
    path = CirclePath(tuple(c0), 0.2, 3.0, normal=normal, phase=0.3, direction=direction)
    n = np.asarray(normal) / np.linalg.norm(normal)
    t = np.linspace(0.0, 3.0, 61)
    s = path.local(t)
    rel = s.p - c0
    np.testing.assert_allclose(np.linalg.norm(rel, axis=1), 0.2, rtol=1e-14)
    np.testing.assert_allclose(rel @ n, 0.0, atol=1e-15)
    assert np.all(np.sign(np.cross(rel, s.v) @ n) == direction)
    np.testing.assert_allclose(s.p[0], s.p[-1], atol=1e-15)
    check_derivatives(path.local, t)


@pytest.mark.parametrize(
    "plane, normal", [("xy", (0, 0, 1)), ("xz", (0, -1, 0)), ("yz", (1, 0, 0))]
)
def test_named_plane_equals_its_normal(plane, normal):
    """The named planes are the circles of their documented normals, point for point."""
    t = np.linspace(0.0, 2.0, 9)
    a = CirclePath((0.1, 0.2, 0.3), 0.1, 2.0, plane=plane, phase=0.7).local(t)
    b = CirclePath((0.1, 0.2, 0.3), 0.1, 2.0, normal=normal, phase=0.7).local(t)
    for x, y in zip(a, b):
        np.testing.assert_allclose(x, y, atol=1e-15)


def test_tilted_circle_on_a_turning_base_matches_differences():
    """A tilted circle riding a moving, turning base: rates equal central differences."""
    path = CirclePath((0.7, 0.1, 0.5), 0.15, 4.0, normal=(1.0, 0.0, 1.0))
    base = TurningBase()
    check_derivatives(lambda x: path.evaluate(x, base.evaluate(x)), np.linspace(0, 5, 51))


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"plane": "xz", "normal": (0, 0, 1)}, "give plane or normal, not both"),
        ({"normal": (0, 0, 0)}, "normal must have a non-zero length"),
        ({"normal": (0, 1)}, "normal must be a vector (nx, ny, nz)"),
    ],
)
def test_circle_rejects_bad_normals(kwargs, message):
    """A zero or short normal, or a normal with a named plane, is a ConfigError."""
    with pytest.raises(ConfigError) as info:
        CirclePath((0, 0, 0), 0.1, 1.0, **kwargs)
    assert str(info.value).startswith(message)


def test_line_segment_goes_rest_to_rest_along_the_segment():
    """The segment starts and ends at rest at its end points and never leaves the line."""
    a, b = np.array([0.5, -0.2, 0.4]), np.array([0.8, 0.3, 0.6])
    path = LineSegmentPath(tuple(a), tuple(b), duration=2.0, start_time=0.5)
    t = np.array([0.0, 0.5, 2.5, 4.0])
    s = path.local(t)
    np.testing.assert_allclose(s.p, [a, a, b, b], atol=1e-15)
    np.testing.assert_allclose(s.v, 0.0, atol=1e-15)
    np.testing.assert_allclose(s.a, 0.0, atol=1e-15)
    tt = np.linspace(0.0, 3.0, 301)
    rel = path.local(tt).p - a
    d = (b - a) / np.linalg.norm(b - a)
    np.testing.assert_allclose(rel - np.outer(rel @ d, d), 0.0, atol=1e-15)
    mid = path.local(1.5)  # u = 1/2: S = 1/2, S' = 140/64 / T
    np.testing.assert_allclose(mid.p[0], (a + b) / 2, atol=1e-15)
    np.testing.assert_allclose(mid.v[0], (b - a) * 140 / 64 / 2.0, atol=1e-15)
    check_derivatives(path.local, np.linspace(-0.5, 3.5, 160))  # off the kinks


def test_line_segment_acceleration_is_consistent_at_its_ends():
    """Central differences of the rate match the acceleration at second order at both ends.

    At t0 and t0 + T (and around them) the mismatch at 1 ms is below 1e-5 relative and
    quarters when the step halves (a jerk jump there, as in a quintic, gives 15 h / T^3).
    """
    path = LineSegmentPath((0.0, 0.0, 0.0), (0.3, 0.0, 0.0), duration=2.0, start_time=0.5)
    ends = np.array([0.5, 2.5])
    errors = []
    for h in (2e-3, 1e-3):
        cd = (path.local(ends + h).v - path.local(ends - h).v) / (2 * h)
        errors.append(np.max(np.abs(cd - path.local(ends).a)))
    peak = np.max(np.abs(path.local(np.linspace(0.5, 2.5, 401)).a))
    assert errors[1] / peak < 1e-5
    assert errors[0] / errors[1] == pytest.approx(4.0, rel=0.1)


def test_figure_eight_spans_its_box_and_crosses_at_the_centre():
    """The lemniscate lies in its plane, spans +-a by +-b, crosses at the centre, closes."""
    c0 = np.array([0.5, 0.0, 0.6])
    path = FigureEightPath(tuple(c0), 0.2, 0.1, 4.0, normal=(0.0, 1.0, 1.0))
    ea, eb, n = path.axes
    t = np.linspace(0.0, 4.0, 4001)
    s = path.local(t)
    rel = s.p - c0
    np.testing.assert_allclose(rel @ n, 0.0, atol=1e-15)
    assert np.max(rel @ ea) == pytest.approx(0.2, abs=1e-12)
    assert np.min(rel @ ea) == pytest.approx(-0.2, abs=1e-12)
    assert np.max(rel @ eb) == pytest.approx(0.1, abs=1e-6)
    np.testing.assert_allclose(path.local([0.0, 2.0, 4.0]).p, [c0, c0, c0], atol=1e-15)
    x, y = rel @ ea, rel @ eb  # Gerono: y^2 = (b/a)^2 x^2 (1 - x^2 / a^2) * 4 ... with b sin 2t
    np.testing.assert_allclose(y**2, 4 * (0.1 / 0.2) ** 2 * x**2 * (1 - x**2 / 0.2**2), atol=1e-15)
    check_derivatives(path.local, np.linspace(0, 4, 81))
    base = TurningBase()
    check_derivatives(lambda x: path.evaluate(x, base.evaluate(x)), np.linspace(0, 4, 41))


TIMES = (0.0, 1.0, 1.5, 3.0, 4.2)
POINTS = ((0.5, 0.0, 0.4), (0.6, 0.1, 0.5), (0.55, 0.25, 0.45), (0.4, 0.1, 0.6), (0.5, 0.0, 0.4))


def test_spline_passes_its_waypoints_and_rests_at_the_ends():
    """The spline passes every waypoint at its time and rests at the first and last."""
    path = SplinePath(TIMES, POINTS, moves_with_base=False)
    s = path.local(TIMES)
    np.testing.assert_allclose(s.p, POINTS, atol=1e-14)
    np.testing.assert_allclose(s.v[[0, -1]], 0.0, atol=1e-13)
    np.testing.assert_allclose(s.a[[0, -1]], 0.0, atol=1e-12)
    out = path.local([-1.0, 5.0])
    np.testing.assert_allclose(out.p, [POINTS[0], POINTS[-1]], atol=1e-14)
    np.testing.assert_array_equal(out.v, 0.0)


def test_spline_is_c2_across_its_knots():
    """Velocity and acceleration are continuous at every knot (left and right limits agree)."""
    path = SplinePath(TIMES, POINTS)
    eps = 1e-9
    for tk in TIMES:
        left, right = path.local(tk - eps), path.local(tk + eps)
        np.testing.assert_allclose(left.v, right.v, atol=1e-7)
        np.testing.assert_allclose(left.a, right.a, atol=1e-6)
    check_derivatives(path.local, np.linspace(-0.5, 4.7, 208), atol=1e-7)


def test_two_point_spline_is_the_quintic_rest_to_rest():
    """Through two points the spline is the quintic 10u^3 - 15u^4 + 6u^5 scaling."""
    path = SplinePath((1.0, 3.0), ((0, 0, 0), (2.0, -1.0, 0.5)))
    t = np.linspace(1.0, 3.0, 11)
    u = (t - 1.0) / 2.0
    S = 10 * u**3 - 15 * u**4 + 6 * u**5
    np.testing.assert_allclose(path.local(t).p, np.outer(S, [2.0, -1.0, 0.5]), atol=1e-14)


@pytest.mark.parametrize(
    "times, points, message",
    [
        ((0.0, 1.0, 1.0), POINTS[:3], "times must be strictly increasing"),
        ((0.0, np.nan), POINTS[:2], "times must be finite"),
        ((0.0,), POINTS[:1], "a spline needs at least 2 points"),
        ((0.0, 1.0), ((0, 0), (1, 1)), "points must be a list of (x, y, z)"),
        ((0.0, 1.0, 2.0), POINTS[:2], "need one point per time"),
    ],
)
def test_spline_rejects_bad_waypoints(times, points, message):
    """Bad spline waypoints raise ConfigError saying what is wrong."""
    with pytest.raises(ConfigError) as info:
        SplinePath(times, points)
    assert str(info.value).startswith(message)


@pytest.mark.parametrize("direction", [1, -1])
def test_arc_stays_on_its_circle_facing_its_motion(direction):
    """The base keeps its distance from the centre, faces along its velocity, at speed V."""
    path = ArcPath(center=(1.0, -0.5), radius=2.0, start_angle=0.3, speed=0.4, direction=direction)
    t = np.linspace(0.0, 20.0, 201)
    s = path.evaluate(t)
    np.testing.assert_allclose(np.hypot(s.p[:, 0] - 1.0, s.p[:, 1] + 0.5), 2.0, rtol=1e-14)
    np.testing.assert_allclose(np.hypot(s.v[:, 0], s.v[:, 1]), 0.4, rtol=1e-14)
    heading = np.column_stack([np.cos(s.p[:, 2]), np.sin(s.p[:, 2])])
    np.testing.assert_allclose(heading * 0.4, s.v[:, :2], atol=1e-14)
    np.testing.assert_allclose(s.v[:, 2], direction * 0.4 / 2.0, rtol=1e-14)
    np.testing.assert_allclose(s.p[0, :2], [1.0 + 2 * np.cos(0.3), -0.5 + 2 * np.sin(0.3)])


def test_arc_with_ramp_matches_differences():
    """A ramped arc: closed-form rates and accelerations equal central differences."""
    path = ArcPath(center=(0.0, 0.0), radius=1.5, speed=0.3, direction=-1, ramp_time=2.0)
    check_derivatives(path.evaluate, np.linspace(-0.5, 4.0, 91))


def test_waypoints_pass_their_poses_and_turn_the_short_way():
    """The base passes its poses; yaw goes 3.0 -> -3.0 through pi (unwrapped, +0.28 rad)."""
    times = (0.0, 2.0, 4.0, 5.0)
    poses = ((0.0, 0.0, 3.0), (1.0, 0.5, -3.0), (2.0, 0.0, -2.0), (2.5, -0.5, -1.0))
    path = WaypointPath(times, poses)
    s = path.evaluate(times)
    np.testing.assert_allclose(s.p[:, :2], np.asarray(poses)[:, :2], atol=1e-14)
    np.testing.assert_allclose(s.p[:, 2], [3.0, 2 * np.pi - 3.0, 2 * np.pi - 2.0, 2 * np.pi - 1.0])
    yaw = path.evaluate(np.linspace(0, 2, 201)).p[:, 2]
    assert yaw.min() > 2.9 and yaw.max() < 3.5  # not the long way round through 0
    check_derivatives(path.evaluate, np.linspace(-0.5, 5.5, 120), atol=1e-7)


def test_waypoints_reject_bad_poses():
    """Poses that are not (x, y, yaw) triples raise ConfigError naming them."""
    with pytest.raises(ConfigError, match=r"poses must be a list of \(x, y, yaw\)"):
        WaypointPath((0.0, 1.0), ((0, 0), (1, 1)))


def test_describe_round_trips_through_the_constructors():
    """describe() without its kind rebuilds an equal path, for every new kind."""
    paths = [
        CirclePath((0.5, 0, 0.4), 0.1, 2.0, normal=(1, 0, 1)),
        LineSegmentPath((0, 0, 0), (1, 1, 1), 2.0, start_time=1.0),
        FigureEightPath((0.5, 0, 0.4), 0.2, 0.1, 4.0, plane="yz"),
        SplinePath(TIMES, POINTS),
        ArcPath((1, 2), 3.0, 0.5, 0.2, -1, 1.0),
        WaypointPath((0, 1), ((0, 0, 0), (1, 0, 1))),
    ]
    for p in paths:
        d = p.describe()
        kind = d.pop("kind")
        assert isinstance(kind, str)
        assert type(p)(**d) == p
