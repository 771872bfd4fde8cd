"""The constrained IK on every robot preset (TIAGo, UR5, UR10, Panda, Kinova): exact, consistent."""

from __future__ import annotations

import functools
import warnings

import numpy as np
import pytest

from smc_mm.ik import IKOptions, joint_bounds
from smc_mm.reference import joint_reference
from smc_mm.robot import PRESETS, RobotModel
from smc_mm.trajectories import ArcPath, CirclePath, FigureEightPath, StraightLinePath

DT = 1e-3
CASES = {
    "tiago": (
        ArcPath(radius=2.0, speed=0.1),
        CirclePath((0.7, -0.1, 0.8), 0.1, 4.0, plane="xz"),
        IKOptions(),
    ),
    "ur5": (
        StraightLinePath(speed=0.1),
        FigureEightPath((0.5, 0.0, 0.4), 0.15, 0.1, 4.0, normal=(1.0, 1.0, 1.0)),
        IKOptions(),
    ),
    "panda": (
        StraightLinePath(speed=0.1),
        CirclePath((0.55, 0.0, 0.45), 0.15, 4.0, normal=(1.0, 0.0, 1.0)),
        IKOptions(orientation="initial"),
    ),
    "ur10": (
        StraightLinePath(speed=0.1),
        FigureEightPath((0.7, 0.0, 0.5), 0.2, 0.1, 4.0, normal=(1.0, 1.0, 1.0)),
        IKOptions(),
    ),
    "kinova": (
        StraightLinePath(speed=0.1),
        CirclePath((0.5, 0.0, 0.4), 0.1, 4.0, plane="xz"),
        IKOptions(),
    ),
}


@functools.cache
def _solved(name: str):
    robot = RobotModel.from_name(name)
    base_path, ee_path, options = CASES[name]
    t = np.arange(0.0, 1.0 + DT / 2, DT)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no RuntimeWarning either
        return robot, options, joint_reference(robot, t, base_path, ee_path, options=options)


def test_every_preset_has_a_case():
    """Each preset of smc_mm.robot.PRESETS is checked here."""
    assert sorted(CASES) == sorted(PRESETS)


@pytest.mark.parametrize("name", sorted(CASES))
def test_preset_reference_is_exact_inside_limits_and_consistent(name):
    """FK = target (< 1e-8 m), inside the URDF limits less the margin (positions) and 0.9 x
    the URDF velocity limits (rates), rates = derivatives."""
    robot, options, ref = _solved(name)
    assert ref.ik == "pinocchio"
    fk = robot.frame_positions(robot.coords.configuration(ref.z))
    assert np.max(np.linalg.norm(fk - ref.ee.p, axis=1)) < 1e-8
    b = joint_bounds(robot, options.margin)
    arm = ref.z[:, robot.base.nv :]
    assert np.all(arm > b.inner_lower) and np.all(arm < b.inner_upper)
    model = robot.model
    limit = [model.velocityLimit[model.joints[model.getJointId(n)].idx_v] for n in b.names]
    assert np.all(np.max(np.abs(ref.zd[:, robot.base.nv :]), axis=0) <= 0.9 * np.array(limit))
    for x, xd in ((ref.z, ref.zd), (ref.zd, ref.zdd)):
        cd = (x[2:] - x[:-2]) / (2 * DT)
        assert np.max(np.abs(cd - xd[1:-1])) / np.max(np.abs(xd)) < 1e-5


def test_preset_posture_is_the_rest_posture():
    """At the first sample the UR5 keeps its preset posture's elbow-up shape (elbow > 0)."""
    robot, _, ref = _solved("ur5")
    assert ref.z[0, robot.base.nv + 2] > 0.5
