"""Adaptive-gain and adaptive fuzzy sliding modes against their design (double integrator)."""

import law_harness as H
import numpy as np

from smc_mm.laws import (
    AdaptiveSmc,
    AdaptiveSmcGains,
    FuzzySmc,
    FuzzySmcGains,
    SlidingMode,
    SmcGains,
)

D = 3.0  # constant matched disturbance [rad/s^2]
LAM = 5.0


def _constant(t, z, v, u):
    return D


def test_fixed_small_gain_loses_the_surface_adaptive_holds_it():
    """Under delta = 3 > k = 0.5: fixed-gain SMC drifts off (s ~ (d - k) t), adaptive holds."""
    fixed = H.run(
        SlidingMode,
        SmcGains(lam=LAM, k=0.5, switching="sign"),
        T=6.0,
        h=1e-3,
        e0=0.2,
        delta=_constant,
    )
    gains = AdaptiveSmcGains(
        lam=LAM,
        gamma=200.0,
        eps=0.05,
        leak=5.0,
        k0=0.5,
        k_min=0.5,
        k_max=20.0,
        switching="sign",
        boundary=1.0,
    )
    ada = H.run(AdaptiveSmc, gains, T=6.0, h=1e-3, e0=0.2, delta=_constant)
    assert fixed.s[-1, 0, 0] > 0.9 * (D - 0.5) * 6.0
    tail = ada.t > 3.0
    assert np.abs(ada.s[tail, 0, 0]).max() < 0.1
    assert np.abs(ada.e[tail, 0, 0]).max() < 0.02


def test_adaptive_gain_settles_near_the_disturbance_within_its_margin():
    """Past the transient |k - |d|| <= m = (gamma eps + r) sqrt(2 eps / r), r = leak (|d| - k_min).

    Also |s| <= sqrt(eps^2 + m^2 / gamma) (both the module's continuous-time bounds; sampling at
    h = 1e-3 adds O(h), covered by 10 %), and k_min <= k <= k_max at every step.
    """
    gamma, eps, leak, k_min, k_max = 200.0, 0.05, 5.0, 0.5, 20.0
    gains = AdaptiveSmcGains(
        lam=LAM,
        gamma=gamma,
        eps=eps,
        leak=leak,
        k0=k_min,
        k_min=k_min,
        k_max=k_max,
        switching="sign",
        boundary=1.0,
    )
    r = H.run(AdaptiveSmc, gains, T=10.0, h=1e-3, e0=0.2, delta=_constant)
    k = r.X[:, 0, 0, 0]
    rate = leak * (D - k_min)
    m = (gamma * eps + rate) * np.sqrt(2 * eps / rate)
    tail = r.t > 5.0
    assert np.abs(k[tail] - D).max() <= 1.1 * m
    assert k[tail].min() < D < k[tail].max()  # it cycles around |d|, not above it
    assert np.abs(r.s[tail, 0, 0]).max() <= 1.1 * np.sqrt(eps**2 + m**2 / gamma)
    assert k.min() >= k_min and k.max() <= k_max


def test_without_band_and_leakage_the_gain_only_grows_to_its_bound():
    """Huang et al.'s law (eps = sigma = 0): sampled |s| never vanishes, k climbs to k_max only."""
    gains = AdaptiveSmcGains(
        lam=LAM,
        gamma=200.0,
        eps=0.0,
        leak=0.0,
        k0=0.5,
        k_min=0.5,
        k_max=20.0,
        switching="sign",
        boundary=1.0,
    )
    r = H.run(AdaptiveSmc, gains, T=6.0, h=1e-3, e0=0.2, delta=_constant)
    k = r.X[:, 0, 0, 0]
    assert np.all(np.diff(k) >= 0.0)
    assert k[-1] == 20.0


def test_leakage_shrinks_the_gain_in_ideal_sliding():
    """Plestan's -gamma |s| vanishes as s -> 0; the leakage alone brings k from k0 = 15 to ~|d|.

    In the layer (Phi = 0.05) s = Phi d / k ~ 0.01 < eps, so with gamma = 1 Plestan's term
    moves k by ~0.04 in 4 s; a leakage of 5 /s takes it down to where s reaches eps, k ~ |d|.
    """
    common = dict(lam=LAM, gamma=1.0, eps=0.05, k0=15.0, k_min=0.5, k_max=20.0)
    runs = {
        leak: H.run(
            AdaptiveSmc,
            AdaptiveSmcGains(**common, leak=leak, switching="sat", boundary=0.05),
            T=4.0,
            h=1e-3,
            e0=0.0,
            delta=_constant,
        ).X[-1, 0, 0, 0]
        for leak in (0.0, 5.0)
    }
    assert runs[0.0] > 14.0  # inside the band, the layer holds s ~ Phi d / k ~ 0: no decrease
    assert abs(runs[5.0] - D) < 1.0


# -- adaptive fuzzy -------------------------------------------------------------------------


M_PAYLOAD, G0 = 0.5, 9.81


def _payload(t, z, v, u):
    """Plant (1 + m) z'' + m g0 sin z = tau, controller's model z'' = tau: delta = z'' - u."""
    return -(M_PAYLOAD * u + M_PAYLOAD * G0 * np.sin(z)) / (1 + M_PAYLOAD)


def _sine(t):
    return 0.5 * np.sin(2 * t), np.cos(2 * t), -2 * np.sin(2 * t)


def test_fuzzy_smc_beats_classic_under_an_unknown_payload():
    """At equal lambda, k, Phi, switching: steady RMS error of fuzzy SMC < 1/3 of the classic one's.

    Measured: classic 2.4e-3 rad, fuzzy 1.9e-4 rad (the switching term no longer has to reject
    the payload's ~1.6 rad/s^2: the fuzzy system learns it).
    """
    common = dict(lam=10.0, k=2.0, boundary=0.05, switching="sat")
    classic = H.run(
        SlidingMode, SmcGains(**common), T=6.0, h=1e-3, e0=0.0, delta=_payload, reference=_sine
    )
    fuzzy = H.run(
        FuzzySmc,
        FuzzySmcGains(**common, theta_max=20.0),
        T=6.0,
        h=1e-3,
        e0=0.0,
        delta=_payload,
        reference=_sine,
    )
    tail = classic.t > 3.0
    rms_c = np.sqrt(np.mean(classic.e[tail] ** 2))
    rms_f = np.sqrt(np.mean(fuzzy.e[tail] ** 2))
    assert rms_f < rms_c / 3.0


def test_fuzzy_lyapunov_function_decreases_and_weights_stay_in_the_box():
    """delta = d constant: theta* = d on every rule, V = s^2/2 + |theta* - theta|^2 / (2 gamma).

    V decreases at every step with |s| > Phi (h = 2.5e-4; Euler's O(h^2) terms are below the
    decrease there), falls overall, and every weight stays within [-theta_max, theta_max]
    although the unprojected update would leave it (the first steps reach the box).
    """
    gamma, phi_, tmax = 200.0, 0.05, 20.0
    gains = FuzzySmcGains(
        lam=10.0, k=1.0, boundary=phi_, switching="sat", gamma=gamma, theta_max=tmax
    )
    r = H.run(FuzzySmc, gains, T=3.0, h=2.5e-4, e0=0.3, delta=_constant)
    theta = r.X[:, 0, :, 0]
    s = r.s[:, 0, 0]
    V = 0.5 * s**2 + ((D - theta) ** 2).sum(1) / (2 * gamma)
    outside = np.abs(s[:-1]) > phi_
    assert outside.sum() > 1000
    assert np.all(np.diff(V)[outside] < 0.0)
    assert V[-1] < 0.5 * V[0]
    assert np.abs(theta).max() <= tmax
    assert np.isclose(np.abs(theta).max(), tmax)  # the projection was active


def test_fuzzy_rule_grid_is_configurable_and_gaussian_works():
    """A 3 x 4 Gaussian rule base has 12 weight rows and also learns the payload (error / 2)."""
    law = FuzzySmc.with_rules(3, 4)
    assert law.state_names[-1] == "theta_2_3" and len(law.state_names) == 12
    common = dict(lam=10.0, k=2.0, boundary=0.05, switching="sat")
    fuzzy = H.run(
        law,
        FuzzySmcGains(**common, membership="gaussian", theta_max=20.0),
        T=6.0,
        h=1e-3,
        e0=0.0,
        delta=_payload,
        reference=_sine,
    )
    classic = H.run(
        SlidingMode, SmcGains(**common), T=6.0, h=1e-3, e0=0.0, delta=_payload, reference=_sine
    )
    tail = fuzzy.t > 3.0
    assert fuzzy.X.shape[2] == 12
    # measured 8.3e-4 against 2.4e-3: the wider Gaussian sets learn more slowly than 5 x 5
    assert np.sqrt(np.mean(fuzzy.e[tail] ** 2)) < np.sqrt(np.mean(classic.e[tail] ** 2)) / 2.0


def test_plestan_band_alone_shrinks_a_too_large_sampled_gain():
    """eps > 0, no leakage, sign switching at h = 1e-3: inside the band the sampled chattering
    |s| ~ h k / 2 makes -gamma |s| shrink k from 15 (measured 9.8 after 4 s; without the term
    the gain could not decrease at all), while the surface holds (|s| < eps)."""
    gains = AdaptiveSmcGains(
        lam=LAM,
        gamma=200.0,
        eps=0.05,
        leak=0.0,
        k0=15.0,
        k_min=0.5,
        k_max=20.0,
        switching="sign",
        boundary=1.0,
    )
    r = H.run(AdaptiveSmc, gains, T=4.0, h=1e-3, e0=0.0, delta=_constant)
    k = r.X[:, 0, 0, 0]
    assert k[-1] < 12.0 and np.all(np.diff(k) <= 0.0)
    assert np.abs(r.s[r.t > 1.0, 0, 0]).max() < 0.05


def test_adaptive_gain_never_falls_below_its_lower_bound():
    """In the band a fast decrease (gamma |s| h = 5 per step here) would drive k negative; the
    clip holds it at k_min, and it never goes below (and never above k_max)."""
    gains = AdaptiveSmcGains(
        lam=LAM,
        gamma=1e4,
        eps=1.0,
        leak=0.0,
        k0=1.0,
        k_min=0.5,
        k_max=20.0,
        switching="sign",
        boundary=1.0,
    )
    r = H.run(AdaptiveSmc, gains, T=0.05, h=1e-3, e0=0.1, delta=_constant)
    k = r.X[:, 0, 0, 0]
    assert k.min() == 0.5 and np.all(k >= 0.5) and np.all(k <= 20.0)
