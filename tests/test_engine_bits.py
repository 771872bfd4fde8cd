"""One engine: a case gives the same bits alone (simulate), as a batch of one, and inside any batch.

The engine's promise (smc_mm.engine, issue 13): no operation mixes lanes and every lane runs the
same compiled kernels whatever N, so these comparisons are exact (``np.array_equal``), on every
base kind, with disturbances, measurement noise, mass variants and Eq. 23's actuator limits, for
both integrators.  Deliberately saturated, chattering cases are included: exactness does not
depend on the run being smooth.
"""

from __future__ import annotations

import numpy as np
import pytest

from smc_mm import (
    PAPER_ARM_LIMITS,
    ActuatorLimits,
    BatchCase,
    CirclePath,
    Disturbance,
    MeasurementNoise,
    ModelVariant,
    PDGains,
    RobotModel,
    SimulationConfig,
    SmcGains,
    StraightLinePath,
    initial_state,
    joint_reference,
    simulate,
    simulate_batch,
)
from smc_mm.errors import SimulationDivergedError
from smc_mm.resources import packaged_urdf
from smc_mm.trajectories import ArcPath

LINE = StraightLinePath(speed=0.1)
CIRCLE = CirclePath(center=(0.85, 0.0, 0.3), radius=0.1, period=5.0)
FIELDS = ("q", "v", "tau_cmd", "tau_applied", "s", "z", "ee_pos")


def _robot(kind):
    if kind == "diff_drive":
        return RobotModel(packaged_urdf("mm2link_diffdrive.urdf"), "diff_drive")
    return RobotModel(base=kind)


def _setup(kind, integrator="semi_implicit_euler"):
    robot = _robot(kind)
    config = SimulationConfig(duration=0.3, integrator=integrator)
    base = {"diff_drive": ArcPath(radius=0.8, speed=0.15), "planar": LINE, "fixed": None}[kind]
    ee = CirclePath((0.6, 0.0, 0.3), 0.15, 5.0) if kind == "fixed" else CIRCLE
    ref = joint_reference(robot, config.time_grid(), base, ee)
    limits = ActuatorLimits.from_mapping(
        robot.coordinate_names, dict(zip(robot.arm_joint_names, PAPER_ARM_LIMITS))
    )
    return robot, ref, limits, config


def _cases(robot):
    """A mixed batch: laws, switching functions, variants, offsets, disturbance, noise."""
    nv = robot.nv
    off = tuple([0.0] * (nv - 2) + [0.1, -0.05])
    dist = Disturbance(amplitude=2.0, frequency=3.0, noise_std=0.5, seed=3)
    noise = MeasurementNoise(q_std=1e-3, v_std=1e-2, seed=4)
    return [
        BatchCase("smc", SmcGains(100.0, 100.0, 0.05, "sign"), z_offset=off),  # chattering
        BatchCase("computed_torque", PDGains(400.0, 40.0), z_offset=off, noise=noise),
        BatchCase(
            "smc",
            SmcGains(50.0, 20.0, 0.05, "arctan"),
            plant=ModelVariant(mass_scale=1.2),
            nominal=ModelVariant(mass_scale=0.9),
            z_offset=off,
            disturbance=dist,
        ),
        BatchCase("smc", SmcGains(30.0, 10.0, 0.1, "tanh"), noise=noise, disturbance=dist),
        BatchCase("smc", SmcGains(50.0, 10.0, 0.05, "sat"), plant=ModelVariant(mass_scale=1.2)),
    ]


def _single(robot, ref, limits, config, case):
    plant = robot.with_variant(case.plant)
    nominal = robot.with_variant(case.nominal)
    q0, v0 = initial_state(plant, ref, case.z_offset, case.zd_offset)
    return simulate(
        plant, case.controller(nominal), ref, limits, config, q0, v0,
        disturbance=case.disturbance, noise=case.noise,
    )  # fmt: skip


def _assert_equal(a, b):
    for name in FIELDS:
        x, y = getattr(a, name), getattr(b, name)
        assert np.array_equal(x, y, equal_nan=True), name


@pytest.mark.parametrize("kind", ["planar", "fixed", "diff_drive"])
def test_single_batch_of_one_and_any_batch_agree_bit_for_bit(kind):
    """simulate == simulate_batch([case]) == the case in a mixed batch, forwards and reversed."""
    robot, ref, limits, config = _setup(kind)
    cases = _cases(robot)
    batch = simulate_batch(robot, ref, limits, config, cases)
    backwards = simulate_batch(robot, ref, limits, config, cases[::-1])[::-1]
    for i, case in enumerate(cases):
        alone = _single(robot, ref, limits, config, case)
        (one,) = simulate_batch(robot, ref, limits, config, [case])
        for other in (one, batch[i], backwards[i]):
            _assert_equal(alone, other)
    # the runs are not trivially equal to each other: the cases differ
    assert not np.array_equal(batch[0].q, batch[4].q)


def test_rk4_and_substeps_agree_bit_for_bit():
    """The generic integrator path (RK4, and Euler with substeps) is as exact as the fast one."""
    for integrator, substeps in (("rk4", 1), ("semi_implicit_euler", 3)):
        robot, ref, limits, config = _setup("planar", integrator)
        config = SimulationConfig(duration=0.2, integrator=integrator, substeps=substeps)
        ref = joint_reference(robot, config.time_grid(), LINE, CIRCLE)
        cases = _cases(robot)
        batch = simulate_batch(robot, ref, limits, config, cases[::-1])[::-1]
        for i, case in enumerate(cases):
            _assert_equal(_single(robot, ref, limits, config, case), batch[i])


def test_a_runaway_lane_leaves_the_others_bit_for_bit():
    """A lane dropped as diverged changes nothing in the others, and gets simulate's error."""
    robot, ref, _, config = _setup("planar")
    config = SimulationConfig(duration=0.3, max_speed=5.0)
    wild = BatchCase("smc", SmcGains(50.0, 10.0, 0.05), zd_offset=(0.0, 0.0, 0.0, 40.0, 0.0))
    cases = _cases(robot)[:3]
    out = simulate_batch(robot, ref, None, config, [cases[0], wild, cases[1], cases[2]])
    assert isinstance(out[1], SimulationDivergedError)
    with pytest.raises(SimulationDivergedError) as info:
        _single(robot, ref, None, config, wild)
    assert str(info.value) == str(out[1])
    for res, case in zip((out[0], out[2], out[3]), cases):
        _assert_equal(_single(robot, ref, None, config, case), res)
