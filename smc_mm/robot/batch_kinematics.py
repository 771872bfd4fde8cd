r"""Frame positions along a whole trajectory at once (one compiled pass over the samples).

The world position of a frame's origin is its offset :math:`t_f` in its parent joint's frame,
carried up the kinematic chain joint by joint:

.. math:: x \leftarrow {}^{\lambda(i)}M_i^{0} \big( X_i(q_i)\, x \big), \qquad x_0 = t_f,

with :math:`{}^{\lambda(i)}M_i^{0}` Pinocchio's ``jointPlacements[i]`` and :math:`X_i` the joint
motion: a rotation about the joint axis (revolute, continuous; Rodrigues'
:math:`R x = c\,x + s\,(a \times x) + (1 - c)(a \cdot x)\,a`), a translation along it
(prismatic), or :math:`(x, y, \psi)` (planar).  The chain is packed once into small arrays and
one compiled kernel (:func:`_carry`) carries every sample's point up it, sample after sample,
with no (N, 3) temporaries: a 10 s run at 1 kHz takes about a millisecond in all instead of
ten thousand forward-kinematics calls.  Each sample's arithmetic is its own (no sum mixes
samples), so a sample's position does not depend on the array it is in: a sweep's block of
samples and lanes gives the bits of a single run's whole history.  Joint kinds not listed
return ``None`` and the caller falls back to Pinocchio's ``forwardKinematics``, which is also
the tests' ground truth.
"""

from __future__ import annotations

import numpy as np

from .._jit import njit

__all__ = ["batch_frame_positions"]

_AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}

# joint kinds of the packed chain
_PLANAR, _UNBOUNDED, _REVOLUTE, _PRISMATIC = range(4)


def _axis(joint, name: str, prefix: str) -> np.ndarray | None:
    suffix = name[len(prefix) :]
    if suffix in _AXES:
        return np.array(_AXES[suffix])
    try:
        axis = np.asarray(joint.extract().axis, dtype=float)
    except AttributeError:  # pragma: no cover - depends on the binding
        return None
    return axis / np.linalg.norm(axis)


def _kind(joint) -> tuple[int, np.ndarray] | None:
    """(kind, unit axis) of a supported joint, or None."""
    name = joint.shortname().replace("JointModel", "")
    if name == "Planar":
        return _PLANAR, np.array([0.0, 0.0, 1.0])
    if name.startswith("RUB") or name == "RevoluteUnboundedUnaligned":
        axis = _axis(joint, name, "RUB" if name.startswith("RUB") else "RevoluteUnbounded")
        return None if axis is None else (_UNBOUNDED, axis)
    if name in ("RX", "RY", "RZ", "RevoluteUnaligned"):
        axis = _axis(joint, name, "R")
        return None if axis is None else (_REVOLUTE, axis)
    if name in ("PX", "PY", "PZ", "PrismaticUnaligned"):
        axis = _axis(joint, name, "P")
        return None if axis is None else (_PRISMATIC, axis)
    return None


def _chain(model, frame_id: int):
    """The packed chain from the frame's joint to the root, or None if a joint is unsupported.

    Returns (ints (m, 3): kind, idx_q, placement turned (1/0); floats (m, 15): axis, the
    placement's rotation row by row, its translation; the frame's offset (3,)).
    """
    frame = model.frames[frame_id]
    ints, floats = [], []
    j = frame.parentJoint
    while j > 0:
        joint = model.joints[j]
        kind = _kind(joint)
        if kind is None:
            return None
        placement = model.jointPlacements[j]
        R = np.asarray(placement.rotation, dtype=float)
        ints.append((kind[0], joint.idx_q, 0 if np.array_equal(R, np.eye(3)) else 1))
        floats.append(np.concatenate([kind[1], R.ravel(), np.asarray(placement.translation)]))
        j = model.parents[j]
    t = np.array(frame.placement.translation, dtype=float)
    return (np.array(ints, dtype=np.int64).reshape(-1, 3),
            np.array(floats, dtype=float).reshape(-1, 15), t)  # fmt: skip


@njit
def _carry(ints, floats, t, Q, out):
    r"""out[i] = the frame's origin at Q[i]: the point carried up the packed chain.

    Rotation by (c, s) about a unit axis a (Rodrigues):
    :math:`c\,x + s\,(a \times x) + ((1 - c)(a \cdot x))\,a`, or about z the plane rotation
    :math:`(c x_0 - s x_1, s x_0 + c x_1, x_2)`.
    """
    for i in range(Q.shape[0]):
        x0, x1, x2 = t[0], t[1], t[2]
        for m in range(ints.shape[0]):
            kind, iq = ints[m, 0], ints[m, 1]
            f = floats[m]
            a0, a1, a2 = f[0], f[1], f[2]
            if kind == _PRISMATIC:
                q = Q[i, iq]
                x0, x1, x2 = x0 + q * a0, x1 + q * a1, x2 + q * a2
            else:
                if kind == _PLANAR:
                    c, s = Q[i, iq + 2], Q[i, iq + 3]
                elif kind == _UNBOUNDED:
                    c, s = Q[i, iq], Q[i, iq + 1]
                else:
                    c, s = np.cos(Q[i, iq]), np.sin(Q[i, iq])
                if a0 == 0.0 and a1 == 0.0 and a2 == 1.0:
                    x0, x1 = c * x0 - s * x1, s * x0 + c * x1
                else:
                    k0 = a1 * x2 - a2 * x1
                    k1 = a2 * x0 - a0 * x2
                    k2 = a0 * x1 - a1 * x0
                    w = (1.0 - c) * (x0 * a0 + x1 * a1 + x2 * a2)
                    x0 = (c * x0 + s * k0) + w * a0
                    x1 = (c * x1 + s * k1) + w * a1
                    x2 = (c * x2 + s * k2) + w * a2
                if kind == _PLANAR:
                    x0, x1 = x0 + Q[i, iq], x1 + Q[i, iq + 1]
            if ints[m, 2]:
                y0 = f[3] * x0 + f[4] * x1 + f[5] * x2
                y1 = f[6] * x0 + f[7] * x1 + f[8] * x2
                x2 = f[9] * x0 + f[10] * x1 + f[11] * x2
                x0, x1 = y0, y1
            x0, x1, x2 = x0 + f[12], x1 + f[13], x2 + f[14]
        out[i, 0] = x0
        out[i, 1] = x1
        out[i, 2] = x2


def batch_frame_positions(model, frame_id: int, Q: np.ndarray) -> np.ndarray | None:
    """World positions (N, 3) of a frame along configurations Q (N, nq), or None if unsupported."""
    Q = np.ascontiguousarray(np.atleast_2d(np.asarray(Q, dtype=float)))
    chain = _chain(model, frame_id)
    if chain is None:
        return None
    out = np.empty((len(Q), 3))
    _carry(*chain, Q, out)
    return out
