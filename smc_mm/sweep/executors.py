"""Where the chunks of a sweep run: in this process, in local workers, or on Dask.

Every executor runs :func:`~smc_mm.sweep.engine.run_chunk` (a plain function of plain
data) once per chunk and hands each finished chunk to ``done(chunk, records, seconds)``
in this process, which writes it.  Which worker runs which chunk does not change any
record: the chunks are fixed by case index.

- :class:`Embedded`: chunk after chunk, here;
- :class:`LocalWorkers`: ``--workers N`` processes (``spawn``), each building its models once;
- :class:`DaskExecutor`: ``--dask tcp://host:8786`` (a running scheduler) or ``--dask local``
  (a LocalCluster of two single-threaded worker processes); one task per chunk.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable, Sequence

from ..errors import ConfigError, ExecutorError
from .engine import run_chunk
from .lifeline import bind_to_parent, dask_preload

__all__ = ["DaskExecutor", "Embedded", "LocalWorkers", "make_executor"]

Done = Callable[[int, list, float], None]

#: Seconds to wait for a Dask scheduler before giving up.
DASK_CONNECT_TIMEOUT_S = 3.0

#: Dask settings of the ``--dask local`` cluster (two workers beside the sweep on its cores).
#:
#: - Dask's nanny starts every worker with ``MALLOC_TRIM_THRESHOLD_=65536``
#:   (``distributed.nanny.pre-spawn-environ``), and glibc then stops raising its mmap
#:   threshold as large blocks are freed: every large array of a chunk (a history is MBs)
#:   was a fresh ``mmap`` whose pages fault in again, about 20 times the page faults of a
#:   ``--workers`` process and 20 % more CPU per chunk.  The workers keep glibc's own
#:   (dynamic) thresholds, as ``--workers`` has them.
#: - The services that feed a dashboard (none here) or time the event loop woke each worker
#:   every 10-100 ms: the statistical profiler (10 ms), the event-loop tick (20 ms), the
#:   system monitor (0.5 s) and the memory monitor (0.1 s) cost each worker 2.3 % of a core
#:   per second of wall time (0.3 % with these settings), a share that grows with the load
#:   as the chunks' own share of the cores shrinks.  Memory is still watched, every second.
LOCAL_CLUSTER_CONFIG = {
    "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.memory.monitor-interval": "1s",
}


class Embedded:
    """Run chunks one after another in this process."""

    name = "embedded"

    def start(self) -> None:
        """Nothing to start."""

    def close(self) -> None:
        """Nothing to stop."""

    def run(self, payload: dict, chunks: Sequence[int], done: Done) -> None:
        """Run ``chunks``; call ``done`` after each."""
        for c in chunks:
            done(*run_chunk(payload, c))


class LocalWorkers:
    """Run chunks on ``n`` local worker processes (started with ``spawn``)."""

    def __init__(self, n: int) -> None:
        if not (isinstance(n, int) and n >= 1):
            raise ConfigError(f"--workers must be an integer >= 1, got {n!r}")
        self.n = n
        self.name = f"workers={n}"

    def start(self) -> None:
        """Workers start with the first chunk."""

    def close(self) -> None:
        """Workers stop with the last chunk."""

    def run(self, payload: dict, chunks: Sequence[int], done: Done) -> None:
        """Run ``chunks``; call ``done`` as each finishes (in any order)."""
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor, as_completed
        from concurrent.futures.process import BrokenProcessPool

        from ..signals import signals_deferred

        pool = ProcessPoolExecutor(
            self.n,
            mp_context=mp.get_context("spawn"),
            initializer=bind_to_parent,  # a worker ends with this process (see .lifeline)
            initargs=(os.getpid(),),
        )
        try:
            # submit() spawns the workers, writing each one's start-up data into its pipe: a
            # signal that unwound this process mid-write left a child reading a cut pipe, and
            # its EOFError traceback reached the caller's stderr after the one line.
            with signals_deferred():
                futures = [pool.submit(run_chunk, payload, c) for c in chunks]
            for f in as_completed(futures):
                done(*f.result())
        except BrokenProcessPool:
            raise ExecutorError(
                "a local worker process died; run the same command again to finish the sweep"
            ) from None
        finally:
            for p in list(getattr(pool, "_processes", {}).values()):
                if p.is_alive():
                    p.terminate()
            pool.shutdown(wait=True, cancel_futures=True)


def _probe(address: str, timeout: float) -> None:
    """Ask the scheduler at ``address`` who it is; raise unless it answers within ``timeout`` s.

    ``Client(address, timeout=...)`` bounds the TCP connect but not the reply it then waits
    for: a peer that accepts connections and never answers would hang it for ever.  This one
    exchange (Dask's handshake, then the ``identity`` request) runs under one deadline.
    """
    import asyncio

    from distributed.comm import connect

    async def ask() -> None:
        comm = await connect(address, timeout=timeout)
        try:
            await comm.write({"op": "identity"})
            reply = await comm.read()
        finally:
            comm.abort()
        if not (isinstance(reply, dict) and reply.get("type") == "Scheduler"):
            raise ConnectionError(f"the peer is not a Dask scheduler (it answered {reply!r:.60})")

    asyncio.run(asyncio.wait_for(ask(), timeout))


class DaskExecutor:
    """Run chunks as Dask tasks on a scheduler at ``address``, or on a LocalCluster."""

    def __init__(self, address: str) -> None:
        if address != "local" and not re.fullmatch(r"(tcp|tls|inproc|ucx|ws|wss)://\S+", address):
            raise ConfigError(
                f"--dask {address!r} is not a scheduler address; valid: tcp://host:port or local"
            )
        self.address = address
        self.name = f"dask={address}"
        self.client = None
        self.cluster = None

    def start(self) -> None:
        """Connect to the scheduler (or start the LocalCluster); one line if none answers.

        Raises:
            ExecutorError: no scheduler answered within :data:`DASK_CONNECT_TIMEOUT_S`.
        """
        try:
            from distributed import Client, LocalCluster
        except ImportError:  # pragma: no cover - a dependency of the package
            raise ExecutorError("--dask needs the 'distributed' package") from None
        import dask

        timeout = f"{DASK_CONNECT_TIMEOUT_S}s"
        config = {"distributed.comm.timeouts.connect": timeout}
        if self.address == "local":
            config |= LOCAL_CLUSTER_CONFIG  # read by each nanny as the cluster starts
        with dask.config.set(config):
            try:
                if self.address == "local":
                    self.cluster = LocalCluster(
                        n_workers=2,
                        threads_per_worker=1,
                        processes=True,
                        dashboard_address=None,
                        # no dashboard, and its HTTP routes on a free port of this host:
                        # Dask's default 8787, taken, printed a warning to stderr.
                        scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
                        silence_logs=50,
                        preload=[dask_preload(os.getpid())],  # workers end with this process
                    )
                    self.client = Client(self.cluster, timeout=timeout)
                else:
                    _probe(self.address, DASK_CONNECT_TIMEOUT_S)
                    self.client = Client(self.address, timeout=timeout)
            except Exception as exc:  # OSError, TimeoutError, or garbage from a non-Dask peer
                self.close()
                raise ExecutorError(
                    f"--dask {self.address}: no Dask scheduler answered within "
                    f"{DASK_CONNECT_TIMEOUT_S:g} s ({type(exc).__name__})"
                ) from None

    def run(self, payload: dict, chunks: Sequence[int], done: Done) -> None:
        """Run ``chunks`` as one task each; call ``done`` as each finishes."""
        from distributed import as_completed

        if self.client is None:
            self.start()
        (shared,) = self.client.scatter([payload], broadcast=True)  # sent once per worker
        futures = self.client.map(run_chunk, [shared] * len(chunks), list(chunks), pure=False)
        for f in as_completed(futures):
            try:
                result = f.result()
            except (OSError, TimeoutError) as exc:
                raise ExecutorError(
                    f"--dask {self.address}: lost the scheduler or a worker ({exc}); run the "
                    "same command again to finish the sweep"
                ) from None
            except Exception as exc:
                if type(exc).__name__ != "KilledWorker":
                    raise
                raise ExecutorError(
                    f"--dask {self.address}: a worker died running a chunk ({exc}); run the "
                    "same command again to finish the sweep"
                ) from None
            done(*result)

    def close(self) -> None:
        """Disconnect (and stop the LocalCluster)."""
        client, cluster = self.client, self.cluster
        self.client = self.cluster = None
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()


def make_executor(workers: int | None = None, dask: str | None = None):
    """The executor of the command-line options (embedded when neither is given)."""
    if workers is not None and dask is not None:
        raise ConfigError("give --workers or --dask, not both")
    if dask is not None:
        return DaskExecutor(dask)
    if workers is not None:
        return LocalWorkers(workers)
    return Embedded()
