"""Replay scene: frame sampling, saturation, paths; the synthetic results all viewer tests use."""

from __future__ import annotations

import numpy as np
import pytest

from smc_mm.errors import ConfigError, ResultFileError
from smc_mm.result import SimulationResult
from smc_mm.robot import RobotModel

K = np.array([[34.67, 12.21], [6.45, 2.4]])  # Eq. 23: |tau_i| <= K_i1 - K_i2 |qdot_i|


def arm_angles(t: np.ndarray) -> np.ndarray:
    """Joint angles [rad] sweeping sinusoids, (N, 2)."""
    w = 2 * np.pi / 5.0
    return np.column_stack([0.3 + 0.5 * np.sin(w * t), 1.1 + 0.4 * np.cos(w * t)])


def synthetic_result(
    duration: float = 2.0,
    dt: float = 0.01,
    robot: RobotModel | None = None,
    saturate: tuple[float, float] | None = (0.8, 1.2),
) -> SimulationResult:
    """A physically consistent run of the paper's robot, without a controller.

    The base drives along world x at 0.1 m/s (y = 0, yaw = 0.2 t), the arm angles sweep
    sinusoids; ee_pos is the forward kinematics of q, ee_ref a circle of radius 0.15 m around a
    point 0.6 m ahead of joint 1.  Joint 1's commanded torque exceeds its Eq. 23 envelope
    exactly for t in ``saturate``.
    """
    robot = robot or RobotModel()
    t = np.arange(int(round(duration / dt)) + 1) * dt
    n = len(t)
    x, y, yaw = 0.1 * t, np.zeros(n), 0.2 * t
    arm = arm_angles(t)
    q = np.column_stack([x, y, np.cos(yaw), np.sin(yaw), arm])
    z = np.column_stack([x, y, yaw, arm])
    zd = np.gradient(z, t, axis=0)
    v = zd.copy()  # LOCAL base velocity: rotate the world rate by -yaw
    v[:, 0] = np.cos(yaw) * zd[:, 0] + np.sin(yaw) * zd[:, 1]
    v[:, 1] = -np.sin(yaw) * zd[:, 0] + np.cos(yaw) * zd[:, 1]
    limit = np.full((n, 5), np.inf)
    limit[:, 3:] = np.maximum(0.0, K[:, 0] - K[:, 1] * np.abs(zd[:, 3:]))
    tau = 0.5 * limit.copy()
    tau[:, :3] = 10.0 * np.sin(t)[:, None]
    if saturate is not None:
        inside = (t >= saturate[0]) & (t <= saturate[1])
        tau[inside, 3] = -1.5 * limit[inside, 3]
    ee = robot.frame_positions(q)
    joint1 = np.column_stack([x + 0.25 * np.cos(yaw), y + 0.25 * np.sin(yaw), np.full(n, 0.3)])
    w = 2 * np.pi / 5.0
    ee_ref = joint1 + np.column_stack(
        [0.6 + 0.15 * np.cos(w * t), 0.15 * np.sin(w * t), np.zeros(n)]
    )
    return SimulationResult(
        t=t,
        q=q,
        v=v,
        z=z,
        zd=zd,
        z_ref=z,
        zd_ref=zd,
        zdd_ref=np.zeros_like(z),
        tau_cmd=tau,
        tau_applied=np.clip(tau, -limit, limit),
        tau_limit=limit,
        s=np.full_like(z, np.nan),
        ee_pos=ee,
        ee_ref=ee_ref,
        base_pose=np.column_stack([x, y, yaw]),
        base_ref=np.column_stack([x, y, yaw]),
        coordinate_names=robot.coordinate_names,
        arm_index=robot.arm_v_index,
        metadata={"robot": robot.describe(), "scenario": {"name": "synthetic"}},
    )


def planar_link_poses(x: float, y: float, yaw: float, q1: float, q2: float) -> dict:
    """Closed-form world positions and yaw angles of mm2link's links (robot_spec.md geometry)."""
    j1 = np.array([x + 0.25 * np.cos(yaw), y + 0.25 * np.sin(yaw), 0.3])
    j2 = j1 + 0.5 * np.array([np.cos(yaw + q1), np.sin(yaw + q1), 0.0])
    ee = j2 + 0.5 * np.array([np.cos(yaw + q1 + q2), np.sin(yaw + q1 + q2), 0.0])
    return {
        "base_link": (np.array([x, y, 0.0]), yaw),
        "link_1": (j1, yaw + q1),
        "link_2": (j2, yaw + q1 + q2),
        "ee": (ee, yaw + q1 + q2),
    }


def unpack(packed: bytes) -> dict:
    import umsgpack

    return umsgpack.unpackb(packed)


def float32_array(ext) -> np.ndarray:
    return np.frombuffer(ext.data, dtype=np.float32)


@pytest.fixture(scope="module")
def result():
    return synthetic_result()


def test_frame_indices_pick_the_last_sample_at_or_before_each_frame_time():
    """At 30 fps over 10 s sampled at 1 kHz, frame j shows sample floor(j * 1000 / 30)."""
    from smc_mm.viewer.scene import frame_indices

    t = np.arange(10001) * 1e-3
    idx = frame_indices(t, 30)
    expected = (np.arange(301) * 1000) // 30
    expected[-1] = 10000  # 300 / 30 = 10 s exactly: the final sample
    np.testing.assert_array_equal(idx, expected)


def test_frame_indices_end_on_the_final_sample():
    """A span that is not a whole number of frames still ends on the last sample."""
    from smc_mm.viewer.scene import frame_indices

    t = np.arange(1051) * 1e-3  # 1.05 s
    idx = frame_indices(t, 10)
    np.testing.assert_array_equal(idx, [0, 100, 200, 300, 400, 500, 600, 700, 800, 900, 1000, 1050])


@pytest.mark.parametrize("fps", [0.0, -5.0, float("nan"), float("inf")])
def test_frame_indices_reject_bad_fps(fps):
    """fps must be positive and finite; the message names the value."""
    from smc_mm.viewer.scene import frame_indices

    with pytest.raises(ConfigError, match="fps must be a positive number"):
        frame_indices(np.arange(10) * 0.1, fps)


def test_saturation_mask_is_the_constructed_window(result):
    """Saturated exactly where |tau_cmd| was built above the Eq. 23 envelope (t in [0.8, 1.2])."""
    from smc_mm.viewer.scene import saturation_mask

    mask = saturation_mask(result)
    np.testing.assert_array_equal(mask, (result.t >= 0.8) & (result.t <= 1.2))


def test_saturation_mask_ignores_unlimited_coordinates(result):
    """Infinite limits (the base) never count, however large the force."""
    from smc_mm.viewer.scene import saturation_mask

    r = synthetic_result(saturate=None)
    r.tau_cmd[:, :3] = 1e9
    assert not saturation_mask(r).any()


def test_scene_draws_the_reference_path_as_given(result):
    """The ee_ref line holds the result's reference points (float32), in order."""
    from smc_mm.viewer.recorder import recording_visualizer
    from smc_mm.viewer.scene import ReplayScene

    vis = recording_visualizer()
    ReplayScene(vis, result)
    node = vis.window.tree["meshcat"]["smc_mm"]["paths"]["ee_ref"]
    obj = unpack(node.object)["object"]
    pts = float32_array(obj["geometries"][0]["data"]["attributes"]["position"]["array"])
    np.testing.assert_allclose(pts.reshape(-1, 3), result.ee_ref, atol=1e-6)
    assert obj["object"]["type"] == "Line"


def test_scene_rejects_a_result_that_does_not_fit_the_robot(result):
    """q with the wrong number of columns is a ResultFileError naming both shapes."""
    from smc_mm.viewer.recorder import recording_visualizer
    from smc_mm.viewer.scene import ReplayScene

    bad = synthetic_result()
    bad.q = bad.q[:, :5]
    with pytest.raises(ResultFileError, match=r"q has shape \(201, 5\).*\(201, 6\)"):
        ReplayScene(recording_visualizer(), bad)


def test_scene_rejects_an_empty_result():
    """A result without samples has nothing to replay."""
    from smc_mm.viewer.recorder import recording_visualizer
    from smc_mm.viewer.scene import ReplayScene

    r = synthetic_result()
    for name in ("t", "q", "ee_pos", "ee_ref", "base_pose", "tau_cmd", "tau_limit"):
        setattr(r, name, getattr(r, name)[:0])
    with pytest.raises(ResultFileError, match="no samples"):
        ReplayScene(recording_visualizer(), r)


def html_commands(text: str) -> list[dict]:
    """The meshcat commands embedded in an HTML replay, decoded."""
    import base64
    import re

    block = text[text.index("var commands = [") : text.index("];", text.index("var commands = ["))]
    return [unpack(base64.b64decode(b64)) for b64 in re.findall(r'"([A-Za-z0-9+/=]+)"', block)]


def test_animation_keyframes_follow_closed_form_kinematics(result):
    """Each keyframe poses the links where the planar closed form puts them, at (t_k - t_0) fps."""
    from smc_mm.viewer.html import render_html_replay
    from smc_mm.viewer.scene import frame_indices

    fps = 20.0
    commands = html_commands(render_html_replay(result, fps=fps))
    (animation,) = [c for c in commands if c["type"] == "set_animation"]
    frames = frame_indices(result.t, fps)
    anims = {a["path"]: a["clip"] for a in animation["animations"]}
    for link in ("base_link", "link_1", "link_2", "ee"):
        tracks = {tr["name"]: tr["keys"] for tr in anims[f"/meshcat/smc_mm/robot/{link}"]["tracks"]}
        times = [key["time"] for key in tracks[".position"]]
        np.testing.assert_allclose(times, result.t[frames] * fps)
        for key, k in zip(tracks[".position"], frames):
            pos, _ = planar_link_poses(*result.z[k])[link]
            np.testing.assert_allclose(key["value"], pos, atol=1e-12)
        for key, k in zip(tracks[".quaternion"], frames):
            _, angle = planar_link_poses(*result.z[k])[link]
            expected = np.array([0.0, 0.0, np.sin(angle / 2), np.cos(angle / 2)])  # x y z w
            got = np.asarray(key["value"])
            assert min(np.abs(got - expected).max(), np.abs(got + expected).max()) < 1e-9
    sat = {tr["name"]: tr["keys"] for tr in anims["/meshcat/smc_mm/saturation"]["tracks"]}
    toggles = [(key["time"] / fps, key["value"]) for key in sat[".visible"]]
    assert [v for _, v in toggles] == [False, True, False]
    np.testing.assert_allclose([tt for tt, _ in toggles], [0.0, 0.8, 1.25], atol=1e-9)
    assert animation["options"] == {"play": True, "repetitions": 1}


def test_frame_indices_never_exceed_the_samples_whatever_the_fps():
    """An fps far above the sample rate shows every sample once, without a frame grid of its size.

    At 1e15 fps a 1 s run would be a grid of 1e15 frames (8 PB); the frames are the samples.
    """
    from smc_mm.viewer.scene import frame_indices

    t = np.arange(1001) * 1e-3
    assert np.array_equal(frame_indices(t, 1e15), np.arange(t.size))
    assert np.array_equal(frame_indices(t, 1000.0), np.arange(t.size))
    sub = frame_indices(t, 10.0)  # below the sample rate: every 100th sample
    assert np.array_equal(sub, np.arange(0, 1001, 100))
