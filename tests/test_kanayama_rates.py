"""The diff-drive controller's wheel-rate references: their rates are their time derivatives.

RollingFeedback.wheel_references returns Kanayama's wheel rates eta_d(t) and their exact rates
d eta_d / dt, built from the reference's speed and its derivative (vr_dot) and, when the axle
is off the base origin, the axle point's acceleration a_c = a_o + alpha x c - w^2 c.  The truth
here is a central difference in time, (eta_d(t + h) - eta_d(t - h)) / 2h, along a consistent
motion: the reference axle accelerates along a circle (a speed ramp, so vr_dot and the turning
rate are not 0), and the measured axle rolls on another circle at the wheel speeds the
controller reads (both move as unicycles, as Kanayama's error rates assume).  With h = 1e-4 s the
difference's own error is about h^2 |eta'''| ~ 1e-8 relative; the tolerance is 1e-6.
"""

from __future__ import annotations

import numpy as np
import pytest

from smc_mm.controllers.rolling import RollingFeedback
from smc_mm.resources import packaged_urdf
from smc_mm.robot import RobotModel

DD_URDF = packaged_urdf("mm2link_diffdrive.urdf")
H = 1e-4
TIMES = (0.4, 0.9, 1.7)


def _reference(robot: RobotModel, t: float):
    """Base reference (x, y, yaw) and two derivatives: the axle on a circle, speed ramping.

    The axle point (the unicycle Kanayama tracks) runs on a circle of radius RHO with arc
    length s(t) = 0.2 t + 0.15 t^2 (speed 0.2 + 0.3 t, heading psi = 0.3 + s / RHO); the base
    origin is the axle point minus R(psi) c, differentiated here by hand.
    """
    rho, cx, cy = 1.2, *robot.rolling.axle
    sp, v, a = 0.2 * t + 0.15 * t * t, 0.2 + 0.3 * t, 0.3
    psi, w, alpha = 0.3 + sp / rho, v / rho, a / rho
    e, n = np.array([np.cos(psi), np.sin(psi)]), np.array([-np.sin(psi), np.cos(psi)])
    p = np.array([0.0, 1.0]) + rho * np.array([np.sin(psi), -np.cos(psi)])
    rc = cx * e + cy * n  # R(psi) c
    jrc = cx * n - cy * e  # d(R(psi) c) / d psi
    pos = p - rc
    vel = v * e - w * jrc
    acc = a * e + v * w * n - alpha * jrc + w * w * rc
    return (
        np.array([pos[0], pos[1], psi]),
        np.array([vel[0], vel[1], w]),
        np.array([acc[0], acc[1], alpha]),
    )


def _measured(robot: RobotModel, t: float):
    """(q, v) of a base whose axle point rolls on a circle at V = 0.25 m/s, W = 0.4 rad/s."""
    proj = robot.rolling
    V, W = 0.25, 0.4
    beta = float(np.arctan2(*proj.forward[::-1]))
    theta = 0.2 + W * t  # base yaw
    phi0, phi = 0.2 + beta, theta + beta  # heading of the axle point
    p = np.array([0.1, -0.05]) + V / W * np.array(
        [np.sin(phi) - np.sin(phi0), -(np.cos(phi) - np.cos(phi0))]
    )
    c, s = np.cos(theta), np.sin(theta)
    origin = p - np.array(
        [c * proj.axle[0] - s * proj.axle[1], s * proj.axle[0] + c * proj.axle[1]]
    )
    z = np.zeros(robot.nv)
    z[:3] = (origin[0], origin[1], theta)
    q = robot.coords.configuration(z)
    v = np.zeros(robot.nv)
    v[list(proj.wheel_v)] = proj.wheel_rates(V, W)
    return q, v


def _eta(fb: RollingFeedback, robot: RobotModel, t: float):
    q, v = _measured(robot, t)
    r = [np.zeros(robot.nv) for _ in range(3)]
    for k, part in enumerate(_reference(robot, t)):
        r[k][:3] = part
    out = fb.wheel_references(q.tolist(), v.tolist(), *(x.tolist() for x in r))
    return np.array(out[:2]), np.array(out[2:])


def _robot(tmp_path, offset: str | None) -> RobotModel:
    if offset is None:
        return RobotModel(DD_URDF, "diff_drive")
    text = DD_URDF.read_text()
    for y in ("0.3", "-0.3"):
        assert f'xyz="0 {y} 0"' in text
        text = text.replace(f'xyz="0 {y} 0"', f'xyz="{offset} {y} 0"')
    path = tmp_path / "offset_axle.urdf"
    path.write_text(text)
    return RobotModel(path, "diff_drive")


@pytest.mark.parametrize("offset", [None, "-0.2", "0.15"], ids=["centred", "behind", "ahead"])
def test_wheel_reference_rates_are_central_differences(tmp_path, offset):
    """d eta_d / dt equals the central difference of eta_d in time, to 1e-6 relative."""
    robot = _robot(tmp_path, offset)
    if offset is not None:
        assert robot.rolling.axle[0] == pytest.approx(float(offset))
    fb = RollingFeedback(robot, robot.model, robot.model.createData())
    for t in TIMES:
        _, rate = _eta(fb, robot, t)
        diff = (_eta(fb, robot, t + H)[0] - _eta(fb, robot, t - H)[0]) / (2 * H)
        scale = 1.0 + np.abs(rate).max()
        assert np.abs(rate - diff).max() < 1e-6 * scale, (t, rate, diff)
        assert np.abs(rate).max() > 0.1  # the ramp and the turn do move the references
