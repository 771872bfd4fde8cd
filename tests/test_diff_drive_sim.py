"""Closed-loop and open-loop runs of the differential-drive paper robot against physical truths."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from smc_mm import (
    PAPER_ARM_LIMITS,
    ActuatorLimits,
    CirclePath,
    ComputedTorqueController,
    PDGains,
    RobotModel,
    SimulationConfig,
    SlidingModeController,
    SmcGains,
    StraightLinePath,
    compute_metrics,
    initial_state,
    joint_reference,
    simulate,
)
from smc_mm.controllers import Controller
from smc_mm.reference import JointReference
from smc_mm.resources import packaged_urdf
from smc_mm.switching import SWITCHING_FUNCTIONS
from smc_mm.trajectories import ArcPath, PathSample, SCurvePath

DD_URDF = packaged_urdf("mm2link_diffdrive.urdf")
EE_CIRCLE = CirclePath(center=(0.85, 0.0, 0.3), radius=0.15, period=5.0)
S_CURVE = SCurvePath(speed=0.1, amplitude=0.3, wavelength=0.8)


@pytest.fixture(scope="module")
def dd():
    return RobotModel(DD_URDF, "diff_drive")


@pytest.fixture(scope="module")
def holo():
    return RobotModel()


def _limits(robot):
    return ActuatorLimits.from_mapping(
        robot.coordinate_names, dict(zip(robot.arm_joint_names, PAPER_ARM_LIMITS))
    )


def _run(robot, base_path, duration, gains=None, law="smc", arm_offset=0.1, z_offset=None):
    config = SimulationConfig(duration=duration)
    ref = joint_reference(robot, config.time_grid(), base_path, EE_CIRCLE)
    off = np.zeros(robot.nv)
    off[robot.arm_v_index] = arm_offset
    if z_offset is not None:
        off += z_offset
    q0, v0 = initial_state(robot, ref, z_offset=off)
    if law == "smc":
        ctrl = SlidingModeController(robot, gains or SmcGains(lam=50, k=10, boundary=0.05))
    else:
        ctrl = ComputedTorqueController(robot, gains or PDGains.critically_damped(20.0))
    return simulate(robot, ctrl, ref, _limits(robot), config, q0, v0), ctrl


@pytest.fixture(scope="module")
def paper_run(dd):
    """The paper scenario (10 s, lambda = 50, k = 10, arctan, +0.1 rad) on an S-curve base."""
    return _run(dd, S_CURVE, 10.0)[0]


class _Zero(Controller):
    """No torque at all (an unforced plant)."""

    name = "zero"

    def compute(self, q, v, z_ref, zd_ref, zdd_ref):
        return np.zeros(self.model.nv)

    def describe(self):
        return {"law": self.name}


def _still_reference(robot, config):
    t = config.time_grid()
    zero = np.zeros((len(t), robot.nv))
    p3 = PathSample(*(np.zeros((len(t), 3)) for _ in range(3)))
    return JointReference(t, zero, zero.copy(), zero.copy(), p3, p3)


def _energy_drift(robot, integrator, dt, duration=2.0):
    config = SimulationConfig(duration=duration, control_rate=1.0 / dt, integrator=integrator)
    rng = np.random.default_rng(7)
    nu = rng.normal(0.0, 6.0, robot.nv - 3)
    z0 = rng.uniform(-1.0, 1.0, robot.nv)
    q0 = robot.coords.configuration(z0)
    v0 = robot.rolling.velocity(nu)
    res = simulate(robot, _Zero(robot), _still_reference(robot, config), None, config, q0, v0)
    data = robot.model.createData()
    energy = np.array([0.5 * v @ pin.crba(robot.model, data, q) @ v for q, v in zip(res.q, res.v)])
    return np.abs(energy - energy[0]).max() / energy[0], res


def test_unforced_energy_is_conserved_at_rk4_order(dd):
    """Kinetic energy stays constant (rolling constraints do no work); RK4 drift shrinks ~h^4."""
    coarse, res = _energy_drift(dd, "rk4", 4e-2)
    fine, _ = _energy_drift(dd, "rk4", 2e-2)
    assert coarse < 1e-7
    assert 12.0 < coarse / fine < 20.0  # 16 for a 4th-order method
    assert np.ptp(res.z[:, dd.wheel_v_index], axis=0).min() > 1.0  # it really moved


def test_unforced_energy_drift_of_euler_is_first_order(dd):
    """Semi-implicit Euler: energy drift small and about halved when the step is halved."""
    coarse, _ = _energy_drift(dd, "semi_implicit_euler", 4e-3)
    fine, _ = _energy_drift(dd, "semi_implicit_euler", 2e-3)
    assert coarse < 2e-3
    assert 1.7 < coarse / fine < 2.3


def _contact_velocities(robot, res):
    """World velocity of each wheel's ground contact point, (N, 2, 3), from Pinocchio frames."""
    data = robot.model.createData()
    R = robot.rolling.radius
    fids = [robot.model.getFrameId(n) for n in ("wheel_right", "wheel_left")]
    out = np.empty((len(res.t), 2, 3))
    for k, (q, v) in enumerate(zip(res.q, res.v)):
        pin.forwardKinematics(robot.model, data, q, v)
        pin.updateFramePlacements(robot.model, data)
        for j, fid in enumerate(fids):
            vel = pin.getFrameVelocity(robot.model, data, fid, pin.LOCAL_WORLD_ALIGNED)
            out[k, j] = vel.linear + np.cross(vel.angular, [0.0, 0.0, -R])
    return out


def test_wheels_roll_without_slip_over_a_run(dd, paper_run):
    """Both contact points stay at rest and the axle has no lateral velocity (< 1e-9 m/s)."""
    res = paper_run
    sub = slice(None, None, 50)
    contact = _contact_velocities(dd, res)[sub]
    assert np.abs(contact).max() < 1e-9
    yaw = res.z[:, 2]
    data = dd.model.createData()
    fid = dd.model.getFrameId("base_link")
    lateral = []
    for q, v, psi in zip(res.q[sub], res.v[sub], yaw[sub]):
        pin.forwardKinematics(dd.model, data, q, v)
        lin = pin.getFrameVelocity(dd.model, data, fid, pin.LOCAL_WORLD_ALIGNED).linear
        lateral.append(-np.sin(psi) * lin[0] + np.cos(psi) * lin[1])
    assert np.abs(lateral).max() < 1e-9
    assert np.abs(res.zd[:, :2]).max() > 0.05  # the base did move


def test_offset_axle_rolls_without_slip(tmp_path):
    """With the axle 0.1 m behind the base origin the wheels still roll without slip."""
    text = DD_URDF.read_text().replace('xyz="0 0.3 0"', 'xyz="-0.1 0.3 0"')
    text = text.replace('xyz="0 -0.3 0"', 'xyz="-0.1 -0.3 0"')
    path = tmp_path / "offset.urdf"
    path.write_text(text)
    robot = RobotModel(path, "diff_drive")
    assert np.allclose(robot.rolling.axle, (-0.1, 0.0))
    res, _ = _run(robot, ArcPath(radius=0.8, speed=0.15), 2.0, arm_offset=0.05)
    assert np.abs(_contact_velocities(robot, res)[::20]).max() < 1e-9
    assert compute_metrics(res, transient=1.0).ee_rms_error_m < 1e-3


def test_paper_scenario_tracks_on_the_diff_drive_base(paper_run):
    """The paper's case (50, 10) on an S-curve: ee RMS < 1 mm after 1 s, base and arm tracked."""
    m = compute_metrics(paper_run, transient=1.0)
    assert m.ee_rms_error_m < 1e-3
    names = m.coordinate_names
    for name, tol in (("base_x", 1e-3), ("base_y", 1e-3), ("base_yaw", 1e-3)):
        assert m.coordinate_max_error[names.index(name)] < tol
    for name in ("joint_1", "joint_2"):
        assert m.coordinate_max_error[names.index(name)] < 1e-3
    assert np.ptp(paper_run.base_pose[:, 1]) > 0.29  # the S really bends the base path


def test_wheel_angles_turn_by_distance_over_radius(dd, paper_run):
    """The recorded wheel angles advance by the travelled arc length / R (they are states)."""
    res = paper_run
    ds = np.linalg.norm(np.diff(res.base_pose[:, :2], axis=0), axis=1).sum()
    unwrapped = np.unwrap(res.z[:, dd.wheel_v_index], axis=0)
    mean_turn = (unwrapped[-1] - unwrapped[0]).mean()
    assert mean_turn == pytest.approx(ds / dd.rolling.radius, rel=1e-3)


def test_same_arm_torques_on_both_base_kinds(dd, holo):
    """Same straight-line base motion and arm motion: the arm torques agree to 1e-9 N m."""
    config = SimulationConfig(duration=2.0)
    line = StraightLinePath(speed=0.3, ramp_time=1.0)
    ref_h = joint_reference(holo, config.time_grid(), line, EE_CIRCLE)
    ref_d = joint_reference(dd, config.time_grid(), line, EE_CIRCLE)
    arm_h, arm_d = holo.arm_v_index, dd.arm_v_index
    assert np.allclose(ref_h.z[:, arm_h], ref_d.z[:, arm_d], atol=1e-12)
    rng = np.random.default_rng(3)
    for law in ("smc", "ct"):
        if law == "smc":
            ch, cd = SlidingModeController(holo, SmcGains()), SlidingModeController(dd, SmcGains())
        else:
            g = PDGains.critically_damped(15.0)
            ch, cd = ComputedTorqueController(holo, g), ComputedTorqueController(dd, g)
        for k in rng.integers(0, len(ref_h.t), 25):
            arm_err = rng.normal(0.0, 0.05, 2)
            arm_rate_err = rng.normal(0.0, 0.2, 2)
            zh, zdh = ref_h.z[k].copy(), ref_h.zd[k].copy()
            zh[arm_h] += arm_err
            zdh[arm_h] += arm_rate_err
            zd_, zdd_ = ref_d.z[k].copy(), ref_d.zd[k].copy()
            zd_[arm_d] += arm_err
            zdd_[arm_d] += arm_rate_err
            qh, vh = holo.coords.configuration(zh), holo.coords.velocity(zh, zdh)
            qd, vd = dd.coords.configuration(zd_), dd.coords.velocity(zd_, zdd_)
            assert abs(dd.rolling.lateral_velocity(vd)) < 1e-15  # the state rolls
            th = ch.compute(qh, vh, ref_h.z[k], ref_h.zd[k], ref_h.zdd[k])[arm_h]
            td = cd.compute(qd, vd, ref_d.z[k], ref_d.zd[k], ref_d.zdd[k])[arm_d]
            assert np.abs(th - td).max() < 1e-9


@pytest.mark.parametrize("switching", sorted(SWITCHING_FUNCTIONS))
def test_every_switching_function_tracks_an_arc(dd, switching):
    """SMC with each switching function keeps the ee on its circle while the base drives an arc."""
    gains = SmcGains(lam=30, k=5, boundary=0.05, switching=switching)
    res, _ = _run(dd, ArcPath(radius=1.0, speed=0.1), 1.5, gains=gains, arm_offset=0.02)
    m = compute_metrics(res, transient=1.0)
    assert m.ee_rms_error_m < 2e-3


def test_computed_torque_tracks_the_s_curve(dd):
    """The computed-torque baseline runs under the same API on the diff-drive base."""
    res, _ = _run(dd, S_CURVE, 2.0, law="ct")
    assert compute_metrics(res, transient=1.0).ee_rms_error_m < 1e-3


def test_kanayama_law_corrects_a_base_offset(dd):
    """Started 3 cm beside the path, 2 deg off, the base converges onto it (law in the loop)."""
    off = np.zeros(dd.nv)
    off[1], off[2] = 0.03, np.deg2rad(2.0)
    res, _ = _run(dd, StraightLinePath(speed=0.2), 6.0, arm_offset=0.0, z_offset=off)
    err = np.abs(res.z[:, :3] - res.z_ref[:, :3])
    assert err[0, 1] == pytest.approx(0.03)
    assert err[-1, 1] < 2e-3 and err[-1, 2] < 2e-3


def test_wheel_reference_rates_are_the_time_derivative_of_the_law(dd):
    """The law's returned derivatives match a central difference along a correcting run."""
    off = np.zeros(dd.nv)
    off[1], off[2] = 0.02, 0.05
    res, ctrl = _run(dd, ArcPath(radius=0.7, speed=0.2), 1.0, z_offset=off)
    rf = ctrl._rolling
    rows = [
        rf.wheel_references(q.tolist(), v.tolist(), zr.tolist(), zdr.tolist(), zddr.tolist())
        for q, v, zr, zdr, zddr in zip(res.q, res.v, res.z_ref, res.zd_ref, res.zdd_ref)
    ]
    eta = np.array(rows)
    h = res.t[1] - res.t[0]
    num = (eta[2:, :2] - eta[:-2, :2]) / (2 * h)
    late = res.t[1:-1] >= 0.2  # after the wheel surfaces' fast start-up transient
    scale = np.abs(eta[1:-1, 2:][late]).max()
    assert np.abs(num - eta[1:-1, 2:])[late].max() < 5e-3 * scale
    assert scale > 0.1  # non-trivial
