r"""C4 quintic interpolating spline through timed points, at rest at both ends.

On each interval :math:`[t_i, t_{i+1}]` of length :math:`h_i`, with :math:`u = (t - t_i)/h_i`,

.. math:: p(t) = \sum_{j=0}^{5} c_{ij} u^j,
   \qquad \frac{d^k p}{dt^k} = h_i^{-k} \sum_{j \ge k} \frac{j!}{(j-k)!} c_{ij} u^{j-k}.

The :math:`6N` coefficients of :math:`N` intervals solve one linear system: the spline passes
through every point (:math:`2N` equations), its derivatives of orders 1 to 4 are continuous at
the :math:`N-1` inner knots (:math:`4N-4`), and its velocity and acceleration are zero at the
first and the last point (4).  So the spline is C4 inside, C2 everywhere once it is held
constant before the first and after the last time (where it rests), and it is a plain quintic
"rest to rest" polynomial for two points.
"""

from __future__ import annotations

from math import factorial

import numpy as np

from ..errors import ConfigError
from .sample import as_times, increasing_times

__all__ = ["QuinticSpline"]


def _row(k: int, u: float, h: float) -> np.ndarray:
    """Coefficients of d^k p / dt^k at u for the 6 unknowns of one interval."""
    out = np.zeros(6)
    for j in range(k, 6):
        out[j] = factorial(j) / factorial(j - k) * u ** (j - k) / h**k
    return out


class QuinticSpline:
    """Quintic spline through ``values`` at ``times`` (see the module docstring).

    Args:
        times: Knot times [s], (K,), strictly increasing, K >= 2.
        values: Points, (K, d).

    Raises:
        ConfigError: fewer than two knots, times not strictly increasing or non-finite,
            values of the wrong shape or non-finite.

    """

    def __init__(self, times, values) -> None:
        t = increasing_times("times", times)
        y = np.asarray(values, dtype=float)
        if y.ndim != 2 or y.shape[0] != t.size:
            raise ConfigError(f"need one point per time: {t.size} times, points of shape {y.shape}")
        if t.size < 2:
            raise ConfigError(f"a spline needs at least 2 points, got {t.size}")
        if not np.all(np.isfinite(y)):
            raise ConfigError("spline points must be finite")
        n = t.size - 1
        h = np.diff(t)
        A = np.zeros((6 * n, 6 * n))
        B = np.zeros((6 * n, y.shape[1]))
        row = 0
        for i in range(n):
            A[row, 6 * i : 6 * i + 6] = _row(0, 0.0, h[i])
            B[row] = y[i]
            A[row + 1, 6 * i : 6 * i + 6] = _row(0, 1.0, h[i])
            B[row + 1] = y[i + 1]
            row += 2
        for m in range(1, n):
            for k in range(1, 5):
                A[row, 6 * (m - 1) : 6 * m] = _row(k, 1.0, h[m - 1])
                A[row, 6 * m : 6 * m + 6] = -_row(k, 0.0, h[m])
                row += 1
        for k in (1, 2):
            A[row, 0:6] = _row(k, 0.0, h[0])
            A[row + 1, 6 * (n - 1) :] = _row(k, 1.0, h[-1])
            row += 2
        self.times = t
        self.steps = h
        self.coefficients = np.linalg.solve(A, B).reshape(n, 6, y.shape[1])

    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Value, rate and acceleration, (N, d) each, at times t [s] (held outside the knots)."""
        t = as_times(t)
        n = self.steps.size
        i = np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, n - 1)
        h = self.steps[i][:, None]
        u = np.clip((t - self.times[i]) / self.steps[i], 0.0, 1.0)[:, None]
        c = self.coefficients[i]  # (N, 6, d)
        p = c[:, 5]
        v = 5.0 * c[:, 5]
        a = 20.0 * c[:, 5]
        for j in (4, 3, 2, 1, 0):
            p = p * u + c[:, j]
        for j in (4, 3, 2, 1):
            v = v * u + j * c[:, j]
        for j in (4, 3, 2):
            a = a * u + j * (j - 1) * c[:, j]
        inside = ((t >= self.times[0]) & (t <= self.times[-1]))[:, None]
        return p, np.where(inside, v / h, 0.0), np.where(inside, a / (h * h), 0.0)
