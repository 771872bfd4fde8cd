r"""``pin.integrate`` for a batch of configurations at once (numpy over the case axis).

:math:`q \oplus \delta` joint by joint, for configurations ``Q`` of shape (N, nq) and tangent
vectors ``D`` of shape (N, nv), written with the same floating-point operations as
Pinocchio's Lie groups (so the result matches ``pin.integrate`` to the last bits of
``sin``/``cos``):

- revolute, prismatic (vector space): :math:`q + \delta`;
- continuous (SO(2) as a unit complex :math:`(c, s)`): rotate by :math:`\delta`,
  :math:`(c', s') = (\cos\delta\, c - \sin\delta\, s,\; \sin\delta\, c + \cos\delta\, s)`, then
  Pinocchio's first-order renormalisation :math:`(c', s') \cdot (3 - |(c', s')|^2) / 2`;
- planar root (SE(2): :math:`(x, y, \cos\psi, \sin\psi)`, body twist :math:`(u_x, u_y, \omega)`):
  the exponential :math:`\exp(\delta) = (R(\omega), t)` with

  .. math:: t = \frac{1}{\omega}\Big(\begin{bmatrix}-u_y\\ u_x\end{bmatrix}
            - R(\omega)\begin{bmatrix}-u_y\\ u_x\end{bmatrix}\Big)
            \;(\text{or } (u_x, u_y) \text{ when } |\omega| \le 10^{-14}),

  composed on the right: :math:`p' = p + R(\psi)\, t`, :math:`R(\psi') = R(\psi) R(\omega)`.

Every operation is elementwise over the case axis, so a case's result does not depend on
which other cases share the batch.  The tests check it against ``pin.integrate``.
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError

__all__ = ["BatchIntegrator"]

_SMALL_ANGLE = 1e-14  # Pinocchio's threshold in SE(2)'s exp


class BatchIntegrator:
    """Q (+) D for batches on one model's configuration manifold.

    Args:
        model: A Pinocchio model whose joints are revolute, prismatic, continuous, or one
            planar joint.

    Raises:
        ConfigError: a joint kind it cannot integrate (free-flyer, spherical, ...).
    """

    def __init__(self, model) -> None:
        lin_q: list[int] = []
        lin_v: list[int] = []
        so2: list[tuple[int, int]] = []
        self.planar: tuple[int, int] | None = None
        for jid in range(1, model.njoints):
            joint = model.joints[jid]
            name = joint.shortname()
            iq, iv, nq, nv = joint.idx_q, joint.idx_v, joint.nq, joint.nv
            if "Planar" in name:
                self.planar = (iq, iv)
            elif nq == 2 and nv == 1:
                so2.append((iq, iv))
            elif nq == nv == 1:
                lin_q.append(iq)
                lin_v.append(iv)
            else:
                raise ConfigError(
                    f"joint {model.names[jid]!r} of type {name} cannot be integrated in a batch; "
                    "supported: revolute, prismatic, continuous, planar"
                )
        self.nq, self.nv = model.nq, model.nv
        self.lin_q = _as_index(lin_q)
        self.lin_v = _as_index(lin_v)
        self.so2_c = _as_index([iq for iq, _ in so2])
        self.so2_s = _as_index([iq + 1 for iq, _ in so2])
        self.so2_v = _as_index([iv for _, iv in so2])

    def __call__(self, Q: np.ndarray, D: np.ndarray) -> np.ndarray:
        """Configurations Q (N, nq) moved by tangent vectors D (N, nv): a new (N, nq) array."""
        out = np.empty_like(Q)
        if self.lin_q is not None:
            out[:, self.lin_q] = Q[:, self.lin_q] + D[:, self.lin_v]
        if self.so2_c is not None:
            c, s, w = Q[:, self.so2_c], Q[:, self.so2_s], D[:, self.so2_v]
            cw, sw = np.cos(w), np.sin(w)
            oc = cw * c - sw * s
            os_ = sw * c + cw * s
            f = (3.0 - (oc * oc + os_ * os_)) / 2.0
            out[:, self.so2_c] = oc * f
            out[:, self.so2_s] = os_ * f
        if self.planar is not None:
            iq, iv = self.planar
            x0, y0, c0, s0 = Q[:, iq], Q[:, iq + 1], Q[:, iq + 2], Q[:, iq + 3]
            ux, uy, w = D[:, iv], D[:, iv + 1], D[:, iv + 2]
            cv, sv = np.cos(w), np.sin(w)
            small = np.abs(w) <= _SMALL_ANGLE
            if small.any():
                w_safe = np.where(small, 1.0, w)
                tx = np.where(small, ux, (-uy - (-uy * cv - ux * sv)) / w_safe)
                ty = np.where(small, uy, (ux - (-uy * sv + ux * cv)) / w_safe)
            else:
                tx = (-uy - (-uy * cv - ux * sv)) / w
                ty = (ux - (-uy * sv + ux * cv)) / w
            out[:, iq] = (c0 * tx - s0 * ty) + x0
            out[:, iq + 1] = (s0 * tx + c0 * ty) + y0
            out[:, iq + 2] = c0 * cv - s0 * sv
            out[:, iq + 3] = s0 * cv + c0 * sv
        return out


def _as_index(idx: list[int]):
    """None if empty, a slice when consecutive (cheaper basic indexing), else an index array."""
    if not idx:
        return None
    if idx == list(range(idx[0], idx[0] + len(idx))):
        return slice(idx[0], idx[0] + len(idx))
    return np.asarray(idx, dtype=np.intp)
