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
    wheel_joints: tuple[str, ...] = ()

    @abc.abstractmethod
    def root_joint(self):
        """The Pinocchio joint model to add at the URDF root, or ``None`` to weld it."""

    def bind(self, model, urdf_path=None):
        """Constraints this base puts on a loaded model (``None``: none, the base is holonomic).

        A differential-drive base returns its :class:`~smc_mm.bases.DiffDriveProjection`.
        """
        return None

    def options(self) -> dict:
        """Constructor arguments beyond the kind, as plain data (empty for most kinds)."""
        return {}

    @property
    def nv(self) -> int:
        """Number of base velocity coordinates."""
        return len(self.coordinate_names)

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


def base_from_kind(kind: str, options: dict | None = None) -> Base:
    """Build a base from its scenario name (and, for ``diff_drive``, its options).

    Raises:
        ConfigError: ``kind`` is not one of :data:`BASE_KINDS`, or options for a kind without.
    """
    from .diff_drive import DiffDriveBase
    from .fixed import FixedBase
    from .planar import PlanarBase

    if kind == "diff_drive":
        return DiffDriveBase.from_options(options or {})
    table = {"planar": PlanarBase, "fixed": FixedBase}
    if kind not in table:
        valid = ", ".join(sorted([*table, "diff_drive"]))
        raise ConfigError(f"unknown base kind {kind!r}; valid kinds: {valid}")
    if options:
        raise ConfigError(f"base kind {kind!r} takes no options, got {sorted(options)}")
    return table[kind]()


BASE_KINDS = ("diff_drive", "fixed", "planar")
