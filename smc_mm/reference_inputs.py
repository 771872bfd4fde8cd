"""Argument checks of :func:`~smc_mm.reference.joint_reference` (layer 2: knows RobotModel)."""

from __future__ import annotations

import numpy as np

from ._validate import check_instance, check_str, check_vector, describe_value, is_number
from .errors import ArgumentTypeError, ConfigError
from .robot import RobotModel

__all__ = ["check_reference_inputs"]


def check_reference_inputs(robot, t, base_path, ee_path, ik, elbow) -> np.ndarray:
    """Arguments of :func:`~smc_mm.reference.joint_reference`; returns the times as an array.

    The times must be finite and never decrease (a reference is a function of time; a
    repeated instant is allowed, it samples the same target twice).

    Raises:
        ArgumentTypeError: a robot that is not a RobotModel, a path without ``evaluate``, a
            non-string ``ik`` or ``elbow``, non-numeric times.
        ConfigError: times that are not finite or that decrease (names the first).
    """
    check_instance("robot", robot, RobotModel)
    for label, path in (("base_path", base_path), ("ee_path", ee_path)):
        if (path is not None or label == "ee_path") and not callable(
            getattr(path, "evaluate", None)
        ):
            raise ArgumentTypeError(
                f"{label} must be a path with an evaluate(t) method (e.g. StraightLinePath, "
                f"CirclePath){' or None' if label == 'base_path' else ''}, got "
                f"{describe_value(path)}"
            )
    check_str("ik", ik)
    check_str("elbow", elbow)
    times = check_vector("t", np.atleast_1d(t) if is_number(t) else t, what="times [s]")
    steps = np.diff(times)
    if steps.size and not np.all(steps >= 0):
        k = int(np.argmax(~(steps >= 0)))
        raise ConfigError(
            f"t must not decrease [s], got t[{k}] = {times[k]:g} then t[{k + 1}] = {times[k + 1]:g}"
        )
    return times
