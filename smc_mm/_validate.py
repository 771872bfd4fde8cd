"""Argument checks shared by the public entry points (plain Python and numpy).

Every check returns the value in its canonical form (a float, an int, a float array) or raises
one of the package's own errors: :class:`~smc_mm.errors.ArgumentTypeError` (also a
``TypeError``) when the argument has the wrong type, :class:`~smc_mm.errors.ConfigError` (also a
``ValueError``) when it has the right type and a bad value.  Messages name the argument, the
value received and what would be valid.  ``bool`` is never accepted as a number (Python counts
it as an ``int``; a gain of ``True`` is a mistake, not 1).
"""

from __future__ import annotations

import math
import numbers
import os
from pathlib import Path

import numpy as np

from .errors import ArgumentTypeError, ConfigError

__all__ = [
    "check_bool",
    "check_instance",
    "check_int",
    "check_number",
    "check_path",
    "check_real",
    "check_str",
    "check_vector",
    "describe_value",
    "is_number",
    "shorten",
]


def shorten(names, limit: int = 20) -> str:
    """Comma-separated names, the first ``limit`` then ``"… (N more)"`` (for long valid lists)."""
    names = list(names)
    shown = ", ".join(names[:limit])
    return shown if len(names) <= limit else f"{shown}, … ({len(names) - limit} more)"


def describe_value(x) -> str:
    """Short text of a value for a message: its repr (cut at 60 characters) and its type."""
    text = repr(x)
    if len(text) > 60:
        text = text[:57] + "..."
    return f"{text} ({type(x).__name__})"


def is_number(x) -> bool:
    """True for a real number that is not a bool (Python ints, floats, numpy scalars)."""
    return isinstance(x, numbers.Real) and not isinstance(x, (bool, np.bool_))


def check_number(
    name: str,
    x,
    *,
    unit: str = "",
    allow_inf: bool = False,
    minimum: float | None = None,
    exclusive: bool = False,
) -> float:
    """``x`` as a float: a real number (not a bool, not a string), finite unless ``allow_inf``.

    Args:
        name: The argument's name for the message.
        x: The value.
        unit: Unit shown in the message (e.g. ``"s"``).
        allow_inf: Accept +-inf (never NaN).
        minimum: Lower bound, inclusive unless ``exclusive``.
        exclusive: ``x`` must be strictly greater than ``minimum``.

    Raises:
        ArgumentTypeError: not a real number.
        ConfigError: NaN, infinite (unless allowed) or below the bound.
    """
    u = f" [{unit}]" if unit else ""
    if not is_number(x):
        raise ArgumentTypeError(f"{name} must be a number{u}, got {describe_value(x)}")
    v = float(x)
    if math.isnan(v) or (math.isinf(v) and not allow_inf):
        valid = "a number (not NaN)" if allow_inf else "a finite number"
        raise ConfigError(f"{name} must be {valid}{u}, got {x!r}")
    if minimum is not None and (v <= minimum if exclusive else v < minimum):
        raise ConfigError(f"{name} must be {'>' if exclusive else '>='} {minimum:g}{u}, got {x!r}")
    return v


def check_real(name: str, x, *, unit: str = "") -> float:
    """``x`` as a float when it is a real number (not a bool, not a string); any value.

    For callers that check the value themselves with their own message.

    Raises:
        ArgumentTypeError: not a real number.
    """
    if not is_number(x):
        u = f" [{unit}]" if unit else ""
        raise ArgumentTypeError(f"{name} must be a number{u}, got {describe_value(x)}")
    return float(x)


def check_int(name: str, x, *, minimum: int | None = None) -> int:
    """``x`` as an int (not a bool, not a float), at least ``minimum``.

    Raises:
        ArgumentTypeError: not an integer.
        ConfigError: below ``minimum``.
    """
    if not isinstance(x, numbers.Integral) or isinstance(x, (bool, np.bool_)):
        bound = f" >= {minimum}" if minimum is not None else ""
        raise ArgumentTypeError(f"{name} must be an integer{bound}, got {describe_value(x)}")
    if minimum is not None and x < minimum:
        raise ConfigError(f"{name} must be an integer >= {minimum}, got {x!r}")
    return int(x)


def check_bool(name: str, x) -> bool:
    """``x`` as a bool (``True``/``False`` only, not 0, 1 or a string).

    Raises:
        ArgumentTypeError: not a bool.
    """
    if not isinstance(x, (bool, np.bool_)):
        raise ArgumentTypeError(f"{name} must be True or False, got {describe_value(x)}")
    return bool(x)


def check_str(name: str, x, choices=None) -> str:
    """``x`` as a str, one of ``choices`` when given.

    Raises:
        ArgumentTypeError: not a string.
        ConfigError: not one of ``choices`` (the message lists them).
    """
    if not isinstance(x, str):
        valid = f" (one of {', '.join(choices)})" if choices else ""
        raise ArgumentTypeError(f"{name} must be a string{valid}, got {describe_value(x)}")
    if choices is not None and x not in choices:
        raise ConfigError(f"unknown {name} {x!r}; valid: {', '.join(choices)}")
    return x


def check_path(name: str, x) -> Path:
    """``x`` as a :class:`~pathlib.Path` (from a str or an ``os.PathLike``; not empty).

    Raises:
        ArgumentTypeError: neither a str nor a path.
        ConfigError: the empty string.
    """
    if not isinstance(x, (str, os.PathLike)):
        raise ArgumentTypeError(
            f"{name} must be a file path (str or Path), got {describe_value(x)}"
        )
    if isinstance(x, str) and not x.strip():
        raise ConfigError(f"{name} must be a file path, got an empty string")
    try:
        return Path(x)
    except TypeError:  # an os.PathLike whose __fspath__ returns bytes
        raise ArgumentTypeError(f"{name} must be a file path, got {describe_value(x)}") from None


def check_instance(name: str, x, cls, what: str | None = None):
    """``x`` itself when it is an instance of ``cls`` (a type or a tuple of types).

    Raises:
        ArgumentTypeError: it is not (the message names the expected type and what came).
    """
    if not isinstance(x, cls):
        if what is None:
            kinds = cls if isinstance(cls, tuple) else (cls,)
            what = "a " + " or ".join(k.__name__ for k in kinds)
        raise ArgumentTypeError(f"{name} must be {what}, got {describe_value(x)}")
    return x


def check_vector(name: str, x, n: int | None = None, *, finite: bool = True, what: str = ""):
    """``x`` as a new 1-D float array of length ``n`` (any length when ``n`` is None).

    Args:
        name: The argument's name for the message.
        x: A sequence or array of real numbers (no strings, no bools).
        n: Required length.
        finite: Reject NaN and inf entries.
        what: What the entries are (e.g. ``"nq"``), shown with the required length.

    Raises:
        ArgumentTypeError: not a sequence of real numbers.
        ConfigError: wrong shape, or a non-finite entry (the message gives its index).
    """
    size = f"{n} numbers" if n is not None else "numbers"
    if what:
        size += f" ({what})"
    if x is None or isinstance(x, (str, bytes, dict)) or is_number(x):
        raise ArgumentTypeError(f"{name} must be a vector of {size}, got {describe_value(x)}")
    if isinstance(x, (list, tuple)):
        bad = [v for v in x if not is_number(v) and not isinstance(v, (list, tuple))][:1]
        if bad:
            raise ArgumentTypeError(
                f"{name} must be a vector of {size}, got an entry {describe_value(bad[0])}"
            )
    try:
        arr = np.asarray(x)
    except (TypeError, ValueError):  # ragged nesting
        raise ConfigError(f"{name} must be a vector of {size}, got {describe_value(x)}") from None
    if arr.dtype.kind not in "iuf":
        if arr.dtype.kind == "O":
            bad = [v for v in arr.ravel() if not is_number(v)][:1]
            if bad:
                raise ArgumentTypeError(
                    f"{name} must be a vector of {size}, got an entry {describe_value(bad[0])}"
                )
            arr = arr.astype(float)
        else:
            raise ArgumentTypeError(
                f"{name} must be a vector of {size}, got {describe_value(x)} of dtype {arr.dtype}"
            )
    if arr.ndim != 1 or (n is not None and arr.shape[0] != n):
        raise ConfigError(f"{name} must be a vector of {size}, got shape {arr.shape}")
    arr = np.array(arr, dtype=float)
    if finite and not np.all(np.isfinite(arr)):
        i = int(np.argmax(~np.isfinite(arr)))
        raise ConfigError(f"{name} must be finite, got {float(arr[i])!r} at index {i}")
    return arr
