"""Metrics on a batch's arrays equal compute_metrics of each case's assembled result, bit for bit.

Bit for bit (``==`` on every number, NaN equal to NaN, ``None`` to ``None``), not to a
tolerance: both go through :class:`smc_mm.lane_metrics.LaneMetrics` in the same sample order,
so any difference is a bug (a lane read wrong, a block cut that moves a sum, a signal derived
differently from :func:`smc_mm.engine.outcome.assemble`).  ``compute_metrics`` itself is
checked against hand-computed answers in ``tests/test_metrics.py``.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from smc_mm import batch_metrics as bm
from smc_mm.actuators import PAPER_ARM_LIMITS, ActuatorLimits
from smc_mm.batch import BatchCase, run_batch, simulate_batch
from smc_mm.controllers import PDGains, SmcGains
from smc_mm.errors import SimulationDivergedError
from smc_mm.metrics import TrackingMetrics, compute_metrics
from smc_mm.reference import joint_reference
from smc_mm.resources import packaged_urdf
from smc_mm.robot import ModelVariant, RobotModel
from smc_mm.robustness import Disturbance, MeasurementNoise
from smc_mm.simulator import SimulationConfig
from smc_mm.trajectories import CirclePath, StraightLinePath

LINE = StraightLinePath(speed=0.1)
CIRCLE = CirclePath(center=(0.85, 0.0, 0.3), radius=0.15, period=5.0)
CONFIG = SimulationConfig(duration=0.3)
EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
TRANSIENT = 0.1


def same(a, b) -> bool:
    """Equal numbers, lists and dicts; NaN equals NaN."""
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    return type(a) is type(b) and a == b


def check_batch(robot, ref, limits, cases, config=CONFIG, orientation=None, block=None):
    """Every good lane's batch metrics equal compute_metrics of its result: every key, bits."""
    results = simulate_batch(robot, ref, limits, config, cases)
    for res in results:
        if orientation is not None and not isinstance(res, Exception):
            res.metadata["scenario"] = {"ik": {"orientation": orientation}}
    br = run_batch(robot, ref, limits, config, cases)
    got = bm.batch_metrics(br, ref, TRANSIENT, orientation)
    keys = [f.name for f in dataclasses.fields(TrackingMetrics) if f.name != "by_joint"]
    for i, res in enumerate(results):
        if isinstance(res, Exception):
            assert i not in got and str(br.failed[i]) == str(res)
            continue
        fields, joints, coords = got[i]
        want = compute_metrics(res, TRANSIENT).to_dict()
        mine = fields | {"joint_names": joints, "coordinate_names": coords}
        assert sorted(mine) == sorted(keys)
        for k in keys:
            assert same(mine[k], want[k]), (i, k, mine[k], want[k])
    return results


def arm_limits(robot):
    return ActuatorLimits.from_mapping(
        robot.coordinate_names, dict(zip(robot.arm_joint_names, PAPER_ARM_LIMITS))
    )


def mixed_cases(nv: int, arm) -> list[BatchCase]:
    """Smooth, saturated, chattering, noisy, disturbed and mass-error cases (seeded)."""
    rng = np.random.default_rng(16)
    offset = np.zeros(nv)
    offset[arm] = 0.1
    cases = [
        BatchCase("smc", SmcGains(50.0, 10.0, 0.05), z_offset=offset),
        BatchCase("smc", SmcGains(100.0, 100.0, 0.05), z_offset=offset),  # saturated
        BatchCase("smc", SmcGains(20.0, 50.0, 0.001, "sign"), z_offset=offset),  # chattering
        BatchCase("computed_torque", PDGains.critically_damped(20.0), z_offset=offset),
        BatchCase(
            "smc",
            SmcGains(30.0, 5.0, 0.1, "tanh"),
            plant=ModelVariant(mass_scale=1.2, payload_mass=0.5),
            disturbance=Disturbance(amplitude=0.3, frequency=3.0),
            noise=MeasurementNoise(q_std=1e-4, v_std=1e-3, seed=5),
        ),
    ]
    for _ in range(7):
        lam, k = rng.uniform(10, 200), rng.uniform(5, 100)
        cases.append(BatchCase("smc", SmcGains(lam, k, 0.05), z_offset=offset * rng.uniform()))
    return cases


@pytest.fixture(scope="module")
def paper():
    robot = RobotModel()
    return robot, joint_reference(robot, CONFIG.time_grid(), LINE, CIRCLE), arm_limits(robot)


def test_planar_batch_with_saturated_and_diverged_lanes(paper):
    """Planar paper robot, 14 lanes: saturated, chattering, noisy, two stopped by runaways."""
    robot, ref, limits = paper
    cases = mixed_cases(robot.nv, robot.arm_v_index)
    cases.insert(2, BatchCase("smc", disturbance=Disturbance(constant={"joint_2": 2000.0})))
    cases.append(BatchCase("computed_torque", PDGains(1e9, 1e2)))
    results = check_batch(robot, ref, limits, cases)
    assert sum(isinstance(r, SimulationDivergedError) for r in results) >= 1
    saturated = compute_metrics(results[1], TRANSIENT).saturated_fraction
    assert max(saturated) > 0.1  # the (100, 100) lane really saturates


@pytest.mark.parametrize("held", ["initial", [0.0, 0.0, 0.3]])
def test_a_held_orientation_gives_the_same_orientation_errors(paper, held):
    """With an [ik] orientation held, the orientation RMS and maximum agree too (and are > 0)."""
    robot, ref, limits = paper
    results = check_batch(robot, ref, limits, mixed_cases(robot.nv, robot.arm_v_index)[:3],
                          orientation=held)  # fmt: skip
    assert compute_metrics(results[0], TRANSIENT).orientation_max_error_rad > 0.01


def test_block_cuts_do_not_move_a_bit(paper, monkeypatch):
    """Blocks of 7 samples (sums carried across 43 cuts) give the same bits as one block."""
    robot, ref, limits = paper
    cases = mixed_cases(robot.nv, robot.arm_v_index)[:4]
    monkeypatch.setattr(bm, "BLOCK_FLOATS", 7 * len(cases) * robot.nv)
    check_batch(robot, ref, limits, cases)


def test_fixed_base_batch():
    """Fixed-base arm (no planar joint, no base coordinates)."""
    robot = RobotModel(base="fixed")
    ref = joint_reference(robot, CONFIG.time_grid(), None, CirclePath((0.6, 0.0, 0.3), 0.15, 5.0))
    check_batch(robot, ref, arm_limits(robot), mixed_cases(robot.nv, robot.arm_v_index)[:6])


def test_diff_drive_batch():
    """Differential drive: the wheels are actuated joints of the metrics."""
    robot = RobotModel(packaged_urdf("mm2link_diffdrive.urdf"), "diff_drive")
    ref = joint_reference(robot, CONFIG.time_grid(), LINE, CIRCLE)
    check_batch(robot, ref, arm_limits(robot), mixed_cases(robot.nv, robot.arm_v_index)[:4])


def test_diff_drive_sweep_rows_equal_compute_metrics_of_their_cases(tmp_path):
    """A diff-drive sweep's rows (wheels among the actuated joints) equal compute_metrics."""
    from smc_mm.scenario import load_scenario
    from smc_mm.sweep.cases import sweep_cases
    from smc_mm.sweep.engine import SweepContext, metric_columns, record, run_full

    text = (EXAMPLES / "paper_diffdrive_scurve.toml").read_text(encoding="utf-8")
    text = text.replace("duration = 10.0", "duration = 0.3").replace(
        "transient = 1.0", "transient = 0.1"
    )
    path = tmp_path / "dd.toml"
    path.write_text(text + "\n[sweep]\nlambda = [20.0, 50.0]\nk = [10.0, 100.0]\n", "utf-8")
    scenario = load_scenario(path)
    ctx = SweepContext(scenario, None)
    assert "wheel_left_joint" in ctx.joints
    cases = sweep_cases(scenario.sweep, None)
    rows = ctx.records(cases)
    columns = metric_columns(ctx.coordinates, ctx.joints)
    for row, (case, outcome) in zip(rows, run_full(ctx, range(len(cases)))):
        want = record(ctx, case, outcome)
        assert sorted(row) == sorted(want) and set(columns) <= set(row)
        assert all(same(row[k], want[k]) for k in want), case.id
