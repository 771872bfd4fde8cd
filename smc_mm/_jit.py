"""The one place smc_mm imports numba: compiled kernels of the law engine.

``njit`` compiles with the IEEE semantics of the Python code it replaces (no ``fastmath``, so no
reassociation and no fused multiply-add), numpy's error model (a division by zero gives inf or
NaN as numpy would, never an exception in the loop) and an on-disk cache.  Intel SVML is turned
off before numba is imported: with it, LLVM would vectorise ``math.atan``/``math.tanh`` over the
lanes of a batch with other roundings in the vector body than in the scalar remainder, and a
case's last bits would depend on its place in the batch.  Without it every lane calls the same
libm function, so a lane's numbers do not depend on N.

numba itself is imported on the first call of a kernel, not when smc_mm is imported: a process
that never simulates (``smc-mm --help``, a refused scenario) does not pay its import time
(reading a result file does: its end-effector positions are checked against the compiled
frame kinematics, :mod:`smc_mm.robot.batch_kinematics`).  Until then a kernel is a
:class:`LazyKernel`; its first call compiles it (or loads it from the cache), first resolving
the kernels it calls through its module's globals, and puts the numba dispatcher in place of
itself in its module; :func:`compiled` gives the dispatcher, for a loop that calls a kernel many
times.

The on-disk cache is checked against every kernel file of the package, not only the kernel's own
file (:mod:`smc_mm._jit_cache`): a kernel compiles its callees and the constants it reads into
itself, so numba's per-file check alone kept a stale kernel after a callee's file changed.
"""

from __future__ import annotations

import functools
import os

os.environ.setdefault("NUMBA_DISABLE_INTEL_SVML", "1")

__all__ = ["LazyKernel", "compiled", "njit"]

_OPTIONS = {"cache": True, "fastmath": False, "error_model": "numpy", "nogil": True}


class LazyKernel:
    """A function to be compiled by ``numba.njit`` on its first call (see module docs).

    Attributes:
        py_func: The Python function.
    """

    def __init__(self, func, options) -> None:
        functools.update_wrapper(self, func)
        self.py_func = func
        self._options = options
        self._dispatcher = None

    def compiled(self):
        """The numba dispatcher (compiled, or loaded from the cache, on the first call)."""
        if self._dispatcher is None:
            import numba

            _stamp_package(self.py_func.__code__.co_filename)
            g = self.py_func.__globals__
            for name in self.py_func.__code__.co_names:  # the kernels this one calls, first
                value = g.get(name)
                if isinstance(value, LazyKernel) and value is not self:
                    g[name] = value.compiled()
            opts = dict(self._options)
            signature = opts.pop("signature", None)  # a callable: numba's types exist only now
            if signature is not None:
                opts["signature_or_function"] = signature()
            self._dispatcher = numba.njit(**opts)(self.py_func)
            if g.get(self.py_func.__name__) is self:
                g[self.py_func.__name__] = self._dispatcher
        return self._dispatcher

    def __call__(self, *args, **kwargs):
        return self.compiled()(*args, **kwargs)


def _stamp_package(module_file: str) -> None:
    """Cache entries of this kernel's package checked against all its kernel files (_jit_cache)."""
    try:
        from . import _jit_cache
    except (ImportError, AttributeError):  # a numba whose cache internals differ: per-file stamps
        return
    _jit_cache.install(module_file)


def compiled(kernel):
    """The numba dispatcher of a kernel (itself if it already is one)."""
    return kernel.compiled() if isinstance(kernel, LazyKernel) else kernel


def njit(func=None, **options):
    """``numba.njit`` with smc_mm's options (see module docs); usable bare or with options.

    ``signature``, if given, is a function returning numba's signature, called on the first
    compilation (so numba is still imported only then).
    """
    opts = {**_OPTIONS, **options}
    if func is None:
        return lambda f: LazyKernel(f, opts)
    return LazyKernel(func, opts)
