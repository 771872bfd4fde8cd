"""Super-twisting and classic SMC against Levant's and Moreno-Osorio's results."""

import law_harness as H
import numpy as np
import pytest

from smc_mm.laws import SlidingMode, SmcGains, SuperTwisting, SuperTwistingGains
from smc_mm.laws.super_twisting import super_twisting_gains

L = 10.0
LAM = 5.0


def _delta(t, z, v, u):
    """A matched disturbance with |d delta / dt| <= L (equality at t = 0)."""
    return 2.0 + (L / 3.0) * np.sin(3.0 * t)


def _steady(law, gains, h):
    r = H.run(law, gains, T=2.0, h=h, e0=0.5, delta=_delta)
    tail = r.t > 1.5
    s = r.s[:, 0, 0]
    return np.abs(s[tail]).max(), np.abs(np.diff(s)[tail[1:]] / h).max()


def test_sampled_accuracy_classic_is_order_h_super_twisting_order_h2():
    """Halving h divides steady |s| by ~2 for sign SMC, by ~4 for super-twisting (Levant 1993).

    Bands: ratio in [1.8, 2.2] for order 1, in [3.0, 5.0] for order 2 (the tail maximum of a
    chattering cycle is a noisy statistic: measured 3.4-4.2); super-twisting's
    |sdot| (difference quotient) is itself order h, ratio in [1.6, 2.4].
    """
    smc = SmcGains(lam=LAM, k=8.0, switching="sign")
    st = SuperTwistingGains(lam=LAM, L=L)
    s_smc = [_steady(SlidingMode, smc, h)[0] for h in (1e-3, 5e-4, 2.5e-4)]
    st_runs = [_steady(SuperTwisting, st, h) for h in (1e-3, 5e-4, 2.5e-4)]
    for a, b in zip(s_smc, s_smc[1:]):
        assert 1.8 < a / b < 2.2
    for (a, da), (b, db) in zip(st_runs, st_runs[1:]):
        assert 3.0 < a / b < 5.0
        assert 1.6 < da / db < 2.4
    assert st_runs[0][0] < 0.02 * s_smc[0]  # and far below SMC's at the same h


def _lyapunov(k1, k2):
    """Moreno-Osorio's P, and c = min over directions and rho = +-L of z'Qz / (|z1| sqrt(z'Pz))."""
    P = 0.5 * np.array([[4 * k2 + k1**2, -k1], [-k1, 2.0]])
    ang = np.linspace(0.0, np.pi, 200001)[1:-1]
    Z = np.stack([np.cos(ang), np.sin(ang)])
    c = np.inf
    for rho in (L, -L):
        # -(A'P + PA) for A = [[-k1/2, 1/2], [-(k2 - rho), 0]], formed here from A and P.
        A = np.array([[-k1 / 2, 0.5], [-(k2 - rho), 0.0]])
        Q = -(A.T @ P + P @ A)
        ratio = (Z * (Q @ Z)).sum(0) / (np.abs(Z[0]) * np.sqrt((Z * (P @ Z)).sum(0)))
        c = min(c, ratio.min())
    return P, c


def test_moreno_osorio_gains_meet_their_lyapunov_condition():
    """k2 = m (1 + 2/alpha^2) L with m > 1 makes Q(+-L) positive definite; m < 1 does not."""
    for alpha in (1.0, 1.5, 3.0):
        for m, ok in ((1.05, True), (0.95, False)):
            k1, k2 = super_twisting_gains(L, alpha, m)
            P = 0.5 * np.array([[4 * k2 + k1**2, -k1], [-k1, 2.0]])
            A = np.array([[-k1 / 2, 0.5], [-(k2 - L), 0.0]])
            assert (np.linalg.eigvalsh(-(A.T @ P + P @ A)).min() > 0) == ok


def test_super_twisting_converges_within_the_lyapunov_time_bound():
    """From s(0) = 2.5, |d delta/dt| <= L: V^(1/2) <= V0^(1/2) - c t / 2, and s = 0 before T."""
    alpha, m, h = 3.0, 2.0, 2e-4
    k1, k2 = super_twisting_gains(L, alpha, m)
    P, c = _lyapunov(k1, k2)
    r = H.run(
        SuperTwisting,
        SuperTwistingGains(lam=LAM, L=L, alpha=alpha, margin=m),
        T=3.0,
        h=h,
        e0=0.5,
        delta=_delta,
    )
    s = r.s[:, 0, 0]
    x2 = r.X[:, 0, 0, 0] + _delta(r.t, 0, 0, 0)  # w + delta
    zeta = np.stack([np.sqrt(np.abs(s)) * np.sign(s), x2])
    sqrtV = np.sqrt((zeta * (P @ zeta)).sum(0))
    T = 2 * sqrtV[0] / c
    assert 1.0 < T < 3.0  # the bound says something on this run
    bound = np.maximum(sqrtV[0] - c * r.t / 2, 0.0)
    assert np.all(sqrtV <= bound + 0.02 * sqrtV[0])  # 2 %: the sampling's O(h) residual
    assert np.abs(s[r.t >= T]).max() < 1e-4  # on the surface to O(h^2) (h^2 k2 ~ 1e-6)


def test_below_the_gain_condition_super_twisting_does_not_converge():
    """k2 = 0.8 L under delta = L t (d delta/dt = L): x2 grows without bound, s never settles."""
    gains = SuperTwistingGains(lam=LAM, L=L, margin=0.8 / (1 + 2 / 1.5**2))
    r = H.run(SuperTwisting, gains, T=5.0, h=1e-3, e0=0.5, delta=lambda t, z, v, u: L * t)
    s = r.s[:, 0, 0]
    assert np.abs(s[r.t > 4.0]).min() > 1.0
    # the same disturbance with the Moreno-Osorio gains is rejected
    ok = H.run(
        SuperTwisting,
        SuperTwistingGains(lam=LAM, L=L),
        T=5.0,
        h=1e-3,
        e0=0.5,
        delta=lambda t, z, v, u: L * t,
    )
    assert np.abs(ok.s[ok.t > 4.0, 0, 0]).max() < 1e-3


@pytest.mark.parametrize("which", ["k1", "k2"])
def test_each_super_twisting_term_is_needed(which):
    """Without k1 |s|^(1/2) sign s (k1 -> 0) or the integral w (k2 -> 0): no convergence."""
    gains = (
        SuperTwistingGains(lam=LAM, L=L, alpha=1e-9, margin=1e-18 * 1.1)
        if which == "k1"
        else SuperTwistingGains(lam=LAM, L=L, margin=1e-12)
    )
    if which == "k1":  # k2 kept at its Moreno-Osorio value with k1 ~ 0
        P = SuperTwisting.params(gains, 1)
        P[2] = super_twisting_gains(L)[1]
        r = H.run(SuperTwisting, None, P=P[None], T=3.0, h=1e-3, e0=0.5, delta=_delta)
    else:
        r = H.run(SuperTwisting, gains, T=3.0, h=1e-3, e0=0.5, delta=_delta)
    assert np.abs(r.s[r.t > 2.0, 0, 0]).max() > 0.05
