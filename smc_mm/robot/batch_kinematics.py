r"""Frame positions along a whole trajectory at once (numpy over the time axis).

The world position of a frame's origin is its offset :math:`t_f` in its parent joint's frame,
carried up the kinematic chain joint by joint:

.. math:: x \leftarrow {}^{\lambda(i)}M_i^{0} \big( X_i(q_i)\, x \big), \qquad x_0 = t_f,

with :math:`{}^{\lambda(i)}M_i^{0}` Pinocchio's ``jointPlacements[i]`` and :math:`X_i` the joint
motion: a rotation about the joint axis (revolute, continuous; Rodrigues'
:math:`R x = c\,x + s\,(a \times x) + (1 - c)(a \cdot x)\,a`), a translation along it
(prismatic), or :math:`(x, y, \psi)` (planar).  Only (N, 3) point arrays are transformed, so a
10 s run at 1 kHz takes well under a millisecond per joint instead of ten thousand
forward-kinematics calls.  Joint kinds not listed return ``None`` and the caller falls back to
Pinocchio's ``forwardKinematics``, which is also the tests' ground truth.
"""

from __future__ import annotations

import numpy as np

__all__ = ["batch_frame_positions"]

_AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}
_Z = np.array([0.0, 0.0, 1.0])


def _axis(joint, name: str, prefix: str) -> np.ndarray | None:
    suffix = name[len(prefix) :]
    if suffix in _AXES:
        return np.array(_AXES[suffix])
    try:
        axis = np.asarray(joint.extract().axis, dtype=float)
    except AttributeError:  # pragma: no cover - depends on the binding
        return None
    return axis / np.linalg.norm(axis)


def _rotate(x: np.ndarray, axis: np.ndarray, c: np.ndarray, s: np.ndarray) -> np.ndarray:
    r"""Rotate points x (N, 3) about a unit axis by angles with cosines c and sines s (N,).

    About z (a planar base, most arms' first joints) the rotation is the plane one,
    :math:`(c x - s y,\; s x + c y,\; z)`, with no cross product or matrix product.
    """
    if axis[0] == 0.0 and axis[1] == 0.0 and axis[2] == 1.0:
        x0, x1 = x[:, 0], x[:, 1]
        y = np.empty_like(x)
        y[:, 0] = c * x0 - s * x1
        y[:, 1] = s * x0 + c * x1
        y[:, 2] = x[:, 2]
        return y
    cross = np.cross(axis, x)
    dot = x @ axis
    return c[:, None] * x + s[:, None] * cross + ((1.0 - c) * dot)[:, None] * axis


def _apply_joint(joint, Q: np.ndarray, x: np.ndarray) -> np.ndarray | None:
    """X_j(q) x for every sample, or None if the joint kind is unsupported."""
    name = joint.shortname().replace("JointModel", "")
    iq = joint.idx_q
    if name == "Planar":
        y = _rotate(x, _Z, Q[:, iq + 2], Q[:, iq + 3])
        y[:, 0] += Q[:, iq]
        y[:, 1] += Q[:, iq + 1]
        return y
    if name.startswith("RUB") or name == "RevoluteUnboundedUnaligned":
        axis = _axis(joint, name, "RUB" if name.startswith("RUB") else "RevoluteUnbounded")
        return None if axis is None else _rotate(x, axis, Q[:, iq], Q[:, iq + 1])
    if name in ("RX", "RY", "RZ", "RevoluteUnaligned"):
        axis = _axis(joint, name, "R")
        th = Q[:, iq]
        return None if axis is None else _rotate(x, axis, np.cos(th), np.sin(th))
    if name in ("PX", "PY", "PZ", "PrismaticUnaligned"):
        axis = _axis(joint, name, "P")
        return None if axis is None else x + Q[:, iq, None] * axis
    return None


def batch_frame_positions(model, frame_id: int, Q: np.ndarray) -> np.ndarray | None:
    """World positions (N, 3) of a frame along configurations Q (N, nq), or None if unsupported."""
    Q = np.atleast_2d(np.asarray(Q, dtype=float))
    frame = model.frames[frame_id]
    x = np.tile(np.array(frame.placement.translation), (len(Q), 1))
    j = frame.parentJoint
    while j > 0:
        x = _apply_joint(model.joints[j], Q, x)
        if x is None:
            return None
        placement = model.jointPlacements[j]
        R = np.asarray(placement.rotation)
        if not np.array_equal(R, np.eye(3)):  # a joint frame turned from its parent's
            x = x @ np.ascontiguousarray(R).T
        x = x + np.array(placement.translation)
        j = model.parents[j]
    return x
