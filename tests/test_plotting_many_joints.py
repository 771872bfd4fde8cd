"""Figures stay readable with many joints: a bounded grid, then pages; every joint drawn once."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from smc_mm.plotting import plot_case, plot_torques  # noqa: E402
from smc_mm.plotting.case import panel_pages  # noqa: E402
from smc_mm.result import SimulationResult  # noqa: E402


def _result(n_arm: int) -> SimulationResult:
    """A 0.2 s result of a planar base and n_arm joints named arm_<i>_joint, limits 10 N m."""
    rng = np.random.default_rng(7)
    n, nv = 201, 3 + n_arm
    t = np.arange(n) * 1e-3
    names = ("base_x", "base_y", "base_yaw", *(f"arm_{i + 1}_joint" for i in range(n_arm)))
    z = rng.normal(size=(n, nv)).cumsum(axis=0) * 1e-3
    tau = rng.normal(size=(n, nv))
    limit = np.full((n, nv), np.inf)
    limit[:, 3:] = 10.0
    return SimulationResult(
        t=t,
        q=np.zeros((n, nv + 1)),
        v=np.zeros((n, nv)),
        z=z,
        zd=np.zeros((n, nv)),
        z_ref=z + 1e-4,
        zd_ref=np.zeros((n, nv)),
        zdd_ref=np.zeros((n, nv)),
        tau_cmd=tau,
        tau_applied=tau,
        tau_limit=limit,
        s=rng.normal(size=(n, nv)),
        ee_pos=np.full((n, 3), 1e-4),
        ee_ref=np.zeros((n, 3)),
        base_pose=np.column_stack([t, 0 * t, 0 * t]),
        base_ref=np.column_stack([t, 0 * t, 0 * t]),
        coordinate_names=names,
        arm_index=np.arange(3, nv),
        metadata={"angular": [False, False, True] + [True] * n_arm},
    )


def _panels(fig):
    """Visible axes in reading order down each column, left to right."""
    shown = [ax for ax in fig.axes if ax.get_visible()]
    return sorted(shown, key=lambda ax: (round(ax.get_position().x0, 2), -ax.get_position().y0))


def _joint_of(ax) -> str:
    return ax.get_ylabel().split("\n")[0]


def test_two_joints_keep_the_paper_layout():
    """Two joints: one column of two panels, 7.5 x 5.6 in, as the paper's figures."""
    fig = plot_torques(_result(2))
    assert len(_panels(fig)) == 2
    assert tuple(fig.get_size_inches()) == pytest.approx((7.5, 5.6))
    plt.close(fig)


def test_nine_joints_fill_a_bounded_grid_with_envelopes():
    """Nine joints: a 3 x 3 grid within 15 x 9 in, each panel with its +-tau_max envelope."""
    fig = plot_torques(_result(9))
    panels = _panels(fig)
    assert len(panels) == 9
    width, height = fig.get_size_inches()
    assert width <= 15.0 and height <= 9.0
    assert [_joint_of(ax) for ax in panels] == [f"arm {i + 1} joint" for i in range(9)]
    for ax in panels:
        gids = {line.get_gid() for line in ax.get_lines()}
        assert {"limit_upper", "limit_lower", "applied"} <= gids
    plt.close(fig)


def test_thirty_joints_make_pages_each_joint_once():
    """Thirty joints: three torque and three angle pages of <= 12 panels, each joint drawn once."""
    figs = plot_case(_result(30))
    assert sorted(figs) == sorted(
        ["paths", "errors", "torques", "torques_2", "torques_3", "angles", "angles_2", "angles_3"]
    )
    torque_joints = [
        _joint_of(ax) for k in ("torques", "torques_2", "torques_3") for ax in _panels(figs[k])
    ]
    assert torque_joints == [f"arm {i + 1} joint" for i in range(30)]
    angle_rows = [
        _joint_of(ax) for k in ("angles", "angles_2", "angles_3") for ax in _panels(figs[k])
    ]
    assert angle_rows == ["base heading"] + [f"arm {i + 1} joint" for i in range(30)]
    for fig in figs.values():
        assert len(_panels(fig)) <= 12 + 1  # the errors figure: 3 rows; pages <= 12
        width, height = fig.get_size_inches()
        assert width <= 15.0 and height <= 11.0
        plt.close(fig)


@pytest.mark.parametrize("n", [0, 1, 12, 13, 24, 25, 48])
def test_pages_cover_every_panel_once(n):
    """panel_pages splits 0..n-1 into consecutive pages of at most 12, sizes within one."""
    pages = panel_pages(n)
    flat = [i for page in pages for i in page]
    assert flat == list(range(n))
    assert all(len(p) <= 12 for p in pages)
    assert max(len(p) for p in pages) - min(len(p) for p in pages) <= 1


def test_a_path_out_of_the_plane_gets_a_side_view():
    """An ee reference whose height varies by 0.2 m adds an x-z panel after the top view."""
    from smc_mm.plotting import plot_paths

    flat = _result(2)
    fig = plot_paths(flat)
    assert len(fig.axes) == 1
    plt.close(fig)
    tilted = _result(2)
    tilted.ee_ref[:, 2] = np.linspace(0.5, 0.7, len(tilted.t))
    fig = plot_paths(tilted)
    top, side = fig.axes
    assert top.get_ylabel() == "world y [m]" and side.get_ylabel() == "world z [m]"
    (line,) = [ln for ln in side.get_lines() if ln.get_gid() == "ee_ref_side"]
    np.testing.assert_array_equal(line.get_ydata(), tilted.ee_ref[:, 2])
    plt.close(fig)
