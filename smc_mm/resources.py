"""Package data: the URDFs and scenario files that ship inside the installed package.

They are found through :mod:`importlib.resources`, so a non-editable ``pip install .``
finds them as well as a source checkout does.  The URDFs live in the repository's top-level
``urdf/`` folder, which setuptools installs as the package ``smc_mm.urdf``.

Robots of the ``example-robot-data`` wheel (installed under its ``cmeel.prefix``) are referred to
as ``package://example-robot-data/robots/...``, as their own URDFs name their meshes.
"""

from __future__ import annotations

import os
import sys
from functools import lru_cache
from importlib import metadata, resources
from pathlib import Path

from .errors import UrdfError

__all__ = [
    "example_robot_data_dir",
    "packaged_reference",
    "packaged_scenario",
    "packaged_urdf",
    "resolve_packaged",
]

_PACKAGE = "smc_mm"
_ERD = "example-robot-data"
_ERD_PREFIX = f"package://{_ERD}/"


@lru_cache(maxsize=1)
def _find_erd() -> Path | None:
    rel = f"cmeel.prefix/share/{_ERD}"
    try:
        candidate = Path(str(metadata.distribution(_ERD).locate_file(rel)))
        if candidate.is_dir():
            return candidate
    except metadata.PackageNotFoundError:
        pass
    for entry in [*sys.path, sys.prefix]:  # a cmeel prefix on the path, without metadata
        candidate = Path(entry or ".") / rel
        if candidate.is_dir():
            return candidate
    return None


def example_robot_data_dir() -> Path:
    """The ``share/example-robot-data`` folder of the installed ``example-robot-data`` wheel.

    Raises:
        UrdfError: the wheel is not installed.
    """
    found = _find_erd()
    if found is None:
        raise UrdfError(f"{_ERD} is not installed (pip install {_ERD}); its robots are needed")
    return found


def _data_path(*parts: str) -> Path:
    if parts and parts[0] == "urdf":
        return _urdf_dir().joinpath(*parts[1:])
    root = resources.files(_PACKAGE)
    return Path(str(root.joinpath("/".join(parts)) if parts else root))


@lru_cache(maxsize=1)
def _urdf_dir() -> Path:
    try:
        return Path(str(resources.files(f"{_PACKAGE}.urdf")))
    except ModuleNotFoundError:
        # A source checkout whose editable install predates the top-level urdf/ folder.
        checkout = Path(__file__).resolve().parents[1] / "urdf"
        if checkout.is_dir():
            return checkout
        raise UrdfError("the packaged URDFs (smc_mm.urdf) are not installed") from None


def packaged_urdf(name: str = "mm2link.urdf") -> Path:
    """Path of a URDF shipped with smc_mm (default: the paper's robot)."""
    return _urdf_dir() / name


def packaged_scenario(name: str = "paper.toml") -> Path:
    """Path of a scenario TOML shipped with smc_mm (default: the paper's scenario)."""
    return _data_path("scenarios", name)


def packaged_reference(path: str | Path) -> str:
    """``"package://smc_mm/<rel>"`` for a file inside the installed package, else the absolute path.

    Result files store this, so a result made from a packaged URDF rebuilds its robot on
    another machine or from another install.  Answers are cached per (path, working folder):
    every result of a batch describes its robot, and resolving the package roots cost about
    0.5 ms a call.
    """
    path = os.fspath(path)
    return _reference(path, "" if os.path.isabs(path) else os.getcwd())


@lru_cache(maxsize=256)
def _reference(path: str, cwd: str) -> str:  # noqa: ARG001 (cwd: part of the cache key)
    resolved = Path(path).resolve()
    for prefix, root in _roots():
        try:
            return prefix + resolved.relative_to(root).as_posix()
        except ValueError:
            continue
    return str(resolved)


@lru_cache(maxsize=1)
def _roots() -> tuple[tuple[str, Path], ...]:
    """(prefix, resolved folder) of every package a reference can be relative to."""
    roots = [
        ("package://smc_mm/urdf/", _urdf_dir().resolve()),
        ("package://smc_mm/", _data_path().resolve()),
    ]
    erd = _find_erd()
    if erd is not None:
        roots.append((_ERD_PREFIX, erd.resolve()))
    return tuple(roots)


def resolve_packaged(spec: str, base_dir: Path | None = None) -> Path:
    """Resolve a file reference used in scenarios and result files.

    ``"package://smc_mm/urdf/mm2link.urdf"`` (or the short ``"smc_mm:mm2link.urdf"``)
    points into the installed package, ``"package://example-robot-data/robots/..."`` into the
    example-robot-data wheel; anything else is a path, relative to ``base_dir``
    (the directory of the scenario file) when it is not absolute.
    """
    prefix = "package://smc_mm/"
    if spec.startswith(prefix):
        return _data_path(*spec[len(prefix) :].split("/"))
    if spec.startswith(_ERD_PREFIX):
        return example_robot_data_dir().joinpath(*spec[len(_ERD_PREFIX) :].split("/"))
    if spec.startswith("smc_mm:"):
        return packaged_urdf(spec[len("smc_mm:") :])
    path = Path(spec).expanduser()
    if not path.is_absolute() and base_dir is not None:
        path = base_dir / path
    return path
