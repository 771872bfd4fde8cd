"""Strict reading of TOML tables: keys are consumed one by one, leftovers are errors.

Every section reader of a scenario works on a :class:`Table`; its messages name the file and
the key's dotted path (``simulation.duration must be a number, got '10'``).

Numbers are finite: :meth:`Table.get` and :meth:`Table.floats` refuse NaN and +-inf (TOML
spells them ``nan`` and ``inf``) in the value and anywhere inside a list or table value, naming
the key, unless the reader passes ``allow_inf=True`` for a key where infinity means something
(NaN is never valid).  Nesting is bounded: :func:`check_toml_depth` scans the text before
``tomllib`` parses it (``tomllib`` recurses once per level and a file nested 1000 deep would end
in a ``RecursionError``) and :func:`check_depth` bounds a parsed or hand-made table.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

from ..errors import ConfigError, ScenarioFileError

__all__ = ["MAX_DEPTH", "Table", "check_depth", "check_toml_depth", "checked", "jsonable"]

MAX_DEPTH = 32
"""Deepest nesting of tables and arrays a scenario may have (a scenario needs 4)."""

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


def check_toml_depth(text: str, source: str, limit: int = MAX_DEPTH) -> None:
    """Refuse TOML text whose arrays and inline tables nest deeper than ``limit``.

    A linear scan that skips strings (basic, literal, multi-line) and comments, so brackets
    inside them do not count.  Table headers (``[a]``, ``[[a]]``) count 1 or 2 and close at once.

    Raises:
        ScenarioFileError: the nesting is too deep (names the file and the line).
    """
    depth, line, i, n = 0, 1, 0, len(text)
    while i < n:
        c = text[i]
        if c == "\n":
            line += 1
        elif c == "#":
            j = text.find("\n", i)
            i = n if j < 0 else j
            continue
        elif c in "\"'":
            quote = c * 3 if text.startswith(c * 3, i) else c
            j = i + len(quote)
            while j < n and not text.startswith(quote, j):
                if c == '"' and text[j] == "\\":
                    j += 1
                elif text[j] == "\n":
                    if len(quote) == 1:
                        break  # unterminated single-line string: let tomllib report it
                    line += 1
                j += 1
            i = j + len(quote)
            continue
        elif c in "[{":
            depth += 1
            if depth > limit:
                raise ScenarioFileError(
                    f"{source}: line {line}: arrays and tables nest deeper than {limit} levels; "
                    f"a scenario needs at most 4"
                )
        elif c in "]}":
            depth = max(0, depth - 1)
        i += 1


def check_depth(data: Any, source: str, limit: int = MAX_DEPTH) -> None:
    """Refuse parsed data (tables and lists) nested deeper than ``limit`` levels (no recursion).

    Raises:
        ConfigError: too deep (names the file and the dotted path where the limit is passed).
    """
    stack = [(data, "", 0)]
    while stack:
        x, path, depth = stack.pop()
        if depth > limit:
            raise ConfigError(
                f"{source}: {path or 'top level'} nests tables and lists deeper than {limit} levels"
            )
        if isinstance(x, Mapping):
            stack.extend((v, f"{path}.{k}" if path else str(k), depth + 1) for k, v in x.items())
        elif isinstance(x, (list, tuple)):
            stack.extend((v, f"{path}[{j}]", depth + 1) for j, v in enumerate(x))


def _non_finite(value: Any, path: str, allow_inf: bool) -> tuple[str, float] | None:
    """The dotted path and value of the first NaN (or inf, unless allowed) inside ``value``."""
    stack = [(value, path)]
    while stack:
        x, where = stack.pop()
        if isinstance(x, float):
            if math.isnan(x) or (math.isinf(x) and not allow_inf):
                return where, x
        elif isinstance(x, Mapping):
            stack.extend((v, f"{where}.{k}") for k, v in reversed(list(x.items())))
        elif isinstance(x, (list, tuple)):
            stack.extend((v, f"{where}[{j}]") for j, v in reversed(list(enumerate(x))))
    return None


class Table:
    """A TOML table whose keys are consumed one by one; leftovers are errors.

    Attributes:
        data: The table's entries.
        path: Its dotted path in the file (``""`` for the top level).
        source: The file name for messages.
        present: False for the empty stand-in :meth:`sub` returns for an absent table.
    """

    def __init__(self, data: Any, path: str, source: str, present: bool = True) -> None:
        if not isinstance(data, Mapping):
            raise ConfigError(f"{source}: {path or 'top level'} must be a table, got {data!r}")
        self.data = dict(data)
        self.path = path
        self.source = source
        self.present = present
        self.seen: set[str] = set()

    def key(self, name: str) -> str:
        """Dotted path of a key of this table."""
        return f"{self.path}.{name}" if self.path else name

    def get(self, name: str, kind, default=dataclasses.MISSING, *, allow_inf: bool = False):
        """The value of a key, checked against ``kind`` (a type or a tuple of types).

        A NaN or infinite number in the value (or inside a list or table value) is an error
        naming its key, unless ``allow_inf`` (NaN is always an error).
        """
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
        bad = _non_finite(value, self.key(name), allow_inf)
        if bad is not None:
            where, x = bad
            valid = "a number, not NaN" if allow_inf else "a finite number"
            raise ConfigError(f"{self.source}: {where} must be {valid}, got {_toml_float(x)}")
        return value

    def floats(
        self, name: str, n: int | None = None, default=dataclasses.MISSING, *, allow_inf=False
    ):
        """A number or a list of numbers (of length ``n`` when given), finite unless allowed."""
        value = self.get(name, (list, float, int), default, allow_inf=allow_inf)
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
            return Table({}, self.key(name), self.source, present=False)
        return Table(self.data[name], self.key(name), self.source)

    def finish(self) -> None:
        """Raise on the first key no reader asked for."""
        unknown = sorted(set(self.data) - self.seen)
        if unknown:
            valid = ", ".join(sorted(self.seen)) or "(none)"
            raise ConfigError(
                f"{self.source}: unknown key {self.key(unknown[0])!r}; valid keys here: {valid}"
            )


def _toml_float(x: float) -> str:
    """A float as TOML writes it (``nan``, ``inf``, ``-inf``)."""
    return "nan" if math.isnan(x) else ("inf" if x > 0 else "-inf") if math.isinf(x) else repr(x)


def checked(source: str, where: str, build):
    """Call ``build()``; a ConfigError it raises is prefixed with the file and the table."""
    try:
        return build()
    except ConfigError as exc:
        if str(exc).startswith(f"{source}: "):  # a Table error: already names file and key
            raise
        raise ConfigError(f"{source}: [{where}] {exc}") from None
