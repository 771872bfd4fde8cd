"""An output never overwrites an input: the check every command runs before writing.

A command's output is a file (``replay --html FILE``, ``init --out FILE``), replaced by an
atomic rename, or a folder (``--out DIR`` of ``run``, ``paper``, ``sweep``, ``payload``),
replaced whole.  Either would destroy an input that is the same file, and a folder would also
destroy any input inside it.  "The same" is decided on what the paths resolve to: symbolic
links and ``..`` through ``os.path.realpath``, hard links through ``os.stat``'s
``(st_dev, st_ino)``.  The error is one line naming the output and the input.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path

from .errors import ConfigError

__all__ = ["refuse_output_onto_inputs", "same_file", "scenario_inputs"]


def same_file(a: str | os.PathLike, b: str | os.PathLike) -> bool:
    """True when ``a`` and ``b`` name one file: the same inode, or the same resolved path."""
    try:
        sa, sb = os.stat(a), os.stat(b)
    except (OSError, ValueError):
        return os.path.realpath(a) == os.path.realpath(b)
    return (sa.st_dev, sa.st_ino) == (sb.st_dev, sb.st_ino)


def _inside(path: str | os.PathLike, folder: str | os.PathLike) -> bool:
    real, top = Path(os.path.realpath(path)), Path(os.path.realpath(folder))
    return real != top and real.is_relative_to(top)


def refuse_output_onto_inputs(
    out: str | os.PathLike,
    what: str,
    inputs: Iterable[tuple[str, str | os.PathLike | None]],
    folder: bool,
) -> None:
    """Refuse an output ``out`` that is, or (a folder) holds, one of ``inputs``.

    Args:
        out: The output path as given.
        what: The option that names it, for the message (``"--out"``, ``"--html"``).
        inputs: ``(what it is, path)`` per input file (``None`` paths are skipped), e.g.
            ``("scenario file", "s.toml")``.
        folder: True when ``out`` is a folder replaced whole.

    Raises:
        ConfigError: ``out`` is an input, or a folder holding one.
    """
    if str(out).strip() == "":  # no path: the command's own check says so
        return
    for label, path in inputs:
        if path is None or str(path) == "":
            continue
        if same_file(out, path):
            raise ConfigError(
                f"{what} {out} is the {label} {path}, an input of this command; an output "
                f"never replaces an input: choose another {'folder' if folder else 'file'}"
            )
        if folder and _inside(path, out):
            raise ConfigError(
                f"{what} {out} holds the {label} {path}, an input of this command, which "
                "replacing the folder would delete; choose another folder"
            )


def scenario_inputs(scenario) -> list[tuple[str, Path | None]]:
    """The input files of a loaded scenario: the scenario file (if from a file) and its URDF."""
    source = getattr(scenario, "source", None)
    files = [("scenario file", Path(source) if source and Path(source).is_file() else None)]
    for name in ("urdf", "base_urdf"):
        path = getattr(scenario, name, None)
        files.append(("URDF", path if isinstance(path, Path) else None))
    return files
