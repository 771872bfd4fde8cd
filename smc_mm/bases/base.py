"""The base-kind interface shared by every mobile base."""

from __future__ import annotations

import abc

from ..errors import ConfigError


class Base(abc.ABC):
    """How a robot's root is attached to the world.

    Attributes:
        kind: Short name used in scenario files (``"planar"``, ``"fixed"``).
        coordinate_names: Names of the base coordinates the controller tracks, in the
            order of the base's velocity block (empty for a fixed base).
    """

    kind: str = ""
    coordinate_names: tuple[str, ...] = ()

    @abc.abstractmethod
    def root_joint(self):
        """The Pinocchio joint model to add at the URDF root, or ``None`` to weld it."""

    @property
    def nv(self) -> int:
        """Number of base velocity coordinates."""
        return len(self.coordinate_names)

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


def base_from_kind(kind: str) -> Base:
    """Build a base from its scenario name.

    Raises:
        ConfigError: ``kind`` is not one of :data:`BASE_KINDS`.
    """
    from .fixed import FixedBase
    from .planar import PlanarBase

    table = {"planar": PlanarBase, "fixed": FixedBase}
    if kind not in table:
        raise ConfigError(f"unknown base kind {kind!r}; valid kinds: {', '.join(sorted(table))}")
    return table[kind]()


BASE_KINDS = ("fixed", "planar")
