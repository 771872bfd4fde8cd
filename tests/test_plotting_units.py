"""Labels follow the joint's unit; the diff-drive error figure draws pose and wheel errors."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")  # test-only: headless

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from test_plotting import NAMES, make_result  # noqa: E402

from smc_mm.plotting import plot_angles, plot_errors, plot_torques  # noqa: E402
from smc_mm.robot import RobotModel  # noqa: E402


@pytest.fixture(autouse=True)
def _close_all():
    yield
    plt.close("all")


def _prismatic_first(result):
    """The result with joint_1 declared prismatic (unit m) in its limits' metadata."""
    result.metadata["joint_limits"] = {n: {"unit": "m" if n == "joint_1" else "rad"} for n in NAMES}
    return result


def test_prismatic_joint_is_labelled_in_m_and_N():
    """A prismatic joint's panels say position [m] and force [N]; a revolute one rad and N m."""
    r = _prismatic_first(make_result())
    torques = [ax.get_ylabel() for ax in plot_torques(r).axes]
    assert torques[0].endswith("force [N]") and torques[1].endswith("torque [N m]")
    angles = [ax.get_ylabel() for ax in plot_angles(r).axes]
    assert angles[0].endswith("angle [rad]")  # the base heading
    assert angles[1].endswith("position [m]") and angles[2].endswith("angle [rad]")
    assert "m/s" in plot_errors(r).axes[1].get_ylabel()


def test_tiago_torso_limits_say_metres():
    """The URDF's prismatic torso is marked "m" in the limits the simulator stores."""
    limits = RobotModel.from_name("tiago").joint_limits.describe()
    assert limits["torso_lift_joint"]["unit"] == "m"
    assert limits["base_yaw"]["unit"] == "rad"
    assert limits["arm_1_joint"]["unit"] == "rad" and limits["base_x"]["unit"] == "m"


def test_diff_drive_errors_draw_base_pose_and_wheel_rate_errors():
    """Wheels without sliding variables: curves of |rate error|; base: |pose error| curves."""
    r = make_result()
    # joint_2 plays a wheel: no surface, a rate error of 0.01 rad/s; the base has no surface.
    r.metadata["robot"] = {"base": "diff_drive", "base_options": {"left_wheel_joint": "joint_2"}}
    r.s[:, [0, 1, 2, 4]] = np.nan
    r.zd = r.zd.copy()
    r.zd[:, 4] += 0.01
    fig = plot_errors(r)
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels[1].startswith("arm |s|") and "wheel rate" in labels[2]
    assert "base pose" in labels[3]
    np.testing.assert_allclose(fig.axes[2].get_lines()[0].get_ydata(), 0.01, rtol=1e-12)
    for i in range(3):
        want = np.abs(r.error[:, i])
        np.testing.assert_array_equal([ln for ln in fig.axes[3].get_lines()][i].get_ydata(), want)
    assert not [t for ax in fig.axes for t in ax.texts]  # no "no sliding variables" note
