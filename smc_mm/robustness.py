r"""Robustness inputs: matched disturbance torques and measurement noise, seeded, sampled up front.

**Disturbance** (matched: it enters where the actuators do).  Per coordinate :math:`i`,

.. math:: d_i(t) = c_i + A_i \sin(2\pi f t + \varphi) + \sigma_i\, n_i(t),

added to the actuators' output after the torque-speed clip (an external force is not limited
by the motors): :math:`\dot v = \mathrm{ABA}(q, v, \mathrm{clip}(\tau, \bar\tau(v)) + d)`.
:math:`n_i` is band-limited Gaussian noise of unit variance: white noise through a first-order
low-pass of cutoff :math:`f_c` on the control grid,

.. math:: n_0 = w_0, \quad n_{k} = \alpha n_{k-1} + \sqrt{1 - \alpha^2}\, w_k, \quad
          \alpha = e^{-2\pi f_c T_c}, \quad w_k \sim \mathcal N(0, 1) \text{ independent},

stationary from the first sample: :math:`\mathrm{Var}\, n_k = 1` and
:math:`\mathrm{Cov}(n_j, n_{j+m}) = \alpha^m` for every k, j (each draw is used once).
:math:`d` is sampled at the control instants and held over each period, like the command.

**Measurement noise.**  The controller sees :math:`\tilde q_k = q_k \oplus \delta q_k` (on the
manifold: ``pin.integrate``, so a planar or continuous joint stays valid) and
:math:`\tilde v_k = v_k + \delta v_k`, with white Gaussian :math:`\delta q, \delta v` per control
sample (:math:`\delta v` on Pinocchio's velocity: the planar base's in its body frame).  The
plant and the recorded state are the true ones.

Per-coordinate values are a number (every coordinate) or a mapping by coordinate name
(coordinates not named get 0).  Every draw comes from ``numpy.random.default_rng(seed)``, so a
spec and a time grid give the same samples on every machine.  Plain numpy.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from .errors import ConfigError

__all__ = ["Disturbance", "MeasurementNoise", "per_coordinate_values"]

PerCoordinate = float | Mapping[str, float]


def _check_values(what: str, value, *, nonnegative: bool):
    """A validated number or a dict of numbers (by coordinate name)."""
    items = value.items() if isinstance(value, Mapping) else [(None, value)]
    for name, x in items:
        label = what if name is None else f"{what}[{name!r}]"
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
            raise ConfigError(f"{label} must be a finite number, got {x!r}")
        if nonnegative and x < 0:
            raise ConfigError(f"{label} must be >= 0, got {x!r}")
    if isinstance(value, Mapping):
        return {str(k): float(x) for k, x in value.items()}
    return float(value)


def per_coordinate_values(value: PerCoordinate, names: Sequence[str], what: str) -> np.ndarray:
    """Broadcast a number, or a mapping by coordinate name, to one float per coordinate.

    Raises:
        ConfigError: a name that is not a coordinate (the message lists them).
    """
    if not isinstance(value, Mapping):
        return np.full(len(names), float(value))
    unknown = sorted(set(value) - set(names))
    if unknown:
        raise ConfigError(
            f"{what} names unknown coordinate(s) {unknown}; coordinates: {', '.join(names)}"
        )
    return np.array([float(value.get(n, 0.0)) for n in names])


def _check_seed(seed) -> int:
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError(f"seed must be an integer >= 0, got {seed!r}")
    return seed


@dataclass(frozen=True)
class Disturbance:
    """A matched disturbance torque d(t) (see the module docs), per coordinate.

    Attributes:
        constant: Offset c [N m or N].
        amplitude: Sinusoid amplitude A [N m or N].
        frequency: Sinusoid frequency f [Hz], >= 0.
        phase: Sinusoid phase [rad].
        noise_std: Standard deviation sigma of the band-limited noise [N m or N], >= 0.
        bandwidth: Cutoff f_c of the noise's first-order low-pass [Hz], > 0.
        seed: Seed of the noise draws, an integer >= 0.
    """

    constant: PerCoordinate = 0.0
    amplitude: PerCoordinate = 0.0
    frequency: float = 1.0
    phase: float = 0.0
    noise_std: PerCoordinate = 0.0
    bandwidth: float = 10.0
    seed: int = 0

    def __post_init__(self) -> None:
        for name, nonneg in (("constant", False), ("amplitude", False), ("noise_std", True)):
            checked = _check_values(f"disturbance {name}", getattr(self, name), nonnegative=nonneg)
            object.__setattr__(self, name, checked)
        for name in ("frequency", "phase", "bandwidth"):
            _check_values(f"disturbance {name}", getattr(self, name), nonnegative=True)
        if not self.bandwidth > 0:
            raise ConfigError(f"disturbance bandwidth must be > 0 Hz, got {self.bandwidth!r}")
        _check_seed(self.seed)

    def __hash__(self) -> int:  # the per-coordinate fields may be dicts
        return hash(repr(self))

    def check_names(self, names: Sequence[str]) -> None:
        """ConfigError if a per-coordinate table names something that is not a coordinate."""
        for name in ("constant", "amplitude", "noise_std"):
            per_coordinate_values(getattr(self, name), names, f"disturbance {name}")

    def sample(self, t: np.ndarray, names: Sequence[str]) -> np.ndarray:
        """The disturbance at the control instants t (n,) [s]: an (n, len(names)) array [N m, N]."""
        t = np.asarray(t, dtype=float)
        n, nv = len(t), len(names)
        c = per_coordinate_values(self.constant, names, "disturbance constant")
        amp = per_coordinate_values(self.amplitude, names, "disturbance amplitude")
        std = per_coordinate_values(self.noise_std, names, "disturbance noise_std")
        d = np.broadcast_to(c, (n, nv)).copy()
        if np.any(amp != 0.0):
            d += np.sin(2.0 * math.pi * self.frequency * t + self.phase)[:, None] * amp
        if np.any(std != 0.0):
            dt = float(t[1] - t[0]) if n > 1 else 1.0
            d += self.unit_noise(n, nv, dt) * std
        return d

    def unit_noise(self, n: int, nv: int, dt: float) -> np.ndarray:
        """The unit-variance band-limited noise n_k, shape (n, nv), on a grid of step dt [s]."""
        rng = np.random.default_rng(self.seed)
        w = rng.standard_normal((n, nv))
        alpha = math.exp(-2.0 * math.pi * self.bandwidth * dt)
        beta = math.sqrt(1.0 - alpha * alpha)
        out = np.empty((n, nv))
        for j in range(nv):
            col = w[:, j].tolist()
            y = col[0]
            res = [y]
            for wk in col[1:]:
                y = alpha * y + beta * wk
                res.append(y)
            out[:, j] = res
        return out

    def describe(self) -> dict:
        """Plain data (for result metadata)."""
        return {
            "constant": self.constant,
            "amplitude": self.amplitude,
            "frequency": self.frequency,
            "phase": self.phase,
            "noise_std": self.noise_std,
            "bandwidth": self.bandwidth,
            "seed": self.seed,
        }


@dataclass(frozen=True)
class MeasurementNoise:
    """White Gaussian noise on the state the controller reads (see the module docs).

    Attributes:
        q_std: Standard deviation of the configuration noise, per tracked coordinate, in the
            tangent space [m or rad], >= 0.
        v_std: Standard deviation of the velocity noise, per velocity entry [m/s or rad/s], >= 0.
        seed: Seed of the draws, an integer >= 0.
    """

    q_std: PerCoordinate = 0.0
    v_std: PerCoordinate = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("q_std", "v_std"):
            checked = _check_values(f"noise {name}", getattr(self, name), nonnegative=True)
            object.__setattr__(self, name, checked)
        _check_seed(self.seed)

    def __hash__(self) -> int:
        return hash(repr(self))

    def check_names(self, names: Sequence[str]) -> None:
        """ConfigError if a per-coordinate table names something that is not a coordinate."""
        for name in ("q_std", "v_std"):
            per_coordinate_values(getattr(self, name), names, f"noise {name}")

    def sample(self, n: int, names: Sequence[str]) -> tuple[np.ndarray | None, np.ndarray | None]:
        """(dq, dv), each (n, len(names)) or ``None`` where its standard deviation is zero.

        Both streams are always drawn (q first), so setting one deviation to zero leaves the
        other's samples unchanged.
        """
        qs = per_coordinate_values(self.q_std, names, "noise q_std")
        vs = per_coordinate_values(self.v_std, names, "noise v_std")
        rng = np.random.default_rng(self.seed)
        dq = rng.standard_normal((n, len(names))) * qs
        dv = rng.standard_normal((n, len(names))) * vs
        return (dq if np.any(qs) else None), (dv if np.any(vs) else None)

    def describe(self) -> dict:
        """Plain data (for result metadata)."""
        return {"q_std": self.q_std, "v_std": self.v_std, "seed": self.seed}
