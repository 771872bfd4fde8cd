"""Transactional output folders: an output folder is replaced whole, or not at all.

The promise, for a folder ``OUT`` written through :class:`OutputFolder`:

* The whole output is built in a temporary sibling ``.OUT.smc-mm-tmp-<pid>-<tag>``; every file
  and folder in it is flushed to disk (``fsync``) before it is moved into place, so ``OUT`` is
  never seen half written.
* A folder already at ``OUT`` is replaced in one step when smc_mm wrote it (it carries the
  marker file :data:`MARKER`) or when it is empty: on Linux by an atomic exchange of the two
  names (``renameat2(RENAME_EXCHANGE)``), elsewhere by renaming it aside to
  ``.OUT.smc-mm-old-<pid>-<tag>``, the new one into place, and undoing the first rename if
  the second fails.  The old folder is deleted afterwards.  Old and new files never mix.
* A folder smc_mm did not write (non-empty, no marker) is never deleted, emptied or changed:
  :class:`~smc_mm.errors.OutputFolderError` before anything is written.
* Any failure before the new folder is in place (an exception, ``ENOSPC``, ``EACCES``, SIGINT,
  SIGTERM, SIGHUP) leaves an earlier ``OUT`` byte for byte as it was and removes the temporary
  sibling; the renames run with those signals held back (:func:`smc_mm.signals.signals_deferred`).
  Errors name ``OUT`` (the path the caller gave), never the temporary folder.
* SIGKILL (or a power loss) can leave a temporary sibling, and, between the two renames of the
  fallback, ``OUT`` renamed aside.  The next :class:`OutputFolder` for ``OUT`` recognises them by
  name: siblings whose process is gone are deleted, and an ``OUT`` renamed aside is put back
  first when ``OUT`` is missing; siblings of a process still running are left alone and listed
  in :attr:`OutputFolder.notes`.

Usage::

    folder = OutputFolder("results/paper", command="paper")
    folder.prepare()              # optional: refuse early (before a long computation)
    with folder as tmp:           # tmp: the temporary sibling, write everything in it
        (tmp / "metrics.json").write_text("{}")
    # here results/paper is the new folder (or, after an exception, the old one)
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import errno
import fcntl
import json
import os
import re
import secrets
import shutil
import time
from collections.abc import Iterator
from pathlib import Path

from . import strict_json
from .atomic import fsync_directory, fsync_file, retarget_error, write_text_atomic
from .errors import ConfigError, OutputFolderError
from .signals import signals_deferred

__all__ = ["MARKER", "MARKER_FORMAT", "OutputFolder", "is_output_folder", "marker_problem"]

MARKER = ".smc_mm-output.json"
"""Name of the marker file that every folder written by :class:`OutputFolder` carries."""

MARKER_FORMAT = "smc_mm-output"
_MARKER_VERSION = 1
_IN_USE: set[str] = set()  # temporary folders this process is writing now (never stale)
_SIBLING = re.compile(r"^\.(?P<name>.+)\.smc-mm-(?P<kind>tmp|old)-(?P<pid>\d+)-(?P<tag>[0-9a-f]+)$")


def is_output_folder(path: str | Path) -> bool:
    """Whether ``path`` is a folder carrying a valid smc_mm marker file."""
    return marker_problem(path) is None


def marker_problem(path: str | Path) -> str | None:
    """What is wrong with the marker file of folder ``path``: ``None`` when it is valid.

    ``"missing"`` when there is none, else how it is damaged (unreadable, not JSON, not an
    smc_mm marker), so that a damaged marker is never reported as a missing one.
    """
    marker = Path(path) / MARKER
    try:
        text = marker.read_bytes()
    except FileNotFoundError:
        return "missing"
    except OSError as exc:
        return f"unreadable ({exc.strerror})"
    try:
        doc = json.loads(text.decode("utf-8"))
    except (UnicodeDecodeError, ValueError):
        return "corrupted (not JSON)"
    if not (isinstance(doc, dict) and doc.get("format") == MARKER_FORMAT):
        return f"corrupted (not a {MARKER_FORMAT!r} marker)"
    return None


def _process_alive(pid: int) -> bool:
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process: alive
        return True
    return True


def _sibling_name(name: str, kind: str) -> str:
    return f".{name}.smc-mm-{kind}-{os.getpid()}-{secrets.token_hex(4)}"


def _exchange(a: Path, b: Path) -> bool:
    """Swap the names ``a`` and ``b`` atomically; ``False`` where the system cannot."""
    fn = _renameat2()
    if fn is None:
        return False
    at_fdcwd, rename_exchange = -100, 2
    if fn(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP):  # kernel or fs lacks it
        return False
    raise OSError(err, os.strerror(err), str(b))


_RENAMEAT2: list = []


def _renameat2():
    if not _RENAMEAT2:
        fn = None
        try:
            libc = ctypes.CDLL(ctypes.util.find_library("c") or None, use_errno=True)
            fn = libc.renameat2
            fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p]
            fn.argtypes += [ctypes.c_uint]
            fn.restype = ctypes.c_int
        except (OSError, AttributeError):
            fn = None
        _RENAMEAT2.append(fn)
    return _RENAMEAT2[0]


def _fsync_tree(root: Path) -> None:
    """Fsync every file and folder under ``root`` (folders after their entries)."""
    for folder, dirs, files in os.walk(root, topdown=False):
        for name in files:
            fsync_file(Path(folder) / name)
        fsync_directory(folder)


class OutputFolder:
    """A folder written as one transaction (see the module docstring for the promise).

    Args:
        path: The output folder, as the user gave it (messages name it so).
        command: What writes it (``"run"``, ``"paper"``, ``"sweep"``); stored in the marker.
        what: How messages call the folder (the CLI passes ``"--out"``).
        info: Extra JSON-able entries for the marker file.

    Attributes:
        path: ``path`` as given.
        target: The folder actually replaced (``path`` made absolute; a symbolic link at
            ``path`` is followed, so the link keeps pointing at the new folder).
        notes: One line per stale sibling cleaned up, restored or left alone.

    Raises:
        ConfigError: ``path`` is empty or names no folder (``""``, ``/``).
    """

    def __init__(
        self,
        path: str | os.PathLike,
        command: str,
        *,
        what: str = "output folder",
        info: dict | None = None,
    ) -> None:
        text = os.fspath(path)
        if not isinstance(text, str) or text.strip() == "":
            raise ConfigError(f"{what} must name a folder, got {text!r}")
        self.path = Path(text)
        self.what = what
        self.command = command
        self.info = dict(info or {})
        absolute = Path(os.path.abspath(text))
        self.target = Path(os.path.realpath(text)) if self.path.is_symlink() else absolute
        if self.target.name in ("", ".", ".."):
            raise ConfigError(f"{what} must name a folder, got {text!r}")
        self.notes: list[str] = []
        self.temp: Path | None = None
        self._temp_text = ""
        self._aside_text = ""
        self._made_parents: list[Path] = []

    # -- checks --------------------------------------------------------------------------
    def check(self) -> None:
        """Raise unless :attr:`target` is missing, an empty folder or an smc_mm output folder.

        Raises:
            OutputFolderError: it is a file, a broken link, the current folder (or holds it),
                unreadable, or a non-empty folder without the marker file.
        """
        t, shown = self.target, f"{self.what} {self.path}"
        if self.path.is_symlink() and not t.exists():
            raise OutputFolderError(f"{shown} is a broken symbolic link")
        if not t.exists():
            return
        if not t.is_dir():
            raise OutputFolderError(f"{shown} exists and is not a folder")
        cwd = Path.cwd().resolve()
        if cwd == t.resolve() or t.resolve() in cwd.parents:
            raise OutputFolderError(
                f"{shown} is the current folder or holds it; run from elsewhere or choose "
                "another folder"
            )
        problem = marker_problem(t)
        if problem is None:
            return
        try:
            empty = next(os.scandir(t), None) is None
        except OSError as exc:
            raise OutputFolderError(f"cannot read {shown}: {exc.strerror}") from None
        if problem != "missing":
            raise OutputFolderError(
                f"{shown} has a {problem} {MARKER}: it may not be a folder smc_mm wrote; "
                "refusing to replace it: check it, then remove the folder yourself or choose "
                "a new folder name"
            )
        if not empty:
            raise OutputFolderError(
                f"{shown} is a folder smc_mm did not write (it has no {MARKER}); refusing to "
                "replace it: choose a new folder name, or empty or remove it yourself"
            )

    def recover(self) -> list[str]:
        """Clean up what a killed earlier run into :attr:`target` left; return the notes.

        A temporary or set-aside sibling whose process is gone is deleted; when :attr:`target`
        is missing, the newest set-aside sibling is renamed back first (a run was killed
        between its two renames).  Siblings of a live process are left alone.
        """
        parent, name = self.target.parent, self.target.name
        stale: list[tuple[str, Path]] = []
        try:
            entries = list(os.scandir(parent))
        except FileNotFoundError:
            return []
        for entry in entries:
            m = _SIBLING.match(entry.name)
            if not m or m["name"] != name or not entry.is_dir(follow_symlinks=False):
                continue
            pid = int(m["pid"])
            if entry.path in _IN_USE:
                continue
            if pid != os.getpid() and _process_alive(pid):
                self._note(f"left {entry.path} alone: process {pid} that made it is running")
                continue
            stale.append((m["kind"], Path(entry.path)))
        olds = sorted((p for k, p in stale if k == "old"), key=lambda p: p.stat().st_mtime)
        if olds and not os.path.lexists(self.target):
            os.rename(olds[-1], self.target)
            fsync_directory(parent)
            stale = [(k, p) for k, p in stale if p != olds[-1]]
            self._note(
                f"restored {self.path} from {olds[-1].name} (a run was killed while replacing it)"
            )
        for _, p in stale:
            shutil.rmtree(p, ignore_errors=True)
            if not p.exists():
                self._note(f"removed {p.name}, left behind by an earlier run that did not finish")
        return list(self.notes)

    def prepare(self) -> list[str]:
        """:meth:`recover` then :meth:`check`; returns the notes.  Call it early to refuse early."""
        with self._parent_lock(create=False):
            self.recover()
            self.check()
        return list(self.notes)

    # -- the transaction -------------------------------------------------------------------
    def __enter__(self) -> Path:
        self._make_parents()
        try:
            with self._parent_lock(create=True):
                self.recover()
                self.check()
                temp = self.target.parent / _sibling_name(self.target.name, "tmp")
                self._temp_text = str(temp)
                os.mkdir(temp, 0o777)
                self.temp = temp
                _IN_USE.add(str(temp))
        except BaseException as exc:
            self._remove_made_parents()
            self._reraise_retargeted(exc)
            raise
        return temp

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc is None:
            try:
                self.commit()
            except BaseException as failure:
                self.discard()
                self._reraise_retargeted(failure)
                raise
            return
        self.discard()
        self._reraise_retargeted(exc)  # else the original exception propagates

    def commit(self) -> None:
        """Write the marker, flush everything, and put the temporary folder in place.

        Raises:
            OutputFolderError: the target became a folder smc_mm did not write meanwhile.
            OSError: a write, flush or rename failed (the old folder is then in place).
        """
        temp = self._require_temp()
        marker = {
            "format": MARKER_FORMAT,
            "format_version": _MARKER_VERSION,
            "command": self.command,
            "smc_mm_version": _version(),
            "written_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
            **self.info,
        }
        write_text_atomic(temp / MARKER, strict_json.dumps(marker, indent=2) + "\n")
        _fsync_tree(temp)
        parent = self.target.parent
        with signals_deferred(), self._parent_lock(create=False):
            self.check()
            leftover = self._swap_into_place(temp, parent)
            self.temp = None
            _IN_USE.discard(str(temp))
            self._made_parents.clear()
            if leftover is not None:
                shutil.rmtree(leftover, ignore_errors=True)
                if leftover.exists():
                    self._note(
                        f"could not delete the replaced folder {leftover}; the next run "
                        "into this folder deletes it"
                    )

    def _swap_into_place(self, temp: Path, parent: Path) -> Path | None:
        """Rename ``temp`` to the target; return the folder that now holds the old output."""
        target = self.target
        if not os.path.lexists(target):
            os.rename(temp, target)
            self._durable(parent, undo=lambda: os.rename(target, temp))
            return None
        if _exchange(temp, target):
            self._durable(parent, undo=lambda: _exchange(temp, target))
            return temp
        aside = parent / _sibling_name(target.name, "old")
        self._aside_text = str(aside)
        os.rename(target, aside)
        try:
            os.rename(temp, target)
        except BaseException:
            os.rename(aside, target)
            raise

        def undo() -> None:
            os.rename(target, temp)
            os.rename(aside, target)

        self._durable(parent, undo=undo)
        return aside

    @staticmethod
    def _durable(parent: Path, undo) -> None:
        try:
            fsync_directory(parent)
        except BaseException:
            undo()
            raise

    def discard(self) -> None:
        """Delete the temporary folder (and parents this object created); idempotent."""
        with signals_deferred():
            if self.temp is not None:
                shutil.rmtree(self.temp, ignore_errors=True)
                if not self.temp.exists():
                    _IN_USE.discard(str(self.temp))
                    self.temp = None
            self._remove_made_parents()

    # -- helpers ---------------------------------------------------------------------------
    def _require_temp(self) -> Path:
        if self.temp is None:
            raise RuntimeError("OutputFolder.commit() outside its with block")
        return self.temp

    def _note(self, text: str) -> None:
        if text not in self.notes:
            self.notes.append(text)

    def _make_parents(self) -> None:
        missing = []
        p = self.target.parent
        while not os.path.lexists(p) and p != p.parent:
            missing.append(p)
            p = p.parent
        for folder in reversed(missing):
            try:
                os.mkdir(folder, 0o777)
            except FileExistsError:
                continue
            except OSError as exc:
                self._remove_made_parents()
                raise OutputFolderError(
                    f"cannot create the folder {folder} for {self.what} {self.path}: {exc.strerror}"
                ) from None
            self._made_parents.append(folder)

    def _remove_made_parents(self) -> None:
        while self._made_parents:
            with contextlib.suppress(OSError):
                os.rmdir(self._made_parents[-1])
            self._made_parents.pop()

    @contextlib.contextmanager
    def _parent_lock(self, create: bool) -> Iterator[None]:
        """An exclusive ``flock`` on the parent folder, so two smc_mm runs never interleave."""
        try:
            fd = os.open(self.target.parent, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
        except OSError:
            if create:
                raise
            yield
            return
        try:
            with contextlib.suppress(OSError):
                fcntl.flock(fd, fcntl.LOCK_EX)
            yield
        finally:
            os.close(fd)

    def _reraise_retargeted(self, exc: BaseException) -> None:
        """Re-raise ``exc`` naming :attr:`path` where it named the temporary folder or target.

        An :class:`OSError` that names no file (a library's ``write`` on a full disk) is
        re-raised naming :attr:`path`, the folder being written.
        """
        if isinstance(exc, OSError) and exc.errno is not None and exc.filename is None:
            named = type(exc)(exc.errno, exc.strerror, str(self.path))
            raise named.with_traceback(exc.__traceback__) from None
        renamed = None
        for old in (self._temp_text, self._aside_text, str(self.target)):
            again = retarget_error(renamed or exc, old, str(self.path))
            renamed = again if again is not None else renamed
        if renamed is not None:
            raise renamed.with_traceback(exc.__traceback__) from None


def _version() -> str:
    from . import __version__

    return __version__
