"""Where the files a URDF names are: ``package://`` URIs, ``file://`` URIs and relative paths.

A ``package://PKG/rest`` URI is resolved against the first of these roots that holds
``rest``:

1. every entry of ``ROS_PACKAGE_PATH`` (``entry/PKG``, or ``entry`` itself when it is named PKG);
2. every prefix in ``AMENT_PREFIX_PATH`` and ``CMAKE_PREFIX_PATH`` (``prefix/share/PKG``);
3. the ``cmeel.prefix`` of every ``sys.path`` entry and ``sys.prefix`` (``.../share/PKG``): this
   is where the PyPI wheels of Pinocchio's ecosystem install, so the URDFs and meshes of the
   ``example-robot-data`` wheel are found with no set-up
   (``package://example-robot-data/robots/ur_description/meshes/ur5/visual/base.dae``);
4. the share directory that the ``example_robot_data`` Python module reports, when it exists;
5. the URDF's own ancestors named PKG (a description package used straight from its checkout).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterator
from pathlib import Path
from urllib.parse import unquote, urlparse

from ..errors import ViewerError

__all__ = ["package_roots", "resolve_resource"]


def _env_dirs(name: str) -> list[Path]:
    return [Path(p) for p in os.environ.get(name, "").split(os.pathsep) if p]


def _example_robot_data_share() -> list[Path]:
    try:  # older wheels ship a Python module that knows its model directory
        from example_robot_data.path import EXAMPLE_ROBOT_DATA_MODEL_DIR  # type: ignore
    except Exception:
        return []
    return [Path(EXAMPLE_ROBOT_DATA_MODEL_DIR).parent.parent]


def package_roots(package: str, urdf_path: Path | None = None) -> Iterator[Path]:
    """Candidate directories for the ROS package ``package``, in search order (may not exist)."""
    for entry in _env_dirs("ROS_PACKAGE_PATH"):
        yield entry if entry.name == package else entry / package
    for prefix in _env_dirs("AMENT_PREFIX_PATH") + _env_dirs("CMAKE_PREFIX_PATH"):
        yield prefix / "share" / package
    for entry in [*sys.path, sys.prefix]:
        if entry:
            yield Path(entry) / "cmeel.prefix" / "share" / package
    yield Path(sys.prefix) / "share" / package
    for share in _example_robot_data_share():
        yield share / package
    if urdf_path is not None:
        for parent in Path(urdf_path).resolve().parents:
            if parent.name == package:
                yield parent


def resolve_resource(filename: str, urdf_path: Path | None = None) -> Path:
    """The local file that a URDF ``filename`` attribute names.

    Args:
        filename: ``package://PKG/rest``, ``file:///abs/path``, an absolute path, or a path
            relative to the URDF's directory.
        urdf_path: The URDF that names the file (for relative paths and the ancestor rule).

    Raises:
        ViewerError: the file does not exist (the message lists where it was looked for).
    """
    if filename.startswith("package://"):
        package, _, rest = filename[len("package://") :].partition("/")
        tried = []
        for root in package_roots(package, urdf_path):
            candidate = root / rest
            if candidate.is_file():
                return candidate
            if root not in tried:
                tried.append(root)
        shown = ", ".join(str(p) for p in tried if p.parent.is_dir()) or "no existing root"
        raise ViewerError(
            f"cannot resolve {filename!r}: package {package!r} with {rest!r} not found "
            f"(searched {shown}; set ROS_PACKAGE_PATH to the directory holding {package})"
        )
    if filename.startswith("file://"):
        path = Path(unquote(urlparse(filename).path))
    else:
        path = Path(filename).expanduser()
        if not path.is_absolute() and urdf_path is not None:
            path = Path(urdf_path).parent / path
    if not path.is_file():
        raise ViewerError(f"mesh file not found: {path} (from {filename!r})")
    return path
