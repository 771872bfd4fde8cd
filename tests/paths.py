"""Closed-form test paths shared by the test modules (not a test module itself)."""

from __future__ import annotations

import numpy as np

from smc_mm.trajectories import PathSample


class TurningBase:
    """Test-local base path: x = 0.2 t + 0.05 t^2, y = 0.1 sin 2t, yaw = 0.3 sin t (closed form)."""

    def evaluate(self, t) -> PathSample:
        t = np.asarray(t, dtype=float)
        p = np.column_stack([0.2 * t + 0.05 * t**2, 0.1 * np.sin(2 * t), 0.3 * np.sin(t)])
        v = np.column_stack([0.2 + 0.1 * t, 0.2 * np.cos(2 * t), 0.3 * np.cos(t)])
        a = np.column_stack([np.full_like(t, 0.1), -0.4 * np.sin(2 * t), -0.3 * np.sin(t)])
        return PathSample(p, v, a)
