"""Atomic file writes: a file is either written whole or not at all.

:func:`atomic_path` yields a temporary name next to the final one; the caller writes there, and
only when that succeeds is the file flushed to disk (``fsync``) and renamed into place (one
``os.replace``, atomic on POSIX file systems), and the directory entry flushed too.  On any
failure, the temporary file is removed and the final path is left as it was.

Errors never name the temporary file: an :class:`OSError` raised while writing is re-raised
naming the final path (:func:`retarget_error`), so a user reads ``No space left on device:
out/metrics.json``, not ``.metrics.json.q1av79cb.tmp.json``.
"""

from __future__ import annotations

import contextlib
import errno
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

from .signals import signals_deferred

__all__ = ["atomic_path", "fsync_directory", "fsync_file", "retarget_error", "write_text_atomic"]


def fsync_file(path: str | Path) -> None:
    """Flush a file's data to disk (``fsync``)."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def fsync_directory(path: str | Path) -> None:
    """Flush a directory's entries to disk, so a rename into it survives a power loss.

    File systems that cannot ``fsync`` a directory (``EINVAL``, ``ENOTSUP``) are accepted.
    """
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    try:
        os.fsync(fd)
    except OSError as exc:
        if exc.errno not in _NO_DIR_FSYNC:
            raise
    finally:
        os.close(fd)


_NO_DIR_FSYNC = {errno.EINVAL, errno.ENOTSUP, errno.EBADF}


def retarget_error(exc: BaseException, old: str, new: str) -> BaseException | None:
    """A copy of ``exc`` that names ``new`` wherever it named ``old``, or ``None``.

    ``None`` means ``exc`` does not mention ``old`` (or cannot be rebuilt): raise it as it is.
    An :class:`OSError` with an ``errno`` keeps its class, errno and message and gets its
    ``filename``/``filename2`` rewritten; any other exception is rebuilt from its ``args`` with
    ``old`` replaced by ``new`` in each string argument.
    """
    if not old or old == new:
        return None
    if isinstance(exc, OSError) and exc.errno is not None:
        names = [exc.filename, exc.filename2]
        if not any(isinstance(n, str) and old in n for n in names):
            return None
        fn, fn2 = (n.replace(old, new) if isinstance(n, str) else n for n in names)
        try:
            return type(exc)(exc.errno, exc.strerror, fn, None, fn2)
        except Exception:  # pragma: no cover - an OSError subclass with its own signature
            return None
    if not any(isinstance(a, str) and old in a for a in exc.args):
        return None
    args = tuple(a.replace(old, new) if isinstance(a, str) else a for a in exc.args)
    try:
        return type(exc)(*args)
    except Exception:  # pragma: no cover - an exception class with its own signature
        return None


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; move it into place only on success.

    The temporary file lives in the same directory (``.<name>.<random>.tmp<suffix>``), so the
    final ``os.replace`` is atomic on POSIX file systems.  Before the rename the file is
    flushed to disk; after it, the directory.  On any exception the temporary file is removed,
    ``path`` is left as it was, and an :class:`OSError` naming the temporary file, or no file
    (``write`` on a full disk), is re-raised naming ``path`` instead.

    SIGINT, SIGTERM and SIGHUP are held back while the caller writes
    (:func:`smc_mm.signals.signals_deferred`) and raised when it has finished, before the
    rename, so an interrupted write leaves ``path`` as it was: a signal turned into an exception
    in the middle of a library's writer (``zipfile`` inside ``numpy.savez``, a PNG encoder) left
    that writer half-closed, and its finalizer later printed a traceback ("seek of closed file")
    after the command's one line.  A signal waits for as long as the file takes to write
    (milliseconds; a figure's rendering, under a second).
    """
    path = Path(path)
    tmp: Path | None = None
    try:
        _make_parent(path)
        fd, tmp_name = tempfile.mkstemp(
            prefix=f".{path.name}.", suffix=".tmp" + path.suffix, dir=path.parent
        )
        os.close(fd)
        tmp = Path(tmp_name)
        with signals_deferred():  # a held signal is raised at the block's end: before the rename
            yield tmp
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the usual file mode
        fsync_file(tmp)
        os.replace(tmp, path)
        tmp = None
        fsync_directory(path.parent)
    except OSError as exc:
        renamed = retarget_error(exc, str(tmp), str(path)) if tmp is not None else None
        if renamed is None and exc.errno is not None and exc.filename is None:
            # write() and flush() name no file (a full disk, an I/O error): name the file
            renamed = type(exc)(exc.errno, exc.strerror, str(path))
        if renamed is None and exc.errno is not None and exc.filename is not None:
            # mkstemp reports its own random name: name the file the caller asked for
            if str(exc.filename).startswith(str(path.parent / f".{path.name}.")):
                renamed = type(exc)(exc.errno, exc.strerror, str(path))
        if renamed is None:
            raise
        raise renamed.with_traceback(exc.__traceback__) from None
    finally:
        if tmp is not None:
            with contextlib.suppress(OSError):
                tmp.unlink()


def _make_parent(path: Path) -> None:
    """Create ``path``'s missing parent folders; a file in the way is "Not a directory".

    ``mkdir(parents=True, exist_ok=True)`` would say "File exists" about the file
    (``out.txt/my.toml`` under a file ``out.txt``); the error names that file instead.
    """
    for up in (path.parent, *path.parent.parents):
        if up.exists() or up.is_symlink():
            if not up.is_dir():
                raise NotADirectoryError(errno.ENOTDIR, os.strerror(errno.ENOTDIR), str(up))
            break
    path.parent.mkdir(parents=True, exist_ok=True)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_text_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically (UTF-8)."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
