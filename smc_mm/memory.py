r"""Memory a run will need, estimated before anything is allocated (plain Python).

A run keeps every sampled signal of every control instant (see
:class:`~smc_mm.result.SimulationResult`), so its memory grows with the number of samples
:math:`N = T f_c + 1` (duration times control rate).  Per sample it stores

.. math:: n_f = 1 + n_q + 14\, n_v + 30

floats: the time; the configuration; the reference :math:`z_d, \dot z_d, \ddot z_d` and the
recorded :math:`v, z, \dot z`, commanded, applied and limit torques, sliding variables and
the error (11 more of width :math:`n_v`); the end-effector and base targets with their
derivatives and the recorded end-effector and base poses (30).  The peak is
:data:`PEAK_FACTOR` times :math:`8 N n_f` bytes: the law engine preallocates its histories
(:mod:`smc_mm.engine`), so the peak is the stored result plus the temporaries of its assembly
(measured with ``tracemalloc`` on the paper's robot with a disturbance and measurement noise,
kernels already compiled: 1.06 to 1.14 for 2-8 s runs).  The first run of a process also
compiles (or loads from the cache) the engine's numba kernels, a one-off cost that does not
grow with the run and is not counted here.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = [
    "PEAK_FACTOR",
    "available_memory",
    "check_fits",
    "floats_per_sample",
    "format_bytes",
    "run_memory",
]

PEAK_FACTOR = 1.5
"""Peak bytes of a run per 8-byte float stored (measured 1.06-1.14, with a margin)."""


def floats_per_sample(nq: int, nv: int) -> int:
    """Floats a run stores per control instant for a robot of sizes (nq, nv) (module docs)."""
    return 1 + nq + 14 * nv + 30


def run_memory(n_samples: int, nq: int, nv: int, runs: int = 1) -> int:
    """Estimated peak memory [bytes] of ``runs`` runs of ``n_samples`` samples each, kept."""
    return int(PEAK_FACTOR * 8 * n_samples * floats_per_sample(nq, nv) * max(1, runs))


def _read_int(path: str) -> int | None:
    try:
        text = Path(path).read_text(encoding="ascii").strip()
    except (OSError, UnicodeDecodeError):
        return None
    return int(text) if text.isdigit() else None


def available_memory() -> int | None:
    """Memory [bytes] this process may still allocate, or None when the system does not say.

    Linux's ``MemAvailable`` (``/proc/meminfo``), else ``os.sysconf`` free pages, lowered to the
    room left under a cgroup v2 limit (``/sys/fs/cgroup/memory.max``) when there is one.
    """
    avail = None
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    avail = int(line.split()[1]) * 1024
                    break
    except (OSError, ValueError, IndexError):
        avail = None
    if avail is None:
        try:
            avail = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
        except (AttributeError, OSError, ValueError):
            avail = None
    limit = _read_int("/sys/fs/cgroup/memory.max")
    used = _read_int("/sys/fs/cgroup/memory.current")
    if limit is not None and used is not None:
        room = max(0, limit - used)
        avail = room if avail is None else min(avail, room)
    return avail


def format_bytes(n: float) -> str:
    """``n`` bytes as a short text with a binary unit (``"3.2 GB"``)."""
    for unit in ("B", "kB", "MB", "GB", "TB", "PB"):
        if abs(n) < 1024 or unit == "PB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.3g} {unit}"
        n /= 1024
    return f"{n:.3g} PB"  # pragma: no cover


def check_fits(what: str, need: float, advice: str) -> None:
    """Refuse before allocating what will not fit in the memory available now.

    Args:
        what: The key and value that ask for it, for the message
            (``"sweep.lambda.linspace n = 1000000000"``).
        need: Estimated bytes.
        advice: What to change, for the message.

    Raises:
        ConfigError: ``need`` exceeds :func:`available_memory` (both are in the message).
    """
    from .errors import ConfigError

    avail = available_memory()
    if avail is None or need <= avail:
        return
    raise ConfigError(
        f"{what} would need about {format_bytes(need)} of memory, {format_bytes(avail)} "
        f"are available; {advice}"
    )
