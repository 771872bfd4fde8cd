"""Scenario section ``[ik]``: which inverse kinematics, and the settings of the general one.

Keys: ``method`` (``"auto"`` | ``"analytic"`` | ``"pinocchio"``), ``elbow`` (``"up"`` |
``"down"``), and for the Pinocchio solver (:class:`~smc_mm.ik.IKOptions`): ``margin`` [rad or m],
``orientation`` (``"none"`` | ``"initial"`` | [roll, pitch, yaw] [rad]), ``posture`` (a table
joint -> rest value [rad or m]), ``posture_weight``, ``limit_weight``, ``tol``, ``max_iter``,
``velocity_fraction`` (rates within this fraction of the URDF velocity limits, default 0.9) and
``max_acceleration`` (a table joint -> bound [rad/s^2 or m/s^2], ``default`` for the others).
"""

from __future__ import annotations

from ..errors import ConfigError
from ..ik import IKOptions
from .table import Table, checked

__all__ = ["IK_METHODS", "read_ik"]

IK_METHODS = ("analytic", "auto", "pinocchio")


def read_ik(ikt: Table) -> tuple[str, str, IKOptions]:
    """(IK method, elbow branch of the analytic 2R solution, settings of the general solver)."""
    ik = ikt.get("method", str, "auto")
    if ik not in IK_METHODS:
        raise ConfigError(f"{ikt.source}: ik.method {ik!r} unknown; valid: {', '.join(IK_METHODS)}")
    elbow = ikt.get("elbow", str, "up")
    defaults = IKOptions()
    orientation = ikt.get("orientation", (str, list), defaults.orientation)
    if isinstance(orientation, list):
        orientation = ikt.floats("orientation", 3)
    posture = ikt.get("posture", dict, {})
    for joint, x in posture.items():
        if isinstance(x, bool) or not isinstance(x, (int, float)):
            raise ConfigError(
                f"{ikt.source}: {ikt.key('posture')}.{joint} must be a number, got {x!r}"
            )
    max_acc = ikt.get("max_acceleration", dict, {})
    for joint, x in max_acc.items():
        if isinstance(x, bool) or not isinstance(x, (int, float)):
            raise ConfigError(
                f"{ikt.source}: {ikt.key('max_acceleration')}.{joint} must be a number, got {x!r}"
            )
    options = checked(
        ikt.source,
        "ik",
        lambda: IKOptions(
            margin=ikt.get("margin", float, defaults.margin),
            orientation=orientation,
            posture=posture,
            posture_weight=ikt.get("posture_weight", float, defaults.posture_weight),
            limit_weight=ikt.get("limit_weight", float, defaults.limit_weight),
            tol=ikt.get("tol", float, defaults.tol),
            max_iter=ikt.get("max_iter", int, defaults.max_iter),
            velocity_fraction=ikt.get("velocity_fraction", float, defaults.velocity_fraction),
            max_acceleration=max_acc,
        ),
    )
    ikt.finish()
    return ik, elbow, options
