"""Strict JSON for every file the package writes: no ``NaN`` or ``Infinity`` tokens.

Python's :mod:`json` writes ``NaN``, ``Infinity`` and ``-Infinity`` by default, which are not
JSON (RFC 8259) and which strict readers (JavaScript's ``JSON.parse``, ``jq``, most other
languages) refuse.  Every writer of the package goes through :func:`dumps`, which encodes a
non-finite float as

- ``NaN`` -> ``null`` (a value that does not exist: no divergence time, no sliding variable);
- ``+inf`` -> the string ``"inf"``, ``-inf`` -> ``"-inf"`` (an unlimited bound, a bracket
  never closed),

and then calls :func:`json.dumps` with ``allow_nan=False``, so a non-finite number that slipped
past the encoding is an error, never a token.  :func:`decode_number` turns such a value back
into a float for readers that need numbers, :func:`decode_numbers` a whole document whose
values are all numbers or strings (a sweep chunk's records).  Plain Python.
"""

from __future__ import annotations

import json
import math
from typing import Any

__all__ = ["INFINITY_STRINGS", "decode_number", "decode_numbers", "dumps", "finite"]

INFINITY_STRINGS = {"inf": math.inf, "-inf": -math.inf}
"""How :func:`dumps` writes the infinities, and what :func:`decode_number` reads back."""


def finite(obj: Any) -> Any:
    """``obj`` with every non-finite float replaced (NaN by None, +-inf by "inf" / "-inf").

    Dicts, lists and tuples are walked (numpy's float64 is a float); other values stay as
    they are, so a type JSON cannot hold still fails in :func:`json.dumps`.
    """
    if isinstance(obj, float):
        if math.isnan(obj):
            return None
        if math.isinf(obj):
            return "inf" if obj > 0 else "-inf"
        return obj
    if isinstance(obj, dict):
        return {k: finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite(v) for v in obj]
    return obj


def dumps(obj: Any, **kwargs) -> str:
    """Strict JSON text of ``obj`` (see the module docs); ``kwargs`` go to :func:`json.dumps`.

    Raises:
        ValueError: a non-finite number that :func:`finite` could not see (a custom type).
    """
    return json.dumps(finite(obj), allow_nan=False, **kwargs)


def decode_number(value: Any) -> Any:
    """A value written by :func:`dumps` as a number again: None -> NaN, "inf" -> inf.

    Other values are returned unchanged.
    """
    if value is None:
        return math.nan
    if isinstance(value, str) and value in INFINITY_STRINGS:
        return INFINITY_STRINGS[value]
    return value


def decode_numbers(obj: Any) -> Any:
    """:func:`decode_number` applied to every value of nested dicts and lists."""
    if isinstance(obj, dict):
        return {k: decode_numbers(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [decode_numbers(v) for v in obj]
    return decode_number(obj)
