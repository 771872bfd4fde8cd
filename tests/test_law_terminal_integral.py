"""Terminal and integral sliding modes against their closed forms (perturbed double integrator)."""

import law_harness as H
import numpy as np
import pytest

from smc_mm.laws import IntegralSmc, IntegralSmcGains, TerminalSmc, TerminalSmcGains

BETA, GAMMA = 50.0, 5.0 / 3.0
R = 1.0 / GAMMA


def _on_surface(e0):
    """edot on s = e + sig(edot)^gamma / beta = 0."""
    return -np.sign(e0) * (BETA * abs(e0)) ** R


def _settling_time(e0):
    """Feng et al.: t_s = |e0|^(1 - q/p) / ((1 - q/p) beta^(q/p))."""
    return abs(e0) ** (1 - R) / ((1 - R) * BETA**R)


@pytest.mark.parametrize("e0", [0.2, -0.05])
@pytest.mark.parametrize("h", [1e-3, 2.5e-4])
def test_terminal_smc_reaches_zero_at_the_closed_form_time(e0, h):
    """On the surface |e|^(1-1/gamma) falls linearly at (1-1/gamma) beta^(1/gamma), hits 0 at t_s.

    Fit over the samples with |e| > 1e-3 |e0|: root within one step h of t_s, slope within
    0.5 %; after t_s + 2h, |e| < 1e-4 |e0| (an exponential with the same start would still be
    at ~e^-3 of it), under a matched disturbance |delta| <= 2 < k.
    """
    ts = _settling_time(e0)
    gains = TerminalSmcGains(beta=BETA, gamma=GAMMA, k=5.0, boundary=1e-5, switching="sat")
    r = H.run(
        TerminalSmc,
        gains,
        T=2 * ts,
        h=h,
        e0=e0,
        ed0=_on_surface(e0),
        delta=lambda t, z, v, u: 2.0 * np.sin(5.0 * t),
    )
    e = r.e[:, 0, 0]
    m = np.abs(e) > 1e-3 * abs(e0)
    slope, icpt = np.polyfit(r.t[m], np.abs(e[m]) ** (1 - R), 1)
    assert abs(-icpt / slope - ts) < h
    assert abs(-slope / ((1 - R) * BETA**R) - 1) < 5e-3
    assert np.abs(e[r.t > ts + 2 * h]).max() < 1e-4 * abs(e0)


def test_terminal_smc_equivalent_term_alone_keeps_the_surface():
    """With k = 0, no disturbance: -(beta/gamma) sig(edot)^(2-gamma) alone gives the closed form."""
    e0 = 0.2
    r = H.run(
        TerminalSmc,
        TerminalSmcGains(beta=BETA, gamma=GAMMA, k=0.0),
        T=0.8 * _settling_time(e0),
        h=1e-4,
        e0=e0,
        ed0=_on_surface(e0),
    )
    ecf = np.maximum(e0 ** (1 - R) - (1 - R) * BETA**R * r.t, 0.0) ** (1 / (1 - R))
    assert np.abs(r.e[:, 0, 0] - ecf).max() < 1e-3 * e0


def test_terminal_smc_reaches_the_surface_from_off_it():
    """From s(0) = e0 (edot = 0) under |delta| <= 2 < k: s enters the layer in finite time, stays.

    k = 50 is comparable to (beta / gamma) |edot|^(2 - gamma) at edot ~ 1: the switching acts on
    sdot through |edot|^(gamma - 1), so a small k creeps off edot = 0 (see module docs).
    """
    gains = TerminalSmcGains(beta=BETA, gamma=GAMMA, k=50.0, boundary=1e-5, switching="sat")
    r = H.run(
        TerminalSmc,
        gains,
        T=0.6,
        h=2.5e-4,
        e0=0.2,
        delta=lambda t, z, v, u: 2.0 * np.sin(5.0 * t),
    )
    assert np.abs(r.s[r.t > 0.3, 0, 0]).max() < 1e-5
    assert np.abs(r.e[r.t > 0.3, 0, 0]).max() < 1e-5


KP, KD = 100.0, 20.0  # critically damped, omega_n = 10 rad/s


def _nominal(t, e0, ed0):
    """Solution of e'' + 20 e' + 100 e = 0: (e0 + (ed0 + 10 e0) t) exp(-10 t)."""
    return (e0 + (ed0 + 10.0 * e0) * t) * np.exp(-10.0 * t)


@pytest.mark.parametrize("e0, ed0", [(0.3, 0.5), (-1.0, 0.5), (0.0, -2.0)])
def test_integral_smc_has_no_reaching_phase(e0, ed0):
    """s(0) = 0 from any offset, and e follows the nominal closed loop from t = 0 under delta.

    |delta| <= 3 < k = 5; the boundary layer leaves |s| <= Phi |delta| / k = 6e-4, so e departs
    from the nominal solution by at most ~|s| / omega_n: tolerance 5e-4 (measured 2e-4).
    """
    gains = IntegralSmcGains(kp=KP, kd=KD, k=5.0, boundary=1e-3, switching="sat")
    r = H.run(
        IntegralSmc,
        gains,
        T=1.0,
        h=1e-4,
        e0=e0,
        ed0=ed0,
        delta=lambda t, z, v, u: 2.0 + np.sin(5.0 * t),
    )
    assert r.s[0, 0, 0] == 0.0
    assert np.abs(r.s[:, 0, 0]).max() <= 1e-3 * 3.0 / 5.0 + 1e-6
    assert np.abs(r.e[:, 0, 0] - _nominal(r.t, e0, ed0)).max() < 5e-4
