"""Per-coordinate numbers given by coordinate name, resolved once the robot is built.

A scenario gives a gain or an offset as one number (every coordinate), a positional list (one
per coordinate, in ``robot.coordinate_names`` order), or a table by name with an optional
``default`` for the coordinates it does not name::

    lambda = { torso_lift_joint = 20, default = 50 }
    offset = { arm_1_joint = 0.1 }          # the others: 0

The names are checked against the robot's coordinates when the scenario is prepared (an
unknown name lists the valid ones).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from .._validate import shorten
from ..errors import ConfigError
from .table import Table

__all__ = ["DEFAULT", "read_named_numbers", "resolve_by_name"]

DEFAULT = "default"
"""The key of a by-name table that applies to every coordinate it does not name."""


def read_named_numbers(tab: Table, name: str) -> dict[str, float]:
    """A table of numbers by coordinate name (``default`` included), each checked as a number."""
    raw = tab.get(name, dict)
    out = {}
    for key, x in raw.items():
        if isinstance(x, bool) or not isinstance(x, (int, float)):
            raise ConfigError(f"{tab.source}: {tab.key(name)}.{key} must be a number, got {x!r}")
        out[str(key)] = float(x)
    return out


def resolve_by_name(value, names: Sequence[str], fallback, what: str) -> float | tuple[float, ...]:
    """One number per coordinate from a number, a positional list or a table by name.

    Args:
        value: A number, a sequence (returned as a tuple, its length checked later by the
            consumer), or a mapping name -> number with an optional ``default``.
        names: The robot's coordinate names.
        fallback: The value of coordinates a mapping neither names nor covers by ``default``
            (a number, or a positional sequence of ``len(names)``).
        what: The key, for messages (``"controller.lambda"``).

    Raises:
        ConfigError: a name that is not a coordinate (the message lists them), or a positional
            fallback of the wrong length.
    """
    if not isinstance(value, Mapping):
        return tuple(float(x) for x in value) if isinstance(value, (list, tuple)) else value
    unknown = sorted(set(value) - set(names) - {DEFAULT})
    if unknown:
        raise ConfigError(
            f"{what} names unknown coordinate(s) {unknown}; coordinates: {shorten(names)}"
        )
    base = value.get(DEFAULT, fallback)
    arr = np.array(base, dtype=float, ndmin=1)
    if arr.size == 1:
        arr = np.full(len(names), float(arr[0]))
    if arr.shape != (len(names),):
        raise ConfigError(
            f"{what}: the positional value {base!r} needs {len(names)} numbers "
            f"(coordinates: {shorten(names)})"
        )
    for i, n in enumerate(names):
        if n in value:
            arr[i] = value[n]
    return tuple(arr.tolist())
