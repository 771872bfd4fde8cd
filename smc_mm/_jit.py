"""The one place smc_mm imports numba: compiled kernels of the law engine.

``njit`` compiles with the IEEE semantics of the Python code it replaces (no ``fastmath``, so no
reassociation and no fused multiply-add), numpy's error model (a division by zero gives inf or
NaN as numpy would, never an exception in the loop) and an on-disk cache.  Intel SVML is turned
off before numba is imported: with it, LLVM would vectorise ``math.atan``/``math.tanh`` over the
lanes of a batch with other roundings in the vector body than in the scalar remainder, and a
case's last bits would depend on its place in the batch.  Without it every lane calls the same
libm function, so a lane's numbers do not depend on N.
"""

from __future__ import annotations

import os

os.environ.setdefault("NUMBA_DISABLE_INTEL_SVML", "1")

import numba  # noqa: E402

__all__ = ["njit"]


def njit(func=None, **options):
    """``numba.njit`` with smc_mm's options (see module docs); usable bare or with options."""
    opts = {"cache": True, "fastmath": False, "error_model": "numpy", "nogil": True, **options}
    if func is None:
        return lambda f: numba.njit(**opts)(f)
    return numba.njit(**opts)(func)
