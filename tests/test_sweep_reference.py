"""A sweep solves its reference (the inverse kinematics) once, whatever its chunks and workers."""

from __future__ import annotations

import pandas as pd
import pytest
from sweep_files import TINY_SWEEP, paper_body, write

import smc_mm.runner as runner
from smc_mm import load_scenario
from smc_mm.sweep import engine, run_sweep
from smc_mm.sweep.engine import run_chunk
from smc_mm.sweep.executors import Embedded


@pytest.fixture
def counted(monkeypatch):
    """Count the IK solves (joint_reference calls) of this process, from a cold cache."""
    calls = []
    solve = runner.joint_reference

    def counting(*args, **kwargs):
        calls.append(1)
        return solve(*args, **kwargs)

    monkeypatch.setattr(runner, "joint_reference", counting)
    engine._CONTEXTS.clear()
    yield calls
    engine._CONTEXTS.clear()


class FreshWorkers:
    """An executor whose every chunk runs as on a new worker: no cached context, no IK allowed.

    It runs :func:`run_chunk` on the very payload a real executor would send, with the
    process's contexts dropped before each chunk and ``joint_reference`` made to fail.
    """

    name = "fresh"

    def __init__(self, monkeypatch) -> None:
        self.monkeypatch = monkeypatch
        self.payloads = []

    def start(self) -> None:
        """Nothing to start."""

    def close(self) -> None:
        """Nothing to stop."""

    def run(self, payload, chunks, done) -> None:
        def no_ik(*args, **kwargs):
            raise AssertionError("a worker solved the inverse kinematics")

        self.payloads.append(payload)
        with self.monkeypatch.context() as m:
            m.setattr(runner, "joint_reference", no_ik)
            for c in chunks:
                engine._CONTEXTS.clear()  # a new worker process: nothing cached
                done(*run_chunk(payload, c))


def test_one_ik_solve_for_a_sweep_of_four_chunks(tmp_path, counted):
    """12 cases in 4 chunks, embedded, kept cases re-run: joint_reference runs exactly once."""
    scenario = load_scenario(write(tmp_path, paper_body() + TINY_SWEEP))
    assert scenario.sweep.n_cases // scenario.sweep.chunk == 4
    run_sweep(scenario, tmp_path / "out", executor=Embedded(), figures=False, quiet=True)
    assert len(counted) == 1


def test_workers_use_the_shipped_reference_and_give_the_same_table(tmp_path, counted, monkeypatch):
    """Chunks run as on fresh workers (IK forbidden there) give the embedded run's table."""
    scenario = load_scenario(write(tmp_path, paper_body() + TINY_SWEEP))
    run_sweep(scenario, tmp_path / "a", executor=Embedded(), figures=False, quiet=True)
    fresh = FreshWorkers(monkeypatch)
    engine._CONTEXTS.clear()
    counted.clear()
    run_sweep(scenario, tmp_path / "b", executor=fresh, figures=False, quiet=True)
    assert len(counted) == 1  # the starting process's solve; none in the 4 chunks
    assert "reference" in fresh.payloads[0]
    a, b = (pd.read_parquet(tmp_path / x / "results.parquet") for x in "ab")
    pd.testing.assert_frame_equal(a, b)
