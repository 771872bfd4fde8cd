"""Scenario keys of a differential-drive base, read from the ``[robot]`` section.

With ``base = "diff_drive"`` the ``[robot]`` section may also hold:

``wheels``
    ``[left, right]`` wheel joint names (default ``["wheel_left_joint", "wheel_right_joint"]``,
    TIAGo's names and the paper robot's).
``wheel_radius``, ``half_track``
    [m]; default: read from the URDF (the wheel link's cylinder, the wheel joint origins).
``[robot.tracking]``
    Kanayama's gains ``kx`` [1/s], ``ky`` [1/m^2], ``ktheta`` [1/m] (default 5, 100, 20).

Wheel torque limits go in ``[actuators]`` by wheel joint name, like the arm's (Eq. 23's
``torque_speed`` form, ``constant`` or the URDF's ``<limit effort>``, the default).
"""

from __future__ import annotations

from ..bases import DiffDriveBase, KanayamaLaw
from ..errors import ConfigError
from .table import Table, checked

__all__ = ["DIFF_DRIVE_KEYS", "read_diff_drive"]

DIFF_DRIVE_KEYS = ("wheels", "wheel_radius", "half_track", "tracking")


def read_diff_drive(rob: Table) -> dict:
    """The diff-drive base options of ``[robot]`` (empty for other base kinds).

    Raises:
        ConfigError: a diff-drive key with another base kind, a bad wheel list, a radius,
            track or gain that is not a positive number (names the key).
    """
    base = rob.data.get("base", "planar")
    given = [k for k in DIFF_DRIVE_KEYS if k in rob.data]
    if base != "diff_drive":
        if given:
            raise ConfigError(
                f"{rob.source}: {rob.key(given[0])} is a key of a diff_drive base; "
                f'robot.base is {base!r} (set base = "diff_drive" or remove the key)'
            )
        return {}
    wheels = rob.get("wheels", list, ["wheel_left_joint", "wheel_right_joint"])
    if len(wheels) != 2 or not all(isinstance(w, str) and w for w in wheels):
        raise ConfigError(
            f"{rob.source}: {rob.key('wheels')} must be [left, right] wheel joint names, "
            f"got {wheels!r}"
        )
    options: dict = {"left_wheel_joint": wheels[0], "right_wheel_joint": wheels[1]}
    radius = rob.get("wheel_radius", float, None)
    half = rob.get("half_track", float, None)
    options["radius"] = radius
    options["half_track"] = half
    if "tracking" in rob.data:
        tr = rob.sub("tracking")
        law = checked(
            rob.source,
            rob.key("tracking"),
            lambda: KanayamaLaw(
                tr.get("kx", float, 5.0), tr.get("ky", float, 100.0), tr.get("ktheta", float, 20.0)
            ),
        )
        tr.finish()
        options["tracking"] = [law.kx, law.ky, law.ktheta]
    checked(rob.source, rob.path, lambda: DiffDriveBase.from_options(options))
    return options
