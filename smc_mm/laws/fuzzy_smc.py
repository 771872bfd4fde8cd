r"""Adaptive fuzzy sliding mode (the paper's future work; Wang 1994, Yoo and Ham 1998 style).

A fuzzy system learns the unknown part of the dynamics on line, so the switching term only
has to reject what it has not yet learnt.  With :math:`e = z - z_d` and the plant
:math:`\ddot z = u + \delta` (:math:`\delta` the unknown acceleration-level mismatch: the
nominal-vs-plant model error, a payload, disturbances), for every coordinate the law acts on:

.. math::

    s &= \dot e + \lambda e                                                       \\
    u &= \ddot z_d - \lambda \dot e - \hat f(e, \dot e \mid \theta) - k\,\varphi(s/\Phi) \\
    \hat f &= \theta^T \xi(e, \dot e), \qquad
        \xi_{ab} = \frac{\mu_a(e)\,\nu_b(\dot e)}{\sum_{a'}\mu_{a'}(e)\sum_{b'}\nu_{b'}(\dot e)}\\
    \dot\theta &= \gamma\, s\, \xi, \qquad
        \theta_{ab} \in [-\theta_{\max}, \theta_{\max}] \quad\text{(projection)}

**Rule base.**  Rule :math:`(a, b)`: IF :math:`e` is :math:`E_a` AND :math:`\dot e` is
:math:`D_b` THEN :math:`\hat f = \theta_{ab}`, for :math:`a < n_e`, :math:`b < n_{\dot e}`
(the registered law: 5 x 5 = 25 rules; :meth:`FuzzySmc.with_rules` builds other grids).
Singleton fuzzifier, product inference, centre-average defuzzifier (Wang 1994).

**Membership functions.**  The sets :math:`E_a` have centres :math:`c_a = -R_e + a\Delta_e`,
:math:`\Delta_e = 2R_e/(n_e - 1)`, on the universe :math:`[-R_e, R_e]` (inputs outside it are
clipped to it, so the outer sets cover the rest); likewise :math:`D_b` on
:math:`[-R_{\dot e}, R_{\dot e}]`.  ``membership = "triangular"``:
:math:`\mu_a(x) = \max(0, 1 - |x - c_a|/\Delta)` (a partition of unity);
``"gaussian"``: :math:`\mu_a(x) = \exp(-\tfrac12((x - c_a)/(w\Delta))^2)` with the width
:math:`w` as a fraction of the spacing.

**Lyapunov design.**  Let :math:`\theta^*` be the best weights in the projection box and
:math:`\delta = \theta^{*T}\xi + \epsilon` (approximation error :math:`\epsilon`).  Then
:math:`\dot s = \delta - \hat f - k\varphi = (\theta^* - \theta)^T\xi + \epsilon - k\varphi`
and, for

.. math:: V = \tfrac12 s^2 + \frac{1}{2\gamma}\|\theta^* - \theta\|^2, \qquad
          \dot V = s\,\epsilon - k\,s\,\varphi(s/\Phi)

(the adaptation cancels the cross term; the projection only moves :math:`\theta` towards the
box that holds :math:`\theta^*`, so it never increases :math:`V`).  Outside the boundary layer,
with :math:`\varphi = \operatorname{sat}` or :math:`\operatorname{sign}` (``sat`` is the
default here), :math:`\dot V \le -(k - |\epsilon|)|s| < 0` once :math:`k > |\epsilon|`: the
switching gain must cover the approximation error, not the whole mismatch.  Inside the layer
the adaptation keeps integrating :math:`s`, so a slowly varying mismatch is learnt and the
steady error falls below the classic law's :math:`\Phi|\delta|/(k\lambda)`.

The weights are the controller state (``"theta_<a>_<b>"``, one row per rule, per coordinate,
zero at :math:`t_0`), advanced by explicit Euler then clipped to the box.

Units: :math:`\lambda` [1/s]; :math:`k`, :math:`\theta`, :math:`\theta_{\max}` [rad/s^2] (or
[m/s^2] on base x, y); :math:`\Phi` [rad/s]; :math:`\gamma` [1/s^2]; :math:`R_e` [rad] (or [m]);
:math:`R_{\dot e}` [rad/s] (or [m/s]); :math:`w` [-].

References: L.-X. Wang, *Adaptive Fuzzy Systems and Control: Design and Stability
Analysis*, Prentice Hall, 1994.  B. K. Yoo and W. C. Ham, "Adaptive fuzzy sliding mode control
of nonlinear system", IEEE Trans. Fuzzy Systems 6(2), 1998, pp. 315-321.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .._jit import njit
from .._validate import check_str
from .base import Law, clear_outputs
from .gains import BOUNDARY, LAMBDA, SWITCHING_GAIN, LawGains
from .switching import phi

__all__ = ["MEMBERSHIPS", "FuzzySmc", "FuzzySmcGains"]

MEMBERSHIPS = ("triangular", "gaussian")


@dataclass(frozen=True)
class FuzzySmcGains(LawGains):
    """Gains of adaptive fuzzy SMC (a number for every coordinate, or one per coordinate).

    Attributes:
        lam: Surface slope lambda [1/s], > 0.
        k: Switching gain k [rad/s^2 or m/s^2], >= 0 (must cover the approximation error).
        boundary: Boundary Phi [rad/s or m/s], > 0.
        switching: One of ``sign``, ``sat``, ``tanh``, ``sigmoid``, ``arctan``.
        gamma: Adaptation rate gamma [1/s^2], > 0.
        theta_max: Projection box half-width of every weight [rad/s^2 or m/s^2], > 0.
        e_range: Universe half-width R_e of the error input [rad or m], > 0.
        ed_range: Universe half-width R_edot of the rate input [rad/s or m/s], > 0.
        membership: ``"triangular"`` or ``"gaussian"``.
        width: Gaussian width as a fraction of the centre spacing [-], > 0.
    """

    lam: float | tuple[float, ...] = 50.0
    k: float | tuple[float, ...] = 10.0
    boundary: float | tuple[float, ...] = 0.05
    switching: str = "sat"
    gamma: float | tuple[float, ...] = 1000.0
    theta_max: float | tuple[float, ...] = 100.0
    e_range: float | tuple[float, ...] = 0.05
    ed_range: float | tuple[float, ...] = 0.5
    membership: str = "triangular"
    width: float | tuple[float, ...] = 0.6

    LIMITS: ClassVar = {
        "lam": LAMBDA,
        "k": SWITCHING_GAIN,
        "boundary": BOUNDARY,
        **{name: (name, False) for name in ("gamma", "theta_max", "e_range", "ed_range", "width")},
    }

    def check(self) -> None:
        """Refuse an unknown membership shape.

        Raises:
            ConfigError: ``membership`` not one of :data:`MEMBERSHIPS`.
        """
        check_str("membership", self.membership, MEMBERSHIPS)


@njit
def _memberships(shape, width, x, r, k, mu):
    """mu[a] = membership of x (clipped to [-r, r]) in set a of k on [-r, r]; returns their sum.

    A triangular set farther than one spacing from x gets 0 without the division (the
    rounded |x - c_a| / spacing is at least 1 then, so the formula gives 0 too).
    """
    d = 2.0 * r / (k - 1.0)
    xc = r if x > r else (-r if x < -r else x)
    total = 0.0
    for a in range(k):
        p = xc - (-r + a * d)
        if shape == 0.0:
            if abs(p) >= d:
                m = 0.0
            else:
                m = 1.0 - abs(p / d)
                m = m if m > 0.0 else 0.0
        else:
            z = p / d
            z = z / width
            m = math.exp(-0.5 * z * z)
        mu[a] = m
        total += m
    return total


@njit
def _in_box(Xn, tmax):
    """Whether every weight of a lane (n_rules, nv) lies in its box (so is finite), none -0."""
    bad = 0
    for r in range(Xn.shape[0]):
        for c in range(Xn.shape[1]):
            x = Xn[r, c]
            bad += (not abs(x) <= tmax[c]) | ((x == 0.0) & (math.copysign(1.0, x) < 0.0))
    return bad == 0


@njit
def _step(e, ed, zdd, P, X, h, cols, u, s):
    r"""Kernel (see module docs).

    With triangular sets at most two sets of each input have a non-zero grade, so most rules
    have :math:`\xi_{ab} = 0`; their terms are skipped when that cannot change a bit: the
    skipped products are exactly +-0 (finite weights, finite :math:`1/\sum\sum` and
    adaptation step) and a sum that starts at +0 never becomes -0, so adding them changes
    nothing; the skipped weights' Euler step adds +-0 to a weight inside the box that is not
    -0, and the projection keeps it.  Otherwise (Gaussian sets, a non-finite value, a weight
    outside the box or -0) every rule is evaluated.
    """
    ne = int(P[0, 10, 0])
    nd = int(P[0, 11, 0])
    mu = np.empty(ne)
    nu = np.empty(nd)
    for n in range(e.shape[0]):
        clear_outputs(u, s, n)
        clean = -1  # lane n's weights in their box and not -0: unknown yet
        for c in cols:
            lam = P[n, 0, c]
            shape = P[n, 8, c]
            width = P[n, 9, c]
            se = _memberships(shape, width, e[n, c], P[n, 6, c], ne, mu)
            sd = _memberships(shape, width, ed[n, c], P[n, 7, c], nd, nu)
            inv = 1.0 / (se * sd)
            si = ed[n, c] + lam * e[n, c]
            s[n, c] = si
            g = h * P[n, 4, c] * si * inv
            tmax = P[n, 5, c]
            sparse = shape == 0.0 and inv - inv == 0.0 and g - g == 0.0
            if sparse and clean < 0:
                clean = 1 if _in_box(X[n], P[n, 5]) else 0
            sparse = sparse and clean == 1
            fhat = 0.0
            for a in range(ne):
                if sparse and mu[a] == 0.0:
                    continue
                for b in range(nd):
                    if sparse and nu[b] == 0.0:
                        continue
                    fhat += X[n, a * nd + b, c] * (mu[a] * nu[b] * inv)
            u[n, c] = (
                zdd[n, c] - lam * ed[n, c] - fhat - P[n, 1, c] * phi(P[n, 3, c], si * P[n, 2, c])
            )
            for a in range(ne):
                if sparse and mu[a] == 0.0:
                    continue
                for b in range(nd):
                    if sparse and nu[b] == 0.0:
                        continue
                    r = a * nd + b
                    th = X[n, r, c] + g * (mu[a] * nu[b])
                    X[n, r, c] = tmax if th > tmax else (-tmax if th < -tmax else th)


class FuzzySmc(Law):
    """Adaptive fuzzy sliding mode on a 5 x 5 rule grid (see module docs).

    Parameter rows: ``lambda, k, 1/Phi, switching code, gamma, theta_max, e_range,
    ed_range, membership code, width, n_e, n_edot``.  State: one weight per rule.
    """

    name = "fuzzy_smc"
    gains_type = FuzzySmcGains
    gain_keys = {
        "lambda": "lam",
        "k": "k",
        "boundary": "boundary",
        "gamma": "gamma",
        "theta_max": "theta_max",
        "e_range": "e_range",
        "ed_range": "ed_range",
        "width": "width",
    }
    sets: tuple[int, int] = (5, 5)
    state_names = tuple(f"theta_{a}_{b}" for a in range(5) for b in range(5))

    @classmethod
    def with_rules(cls, n_e: int, n_ed: int) -> type[FuzzySmc]:
        """The same law on an n_e x n_ed rule grid (each >= 2 sets)."""
        from .._validate import check_int

        n_e = check_int("n_e", n_e, minimum=2)
        n_ed = check_int("n_ed", n_ed, minimum=2)
        names = tuple(f"theta_{a}_{b}" for a in range(n_e) for b in range(n_ed))
        return type(cls.__name__, (cls,), {"sets": (n_e, n_ed), "state_names": names})

    @classmethod
    def params(cls, gains: FuzzySmcGains, nv: int) -> np.ndarray:
        """The parameter rows (12, nv) listed in the class docs."""
        lam, k = gains.rows(nv, "lam", "k")
        adapt = gains.rows(nv, "gamma", "theta_max", "e_range", "ed_range")
        (width,) = gains.rows(nv, "width")
        shape = np.full(nv, float(MEMBERSHIPS.index(gains.membership)))
        sets = [np.full(nv, float(n)) for n in cls.sets]
        return np.stack([lam, k, *gains.switching_rows(nv), *adapt, shape, width, *sets])

    step = staticmethod(_step)
