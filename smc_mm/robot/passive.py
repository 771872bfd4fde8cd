r"""Passive joint dynamics: the URDF's ``<dynamics damping friction>`` as a joint torque.

Per velocity coordinate :math:`i` with viscous damping :math:`b_i` [N s/m or N m s/rad] and
Coulomb friction :math:`F_i` [N or N m] (Pinocchio's ``model.damping`` and ``model.friction``,
filled by its URDF parser), the passive torque is

.. math:: \tau_{p,i}(v) = -b_i v_i - F_i \tanh(v_i / v_s),

and the plant obeys :math:`M(q)\dot v + h(q, v) = \tau + \tau_p(v)`.

**The regularisation.** Exact Coulomb friction :math:`-F_i\,\mathrm{sign}(v_i)` with stiction
(the joint held while :math:`|\tau_i| \le F_i`) is a set-valued law that an explicit step cannot
follow.  The :math:`\tanh` with the regularisation speed :math:`v_s` [rad/s or m/s] (default
:data:`DEFAULT_FRICTION_SPEED`) is used instead; its error against the exact law is
:math:`F_i(1 - \tanh(|v_i|/v_s)) \le 2 F_i e^{-2|v_i|/v_s}`, below 2 % of :math:`F_i` once
:math:`|v_i| > 2 v_s`.  What it changes, in closed form (a block of mass :math:`m`):

- *stopping*: from :math:`v_0` the exact law stops at :math:`t^* = m v_0 / F`; the
  regularised block reaches :math:`v` at :math:`t(v) = (m v_s / F)\ln(\sinh(v_0/v_s) /
  \sinh(v/v_s))`, within :math:`m v_s / F` of :math:`t^*` at :math:`v = v_s`, then decays
  exponentially with time constant :math:`m v_s / F`;
- *holding*: under a force :math:`f < F` the exact law holds the block; the regularised one
  lets it creep at :math:`v = v_s\,\mathrm{artanh}(f / F)`.

**Its effect on the step.**  Near :math:`v = 0` the passive torque is a viscous term of
stiffness :math:`c_i = b_i + F_i / v_s` (in general the slope :math:`c_i(v) = b_i + (F_i/v_s)
\mathrm{sech}^2(v_i/v_s)`, :meth:`PassiveDynamics.slope`).  URDF values can make it stiff:
TIAGo's wrist (1 N m s/rad, 1 N m on about 3e-4 kg m^2) has :math:`h\,c/I \approx 70` at
1 kHz with :math:`v_s` = 0.05 rad/s, far beyond what an explicit step survives (unstable
beyond 2, overshooting beyond 1).  Hence:

- under the semi-implicit Euler step the plant integrates the passive term *linearly
  implicitly*, :math:`(M + hC(v))\dot v = \tau + \tau_p(v) - h(q, v)`
  (:mod:`smc_mm.engine.dynamics`): unconditionally stable for this dissipative term, a
  viscous mode decays by :math:`1/(1 + h b/m)` a step (backward Euler), and the fixed points
  (the holding creep) are those of the continuous law;
- under RK4 it is explicit: :meth:`PassiveDynamics.check_step` computes the step number
  :math:`\rho = h\,\lambda_{max}(M^{-1} C)` at the initial configuration and refuses a run
  above :data:`STEP_BOUND` = 1, naming the coordinate and the smallest :math:`v_s` (or the
  number of substeps) that passes.

The torque is one compiled kernel (:func:`smc_mm._jit.njit`) over (N, nv) velocities, the same
code for a single run (N = 1) and a batch: every element calls the same libm ``tanh``, so a
lane's bits do not depend on N.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .._jit import njit
from .._linalg import cholesky_solve
from ..errors import ConfigError

__all__ = [
    "DEFAULT_FRICTION_SPEED",
    "PASSIVE_MODES",
    "STEP_BOUND",
    "PassiveDynamics",
    "accumulate_passive",
    "implicit_passive",
    "passive_torque",
]

DEFAULT_FRICTION_SPEED = 0.05
"""Default regularisation speed :math:`v_s` of Coulomb friction [rad/s or m/s]."""

STEP_BOUND = 1.0
r"""Largest step number :math:`h\,\lambda_{max}(M^{-1}C)` accepted (no overshoot) [-]."""

PASSIVE_MODES = ("urdf", "none")
"""``[plant] passive`` / ``[nominal] passive``: the URDF's damping and friction, or neither."""


@njit
def _torque_kernel(V, b, F, vs, out):  # pragma: no cover - compiled
    n, m = V.shape
    for i in range(n):
        for j in range(m):
            v = V[i, j]
            out[i, j] = -b[j] * v - F[j] * math.tanh(v / vs)


@njit
def accumulate_passive(V, b, F, vs, sign, out):  # pragma: no cover - compiled
    """Out += sign * tau_p(V) for (N, nv) arrays V, out (compiled; the engine's hot path)."""
    n, m = V.shape
    for i in range(n):
        for j in range(m):
            v = V[i, j]
            out[i, j] += sign * (-b[j] * v - F[j] * math.tanh(v / vs))


@njit
def _slope_kernel(V, b, F, vs, out):  # pragma: no cover - compiled
    n, m = V.shape
    for i in range(n):
        for j in range(m):
            th = math.tanh(V[i, j] / vs)
            out[i, j] = b[j] + F[j] / vs * (1.0 - th * th)


@njit
def implicit_passive(Mu, a, v, b, F, vs, h, out):  # pragma: no cover - compiled
    """Out = (M + h C(v))^-1 M a, M from its upper triangle Mu, by Cholesky (compiled).

    ``out`` may be ``a`` itself: a is read only before out is written.
    """
    n = a.shape[0]
    K = np.empty((n, n))
    y = np.empty(n)
    for i in range(n):
        for j in range(n):
            K[i, j] = Mu[i, j] if j >= i else Mu[j, i]
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += K[i, j] * a[j]
        y[i] = s
    for i in range(n):
        th = math.tanh(v[i] / vs)
        K[i, i] += h * (b[i] + F[i] / vs * (1.0 - th * th))
    cholesky_solve(K, n, y, out)


def passive_torque(V, damping, friction, friction_speed: float, out=None) -> np.ndarray:
    r""":math:`\tau_p = -b\,v - F\tanh(v / v_s)` for velocities V of shape (N, nv) or (nv,).

    Args:
        V: Velocities [rad/s or m/s], (N, nv) or (nv,).
        damping: b (nv,) [N s/m or N m s/rad].
        friction: F (nv,) [N or N m].
        friction_speed: v_s [rad/s or m/s], > 0.
        out: Optional array of V's shape to write into.

    Returns:
        The passive torque [N or N m], V's shape.
    """
    V = np.asarray(V, dtype=float)
    V2 = np.ascontiguousarray(V.reshape(-1, V.shape[-1]))
    res = np.empty_like(V2) if out is None else out.reshape(V2.shape)
    _torque_kernel(
        V2,
        np.ascontiguousarray(damping, dtype=float),
        np.ascontiguousarray(friction, dtype=float),
        float(friction_speed),
        res,
    )
    return res.reshape(V.shape) if out is None else out


def _nonnegative(label: str, names: Sequence[str], x) -> tuple[float, ...]:
    arr = np.asarray(x, dtype=float).reshape(-1)
    if len(arr) != len(names):
        raise ConfigError(f"{label} has {len(arr)} entries for {len(names)} coordinates")
    for name, value in zip(names, arr.tolist()):
        if not (math.isfinite(value) and value >= 0.0):
            raise ConfigError(f"{label} of {name} must be a finite number >= 0, got {value!r}")
    return tuple(arr.tolist())


def _round_up(x: float) -> float:
    """X rounded up to 3 significant digits (a printed bound that still passes)."""
    scale = 10.0 ** (math.floor(math.log10(x)) - 2)
    return math.ceil(x / scale) * scale


@dataclass(frozen=True)
class PassiveDynamics:
    """Viscous damping and regularised Coulomb friction per velocity coordinate.

    Attributes:
        names: One name per velocity coordinate.
        damping: b per coordinate [N s/m or N m s/rad], >= 0.
        friction: F per coordinate [N or N m], >= 0.
        friction_speed: Regularisation speed v_s [rad/s or m/s], > 0.
    """

    names: tuple[str, ...]
    damping: tuple[float, ...]
    friction: tuple[float, ...]
    friction_speed: float = DEFAULT_FRICTION_SPEED

    def __post_init__(self) -> None:
        names = tuple(str(n) for n in self.names)
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "damping", _nonnegative("damping", names, self.damping))
        object.__setattr__(self, "friction", _nonnegative("friction", names, self.friction))
        vs = self.friction_speed
        if isinstance(vs, bool) or not isinstance(vs, (int, float)) or not vs > 0 or vs == math.inf:
            raise ConfigError(
                f"friction_speed must be a finite number > 0 [rad/s or m/s], got {vs!r}"
            )
        object.__setattr__(self, "friction_speed", float(vs))
        object.__setattr__(self, "_b", np.array(self.damping))
        object.__setattr__(self, "_F", np.array(self.friction))

    @classmethod
    def none(cls, names: Sequence[str]) -> PassiveDynamics:
        """No passive dynamics on the coordinates ``names``."""
        zeros = (0.0,) * len(names)
        return cls(tuple(names), zeros, zeros)

    @classmethod
    def from_model(
        cls,
        model,
        names: Sequence[str],
        mode: str = "urdf",
        friction_speed: float = DEFAULT_FRICTION_SPEED,
    ) -> PassiveDynamics:
        """From a Pinocchio model's ``damping`` and ``friction`` (``mode="urdf"``) or none.

        Raises:
            ConfigError: ``mode`` is not one of :data:`PASSIVE_MODES`.
        """
        if mode not in PASSIVE_MODES:
            raise ConfigError(f"passive {mode!r} unknown; valid: {', '.join(PASSIVE_MODES)}")
        if mode == "none":
            return cls(tuple(names), (0.0,) * len(names), (0.0,) * len(names), friction_speed)
        return cls(
            tuple(names),
            np.asarray(model.damping, dtype=float),
            np.asarray(model.friction, dtype=float),
            friction_speed,
        )

    @property
    def is_zero(self) -> bool:
        """True when no coordinate has damping or friction."""
        return not (any(self.damping) or any(self.friction))

    @property
    def nv(self) -> int:
        """Number of velocity coordinates."""
        return len(self.names)

    def torque(self, V, out=None) -> np.ndarray:
        """Passive torque [N or N m] at velocities V, (N, nv) or (nv,) (see module docs)."""
        return passive_torque(V, self._b, self._F, self.friction_speed, out)

    def accumulate(self, V: np.ndarray, out: np.ndarray, sign: float = 1.0) -> None:
        """Out += sign * tau_p(V) in place, for C-contiguous float arrays V, out of shape (N, nv).

        The same elementwise formula as :meth:`torque` (no temporary): the engine's hot path.
        """
        accumulate_passive(V, self._b, self._F, self.friction_speed, float(sign), out)

    def power(self, V) -> np.ndarray:
        r"""Power of the passive torque :math:`\tau_p \cdot v` [W] (<= 0), per row of V."""
        V = np.asarray(V, dtype=float)
        return np.sum(self.torque(V) * V, axis=-1)

    def slope(self, V) -> np.ndarray:
        r"""Slope :math:`c_i(v) = b_i + (F_i/v_s)\,\mathrm{sech}^2(v_i/v_s)` of -tau_p, (N, nv).

        The derivative :math:`-\partial\tau_{p,i}/\partial v_i` at velocities V (N, nv) or
        (nv,) [N s/m or N m s/rad]: the matrix C of the linearly implicit step.
        """
        V2 = np.ascontiguousarray(np.atleast_2d(np.asarray(V, dtype=float)))
        out = np.empty_like(V2)
        _slope_kernel(V2, self._b, self._F, self.friction_speed, out)
        return out

    def implicit(self, M_upper: np.ndarray, a: np.ndarray, v: np.ndarray, h: float, out) -> None:
        r"""Out = :math:`(M + h C(v))^{-1} M a`: the linearly implicit passive step (one lane).

        Args:
            M_upper: M(q) with at least its upper triangle filled (Pinocchio's ``crba``).
            a: The explicit acceleration ABA(q, v, tau + tau_p(v)) (nv,).
            v: The step's velocity (nv,).
            h: Plant step [s].
            out: (nv,) array written in place (may be ``a`` itself).
        """
        implicit_passive(
            np.asarray(M_upper), np.array(a, dtype=float), np.asarray(v, dtype=float),
            self._b, self._F, self.friction_speed, float(h), out,
        )  # fmt: skip

    @property
    def stiffness(self) -> np.ndarray:
        """Stiffness c = b + F / v_s per coordinate: -d tau_p / dv at v = 0 [N s/m or N m s/rad]."""
        return self._b + self._F / self.friction_speed

    def step_number(self, M: np.ndarray, h: float) -> float:
        r""":math:`\rho = h\,\lambda_{max}(M^{-1} C)` for the mass matrix M and step h [s]."""
        c = self.stiffness
        if not c.any():
            return 0.0
        L = np.linalg.cholesky(np.asarray(M, dtype=float))
        Li = np.linalg.inv(L)
        sym = Li @ np.diag(c) @ Li.T  # same spectrum as M^-1 C
        return float(h * np.linalg.eigvalsh(sym).max())

    def check_step(self, M: np.ndarray, h: float, substeps: int = 1, what: str = "") -> float:
        """Refuse a plant step h / substeps whose step number exceeds :data:`STEP_BOUND`.

        Args:
            M: Mass matrix at the initial configuration (nv, nv).
            h: Control period [s].
            substeps: Plant steps per control period.
            what: Prefix of the message (e.g. the scenario file).

        Returns:
            The step number rho [-].

        Raises:
            ConfigError: rho > STEP_BOUND; names the coordinate, its damping, friction and
                v_s, and the smallest v_s and the number of substeps that would pass.
        """
        dt = h / substeps
        rho = self.step_number(M, dt)
        if rho <= STEP_BOUND:
            return rho
        minv = np.diag(np.linalg.inv(M))
        worst = int(np.argmax(self.stiffness * minv))
        b, F = self.damping[worst], self.friction[worst]
        need_sub = substeps * math.ceil(rho / STEP_BOUND)
        fix = f"at least {need_sub} substeps"
        room = STEP_BOUND / (dt * minv[worst]) - b
        if F > 0 and room > 0:
            fix = f"friction_speed >= {_round_up(F / room):g} or {fix}"
        raise ConfigError(
            f"{what}passive dynamics too stiff for the plant step {dt:g} s: "
            f"h lambda_max(M^-1 C) = {rho:.3g} > {STEP_BOUND:g}, mostly {self.names[worst]} "
            f"(damping {b:g}, friction {F:g}, friction_speed {self.friction_speed:g}); "
            f"use {fix}"
        )

    def describe(self) -> dict:
        """Plain data: v_s and, per coordinate with any, its damping and friction."""
        return {
            "friction_speed": self.friction_speed,
            "joints": {
                n: {"damping": b, "friction": F}
                for n, b, F in zip(self.names, self.damping, self.friction)
                if b or F
            },
        }
