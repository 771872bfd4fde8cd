r"""The ideal wheel motion along a base path, and the paths a differential drive cannot follow.

Along a base path :math:`(x_r, y_r, \psi_r)(t)` the axle midpoint moves as
:math:`P_r = p_r + R(\psi_r) c` with heading :math:`\theta_r = \psi_r + \beta` (β: the angle of
the base's forward direction in the base frame, 0 when the wheels turn about the base y axis):

.. math::
    V_r = (\cos\theta_r, \sin\theta_r) \cdot \dot P_r, \qquad
    L_r = (-\sin\theta_r, \cos\theta_r) \cdot \dot P_r, \qquad \Omega_r = \dot\psi_r,

and the wheel rates follow from :math:`V_r, \Omega_r` by ``DiffDriveProjection.wheel_rates``.
A path is refused when the base would have to slide sideways (:math:`|L_r|` above 1e-6 m/s: its
yaw does not follow its direction of travel), or when it has a cusp (the forward speed changes
sign) or drives backwards: Kanayama's law is stable for :math:`V_r > 0` only.  The reference
wheel ANGLES (reported, not used by the law) integrate the rates from 0 with the 4th-order
Hermite rule :math:`\int_{t_k}^{t_{k+1}} \omega = \tfrac h2(\omega_k + \omega_{k+1}) +
\tfrac{h^2}{12}(\dot\omega_k - \dot\omega_{k+1})`.
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError

__all__ = ["axle_path_to_root", "check_base_path", "wheel_reference"]

LATERAL_TOL = 1e-6  # [m/s]
SPEED_TOL = 1e-9  # [m/s]


def axle_path_to_root(projection, axle):
    r"""The root frame's path (x, y, yaw) from the path of the axle midpoint and its heading.

    A diff-drive scenario's base path is followed by the axle midpoint :math:`P` with heading
    :math:`\theta` (the unicycle point); the root frame then sits at
    :math:`p = P - R(\psi) c`, :math:`\psi = \theta - \beta`, so
    :math:`\dot p = \dot P - \dot\psi R J c` and
    :math:`\ddot p = \ddot P - \ddot\psi R J c + \dot\psi^2 R c`.  Identity when the axle
    midpoint is the root origin and the wheels turn about the base y axis (the paper robot,
    TIAGo).
    """
    P, V, A = (np.array(x, dtype=float) for x in axle)
    cx, cy = (float(x) for x in projection.axle)
    beta = projection._beta
    if cx == 0.0 and cy == 0.0 and beta == 0.0:
        return type(axle)(P, V, A)
    psi, w, al = P[:, 2] - beta, V[:, 2], A[:, 2]
    c, s = np.cos(psi), np.sin(psi)
    rcx, rcy = c * cx - s * cy, s * cx + c * cy  # R c
    P[:, 0] -= rcx
    P[:, 1] -= rcy
    P[:, 2] = psi
    V[:, 0] += w * rcy  # - w R J c = - w (-rcy, rcx)
    V[:, 1] -= w * rcx
    A[:, 0] += al * rcy + w * w * rcx
    A[:, 1] += -al * rcx + w * w * rcy
    return type(axle)(P, V, A)


def _axle_motion(projection, base):
    """Forward speed, lateral speed, their rates, and the yaw rate/acceleration, (N,) each."""
    p, v, a = (np.asarray(x, dtype=float) for x in base)
    psi, w, al = p[:, 2], v[:, 2], a[:, 2]
    c, s = np.cos(psi), np.sin(psi)
    cx, cy = projection.axle
    rcx, rcy = c * cx - s * cy, s * cx + c * cy
    vx, vy = v[:, 0] - w * rcy, v[:, 1] + w * rcx
    ax = a[:, 0] - al * rcy - w * w * rcx
    ay = a[:, 1] + al * rcx - w * w * rcy
    th = psi + projection._beta
    ch, sh = np.cos(th), np.sin(th)
    V = ch * vx + sh * vy
    L = -sh * vx + ch * vy
    Vd = ch * ax + sh * ay + w * L
    return V, L, Vd, w, al


def _when(t, k: int) -> str:
    return f"t = {float(t[k]):.4f} s"


def check_base_path(projection, t, base) -> None:
    """Refuse a base path a differential drive cannot follow (see the module docs).

    Raises:
        ConfigError: lateral motion, a cusp or backward driving, naming the first time.
    """
    t = np.asarray(t, dtype=float)
    V, L, _, _, _ = _axle_motion(projection, base)
    bad = np.flatnonzero(np.abs(L) > LATERAL_TOL)
    if bad.size:
        k = int(bad[0])
        raise ConfigError(
            f"base path is not feasible for a differential drive at {_when(t, k)}: it moves "
            f"{L[k]:+.3g} m/s sideways at the axle (the base yaw must follow the direction of "
            "travel)"
        )
    back = np.flatnonzero(V < -SPEED_TOL)
    if back.size:
        k = int(back[0])
        ahead = np.flatnonzero(V[:k] > SPEED_TOL)
        if ahead.size:
            j = int(ahead[-1])
            cusp = j + int(np.argmin(np.abs(V[j : k + 1])))  # where the speed passes 0
            raise ConfigError(
                f"base path has a cusp at {_when(t, cusp)}: the forward speed changes sign "
                f"({V[j]:+.3g} m/s before, {V[k]:+.3g} m/s after); Kanayama's law "
                "follows forward motion only (split the path at the cusp)"
            )
        raise ConfigError(
            f"base path drives backwards at {_when(t, k)} (forward speed {V[k]:+.3g} m/s); "
            "Kanayama's law follows forward motion only"
        )


def wheel_reference(projection, t, base):
    """Ideal wheel angles, rates and accelerations, each (N, 2) as (right, left) [rad, /s, /s^2].

    Raises:
        ConfigError: see :func:`check_base_path`.
    """
    t = np.asarray(t, dtype=float)
    check_base_path(projection, t, base)
    V, _, Vd, w, al = _axle_motion(projection, base)
    rates = np.column_stack(projection.wheel_rates(V, w))
    accs = np.column_stack(projection.wheel_rates(Vd, al))
    angles = np.zeros_like(rates)
    if len(t) > 1:
        h = np.diff(t)[:, None]
        inc = 0.5 * h * (rates[:-1] + rates[1:]) + h * h / 12.0 * (accs[:-1] - accs[1:])
        angles[1:] = np.cumsum(inc, axis=0)
    return angles, rates, accs
