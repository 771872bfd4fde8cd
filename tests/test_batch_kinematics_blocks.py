"""A sample's batched frame position does not depend on the array it is computed in."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from conftest import EXAMPLES

from smc_mm.scenario import load_scenario


@pytest.mark.parametrize("example", ["paper_gain_map.toml", "tiago_arc.toml"])
def test_positions_alone_in_blocks_and_in_one_array_are_the_same_bits(example):
    """Row alone, any block of rows, reversed order: the same bits (a sweep's blocks = a run)."""
    scenario = load_scenario(EXAMPLES / example)
    robot = scenario.robot_spec().model(scenario.plant)
    m = robot.model
    rng = np.random.default_rng(7)
    Q = np.array([pin.integrate(m, pin.neutral(m), rng.uniform(-3, 3, m.nv)) for _ in range(97)])
    whole = robot.frame_positions(Q)
    alone = np.vstack([robot.frame_positions(Q[i : i + 1]) for i in range(len(Q))])
    blocks = np.vstack([robot.frame_positions(Q[i : i + 13]) for i in range(0, len(Q), 13)])
    backwards = robot.frame_positions(Q[::-1])[::-1]
    for other in (alone, blocks, backwards):
        assert other.tobytes() == np.ascontiguousarray(whole).tobytes()
