"""Validation of a result file's content: every header field and every array.

:meth:`smc_mm.result.SimulationResult.load` calls these before it builds a result, so a file
that was damaged, hand-edited or written by something else fails with one
:class:`~smc_mm.errors.ResultFileError` naming the file and the field (``metadata.robot.variant``,
``q``, ``t``) instead of a ``KeyError`` in the viewer or a ``LinAlgError`` inside meshcat.

What is checked:

- the header: each key of :data:`HEADER_KEYS` present with its type; ``metadata.robot`` after
  :data:`ROBOT_KEYS` (known keys typed strictly; other keys only when they are keyword
  arguments of :class:`~smc_mm.robot.RobotModel`, which rebuilds the robot from them), its
  ``variant`` after :data:`VARIANT_KEYS` (no unknown key);
- each array of :data:`ARRAY_RULES`: present, numeric, of N = len(t) rows and the width its
  rule names (nq, nv = number of coordinate names, or 3), finite where it must be (``s`` may be
  NaN, ``tau_limit`` may be +inf, never negative); ``t`` strictly increasing; ``arm_index``
  integers in [0, nv), no repeats;
- against the rebuilt robot (:func:`check_against_robot`): nq, nv and the coordinate names,
  every (cos, sin) pair of q (planar yaw, continuous joints) of unit norm, and the end
  effector (:func:`check_end_effector`): ``ee_pos`` is the forward kinematics of ``q`` to
  :data:`EE_TOLERANCE` (a swapped ``ee_pos`` / ``ee_ref`` pair is named as swapped).

A new key of ``RobotModel.describe()`` is one line in :data:`ROBOT_KEYS`.  Plain numpy.
"""

from __future__ import annotations

import inspect
from collections.abc import Mapping

import numpy as np

from ._validate import describe_value, is_number
from .errors import ResultFileError
from .robot.passive import PASSIVE_MODES

__all__ = [
    "ARRAY_RULES",
    "EE_TOLERANCE",
    "HEADER_KEYS",
    "ROBOT_KEYS",
    "UNIT_TOLERANCE",
    "VARIANT_KEYS",
    "check_against_robot",
    "check_angular",
    "check_arrays",
    "check_end_effector",
    "check_header",
]

UNIT_TOLERANCE = 1e-6
"""How far from 1 a stored (cos, sin) pair's norm may be (float rounding over long runs)."""

EE_TOLERANCE = 1e-6
"""How far [m] a stored end-effector position may be from the forward kinematics it records.

``simulate`` stores ``ee_pos = FK(q)`` exactly (recomputing it differs by rounding, ~1e-16 m),
so 1 um is rounding times 1e9 and still far below an error a reader could mistake for tracking.
"""

_NUMBER = "number"
_STR_LIST = "list of strings"
_NUMBER_MAP = "table of numbers"

HEADER_KEYS = {
    "format": str,
    "format_version": int,
    "coordinate_names": _STR_LIST,
    "metadata": dict,
}
"""Header key -> type; all are required."""

ROBOT_KEYS = {
    # key: (type or types, required)
    "urdf": (str, True),
    "base": (str, True),
    "ee_frame": (str, True),
    "variant": (dict, True),
    "joints": ((_STR_LIST, type(None)), False),
    "locked": ((_NUMBER_MAP, type(None)), False),
    "posture": ((_NUMBER_MAP, type(None)), False),
    "mount": ((dict, type(None)), False),
    "name": ((str, type(None)), False),
    "base_options": ((dict, type(None)), False),  # a diff_drive base's wheels, radius, track
}
"""``metadata.robot`` key -> (type or tuple of types, required)."""

VARIANT_KEYS = {
    "mass_scale": _NUMBER,
    "joint_mass_scale": _NUMBER_MAP,
    "payload_mass": _NUMBER,
    "payload_radius": _NUMBER,
    "passive": str,
    "friction_speed": _NUMBER,
    "armature": _NUMBER_MAP,
}
"""``metadata.robot.variant`` key -> type (the fields of ModelVariant; each optional)."""

ARRAY_RULES = {
    # name: (width, values): width "nq", "nv", an int, or None for 1-D (N,)
    "t": (None, "finite"),
    "q": ("nq", "finite"),
    "v": ("nv", "finite"),
    "z": ("nv", "finite"),
    "zd": ("nv", "finite"),
    "z_ref": ("nv", "finite"),
    "zd_ref": ("nv", "finite"),
    "zdd_ref": ("nv", "finite"),
    "tau_cmd": ("nv", "finite"),
    "tau_applied": ("nv", "finite"),
    "tau_limit": ("nv", "limit"),
    "s": ("nv", "finite_or_nan"),
    "ee_pos": (3, "finite"),
    "ee_ref": (3, "finite"),
    "base_pose": (3, "finite"),
    "base_ref": (3, "finite"),
}
"""Array name -> (width, which values are valid)."""

_VALUES = {
    "finite": "finite numbers",
    "limit": "numbers >= 0 or inf",
    "finite_or_nan": "finite numbers or NaN",
}


def _kind_ok(x, kind) -> bool:
    if isinstance(kind, tuple):
        return any(_kind_ok(x, k) for k in kind)
    if kind == _NUMBER:
        return is_number(x)
    if kind == _STR_LIST:
        return isinstance(x, list) and all(isinstance(v, str) for v in x)
    if kind == _NUMBER_MAP:
        return isinstance(x, Mapping) and all(
            isinstance(k, str) and is_number(v) for k, v in x.items()
        )
    if kind is int:
        return isinstance(x, int) and not isinstance(x, bool)
    return isinstance(x, kind)


def _kind_name(kind) -> str:
    if isinstance(kind, tuple):
        return " or ".join(_kind_name(k) for k in kind)
    if kind is type(None):
        return "null"
    names = {str: "a string", int: "an integer", dict: "a table", list: "a list"}
    return names.get(kind, f"a {kind}")


def _typed(path, where: str, value, kind) -> None:
    if not _kind_ok(value, kind):
        raise ResultFileError(
            f"{path}: header field {where} must be {_kind_name(kind)}, got {describe_value(value)}"
        )


def _robot_parameters() -> set[str]:
    """Keyword arguments of RobotModel (the keys from_description may pass on)."""
    from .robot import RobotModel

    return set(inspect.signature(RobotModel.__init__).parameters) - {"self"}


def check_header(header, path) -> tuple[tuple[str, ...], dict]:
    """Validate a decoded header; returns (coordinate names, metadata).

    Raises:
        ResultFileError: a missing field, a field of the wrong type, an unknown robot or
            variant key (the message names the field by its dotted path).
    """
    if not isinstance(header, dict):
        raise ResultFileError(f"{path}: header must be a table, got {type(header).__name__}")
    for key, kind in HEADER_KEYS.items():
        if key not in header:
            raise ResultFileError(f"{path}: header lacks the field {key!r}")
        _typed(path, key, header[key], kind)
    names = header["coordinate_names"]
    if not names:
        raise ResultFileError(f"{path}: header field coordinate_names is empty")
    if len(set(names)) != len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise ResultFileError(f"{path}: header field coordinate_names repeats {dup!r}")
    meta = header["metadata"]
    robot = meta.get("robot")
    if robot is not None:
        _check_robot(robot, path)
    if "angular" in meta:
        ang = meta["angular"]
        if not (isinstance(ang, list) and all(isinstance(a, bool) for a in ang)):
            raise ResultFileError(
                f"{path}: header field metadata.angular must be a list of true/false"
            )
    return tuple(names), dict(meta)


def check_angular(meta: Mapping, nv: int, path) -> None:
    """``metadata.angular`` (when present) has one entry per coordinate (after the arrays)."""
    ang = meta.get("angular")
    if ang is not None and len(ang) != nv:
        raise ResultFileError(
            f"{path}: header field metadata.angular has {len(ang)} entries for {nv} coordinates"
        )


def _check_robot(robot, path) -> None:
    _typed(path, "metadata.robot", robot, dict)
    for key, (kind, required) in ROBOT_KEYS.items():
        if key not in robot:
            if required:
                raise ResultFileError(f"{path}: header lacks the field metadata.robot.{key}")
            continue
        _typed(path, f"metadata.robot.{key}", robot[key], kind)
    extra = sorted(set(robot) - set(ROBOT_KEYS))
    if extra:
        unknown = [k for k in extra if k not in _robot_parameters()]
        if unknown:
            raise ResultFileError(
                f"{path}: unknown header field metadata.robot.{unknown[0]}; known: "
                f"{', '.join(ROBOT_KEYS)}"
            )
    variant = robot["variant"]
    for key, value in variant.items():
        if key not in VARIANT_KEYS:
            raise ResultFileError(
                f"{path}: unknown header field metadata.robot.variant.{key}; "
                f"valid: {', '.join(VARIANT_KEYS)}"
            )
        _typed(path, f"metadata.robot.variant.{key}", value, VARIANT_KEYS[key])
    passive = variant.get("passive", PASSIVE_MODES[0])
    if passive not in PASSIVE_MODES:
        raise ResultFileError(
            f"{path}: metadata.robot.variant.passive must be one of {', '.join(PASSIVE_MODES)}, "
            f"got {passive!r}"
        )


def _bad_values(a: np.ndarray, rule: str) -> np.ndarray:
    if rule == "finite":
        return ~np.isfinite(a)
    if rule == "limit":
        return np.isnan(a) | (a < 0) | np.isneginf(a)
    return np.isinf(a)  # finite_or_nan


def check_arrays(arrays: Mapping[str, np.ndarray], arm_index, n_coords: int, path):
    """Validate the arrays of a result; returns (float arrays by name, arm_index as intp).

    Args:
        arrays: Every array of :data:`ARRAY_RULES` by name.
        arm_index: The stored arm index array.
        n_coords: nv, the number of coordinate names in the header.
        path: The file, for messages.

    Raises:
        ResultFileError: naming the array: missing, not numeric, of the wrong shape, a
            non-finite (or negative) value where it must not be, times not strictly
            increasing, an arm index out of range.
    """
    out = {}
    for name in ARRAY_RULES:
        if name not in arrays:
            raise ResultFileError(f"{path}: result file lacks the array {name!r}")
        a = np.asarray(arrays[name])
        if a.dtype.kind not in "iuf":
            raise ResultFileError(
                f"{path}: array {name} must hold real numbers, got dtype {a.dtype}"
            )
        out[name] = a.astype(float, copy=False)
    t = out["t"]
    if t.ndim != 1 or t.size == 0:
        raise ResultFileError(f"{path}: array t must have shape (N,) with N >= 1, got {t.shape}")
    n = t.size
    q = out["q"]
    nq = q.shape[1] if q.ndim == 2 else -1
    widths = {"nq": nq, "nv": n_coords}
    for name, (width, rule) in ARRAY_RULES.items():
        a = out[name]
        if width is not None:
            w = widths.get(width, width)
            label = f"{width} = {w}" if isinstance(width, str) else str(w)
            if a.ndim != 2 or a.shape[0] != n or (w >= 0 and a.shape[1] != w):
                raise ResultFileError(
                    f"{path}: array {name} must have shape (N, {label}) with N = len(t) = {n}, "
                    f"got {a.shape}"
                )
        bad = _bad_values(a, rule)
        if bad.any():
            k = int(np.argmax(bad.reshape(n, -1).any(axis=1)))
            value = a.reshape(n, -1)[k][bad.reshape(n, -1)[k]][0]
            when = f" (t = {t[k]:g} s)" if name != "t" else ""
            raise ResultFileError(
                f"{path}: array {name} must hold {_VALUES[rule]}, got {float(value)!r} at "
                f"sample {k}{when}"
            )
    if n > 1 and not np.all(np.diff(t) > 0):
        k = int(np.argmax(~(np.diff(t) > 0)))
        raise ResultFileError(
            f"{path}: array t must be strictly increasing, got t[{k}] = {t[k]:g} s then "
            f"t[{k + 1}] = {t[k + 1]:g} s"
        )
    idx = np.asarray(arm_index)
    if idx.dtype.kind not in "iu" or idx.ndim != 1:
        raise ResultFileError(
            f"{path}: array arm_index must be a 1-D array of integers, got dtype {idx.dtype} "
            f"shape {idx.shape}"
        )
    if idx.size and (idx.min() < 0 or idx.max() >= n_coords):
        bad_i = int(idx[(idx < 0) | (idx >= n_coords)][0])
        raise ResultFileError(
            f"{path}: array arm_index holds {bad_i}, outside the {n_coords} coordinates "
            f"(valid: 0 .. {n_coords - 1})"
        )
    if np.unique(idx).size != idx.size:
        raise ResultFileError(f"{path}: array arm_index repeats an index: {idx.tolist()}")
    return out, idx.astype(np.intp)


def check_against_robot(result, robot, path) -> None:
    """The result's sizes, coordinate names and (cos, sin) pairs against its rebuilt robot.

    Raises:
        ResultFileError: names the field that does not fit the robot.
    """
    if result.q.shape[1] != robot.nq:
        raise ResultFileError(
            f"{path}: array q has {result.q.shape[1]} columns, the result's robot has nq = "
            f"{robot.nq}"
        )
    if tuple(result.coordinate_names) != tuple(robot.coordinate_names):
        raise ResultFileError(
            f"{path}: header field coordinate_names {list(result.coordinate_names)} does not "
            f"match the result's robot: {list(robot.coordinate_names)}"
        )
    cm = robot.coords
    for ic, is_ in zip(cm.cos_idx.tolist(), cm.sin_idx.tolist()):
        norm = np.hypot(result.q[:, ic], result.q[:, is_])
        off = np.abs(norm - 1.0) > UNIT_TOLERANCE
        if off.any():
            k = int(np.argmax(off))
            raise ResultFileError(
                f"{path}: array q columns {ic}, {is_} are a (cos, sin) pair of norm "
                f"{norm[k]:.6g} at sample {k} (t = {result.t[k]:g} s); it must be 1"
            )
    check_end_effector(result, robot, path)


def _farthest(a: np.ndarray, b: np.ndarray) -> tuple[int, float]:
    """The sample where two (N, 3) position arrays are farthest apart, and that distance [m]."""
    d = np.linalg.norm(a - b, axis=1)
    k = int(np.argmax(d))
    return k, float(d[k])


def check_end_effector(result, robot, path) -> None:
    """``ee_pos`` against the forward kinematics of ``q``, to :data:`EE_TOLERANCE`.

    ``ee_ref`` is the path as the reference sampled it; it is not recomputed (a reference
    may come from anywhere), but an ``ee_ref`` that is FK(q) while ``ee_pos`` is not is
    reported as a swapped pair.

    Raises:
        ResultFileError: names the array, the distance [m], the sample and its time.
    """
    fk = robot.frame_positions(result.q)
    k, off = _farthest(result.ee_pos, fk)
    if off <= EE_TOLERANCE:
        return
    if _farthest(result.ee_ref, fk)[1] <= EE_TOLERANCE:
        raise ResultFileError(
            f"{path}: arrays ee_pos and ee_ref are swapped: ee_ref is the forward kinematics of "
            f"q and ee_pos is {off:.3g} m from it at sample {k} (t = {result.t[k]:g} s)"
        )
    raise ResultFileError(
        f"{path}: array ee_pos is not the end effector's forward kinematics of q: {off:.3g} m "
        f"from it at sample {k} (t = {result.t[k]:g} s); tolerance {EE_TOLERANCE:g} m"
    )
