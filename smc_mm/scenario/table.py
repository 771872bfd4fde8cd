"""Strict reading of TOML tables: keys are consumed one by one, leftovers are errors.

Every section reader of a scenario works on a :class:`Table`; its messages name the file and
the key's dotted path (``simulation.duration must be a number, got '10'``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from ..errors import ConfigError

__all__ = ["Table", "checked", "jsonable"]

_KIND_NAMES = {
    float: "a number",
    int: "an integer",
    str: "a string",
    bool: "true or false",
    dict: "a table",
    list: "a list",
}


def jsonable(x):
    """Plain JSON-friendly copy of parsed TOML (tables to dicts, arrays to lists)."""
    if isinstance(x, Mapping):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    return x


class Table:
    """A TOML table whose keys are consumed one by one; leftovers are errors."""

    def __init__(self, data: Any, path: str, source: str) -> None:
        if not isinstance(data, Mapping):
            raise ConfigError(f"{source}: {path or 'top level'} must be a table, got {data!r}")
        self.data = dict(data)
        self.path = path
        self.source = source
        self.seen: set[str] = set()

    def key(self, name: str) -> str:
        """Dotted path of a key of this table."""
        return f"{self.path}.{name}" if self.path else name

    def get(self, name: str, kind, default=dataclasses.MISSING):
        """The value of a key, checked against ``kind`` (a type or a tuple of types)."""
        self.seen.add(name)
        if name not in self.data:
            if default is dataclasses.MISSING:
                raise ConfigError(f"{self.source}: missing key {self.key(name)!r}")
            return default
        value = self.data[name]
        if kind is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        wrong_type = kind is not None and not isinstance(value, kind)
        bool_for_number = isinstance(value, bool) and kind in (float, int)  # bool is an int
        if wrong_type or bool_for_number:
            kinds = kind if isinstance(kind, tuple) else (kind,)
            want = " or ".join(
                _KIND_NAMES.get(k, k.__name__) for k in kinds if not (k is int and float in kinds)
            )
            raise ConfigError(f"{self.source}: {self.key(name)} must be {want}, got {value!r}")
        return value

    def floats(self, name: str, n: int | None = None, default=dataclasses.MISSING):
        """A number or a list of numbers (of length ``n`` when given)."""
        value = self.get(name, (list, float, int), default)
        if value is default and default is not dataclasses.MISSING:
            return value
        seq = value if isinstance(value, list) else [value]
        if not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in seq) or (
            n is not None and len(seq) != n
        ):
            want = f"a list of {n} numbers" if n else "a number or a list of numbers"
            raise ConfigError(f"{self.source}: {self.key(name)} must be {want}, got {value!r}")
        floats = tuple(float(x) for x in seq)
        return floats if isinstance(value, list) else floats[0]

    def sub(self, name: str, required: bool = False) -> Table:
        """A sub-table (empty when absent and not required)."""
        self.seen.add(name)
        if name not in self.data:
            if required:
                raise ConfigError(f"{self.source}: missing table [{self.key(name)}]")
            return Table({}, self.key(name), self.source)
        return Table(self.data[name], self.key(name), self.source)

    def finish(self) -> None:
        """Raise on the first key no reader asked for."""
        unknown = sorted(set(self.data) - self.seen)
        if unknown:
            valid = ", ".join(sorted(self.seen)) or "(none)"
            raise ConfigError(
                f"{self.source}: unknown key {self.key(unknown[0])!r}; valid keys here: {valid}"
            )


def checked(source: str, where: str, build):
    """Call ``build()``; a ConfigError it raises is prefixed with the file and the table."""
    try:
        return build()
    except ConfigError as exc:
        if str(exc).startswith(f"{source}: "):  # a Table error: already names file and key
            raise
        raise ConfigError(f"{source}: [{where}] {exc}") from None
