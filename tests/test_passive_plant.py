"""The URDF's damping and friction in the simulated plant and the nominal model (closed forms)."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from test_batch import assert_bitwise, single
from test_passive import BLOCK, MASS

from smc_mm import (
    ComputedTorqueController,
    ConfigError,
    PDGains,
    RobotModel,
    SimulationConfig,
    SmcGains,
    simulate,
)
from smc_mm.batch import BatchCase, simulate_batch
from smc_mm.controllers import Controller
from smc_mm.reference import JointReference
from smc_mm.robot import ModelVariant
from smc_mm.trajectories import PathSample

LINK = (
    '<link name="{n}"><inertial><origin xyz="0.25 0 0"/><mass value="1.5"/>'
    '<inertia ixx="0.002" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/></inertial></link>'
)
PENDULUM = f"""<?xml version="1.0"?>
<robot name="pendulum">
  <link name="ground"><inertial><mass value="1"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  {LINK.format(n="a")}{LINK.format(n="b")}<link name="tip"/>
  <joint name="j1" type="revolute"><parent link="ground"/><child link="a"/>
    <axis xyz="0 1 0"/><limit lower="-10" upper="10" effort="100" velocity="100"/>
    <dynamics damping="0.4" friction="0.3"/></joint>
  <joint name="j2" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0.5 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-10" upper="10" effort="100" velocity="100"/>
    <dynamics damping="0.1" friction="0.2"/></joint>
  <joint name="tip_joint" type="fixed"><parent link="b"/><child link="tip"/>
    <origin xyz="0.5 0 0"/></joint>
</robot>
"""


class _Constant(Controller):
    """A constant generalized force (zero: the unforced plant)."""

    name = "constant"

    def __init__(self, model, force=0.0):
        super().__init__(model)
        self.force = force

    def compute(self, q, v, z_ref, zd_ref, zdd_ref):
        return np.full(self.model.nv, self.force)

    def describe(self):
        return {"law": self.name}


def _still(robot, config, z=0.0):
    t = config.time_grid()
    zero = np.zeros((len(t), robot.nv))
    p3 = PathSample(*(np.zeros((len(t), 3)) for _ in range(3)))
    return JointReference(t, zero + z, zero.copy(), zero.copy(), p3, p3)


def _block(tmp_path, b=0.0, F=0.0, **variant):
    path = tmp_path / "block.urdf"
    path.write_text(BLOCK.format(m=MASS, b=b, F=F))
    return RobotModel(path, "fixed", "tip", ModelVariant(**variant))


def _pendulum(tmp_path, **variant):
    path = tmp_path / "pendulum.urdf"
    path.write_text(PENDULUM)
    return RobotModel(path, "fixed", "tip", ModelVariant(**variant))


def _free_run(robot, config, v0, force=0.0, q0=None):
    q0 = robot.neutral() if q0 is None else q0
    ctrl = _Constant(robot, force)
    return simulate(robot, ctrl, _still(robot, config), None, config, q0, np.atleast_1d(v0))


def test_mass_damper_decays_as_exp(tmp_path):
    """m x'' = -b x': v = v0 exp(-b t/m), x = v0 m/b (1 - exp(-b t/m)); Euler: (1 + h b/m)^-k."""
    robot = _block(tmp_path, b=3.0)
    rk4 = _free_run(robot, SimulationConfig(duration=1.0, integrator="rk4"), [1.0])
    t = rk4.t
    np.testing.assert_allclose(rk4.v[:, 0], np.exp(-1.5 * t), rtol=1e-9)
    np.testing.assert_allclose(rk4.q[:, 0], (2.0 / 3.0) * (1 - np.exp(-1.5 * t)), atol=1e-9)
    euler = _free_run(robot, SimulationConfig(duration=1.0), [1.0])
    k = np.arange(len(t))
    # The linearly implicit passive term: backward Euler's factor per step.
    np.testing.assert_allclose(euler.v[:, 0], (1 + 1e-3 * 1.5) ** -k.astype(float), rtol=1e-12)
    off = _free_run(_block(tmp_path, b=3.0, passive="none"), SimulationConfig(duration=0.1), [1])
    assert np.all(off.v[:, 0] == 1.0)  # "none": the damping is not in the plant


def test_coulomb_block_stops_at_the_closed_form_time(tmp_path):
    """v reaches v_s at (m v_s/F) ln(sinh(v0/v_s)/sinh(1)), within m v_s/F of t* = m v0/F."""
    F, vs, v0 = 4.0, 0.01, 1.0
    robot = _block(tmp_path, F=F, friction_speed=vs)
    run = _free_run(robot, SimulationConfig(duration=0.7, integrator="rk4"), [v0])
    t_reg = MASS * vs / F * math.log(math.sinh(v0 / vs) / math.sinh(1.0))
    t_hit = run.t[np.argmax(run.v[:, 0] <= vs)]
    assert t_reg <= t_hit < t_reg + 1e-3  # the first sample at or below v_s
    assert abs(t_reg - MASS * v0 / F) <= MASS * vs / F
    # While sliding fast the deceleration is the exact law's F/m (within 2F e^-6 / m).
    fast = run.v[1:, 0] > 3 * vs  # both ends of the step above 3 v_s
    slope = np.diff(run.v[:, 0])[fast] / 1e-3
    assert np.all(np.abs(slope + F / MASS) < 2 * F / MASS * math.exp(-6.0) + 1e-9)


def test_coulomb_block_holds_below_breakaway_and_slides_above(tmp_path):
    """Pushed by f < F it creeps at v_s artanh(f/F) (the regularisation's holding error)."""
    F, vs = 4.0, 0.01
    robot = _block(tmp_path, F=F, friction_speed=vs)
    held = _free_run(robot, SimulationConfig(duration=0.5), [0.0], force=3.0)
    assert held.v[-1, 0] == pytest.approx(vs * math.atanh(3.0 / F), rel=1e-9)
    slid = _free_run(robot, SimulationConfig(duration=0.5), [0.0], force=6.0)
    late = slid.t[:-1] > 0.2
    np.testing.assert_allclose(np.diff(slid.v[:, 0])[late] / 1e-3, (6.0 - F) / MASS, rtol=1e-9)


def test_energy_lost_equals_the_friction_work(tmp_path):
    """E(0) - E(T) = -integral of (tau_p . v) dt for a damped double pendulum under gravity."""
    robot = _pendulum(tmp_path)
    config = SimulationConfig(duration=2.0, integrator="rk4", substeps=4)
    q0 = robot.neutral() + np.array([0.8, -0.5])
    run = _free_run(robot, config, [0.0, 1.0], q0=q0)
    m, d = robot.model, robot.model.createData()
    energy = np.array(
        [
            pin.computeKineticEnergy(m, d, q, v) + pin.computePotentialEnergy(m, d, q)
            for q, v in zip(run.q, run.v)
        ]
    )
    b, F, vs = np.array([0.4, 0.1]), np.array([0.3, 0.2]), 0.05
    power = (-b * run.v**2 - F * run.v * np.tanh(run.v / vs)).sum(axis=1)  # by hand
    work = np.concatenate([[0.0], np.cumsum((power[1:] + power[:-1]) / 2 * np.diff(run.t))])
    lost = energy[0] - energy
    assert lost[-1] > 0.5  # the pendulum really swings down and loses energy
    np.testing.assert_allclose(lost, -work, atol=2e-4 * lost[-1])


def test_the_nominal_model_compensates_what_it_knows(tmp_path):
    """Knowing b and F, computed torque on a damped block tracks as on an undamped one.

    The truth: the same controller on the block without passive dynamics. Knowing them, the
    run departs from it only by the zero-order hold (below 5 % of the departure when the
    controller does not know them, which is the full unmodelled damping).
    """
    config = SimulationConfig(duration=1.0)
    gains = PDGains(100.0, 20.0)
    bare = _block(tmp_path, b=0.0)
    ref = _still(bare, config)
    x0 = (np.array([0.1]), np.zeros(1))
    truth = simulate(bare, ComputedTorqueController(bare, gains), ref, None, config, *x0)
    plant = _block(tmp_path, b=8.0, F=1.0)
    err = {}
    for nominal in ("urdf", "none"):
        nom = _block(tmp_path, b=8.0, F=1.0, passive=nominal)
        run = simulate(plant, ComputedTorqueController(nom, gains), ref, None, config, *x0)
        err[nominal] = float(np.max(np.abs(run.q[:, 0] - truth.q[:, 0])))
    assert err["none"] > 5e-3
    assert err["urdf"] < 0.05 * err["none"], err


def test_stiff_friction_under_euler_stops_without_overshoot(tmp_path):
    """v_s = 1e-4 m/s (rho = 20 explicit): the implicit step stops the block at t* = m v0 / F."""
    F, v0 = 4.0, 1.0
    robot = _block(tmp_path, F=F, friction_speed=1e-4)
    run = _free_run(robot, SimulationConfig(duration=0.8), [v0])
    v = run.v[:, 0]
    assert np.all(v >= -1e-12) and np.all(np.diff(v) <= 1e-12)  # monotone (to round-off)
    t_stop = run.t[np.argmax(v <= 1e-3)]
    assert abs(t_stop - MASS * v0 / F) <= 2e-3  # within two steps of the exact law's stop
    assert v[-1] < 1e-6


def test_too_stiff_friction_is_refused_before_the_run(tmp_path):
    """RK4 (explicit) with v_s = 1e-4 m/s at 1 kHz on 2 kg: rho = 20 > 1; v_s >= F h / m passes."""
    robot = _block(tmp_path, F=4.0, friction_speed=1e-4)
    with pytest.raises(
        ConfigError, match=r"mostly slide .*friction_speed >= 0\.002 or at least 20 substeps"
    ):
        _free_run(robot, SimulationConfig(duration=0.1, integrator="rk4"), [0.0])


@pytest.mark.parametrize("law", ["smc", "computed_torque"])
def test_batch_equals_single_for_every_passive_option(tmp_path, law):
    """Plant and nominal passive urdf/none in one batch: each case = its single run, bitwise."""
    robot = _pendulum(tmp_path)
    config = SimulationConfig(duration=0.3)
    ref = _still(robot, config, z=0.3)
    gains = SmcGains(20.0, 5.0) if law == "smc" else PDGains(400.0, 40.0)
    cases = [
        BatchCase(
            law,
            gains,
            plant=ModelVariant(passive=p),
            nominal=ModelVariant(passive=n),
            z_offset=(0.2, -0.1),
        )
        for p in ("urdf", "none")
        for n in ("urdf", "none")
    ]
    runs = simulate_batch(robot, ref, None, config, cases)
    for case, res in zip(cases, runs):  # the same bits alone, in a batch of one, among four
        assert_bitwise(res, single(robot, ref, None, config, case))
        assert_bitwise(res, simulate_batch(robot, ref, None, config, [case])[0])
    # The options matter: the four runs differ.
    assert len({round(float(r.q[50, 0]), 9) for r in runs}) == 4
