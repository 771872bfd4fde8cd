"""`--dask local` workers run chunks as `--workers` processes do: same allocator, quiet start.

Dask's nanny starts each worker with ``MALLOC_TRIM_THRESHOLD_=65536``; glibc then keeps its
mmap threshold fixed, so every large array is a fresh ``mmap`` whose pages fault in again
(a chunk's histories are MBs: about 20 times the page faults and 20 % more CPU per chunk
than a ``--workers`` process).  These tests run on a real LocalCluster of two workers.
"""

from __future__ import annotations

import os
import platform
import socket
import sys
import warnings

import pytest

from smc_mm.sweep.executors import DaskExecutor

pytestmark = pytest.mark.skipif(
    not sys.platform.startswith("linux") or platform.libc_ver()[0] != "glibc",
    reason="glibc's malloc thresholds and RUSAGE_THREAD are Linux/glibc behaviour",
)

#: Floats of one test array: 4 MiB, 1024 pages of 4 KiB, well above glibc's 128 KiB mmap start.
FLOATS = 2**19
PAGES = FLOATS * 8 // 4096
#: This process's own environment sets a trim threshold (workers inherit it): read at import,
#: before any cluster starts (a nanny writes its settings into the environment of this process).
OWN_TRIM = "MALLOC_TRIM_THRESHOLD_" in os.environ


def _faults_per_array(n: int = 20) -> float:
    """Minor page faults of this thread per 4 MiB array allocated, filled and freed ``n`` times.

    One array is freed first: glibc raises its mmap threshold past a freed mmapped block
    (unless a threshold was fixed by the environment), so the next ones reuse heap pages.
    """
    import resource

    import numpy as np

    a = np.ones(FLOATS)
    del a
    before = resource.getrusage(resource.RUSAGE_THREAD).ru_minflt
    for _ in range(n):
        a = np.ones(FLOATS)
        del a
    return (resource.getrusage(resource.RUSAGE_THREAD).ru_minflt - before) / n


@pytest.fixture(scope="module")
def cluster():
    """A started ``--dask local`` executor (two single-threaded worker processes)."""
    ex = DaskExecutor("local")
    ex.start()
    yield ex
    ex.close()


def test_local_workers_keep_glibcs_dynamic_malloc_thresholds(cluster):
    """A task on each worker reuses freed 4 MiB blocks: under 1/8 of their pages fault again.

    With Dask's default ``MALLOC_TRIM_THRESHOLD_`` every array faults in all its pages anew
    (about 1024 per array, or half that with fault-around), far above the bound.
    """
    workers = list(cluster.client.scheduler_info()["workers"])
    assert len(workers) == 2
    for w in workers:
        faults = cluster.client.submit(_faults_per_array, workers=[w], pure=False).result()
        assert faults < PAGES / 8, (w, faults)


def test_local_workers_get_no_malloc_trim_threshold(cluster):
    """The workers' environment has no MALLOC_TRIM_THRESHOLD_ (unless this process had one)."""
    if OWN_TRIM:
        pytest.skip("this process's own environment sets MALLOC_TRIM_THRESHOLD_")
    env = cluster.client.run(lambda: os.environ.get("MALLOC_TRIM_THRESHOLD_"))
    assert list(env.values()) == [None, None]


def test_local_cluster_starts_quietly_with_port_8787_taken(capfd):
    """With Dask's default dashboard port held, the cluster starts without a warning or a word.

    Dask's scheduler (in this process) took 8787 for its HTTP routes, and warned when another
    program held it; the warning reached a sweep's stderr.
    """
    holder = socket.socket()
    try:
        holder.bind(("", 8787))
        holder.listen()
    except OSError:
        pass  # someone else holds it: taken all the same
    ex = DaskExecutor("local")
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            ex.start()
        assert len(ex.client.scheduler_info()["workers"]) == 2
    finally:
        ex.close()
        holder.close()
    said = [str(w.message) for w in caught if not issubclass(w.category, ResourceWarning)]
    assert said == []
    err = capfd.readouterr().err
    assert "8787" not in err and "Warning" not in err, err


def test_a_sweep_stops_its_dask_workers_before_it_assembles_the_table(tmp_path, monkeypatch):
    """The LocalCluster's worker processes are gone when the table is built (memory freed).

    They used to live, idle, through the table, figures and report (about 280 MB each).
    """
    import importlib

    import psutil
    from sweep_files import TINY_SWEEP, paper_body, write

    from smc_mm import load_scenario

    run_module = importlib.import_module("smc_mm.sweep.run")
    scenario = load_scenario(write(tmp_path, paper_body() + TINY_SWEEP))
    ex = DaskExecutor("local")
    pids: list[int] = []
    run_chunks = ex.run

    def run(payload, chunks, done):
        pids.extend(ex.client.run(os.getpid).values())
        run_chunks(payload, chunks, done)

    def living() -> list[int]:
        return [
            p
            for p in pids
            if psutil.pid_exists(p) and psutil.Process(p).status() != psutil.STATUS_ZOMBIE
        ]

    alive_at_table: list[int] = []
    build_table = run_module.build_table

    def build(*args, **kwargs):
        alive_at_table.extend(living())
        return build_table(*args, **kwargs)

    ex.run = run
    monkeypatch.setattr(run_module, "build_table", build)
    run_sweep_ = run_module.run_sweep
    run_sweep_(scenario, tmp_path / "out", executor=ex, figures=False, quiet=True, report=False)
    assert len(pids) == 2
    assert alive_at_table == []


def test_local_workers_run_without_the_dashboard_services(cluster):
    """Profiler off, event-loop tick and monitors slowed: the settings reach both workers.

    Each woke a worker every 10-100 ms (2.3 % of a core per second of wall time together).
    """

    def settings(dask_worker):
        import dask

        return {
            "profile": dask.config.get("distributed.worker.profile.enabled"),
            "tick": dask.config.get("distributed.admin.tick.interval"),
            "callbacks": {k: pc.callback_time for k, pc in dask_worker.periodic_callbacks.items()},
        }

    for got in cluster.client.run(settings).values():
        assert got["profile"] is False and got["tick"] == "1s", got
        # these periodic callbacks of a worker fire at most once a second (times in ms);
        # the heartbeat's own pace is Dask's (it adapts to the cluster)
        calls = got["callbacks"]
        slow = ("tick", "monitor", "memory_monitor")
        assert all(calls[k] >= 1000 for k in slow), calls
        assert all(calls.get(k, 1000) >= 1000 for k in ("profile", "profile-cycle")), calls
