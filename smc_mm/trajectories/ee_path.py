r"""End-effector paths: where the end effector should be, in the world or riding on the base.

An end-effector path has ``evaluate(t, base) -> PathSample`` with world positions (N, 3) and
closed-form derivatives.  A path that moves with the base is written in the BASE frame and
composed with the base pose :math:`(x, y, \psi)` from a base path (see
:func:`compose_with_base`).  Every end-effector path derives from :class:`EndEffectorPath`:
it writes ``local(t)`` (in its own frame) and inherits ``evaluate(t, base)``.
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError
from .sample import PathSample

__all__ = ["EndEffectorPath", "compose_with_base"]


def _rot_z(c: np.ndarray, s: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Rz(yaw) w for rows w (N, 3), given cos and sin of yaw (N,)."""
    out = np.empty_like(w)
    out[:, 0] = c * w[:, 0] - s * w[:, 1]
    out[:, 1] = s * w[:, 0] + c * w[:, 1]
    out[:, 2] = w[:, 2]
    return out


def _jz(w: np.ndarray) -> np.ndarray:
    """Jz w = e_z x w for rows w (N, 3)."""
    out = np.zeros_like(w)
    out[:, 0] = -w[:, 1]
    out[:, 1] = w[:, 0]
    return out


def compose_with_base(local: PathSample, base: PathSample) -> PathSample:
    r"""World path of a point given in the base frame of a base moving as (x, y, yaw).

    With :math:`b = (x, y, 0)`, :math:`R = R_z(\psi)` (the z of c untouched),
    :math:`J_z = [e_z]_\times` and :math:`\dot R = \dot\psi R J_z`:

    .. math::
        p &= b + R c,\\
        \dot p &= \dot b + R \dot c + \dot\psi R J_z c,\\
        \ddot p &= \ddot b + R \ddot c + 2\dot\psi R J_z \dot c + \ddot\psi R J_z c
                  - \dot\psi^2 R c_{xy},

    where :math:`c_{xy} = (c_x, c_y, 0) = -J_z^2 c`.

    Args:
        local: The point c in the base frame [m], (N, 3), with derivatives.
        base: Base pose (x, y, yaw) [m, m, rad], (N, 3), with derivatives.

    Raises:
        ConfigError: the base sample does not have shape (N, 3).

    """
    n = local.p.shape[0]
    bp, bv, ba = (np.asarray(x, dtype=float) for x in base)
    for name, arr in (("p", bp), ("v", bv), ("a", ba)):
        if arr.shape != (n, 3):
            raise ConfigError(
                f"base sample {name} must have shape ({n}, 3) (x, y, yaw per time), got {arr.shape}"
            )
    c, cd, cdd = local
    yaw, wz, az = bp[:, 2], bv[:, 2], ba[:, 2]
    cos, sin = np.cos(yaw), np.sin(yaw)
    b, bd, bdd = (np.column_stack([x[:, 0], x[:, 1], np.zeros(n)]) for x in (bp, bv, ba))
    c_xy = c.copy()
    c_xy[:, 2] = 0.0
    jc, jcd = _jz(c), _jz(cd)
    p = b + _rot_z(cos, sin, c)
    v = bd + _rot_z(cos, sin, cd + wz[:, None] * jc)
    a = bdd + _rot_z(
        cos,
        sin,
        cdd + 2.0 * wz[:, None] * jcd + az[:, None] * jc - (wz * wz)[:, None] * c_xy,
    )
    return PathSample(p, v, a)


class EndEffectorPath:
    """Base of the end-effector paths: ``local(t)`` in the path's frame, ``evaluate`` in the world.

    Subclasses are frozen dataclasses with a ``moves_with_base`` field and a ``local(t)``
    method returning a :class:`PathSample` of shape (N, 3) in the BASE frame when
    ``moves_with_base`` is true, else in the world.
    """

    moves_with_base: bool

    def local(self, t) -> PathSample:  # pragma: no cover - abstract
        """The path in its own frame (base or world) [m, m/s, m/s^2], (N, 3), at times t [s]."""
        raise NotImplementedError

    def evaluate(self, t, base: PathSample | None = None) -> PathSample:
        """World target (N, 3) [m, m/s, m/s^2] at times t [s].

        Args:
            t: Times [s], (N,).
            base: Base pose (x, y, yaw) with derivatives, (N, 3); required when
                ``moves_with_base`` (see :func:`compose_with_base`), ignored otherwise.

        Raises:
            ConfigError: ``moves_with_base`` and no base sample, or a base of the wrong shape.

        """
        local = self.local(t)
        if not self.moves_with_base:
            return local
        if base is None:
            name = type(self).__name__
            raise ConfigError(
                f"this {name} moves with the base (moves_with_base=True) but no base sample "
                "was given; pass the base path's evaluate(t) or set moves_with_base=False"
            )
        return compose_with_base(local, base)
