"""Where example-robot-data's URDFs are installed (a helper of the test modules, not a test)."""

from __future__ import annotations

from pathlib import Path


def erd_urdf(relative: str) -> Path:
    """A URDF of example-robot-data, e.g. ``panda_description/urdf/panda.urdf``."""
    from smc_mm.viewer.packages import package_roots

    for root in package_roots("example-robot-data"):
        if (Path(root) / "robots" / relative).is_file():
            return Path(root) / "robots" / relative
    raise AssertionError(f"example-robot-data's {relative} not found")
