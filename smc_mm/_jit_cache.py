"""Numba's on-disk cache of smc_mm's kernels, invalidated by any change to any kernel file.

Numba validates a cached kernel by its own source file only (a content hash of that file).
A kernel compiles the kernels it calls and the module constants it reads INTO itself, so a
change to a callee's file (``rigid_body.py`` under ``compiled_dynamics.py``), or to a constant
imported from another file, left the caller's cache entry valid and stale: the old code ran.

The locators here replace that stamp, for functions of a package that uses
:func:`smc_mm._jit.njit`, with a digest of every kernel file of that package (each ``.py`` file
that imports from ``_jit``, plus ``_jit.py`` and this file): a change to any of them recompiles
every kernel of the package once; a change elsewhere (the CLI, the plots) recompiles nothing.
The cache stays where numba would put it (``NUMBA_CACHE_DIR`` if set, else the ``__pycache__``
beside the file, else the user-wide cache).  Functions of other packages are left to numba's
own locators.
"""

from __future__ import annotations

import functools
import hashlib
import os
from pathlib import Path

from numba.core import caching

__all__ = ["install", "kernel_digest"]

_ROOTS: set[str] = set()
_MARKERS = (b"_jit import", b"from smc_mm._jit import")


@functools.cache
def kernel_digest(root: str) -> bytes:
    """SHA-256 over the kernel files of the package at ``root`` (paths and contents, sorted)."""
    h = hashlib.sha256()
    for path in sorted(Path(root).rglob("*.py")):
        data = path.read_bytes()
        if path.name in ("_jit.py", "_jit_cache.py") or any(m in data for m in _MARKERS):
            h.update(path.relative_to(root).as_posix().encode())
            h.update(len(data).to_bytes(8, "little"))
            h.update(data)
    return h.digest()


def _root_of(py_file: str) -> str | None:
    path = os.path.realpath(py_file)
    for root in _ROOTS:
        if path.startswith(root + os.sep):
            return root
    return None


class _PackageStamp:
    """Mixin: the source stamp is the own file's hash plus the package's kernel digest."""

    @classmethod
    def from_function(cls, py_func, py_file):
        if _root_of(py_file) is None:
            return None
        return super().from_function(py_func, py_file)

    def get_source_stamp(self):
        return (super().get_source_stamp(), kernel_digest(_root_of(self._py_file)))


class PackageUserDirLocator(_PackageStamp, caching.UserProvidedCacheLocator):
    """``NUMBA_CACHE_DIR``, with the package stamp."""


class PackageInTreeLocator(_PackageStamp, caching.InTreeCacheLocator):
    """``__pycache__`` beside the source file, with the package stamp."""


class PackageUserWideLocator(_PackageStamp, caching.UserWideCacheLocator):
    """The user-wide cache directory, with the package stamp."""


_LOCATORS = (PackageUserDirLocator, PackageInTreeLocator, PackageUserWideLocator)


def install(module_file: str) -> None:
    """Put the package stamp on kernels of the top-level package holding ``module_file``.

    Idempotent.  A numba without the locator list (an internal of ``numba.core.caching``)
    keeps its own per-file stamps.
    """
    top = Path(os.path.realpath(module_file)).parent
    while (top.parent / "__init__.py").exists():
        top = top.parent
    _ROOTS.add(str(top))
    impl = getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl", None)
    classes = getattr(impl, "_locator_classes", None)
    if isinstance(classes, list) and classes[: len(_LOCATORS)] != list(_LOCATORS):
        classes[:0] = [c for c in _LOCATORS if c not in classes]
