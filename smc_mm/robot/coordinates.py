r"""Tracked coordinates versus Pinocchio's configuration and velocity.

The controller tracks one scalar coordinate :math:`z_i` per velocity entry of the model:

- a revolute or prismatic joint (``nq = nv = 1``): :math:`z = q`, :math:`\dot z = v`;
- a continuous joint (``nq = 2``: :math:`\cos\theta, \sin\theta`): :math:`z = \theta`
  (from ``arctan2``, in :math:`(-\pi, \pi]`), :math:`\dot z = v`;
- the planar root (``nq = 4``, ``nv = 3``): :math:`z = (x, y, \psi)` in the WORLD frame, while
  Pinocchio's :math:`v = (v_x, v_y, \omega)` is in the base's LOCAL frame, so

  .. math::
     \begin{bmatrix}\dot x\\ \dot y\end{bmatrix} = R(\psi) \begin{bmatrix}v_x\\ v_y\end{bmatrix},
     \qquad
     \dot v_{xy} = R(\psi)^T \ddot{p}_{xy} - \omega J v_{xy},
     \quad J = \begin{bmatrix}0 & -1\\ 1 & 0\end{bmatrix}.

Angular coordinates (yaw, continuous joints) are compared with :func:`wrap_angle`, which
maps differences to :math:`[-\pi, \pi)`.
Every function here accepts a single state (1-D) or a batch (shape ``(N, nq)``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError

__all__ = ["CoordinateMap", "wrap_angle"]


def wrap_angle(a):
    r"""Wrap angles [rad] to :math:`[-\pi, \pi)`."""
    return (np.asarray(a) + np.pi) % (2.0 * np.pi) - np.pi


@dataclass(frozen=True)
class CoordinateMap:
    """Index tables that map Pinocchio's (q, v) to tracked coordinates and back.

    Attributes:
        nq: Configuration size.
        nv: Velocity size (= number of tracked coordinates).
        q_lin: q indices copied straight into z.
        z_lin: z indices that receive them.
        cos_idx, sin_idx: q indices of the (cos, sin) pairs of angular coordinates.
        z_ang: z indices of those angles.
        planar: ``(q_start, v_start)`` of the planar root joint, or ``None``.
        angular: boolean mask over z of coordinates compared modulo 2 pi.
    """

    nq: int
    nv: int
    q_lin: np.ndarray
    z_lin: np.ndarray
    cos_idx: np.ndarray
    sin_idx: np.ndarray
    z_ang: np.ndarray
    planar: tuple[int, int] | None
    angular: np.ndarray

    @classmethod
    def from_model(cls, model) -> CoordinateMap:
        """Build the tables from a Pinocchio model.

        Raises:
            ConfigError: the model has a joint kind smc_mm cannot track (free-flyer, spherical).
        """
        q_lin: list[int] = []
        z_lin: list[int] = []
        cos_idx: list[int] = []
        sin_idx: list[int] = []
        z_ang: list[int] = []
        planar = None
        for jid in range(1, model.njoints):
            joint = model.joints[jid]
            iq, iv, nq, nv = joint.idx_q, joint.idx_v, joint.nq, joint.nv
            name = joint.shortname()
            if nq == nv and nv >= 1 and "Spherical" not in name and "FreeFlyer" not in name:
                q_lin += list(range(iq, iq + nq))
                z_lin += list(range(iv, iv + nv))
            elif nq == 2 and nv == 1:  # continuous (revolute unbounded)
                cos_idx.append(iq)
                sin_idx.append(iq + 1)
                z_ang.append(iv)
            elif "Planar" in name:
                if planar is not None:
                    raise ConfigError("a model may have at most one planar joint")
                planar = (iq, iv)
                q_lin += [iq, iq + 1]
                z_lin += [iv, iv + 1]
                cos_idx.append(iq + 2)
                sin_idx.append(iq + 3)
                z_ang.append(iv + 2)
            else:
                raise ConfigError(
                    f"joint {model.names[jid]!r} of type {name} is not supported; "
                    "supported: revolute, prismatic, continuous, planar root"
                )
        angular = np.zeros(model.nv, dtype=bool)
        angular[z_ang] = True
        as_idx = lambda x: np.asarray(x, dtype=np.intp)  # noqa: E731
        return cls(
            nq=model.nq,
            nv=model.nv,
            q_lin=as_idx(q_lin),
            z_lin=as_idx(z_lin),
            cos_idx=as_idx(cos_idx),
            sin_idx=as_idx(sin_idx),
            z_ang=as_idx(z_ang),
            planar=planar,
            angular=angular,
        )

    def joint_segments(self) -> tuple[tuple[int, int, int], ...] | None:
        """The layout after an optional planar root at (0, 0), for per-step float code.

        Returns ``((kind, q_start, q_stop), ...)`` in z order for the joints after the base:
        kind 0 is a run of 1-dof joints (z = q[q_start:q_stop]), kind 1 one continuous joint
        (z = atan2(q[q_start + 1], q[q_start])); or ``None`` when the planar root is not the
        first joint (no float fast path).
        """
        start_q = 0
        if self.planar is not None:
            if self.planar != (0, 0):
                return None
            start_q = 4
        cont = {int(c) for c in self.cos_idx} - ({2} if self.planar is not None else set())
        segments: list[tuple[int, int, int]] = []
        i = start_q
        run = i
        while i < self.nq:
            if i in cont:
                if run < i:
                    segments.append((0, run, i))
                segments.append((1, i, i + 2))
                i += 2
                run = i
            else:
                i += 1
        if run < self.nq:
            segments.append((0, run, self.nq))
        return tuple(segments)

    # -- q, v -> z, zdot -------------------------------------------------------------
    def coordinates(self, q: np.ndarray) -> np.ndarray:
        """Tracked coordinates z [m or rad] of configuration(s) q."""
        q = np.asarray(q, dtype=float)
        z = np.empty(q.shape[:-1] + (self.nv,))
        z[..., self.z_lin] = q[..., self.q_lin]
        z[..., self.z_ang] = np.arctan2(q[..., self.sin_idx], q[..., self.cos_idx])
        return z

    def rates(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Coordinate rates zdot [m/s or rad/s] from Pinocchio velocities v."""
        q = np.asarray(q, dtype=float)
        zd = np.array(v, dtype=float, copy=True)
        if self.planar is not None:
            iq, iv = self.planar
            c, s = q[..., iq + 2], q[..., iq + 3]
            vx, vy = zd[..., iv].copy(), zd[..., iv + 1].copy()
            zd[..., iv] = c * vx - s * vy
            zd[..., iv + 1] = s * vx + c * vy
        return zd

    def tangent_acceleration(self, q: np.ndarray, v: np.ndarray, zdd: np.ndarray) -> np.ndarray:
        """Pinocchio acceleration dv/dt that realises coordinate accelerations zdd."""
        q = np.asarray(q, dtype=float)
        v = np.asarray(v, dtype=float)
        a = np.array(zdd, dtype=float, copy=True)
        if self.planar is not None:
            iq, iv = self.planar
            c, s = q[..., iq + 2], q[..., iq + 3]
            ax, ay = a[..., iv].copy(), a[..., iv + 1].copy()
            w = v[..., iv + 2]
            a[..., iv] = c * ax + s * ay + w * v[..., iv + 1]
            a[..., iv + 1] = -s * ax + c * ay - w * v[..., iv]
        return a

    def coordinate_accelerations(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        """Coordinate accelerations zdd from Pinocchio's (q, v, dv/dt) (inverse of the above)."""
        q = np.asarray(q, dtype=float)
        v = np.asarray(v, dtype=float)
        a = np.asarray(a, dtype=float)
        zdd = np.array(a, copy=True)
        if self.planar is not None:
            iq, iv = self.planar
            c, s = q[..., iq + 2], q[..., iq + 3]
            w = v[..., iv + 2]
            bx = a[..., iv] - w * v[..., iv + 1]
            by = a[..., iv + 1] + w * v[..., iv]
            zdd[..., iv] = c * bx - s * by
            zdd[..., iv + 1] = s * bx + c * by
        return zdd

    # -- z, zdot -> q, v -------------------------------------------------------------
    def configuration(self, z: np.ndarray) -> np.ndarray:
        """Configuration(s) q for tracked coordinates z."""
        z = np.asarray(z, dtype=float)
        q = np.empty(z.shape[:-1] + (self.nq,))
        q[..., self.q_lin] = z[..., self.z_lin]
        ang = z[..., self.z_ang]
        q[..., self.cos_idx] = np.cos(ang)
        q[..., self.sin_idx] = np.sin(ang)
        return q

    def velocity(self, z: np.ndarray, zd: np.ndarray) -> np.ndarray:
        """Pinocchio velocities v for coordinates z and rates zdot."""
        z = np.asarray(z, dtype=float)
        v = np.array(zd, dtype=float, copy=True)
        if self.planar is not None:
            _, iv = self.planar
            psi = z[..., iv + 2]
            c, s = np.cos(psi), np.sin(psi)
            xd, yd = v[..., iv].copy(), v[..., iv + 1].copy()
            v[..., iv] = c * xd + s * yd
            v[..., iv + 1] = -s * xd + c * yd
        return v

    def error(self, z: np.ndarray, z_ref: np.ndarray) -> np.ndarray:
        """Tracking error z - z_ref, angular coordinates wrapped to [-pi, pi)."""
        e = np.asarray(z, dtype=float) - np.asarray(z_ref, dtype=float)
        if self.z_ang.size:
            e[..., self.z_ang] = wrap_angle(e[..., self.z_ang])
        return e
