"""Small dense linear algebra for the compiled kernels (no LAPACK call per lane).

:func:`cholesky_solve` serves the implicit passive step (:mod:`smc_mm.robot.passive`) and the
rolling plant's reduced solve (:mod:`smc_mm.engine.rolling_kernels`): one copy of the
arithmetic, so both keep the same bits on every machine (a fixed order of operations, no
blocking or threading as a LAPACK build might choose).
"""

from __future__ import annotations

import math

from ._jit import njit

__all__ = ["cholesky_solve"]


@njit
def cholesky_solve(K, n, y, x):  # pragma: no cover - compiled
    r"""Solve K x = y for a symmetric positive-definite K (its leading n x n block), by Cholesky.

    :math:`K = LL^T` in place (L in the lower triangle, the upper one untouched), then
    :math:`Lz = y` (z overwrites y) and :math:`L^T x = z`.  ``x`` may be a different length
    from n; only its first n entries are written.
    """
    for j in range(n):
        s = K[j, j]
        for m in range(j):
            s -= K[j, m] * K[j, m]
        d = math.sqrt(s)
        K[j, j] = d
        for i in range(j + 1, n):
            s = K[i, j]
            for m in range(j):
                s -= K[i, m] * K[j, m]
            K[i, j] = s / d
    for i in range(n):
        s = y[i]
        for m in range(i):
            s -= K[i, m] * y[m]
        y[i] = s / K[i, i]
    for i in range(n - 1, -1, -1):
        s = y[i]
        for m in range(i + 1, n):
            s -= K[m, i] * x[m]
        x[i] = s / K[i, i]
