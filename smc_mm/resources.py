"""Package data: the URDFs and scenario files that ship inside the installed package.

They are found through :mod:`importlib.resources`, so a non-editable ``pip install .``
finds them as well as a source checkout does.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

__all__ = ["packaged_reference", "packaged_scenario", "packaged_urdf", "resolve_packaged"]

_PACKAGE = "smc_mm"


def _data_path(*parts: str) -> Path:
    root = resources.files(_PACKAGE)
    return Path(str(root.joinpath("/".join(parts)) if parts else root))


def packaged_urdf(name: str = "mm2link.urdf") -> Path:
    """Path of a URDF shipped with smc_mm (default: the paper's robot)."""
    return _data_path("urdf", name)


def packaged_scenario(name: str = "paper.toml") -> Path:
    """Path of a scenario TOML shipped with smc_mm (default: the paper's scenario)."""
    return _data_path("scenarios", name)


def packaged_reference(path: str | Path) -> str:
    """``"package://smc_mm/<rel>"`` for a file inside the installed package, else the absolute path.

    Result files store this, so a result made from a packaged URDF rebuilds its robot on
    another machine or from another install.
    """
    path = Path(path).resolve()
    root = _data_path().resolve()
    try:
        rel = path.relative_to(root)
    except ValueError:
        return str(path)
    return "package://smc_mm/" + rel.as_posix()


def resolve_packaged(spec: str, base_dir: Path | None = None) -> Path:
    """Resolve a file reference used in scenarios.

    ``"package://smc_mm/urdf/mm2link.urdf"`` (or the short ``"smc_mm:mm2link.urdf"``)
    points into the installed package; anything else is a path, relative to ``base_dir``
    (the directory of the scenario file) when it is not absolute.
    """
    prefix = "package://smc_mm/"
    if spec.startswith(prefix):
        return _data_path(*spec[len(prefix) :].split("/"))
    if spec.startswith("smc_mm:"):
        return packaged_urdf(spec[len("smc_mm:") :])
    path = Path(spec).expanduser()
    if not path.is_absolute() and base_dir is not None:
        path = base_dir / path
    return path
