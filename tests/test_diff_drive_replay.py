"""Figures and an HTML replay of a diff-drive run: the wheels turn with the stored angles."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from browser import browser_page, next_frames

from smc_mm import (
    PAPER_ARM_LIMITS,
    ActuatorLimits,
    CirclePath,
    RobotModel,
    SimulationConfig,
    SimulationResult,
    SlidingModeController,
    SmcGains,
    initial_state,
    joint_reference,
    simulate,
)
from smc_mm.resources import packaged_urdf
from smc_mm.trajectories import ArcPath

pytest.importorskip("meshcat")

NODE = "viewer.scene_tree.find(['meshcat', 'smc_mm', 'robot']).object"


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """A 2 s diff-drive run on an arc, saved and loaded back (what a replay reads)."""
    robot = RobotModel(packaged_urdf("mm2link_diffdrive.urdf"), "diff_drive")
    config = SimulationConfig(duration=2.0)
    ref = joint_reference(
        robot,
        config.time_grid(),
        ArcPath(radius=0.6, speed=0.2),
        CirclePath(center=(0.85, 0.0, 0.3), radius=0.15, period=5.0),
    )
    limits = ActuatorLimits.from_mapping(
        robot.coordinate_names, dict(zip(robot.arm_joint_names, PAPER_ARM_LIMITS))
    )
    q0, v0 = initial_state(robot, ref)
    res = simulate(robot, SlidingModeController(robot, SmcGains()), ref, limits, config, q0, v0)
    path = tmp_path_factory.mktemp("dd") / "run.npz"
    res.save(path)
    return robot, SimulationResult.load(path), path.parent


def test_result_rebuilds_the_diff_drive_robot(run):
    """The stored metadata rebuilds the same diff-drive geometry (wheels, radius, track)."""
    robot, res, _ = run
    again = res.rebuild_robot()
    assert again.base.kind == "diff_drive"
    assert again.rolling.describe() == robot.rolling.describe()
    assert again.coordinate_names == robot.coordinate_names


def test_figures_are_drawn_for_a_diff_drive_run(run):
    """The case figures draw from a diff-drive result (paths, torques incl. the base pose)."""
    import matplotlib

    matplotlib.use("Agg")
    from smc_mm.plotting import case as case_plots

    _, res, _ = run
    figures = case_plots.plot_case(res)
    assert set(figures) >= {"paths", "torques", "angles", "errors"}
    for fig in figures.values():
        fig = fig[0] if isinstance(fig, (tuple, list)) else fig
        assert fig.axes


@pytest.mark.browser
def test_replay_turns_the_wheels_with_the_stored_angles(run):
    """In Chromium, the wheel link's orientation at t follows Rz(yaw) Ry(wheel angle) of q[k]."""
    from smc_mm.viewer import write_html_replay

    robot, res, folder = run
    html = write_html_replay(res, folder / "replay.html", fps=50)
    data = robot.model.createData()
    fid = robot.model.getFrameId("wheel_left")
    iw = robot.joint_v_index("wheel_left_joint")
    turned = []
    with browser_page() as page:
        page.goto(html.as_uri())
        page.wait_for_function("() => window.smcMmCommands > 0 && viewer.animator.duration > 0")
        for t in (0.5, 1.5):
            page.evaluate("(t) => { viewer.animator.pause(); viewer.animator.seek(t); }", t)
            next_frames(page)
            quat = page.evaluate(
                f"() => {NODE}.children.find(c => c.name === 'wheel_left').quaternion.toArray()"
            )
            k = int(round(t / (res.t[1] - res.t[0])))
            pin.framesForwardKinematics(robot.model, data, res.q[k])
            want = pin.Quaternion(data.oMf[fid].rotation).coeffs()  # x, y, z, w
            assert (
                min(np.abs(np.array(quat) - want).max(), np.abs(np.array(quat) + want).max()) < 1e-5
            )
            turned.append(res.z[k, iw])
    assert abs(turned[1] - turned[0]) > 0.5  # the wheel really turned between the two frames
