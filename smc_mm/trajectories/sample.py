"""The sampled form of every path: position, velocity and acceleration over time."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .._validate import is_number
from ..errors import ArgumentTypeError, ConfigError

__all__ = ["PathSample", "as_times", "finite_number", "finite_vector", "increasing_times"]


class PathSample(NamedTuple):
    r"""A path sampled at N times: :math:`p(t_k)`, :math:`\dot p(t_k)`, :math:`\ddot p(t_k)`.

    All three arrays have the leading time axis N and the same shape ``(N, d)``.  Units follow
    the coordinates: [m], [m/s], [m/s^2] for positions, [rad], [rad/s], [rad/s^2] for angles.

    Attributes:
        p: Position, shape (N, d).
        v: First time derivative, shape (N, d).
        a: Second time derivative, shape (N, d).

    """

    p: np.ndarray
    v: np.ndarray
    a: np.ndarray


def as_times(t) -> np.ndarray:
    """Convert times [s] to a finite 1-D float array (a scalar becomes one sample).

    Raises:
        ConfigError: ``t`` is not numeric, has more than one dimension or non-finite entries.

    """
    try:
        arr = np.asarray(t, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(f"times must be numbers [s], got {t!r}") from None
    if arr.ndim > 1:
        raise ConfigError(f"times must be a scalar or a 1-D array, got shape {arr.shape}")
    arr = arr.reshape(-1)
    if not np.all(np.isfinite(arr)):
        raise ConfigError("times must be finite, got NaN or inf")
    return arr


def finite_number(name: str, value, unit: str) -> float:
    """``value`` as a finite float, else an error naming ``name``, the value and the unit.

    Raises:
        ArgumentTypeError: not a real number (a string, a bool, None).
        ConfigError: NaN or infinite.
    """
    if not is_number(value):
        raise ArgumentTypeError(f"{name} must be a number [{unit}], got {value!r}")
    x = float(value)
    if not math.isfinite(x):
        raise ConfigError(f"{name} must be finite [{unit}], got {value!r}")
    return x


def finite_vector(name: str, value, n: int, unit: str, what: str) -> tuple[float, ...]:
    """``value`` as ``n`` finite floats, else ConfigError (``what``: e.g. ``"(x, y, z)"``)."""
    try:
        vals = tuple(value)
    except TypeError:
        vals = (value,)
    if len(vals) != n:
        raise ConfigError(f"{name} must be {what} [{unit}], got {value!r}")
    return tuple(finite_number(name, x, unit) for x in vals)


def increasing_times(name: str, t, strict: bool = True) -> np.ndarray:
    """Finite 1-D times [s], increasing (strictly, or never decreasing when not ``strict``).

    Raises:
        ConfigError: non-finite or not increasing (names the first bad pair).

    """
    arr = as_times(t)
    steps = np.diff(arr)
    bad = np.flatnonzero(steps <= 0.0 if strict else steps < 0.0)
    if bad.size:
        k = int(bad[0])
        how = "strictly increasing" if strict else "non-decreasing"
        raise ConfigError(
            f"{name} must be {how} [s]; {name}[{k}] = {arr[k]:g} is followed by "
            f"{name}[{k + 1}] = {arr[k + 1]:g}"
        )
    return arr
