"""Broadcasting and validation of per-coordinate gains (shared by every law's gains dataclass)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import ClassVar

import numpy as np

from .._validate import check_str, describe_value, is_number
from ..errors import ArgumentTypeError, ConfigError
from .switching import switching_code

__all__ = [
    "BOUNDARY",
    "LAMBDA",
    "SWITCHING_GAIN",
    "LawGains",
    "check_gain",
    "check_switching",
    "per_coordinate",
]

#: :attr:`LawGains.LIMITS` entries most laws share: the surface slope lambda (> 0), the
#: switching gain k (>= 0) and the boundary layer Phi (> 0).
LAMBDA = ("lambda", False)
SWITCHING_GAIN = ("k", True)
BOUNDARY = ("boundary (Phi)", False)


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


def check_switching(name) -> float:
    """Validate a switching function's name; its float code (:func:`.switching.switching_code`).

    Raises:
        ArgumentTypeError: not a string.
        ConfigError: an unknown name (the message lists the valid ones).
    """
    check_str("switching", name)
    return switching_code(name)


class LawGains:
    """Base of a law's frozen gains dataclass: one table of limits checks every gain.

    A subclass lists its numeric gains in :attr:`LIMITS`, field -> (name in messages, whether
    0 is allowed); each is validated by :func:`check_gain` in ``__post_init__`` (a number or a
    tuple of numbers, finite, > 0 or >= 0), a ``switching`` field by :func:`check_switching`,
    then :meth:`check` runs the law's own conditions (an exponent's interval, an ordering).
    :meth:`rows` gives the same gains broadcast per coordinate for :meth:`Law.params
    <smc_mm.laws.base.Law.params>`, under the same limits.
    """

    LIMITS: ClassVar[Mapping[str, tuple[str, bool]]] = {}

    def __post_init__(self) -> None:
        for attr, (label, zero) in self.LIMITS.items():
            object.__setattr__(self, attr, check_gain(label, getattr(self, attr), allow_zero=zero))
        if hasattr(self, "switching"):
            check_switching(self.switching)
        self.check()

    def check(self) -> None:
        """The law's own conditions on its gains, after the limits (default: none).

        Raises:
            ConfigError: a condition fails (the message names the values).
        """

    def rows(self, nv: int, *attrs: str) -> list[np.ndarray]:
        """The gains ``attrs`` as (nv,) arrays, broadcast and checked by :func:`per_coordinate`.

        Raises:
            ConfigError: a gain of the wrong length for ``nv`` coordinates.
        """
        out = []
        for attr in attrs:
            label, zero = self.LIMITS[attr]
            value = getattr(self, attr)
            out.append(per_coordinate(value, nv, label, positive=True, allow_zero=zero))
        return out

    def switching_rows(self, nv: int) -> list[np.ndarray]:
        r"""Rows :math:`1/\Phi` and the switching code (each (nv,)) of a law with a boundary."""
        (boundary,) = self.rows(nv, "boundary")
        return [1.0 / boundary, np.full(nv, check_switching(self.switching))]
