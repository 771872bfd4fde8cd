"""The chunked store of a sweep: resumable, each chunk written atomically, one sweep per folder.

While a sweep runs, its chunks live in a work folder beside the output, named
``.<out>.sweep-partial`` (recognisable, and reused by the next run of the same command)::

    .<out>.sweep-partial/sweep.json                the marker: spec hash, seed, sizes
    .<out>.sweep-partial/chunks/chunk_000000.json  records of cases [0, B), written atomically

When every chunk is in, the output folder is written as one transaction
(:class:`~smc_mm.output_dir.OutputFolder`): table, summary, pictures, kept cases and a copy of
the chunks are built in a temporary sibling and moved to ``<out>`` in one step, so ``<out>``
is either as it was or complete; then the work folder is deleted.  The
spec hash is the SHA-256 of the canonical JSON of the scenario's parsed table (``[sweep]``
included, its ``keep`` list excepted: it changes no chunk), the URDF's bytes and the package
version; a run whose hash differs from the folder's is refused.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import json
import os
import shutil
from pathlib import Path

from ..atomic import write_text_atomic
from ..errors import ConfigError, ResultFileError
from ..scenario import Scenario
from ..scenario.table import jsonable

__all__ = ["MARKER", "SweepStore", "spec_hash"]

MARKER = "sweep.json"
KIND = "smc_mm.sweep"


def spec_hash(scenario: Scenario) -> str:
    """SHA-256 (hex) of the scenario + sweep spec + URDF + package version (see module docs)."""
    from .. import __version__

    raw = jsonable(scenario.raw)
    if isinstance(raw.get("sweep"), dict):
        raw["sweep"] = {k: v for k, v in raw["sweep"].items() if k != "keep"}
    try:
        urdf = hashlib.sha256(Path(scenario.urdf).read_bytes()).hexdigest()
    except OSError:
        urdf = str(scenario.urdf)
    doc = {"scenario": raw, "urdf_sha256": urdf, "version": __version__}
    text = json.dumps(doc, sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def read_marker(folder: Path) -> dict | None:
    """The sweep marker of a folder, or None when the folder holds none."""
    path = folder / MARKER
    if not path.is_file():
        return None
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return doc if isinstance(doc, dict) and doc.get("kind") == KIND else None


class SweepStore:
    """The work folder of one sweep at ``out`` (see the module docs)."""

    def __init__(self, out: Path) -> None:
        self.out = Path(out)
        self.work = self.out.parent / f".{self.out.name}.sweep-partial"
        self.chunks = self.work / "chunks"
        self._lock = None

    # -- checks before anything is written ------------------------------------------------
    def check(self, digest: str, source: str) -> dict | None:
        """Refuse an output or work folder holding another sweep; return the work marker.

        (A folder smc_mm did not write is refused by :class:`~smc_mm.output_dir.OutputFolder`.)

        Raises:
            ConfigError: ``out`` or the work folder holds a different sweep.
        """
        final = self.complete()
        if final is not None and final.get("hash") != digest:
            raise ConfigError(
                f"--out {self.out} holds a different sweep (spec hash "
                f"{str(final.get('hash', '?'))[:12]}, {source} has {digest[:12]}); "
                "choose another --out"
            )
        work = read_marker(self.work) if self.work.is_dir() else None
        if work is not None and work.get("hash") != digest:
            raise ConfigError(
                f"{source} changed since the interrupted sweep in {self.work} began (spec hash "
                f"{str(work.get('hash', '?'))[:12]} there, {digest[:12]} now); restore the file, "
                f"or delete {self.work} to start over"
            )
        return work

    def complete(self) -> dict | None:
        """The marker of a finished sweep at ``out``, else None."""
        return read_marker(self.out) if self.out.is_dir() else None

    # -- the work folder ----------------------------------------------------------------
    def open(self, marker: dict) -> None:
        """Create (or reopen) the work folder, take its lock, drop stale temporary files."""
        self.chunks.mkdir(parents=True, exist_ok=True)
        fd = os.open(self.work / ".lock", os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            raise ConfigError(f"another smc-mm sweep is writing {self.work}") from None
        self._lock = fd
        for stale in self.chunks.glob(".*.tmp*"):
            with contextlib.suppress(OSError):
                stale.unlink()
        if read_marker(self.work) is None:
            write_text_atomic(self.work / MARKER, json.dumps(marker, indent=2) + "\n")

    def close(self) -> None:
        """Release the lock."""
        if self._lock is not None:
            os.close(self._lock)
            self._lock = None

    def chunk_path(self, chunk: int) -> Path:
        """File of chunk ``chunk``."""
        return self.chunks / f"chunk_{chunk:06d}.json"

    def write_chunk(self, chunk: int, records: list[dict]) -> None:
        """Write one chunk's records atomically."""
        text = json.dumps({"chunk": chunk, "records": records}, allow_nan=True)
        write_text_atomic(self.chunk_path(chunk), text + "\n")

    def read_chunk(self, chunk: int, size: int) -> list[dict] | None:
        """The records of a chunk, or None when it is absent or not whole."""
        try:
            doc = json.loads(self.chunk_path(chunk).read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None
        if not isinstance(doc, dict):  # a damaged chunk (e.g. a JSON list) is rewritten
            return None
        recs = doc.get("records")
        if doc.get("chunk") != chunk or not isinstance(recs, list) or len(recs) != size:
            return None
        return recs

    def missing(self, sizes: list[int]) -> list[int]:
        """Chunks not yet (wholly) written, given each chunk's number of cases."""
        return [c for c, n in enumerate(sizes) if self.read_chunk(c, n) is None]

    def records(self, sizes: list[int]) -> list[dict]:
        """Every record, in case order.

        Raises:
            ResultFileError: a chunk is missing (the sweep is not finished).
        """
        out = []
        for c, n in enumerate(sizes):
            recs = self.read_chunk(c, n)
            if recs is None:
                raise ResultFileError(f"chunk {c} of {self.work} is missing or damaged")
            out += recs
        return out

    def copy_into(self, folder: Path) -> None:
        """Hard-link (or copy) the marker and every chunk into ``folder`` (the final output)."""
        (folder / "chunks").mkdir(exist_ok=True)
        for src in [self.work / MARKER, *sorted(self.chunks.glob("chunk_*.json"))]:
            dst = folder / src.relative_to(self.work)
            try:
                os.link(src, dst)
            except OSError:
                shutil.copy2(src, dst)

    def remove(self) -> None:
        """Delete the work folder (once its output is in place)."""
        self.close()
        shutil.rmtree(self.work, ignore_errors=True)
