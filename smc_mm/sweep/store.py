"""The chunked store of a sweep: resumable, verified, each chunk written atomically.

While a sweep runs, its chunks live in a work folder beside the output, named
``.<out>.sweep-partial`` (recognisable, and reused by the next run of the same command)::

    .<out>.sweep-partial/.lock                     the owner lock (see :mod:`.lock`)
    .<out>.sweep-partial/sweep.json                the marker: spec hash, seed, sizes, checksums
    .<out>.sweep-partial/chunks/chunk_000000.json  records of cases [0, B), written atomically

When every chunk is in, the output folder is written as one transaction
(:class:`~smc_mm.output_dir.OutputFolder`): table, summary, pictures, kept cases and a copy of
the marker and chunks are built in a temporary sibling and moved to ``<out>`` in one step, so
``<out>`` is either as it was or complete; then the work folder is deleted.  The spec hash is
the SHA-256 of the canonical JSON of the scenario's parsed table (``[sweep]`` included, its
``keep`` list excepted: it changes no chunk), the URDF's bytes and the package version.

A resume trusts nothing it cannot verify:

- the marker is *sealed*: its ``sha256`` entry is the SHA-256 of the rest of it, and it must
  fit the spec (hash, case and chunk counts, seed).  A work folder without a valid marker
  has its chunks discarded (never reused), with a note;
- the marker records the SHA-256 of every chunk file as written (``sums``).  A chunk is
  reused only when its bytes have that checksum and its records are those the spec implies
  (:mod:`.verify`); any other chunk is re-run, with a note;
- files in ``chunks/`` that are no chunk of the spec are ignored, and never copied into
  ``<out>``.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import re
import shutil
from collections.abc import Callable
from pathlib import Path

from .. import strict_json
from ..atomic import write_text_atomic
from ..errors import ConfigError, ResultFileError
from ..scenario import Scenario
from ..scenario.table import jsonable
from ..signals import signals_deferred
from .lock import OwnerLock
from .verify import RecordRules, chunk_problem

__all__ = ["MARKER", "SweepStore", "load_marker", "seal", "spec_hash"]

MARKER = "sweep.json"
KIND = "smc_mm.sweep"
#: The files a finished output folder always holds (besides its figures and kept cases).
OUTPUTS = ("summary.json", "results.csv", "results.parquet")
_SHA = re.compile(r"[0-9a-f]{64}")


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


def _digest(marker: dict) -> str:
    body = {k: v for k, v in marker.items() if k != "sha256"}
    text = json.dumps(body, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def seal(marker: dict) -> dict:
    """``marker`` with its ``sha256`` entry set to the SHA-256 of the rest of it."""
    body = {k: v for k, v in marker.items() if k != "sha256"}
    return body | {"sha256": _digest(body)}


def load_marker(folder: Path) -> tuple[dict | None, str]:
    """The sweep marker of ``folder`` and ``""``, or what is wrong with it.

    Returns:
        ``(doc, "")`` for a sealed marker; ``(doc, why)`` for a readable sweep marker whose
        seal is broken; ``(None, why)`` when there is none or it is no sweep marker.
    """
    path = Path(folder) / MARKER
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return None, "missing"
    except (OSError, ValueError) as exc:
        return None, f"unreadable ({type(exc).__name__})"
    if not isinstance(doc, dict) or doc.get("kind") != KIND:
        return None, "not a sweep marker"
    try:
        sealed = doc.get("sha256") == _digest(doc)
    except ValueError:  # NaN or Infinity in it: never written so
        sealed = False
    return doc, "" if sealed else "damaged (its SHA-256 does not match its content)"


def fits(marker: dict, template: dict, seed_free: bool) -> bool:
    """Whether a sealed marker belongs to the sweep that ``template`` describes.

    ``template`` holds ``hash``, ``cases``, ``chunk``, ``chunks`` and ``seed``; with
    ``seed_free`` (random draws without a seed in the file) any recorded integer seed fits.
    """
    if any(marker.get(k) != template[k] for k in ("hash", "cases", "chunk", "chunks")):
        return False
    seed = marker.get("seed")
    if seed_free:
        if not (isinstance(seed, int) and not isinstance(seed, bool) and 0 <= seed < 2**63):
            return False
    elif seed != template["seed"]:
        return False
    sums = marker.get("sums")
    return (
        isinstance(sums, list)
        and len(sums) == template["chunks"]
        and all(s is None or (isinstance(s, str) and _SHA.fullmatch(s)) for s in sums)
    )


class SweepStore:
    """The work folder of one sweep at ``out`` (see the module docs)."""

    def __init__(self, out: Path) -> None:
        self.out = Path(out)
        self.work = self.out.parent / f".{self.out.name}.sweep-partial"
        self.chunks = self.work / "chunks"
        self.lock = OwnerLock(self.work / ".lock", str(self.work))
        self.marker: dict | None = None

    # -- checks before anything is written ------------------------------------------------
    def claim(self, digest: str) -> None:
        """Take the lock of an existing work folder (a dead owner's is taken over).

        Raises:
            ConfigError: a live sweep owns the work folder (named by its pid).
        """
        if self.work.is_dir():
            doc, _ = load_marker(self.work)
            self.lock.acquire(same_sweep=doc is not None and doc.get("hash") == digest)

    def check(self, digest: str, source: str, template: dict, seed_free: bool) -> dict | None:
        """Refuse an output or work folder holding another sweep; return a reusable marker.

        (A folder smc_mm did not write is refused by :class:`~smc_mm.output_dir.OutputFolder`.)

        Returns:
            The work folder's marker when it is valid and of this sweep, else None.

        Raises:
            ConfigError: ``out`` or the work folder holds a different sweep.
        """
        final, _ = load_marker(self.out) if self.out.is_dir() else (None, "")
        if final is not None and final.get("hash") != digest:
            raise ConfigError(
                f"--out {self.out} holds a different sweep (spec hash "
                f"{str(final.get('hash', '?'))[:12]}, {source} has {digest[:12]}); "
                "choose another --out"
            )
        work, why = load_marker(self.work) if self.work.is_dir() else (None, "missing")
        if work is not None and not why and work.get("hash") != digest:
            raise ConfigError(
                f"{source} changed since the interrupted sweep in {self.work} began (spec hash "
                f"{str(work.get('hash', '?'))[:12]} there, {digest[:12]} now); restore the file, "
                f"or delete {self.work} to start over"
            )
        return work if work is not None and not why and fits(work, template, seed_free) else None

    def complete(self, template: dict, seed_free: bool) -> dict | None:
        """The marker of this very sweep, finished at ``out``, else None."""
        doc, why = load_marker(self.out) if self.out.is_dir() else (None, "missing")
        return doc if doc is not None and not why and fits(doc, template, seed_free) else None

    def lacking(self) -> list[str]:
        """Files a finished ``out`` should hold but does not (its summary lists them)."""
        try:
            summary = json.loads((self.out / "summary.json").read_text(encoding="utf-8"))
        except (OSError, ValueError):
            summary = None
        if not isinstance(summary, dict):
            return [n for n in OUTPUTS if n == "summary.json" or not (self.out / n).is_file()]
        files = summary.get("files") if isinstance(summary.get("files"), list) else []
        kept = summary.get("kept") if isinstance(summary.get("kept"), list) else []
        names = [*OUTPUTS, *files, *(k.get("result_file") for k in kept if isinstance(k, dict))]
        return [
            n for n in dict.fromkeys(names) if isinstance(n, str) and not (self.out / n).is_file()
        ]

    # -- the work folder ----------------------------------------------------------------
    def open(
        self, marker: dict, notes: list[str], reuse: dict | None = None, adopt: dict | None = None
    ) -> None:
        """Create (or reopen) the work folder under its lock; discard what cannot be verified.

        Args:
            marker: The marker of this run (its ``sums`` all None).
            notes: Gets one line per thing discarded.
            reuse: The folder's own valid marker of this sweep (from :meth:`check`), if any.
            adopt: Without ``reuse``, the marker of a finished ``out`` to rebuild from: its
                marker and chunks are copied in.
        """
        self.chunks.mkdir(parents=True, exist_ok=True)
        self.lock.acquire(same_sweep=True)
        for stale in self.chunks.glob(".*.tmp*"):
            with contextlib.suppress(OSError):
                stale.unlink()
        mine = reuse
        if mine is None:
            _, why = load_marker(self.work)
            present = sorted(self.chunks.glob("chunk_*.json"))
            for path in present:
                path.unlink()
            if present:
                notes.append(
                    f"discarded {len(present)} chunk file(s) in {self.work}: its marker "
                    f"{MARKER} is {why or 'not of this sweep'}, so they cannot be verified"
                )
            mine = marker
            if adopt is not None:
                for c in range(adopt["chunks"]):
                    src = self.out / "chunks" / self.chunk_path(c).name
                    if src.is_file():
                        shutil.copyfile(src, self.chunk_path(c))
                mine = adopt
        self.marker = seal(mine)
        write_text_atomic(self.work / MARKER, strict_json.dumps(self.marker, indent=2) + "\n")

    def close(self) -> None:
        """Release the lock."""
        self.lock.release()

    def chunk_path(self, chunk: int) -> Path:
        """File of chunk ``chunk``."""
        return self.chunks / f"chunk_{chunk:06d}.json"

    def write_chunk(self, chunk: int, records: list[dict]) -> None:
        """Write one chunk's records atomically, then its SHA-256 into the marker."""
        data = (strict_json.dumps({"chunk": chunk, "records": records}) + "\n").encode()
        assert self.marker is not None
        sums = list(self.marker["sums"])
        sums[chunk] = hashlib.sha256(data).hexdigest()
        marker = seal(self.marker | {"sums": sums})
        with signals_deferred():  # a SIGINT does not part a chunk from its checksum
            write_text_atomic(self.chunk_path(chunk), data.decode("utf-8"))
            write_text_atomic(self.work / MARKER, strict_json.dumps(marker, indent=2) + "\n")
            self.marker = marker

    def problem(self, chunk: int, cases, rules: RecordRules) -> str | None:
        """Why chunk ``chunk``'s file cannot be trusted (None when it can; "missing")."""
        return self._read(chunk, cases, rules)[0]

    def _read(self, chunk: int, cases, rules: RecordRules) -> tuple[str | None, dict | None]:
        """(why the chunk cannot be trusted or None, its decoded document when it can)."""
        try:
            data = self.chunk_path(chunk).read_bytes()
        except FileNotFoundError:
            return "missing", None
        except OSError as exc:
            return f"unreadable ({exc.strerror})", None
        try:
            doc = strict_json.decode_numbers(json.loads(data))  # null -> NaN, "inf" -> inf
        except ValueError:
            return "not JSON", None
        why = chunk_problem(doc, chunk, cases, rules)
        if why is not None:
            return why, None
        want = self.marker["sums"][chunk] if self.marker is not None else None
        if want is None:
            return "not in the marker (the sweep stopped while writing it)", None
        if hashlib.sha256(data).hexdigest() != want:
            return "changed since it was written (its SHA-256 is not the marker's)", None
        return None, doc

    def missing(self, sizes: list[int], cases_of: Callable, rules: RecordRules, notes) -> list:
        """Chunks to (re-)run: absent or untrusted ones (the latter removed, with a note).

        Files in ``chunks/`` that are no chunk of this sweep get a note and are left alone.
        """
        names = {self.chunk_path(c).name for c in range(len(sizes))}
        for path in sorted(self.chunks.iterdir()):
            if path.name not in names and not path.name.startswith("."):
                notes.append(
                    f"ignored {path}: not a chunk of this sweep (chunks 0 .. {len(sizes) - 1})"
                )
        out = []
        for c in range(len(sizes)):
            why = self.problem(c, cases_of(c), rules)
            if why is None:
                continue
            out.append(c)
            if why != "missing":
                notes.append(f"re-running chunk {c}: {self.chunk_path(c)}: {why}")
                with contextlib.suppress(OSError):
                    self.chunk_path(c).unlink()
        return out

    def records(self, sizes: list[int], cases_of: Callable, rules: RecordRules) -> list[dict]:
        """Every record, in case order, each chunk verified again.

        Raises:
            ResultFileError: a chunk is missing or changed while the sweep ran.
        """
        out = []
        for c in range(len(sizes)):
            why, doc = self._read(c, cases_of(c), rules)  # the bytes verified are those used
            if why is not None:
                raise ResultFileError(
                    f"chunk {c} of {self.work} ({why}); run the same command again to re-run it"
                )
            out += doc["records"]
        return out

    def copy_into(self, folder: Path, n_chunks: int) -> None:
        """Hard-link (or copy) the marker and the sweep's chunks into ``folder`` (the output)."""
        (folder / "chunks").mkdir(exist_ok=True)
        for src in [self.work / MARKER, *(self.chunk_path(c) for c in range(n_chunks))]:
            dst = folder / src.relative_to(self.work)
            try:
                os.link(src, dst)
            except OSError:
                shutil.copy2(src, dst)

    def remove(self) -> None:
        """Delete the work folder (once its output is in place)."""
        shutil.rmtree(self.work, ignore_errors=True)
        self.close()
