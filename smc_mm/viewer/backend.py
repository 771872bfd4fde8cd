"""The one place that imports meshcat, so that a missing install is one clear error."""

from __future__ import annotations

import importlib
from types import ModuleType

from ..errors import ViewerError

__all__ = ["require_meshcat"]


def require_meshcat() -> ModuleType:
    """Import and return the ``meshcat`` package.

    Raises:
        ViewerError: meshcat (or one of its own imports: pyzmq, tornado, umsgpack, Pillow,
            IPython) is not importable.
    """
    try:
        return importlib.import_module("meshcat")
    except ImportError as exc:
        raise ViewerError(
            f"meshcat is not importable ({exc}); install it with 'pip install meshcat' to replay"
        ) from None
