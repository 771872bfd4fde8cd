"""The index table the kernels read (:mod:`smc_mm.engine.kernels`, ``lay``) from a robot model.

One int64 array per robot structure: the tracked coordinates (how z, zdot come from q, v), the
planar root's indices, and each joint's Lie group for :func:`~smc_mm.engine.kernels.integrate`.
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError

__all__ = ["layout"]


def layout(model, coords) -> np.ndarray:
    """The packed layout of a Pinocchio model and its :class:`~smc_mm.robot.CoordinateMap`.

    Raises:
        ConfigError: a joint kind the engine cannot integrate (free-flyer, spherical, ...).
    """
    nv = coords.nv
    joints = []
    for jid in range(1, model.njoints):
        joint = model.joints[jid]
        name = joint.shortname()
        iq, iv, nq, jnv = joint.idx_q, joint.idx_v, joint.nq, joint.nv
        if "Planar" in name:
            joints.append((2, iq, iv, 0))
        elif nq == 2 and jnv == 1:
            joints.append((1, iq, iv, 0))
        elif nq == jnv == 1:
            joints.append((0, iq, iv, 0))
        else:
            raise ConfigError(
                f"joint {model.names[jid]!r} of type {name} cannot be integrated by the engine; "
                "supported: revolute, prismatic, continuous, planar"
            )
    lay = np.zeros((1 + nv + len(joints), 4), dtype=np.int64)
    pq, pv = coords.planar if coords.planar is not None else (-1, -1)
    lay[0] = (len(joints), pq, pv, 0)
    for iq, iz in zip(coords.q_lin.tolist(), coords.z_lin.tolist()):
        lay[1 + iz] = (0, iq, 0, 0)
    for ic, is_, iz in zip(coords.cos_idx.tolist(), coords.sin_idx.tolist(), coords.z_ang.tolist()):
        lay[1 + iz] = (1, ic, is_, 0)
    lay[1 + nv :] = joints
    return lay
