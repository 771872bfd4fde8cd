"""Broadcasting and validation of per-coordinate gains (shared by every law's gains dataclass)."""

from __future__ import annotations

import numpy as np

from .._validate import describe_value, is_number
from ..errors import ArgumentTypeError, ConfigError


def _check_numeric(name: str, value) -> None:
    """Refuse bools, strings and other non-numbers, alone or inside a sequence."""
    entries = value if isinstance(value, (list, tuple, np.ndarray)) else [value]
    flat = np.asarray(entries, dtype=object).ravel() if len(entries) else []
    bad = [x for x in flat if not is_number(x)][:1]
    if bad or (isinstance(value, np.ndarray) and value.dtype.kind == "b"):
        shown = describe_value(bad[0] if bad else value)
        raise ArgumentTypeError(f"{name} must be a number or a list of numbers, got {shown}")


def per_coordinate(value, n: int, name: str, *, positive: bool, allow_zero: bool = False):
    """Broadcast a scalar or length-n sequence to a float array and validate its sign.

    Raises:
        ConfigError: wrong length, non-finite, or out of range (the message names the value).
    """
    _check_numeric(name, value)
    arr = np.array(value, dtype=float, ndmin=1)
    if arr.size == 1:
        arr = np.full(n, float(arr[0]))
    if arr.shape != (n,):
        raise ConfigError(f"{name} must be a number or a list of {n} numbers, got {value!r}")
    if not np.all(np.isfinite(arr)):
        raise ConfigError(f"{name} must be finite, got {value!r}")
    if positive:
        bad = arr < 0 if allow_zero else arr <= 0
        if np.any(bad):
            rel = ">= 0" if allow_zero else "> 0"
            raise ConfigError(f"{name} must be {rel}, got {value!r}")
    return arr


def check_gain(name: str, value, *, allow_zero: bool):
    """Validate a gain given as a number or a sequence; return a float or a tuple of floats.

    Raises:
        ArgumentTypeError: a bool, a string or another non-number (a gain of ``True`` is a
            mistake, not 1).
        ConfigError: a non-finite or out-of-range entry (the message names the value).
    """
    _check_numeric(name, value)
    try:
        arr = np.atleast_1d(np.asarray(value, dtype=float))
    except (TypeError, ValueError):
        raise ConfigError(f"{name} must be a number or a list of numbers, got {value!r}") from None
    if arr.ndim != 1 or arr.size == 0:
        raise ConfigError(f"{name} must be a number or a list of numbers, got {value!r}")
    if not np.all(np.isfinite(arr)):
        raise ConfigError(f"{name} must be finite, got {value!r}")
    if np.any(arr < 0) or (not allow_zero and np.any(arr == 0)):
        raise ConfigError(f"{name} must be {'>= 0' if allow_zero else '> 0'}, got {value!r}")
    return tuple(arr.tolist()) if np.ndim(value) else float(arr[0])
