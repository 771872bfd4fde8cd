"""One step of each law against its docstring formula by hand (N = 4, nv = 3, cols = [0, 2])."""

import numpy as np
import pytest

from smc_mm.errors import ConfigError
from smc_mm.laws import (
    LAWS,
    AdaptiveSmc,
    AdaptiveSmcGains,
    FuzzySmc,
    FuzzySmcGains,
    IntegralSmc,
    IntegralSmcGains,
    SuperTwisting,
    SuperTwistingGains,
    TerminalSmc,
    TerminalSmcGains,
)

H = 1e-3
N, NV = 4, 3
COLS = np.array([0, 2], dtype=np.int64)


def _inputs(seed):
    rng = np.random.default_rng(seed)
    return rng.normal(0, 0.1, (N, NV)), rng.normal(0, 0.5, (N, NV)), rng.normal(0, 2, (N, NV))


def _step(law, gains, X, seed=0):
    e, ed, zdd = _inputs(seed)
    P = law.lanes([gains] * N, NV)
    X = np.ascontiguousarray(X, dtype=float)
    X0 = X.copy()
    u = np.full((N, NV), 7.0)
    s = np.full((N, NV), 7.0)
    law.step(e, ed, zdd, P, X, H, COLS, u, s)
    assert np.all(u[:, 1] == 0.0) and np.all(np.isnan(s[:, 1]))  # outside cols
    if X.size:
        assert np.array_equal(X[:, :, 1], X0[:, :, 1])
    return e, ed, zdd, X0, X, u, s


def _sat(x):
    return np.clip(x, -1.0, 1.0)


def test_integral_smc_one_step():
    """s = ed + w; u = zdd - kp e - kd ed - k sat(s/Phi); w+ = w + h (kp e + kd ed); w0 = -ed0."""
    g = IntegralSmcGains(
        kp=(100.0, 1.0, 40.0), kd=(20.0, 1.0, 9.0), k=3.0, boundary=0.2, switching="sat"
    )
    rng = np.random.default_rng(1)
    e, ed, zdd, X0, X, u, s = _step(IntegralSmc, g, rng.normal(0, 0.3, (N, 1, NV)))
    kp, kd = np.array(g.kp), np.array(g.kd)
    w = X0[:, 0]
    ss = ed + w
    c = COLS
    np.testing.assert_allclose(s[:, c], ss[:, c], rtol=1e-15)
    ref = zdd - kp * e - kd * ed - 3.0 * _sat(ss / 0.2)
    np.testing.assert_allclose(u[:, c], ref[:, c], rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(X[:, 0, c], (w + H * (kp * e + kd * ed))[:, c], rtol=1e-15)
    P = IntegralSmc.lanes([g] * N, NV)
    X_init = IntegralSmc.initial_state(P, e, ed)
    assert X_init.shape == (N, 1, NV) and np.array_equal(X_init[:, 0], -ed)


def test_terminal_smc_one_step():
    """s = e + sig(ed)^g / beta; u = zdd - (beta/g) sig(ed)^(2-g) - k sat(s/Phi)."""
    g = TerminalSmcGains(
        beta=(30.0, 1.0, 80.0), gamma=(1.4, 1.5, 5 / 3), k=4.0, boundary=0.01, switching="sat"
    )
    e, ed, zdd, _, _, u, s = _step(TerminalSmc, g, np.zeros((N, 0, NV)))
    beta, gam = np.array(g.beta), np.array(g.gamma)
    sig = np.sign(ed) * np.abs(ed) ** gam
    ss = e + sig / beta
    c = COLS
    np.testing.assert_allclose(s[:, c], ss[:, c], rtol=1e-13)
    ref = zdd - beta / gam * np.sign(ed) * np.abs(ed) ** (2 - gam) - 4.0 * _sat(ss / 0.01)
    np.testing.assert_allclose(u[:, c], ref[:, c], rtol=1e-13)


def test_super_twisting_one_step():
    """u = zdd - lam ed - k1 |s|^(1/2) sign s + w; w+ = w - h k2 sign s; k1, k2 from L."""
    g = SuperTwistingGains(lam=(5.0, 1.0, 20.0), L=(10.0, 1.0, 40.0), alpha=2.0, margin=1.5)
    rng = np.random.default_rng(2)
    e, ed, zdd, X0, X, u, s = _step(SuperTwisting, g, rng.normal(0, 1.0, (N, 1, NV)))
    lam, L = np.array(g.lam), np.array(g.L)
    k1, k2 = 2.0 * np.sqrt(L), 1.5 * (1 + 2 / 4.0) * L
    ss = ed + lam * e
    w = X0[:, 0]
    c = COLS
    np.testing.assert_allclose(s[:, c], ss[:, c], rtol=1e-15)
    ref = zdd - lam * ed - k1 * np.sqrt(np.abs(ss)) * np.sign(ss) + w
    np.testing.assert_allclose(u[:, c], ref[:, c], rtol=1e-13)
    np.testing.assert_allclose(X[:, 0, c], (w - H * k2 * np.sign(ss))[:, c], rtol=1e-15)
    assert np.array_equal(
        SuperTwisting.initial_state(SuperTwisting.lanes([g], NV), e, ed), np.zeros((1, 1, NV))
    )


def test_adaptive_smc_one_step():
    """u = zdd - lam ed - k sat(s/Phi); k+ = clip(k + h kdot) with the band, Plestan and leakage."""
    g = AdaptiveSmcGains(
        lam=8.0,
        gamma=300.0,
        eps=0.5,
        leak=4.0,
        k0=2.0,
        k_min=0.5,
        k_max=6.0,
        boundary=0.05,
        switching="sat",
    )
    k0 = np.array([[[0.5001, 9, 3.0]], [[5.9999, 9, 1.0]], [[2.0, 9, 5.0]], [[4.0, 9, 0.6]]])
    e, ed, zdd, X0, X, u, s = _step(AdaptiveSmc, g, k0)
    ss = ed + 8.0 * e
    k = X0[:, 0]
    c = COLS
    np.testing.assert_allclose(u[:, c], (zdd - 8.0 * ed - k * _sat(ss / 0.05))[:, c], rtol=1e-13)
    a = np.abs(ss)
    kdot = np.where(a > 0.5, 300.0 * a, -300.0 * a - 4.0 * (k - 0.5))
    np.testing.assert_allclose(X[:, 0, c], np.clip(k + H * kdot, 0.5, 6.0)[:, c], rtol=1e-15)
    assert (a[:, c] > 0.5).any() and (a[:, c] <= 0.5).any()  # both branches exercised
    P = AdaptiveSmc.lanes([g], NV)
    assert np.array_equal(AdaptiveSmc.initial_state(P, e[:1], ed[:1]), np.full((1, 1, NV), 2.0))


def _tri(x, r, n):
    c = np.linspace(-r, r, n)
    d = c[1] - c[0]
    return np.maximum(0.0, 1.0 - np.abs(np.clip(x, -r, r) - c) / d)


def _gauss(x, r, n, w):
    c = np.linspace(-r, r, n)
    d = c[1] - c[0]
    return np.exp(-0.5 * ((np.clip(x, -r, r) - c) / (w * d)) ** 2)


@pytest.mark.parametrize("membership", ["triangular", "gaussian"])
def test_fuzzy_smc_one_step(membership):
    """u = zdd - lam ed - theta . xi - k sat(s/Phi); theta+ = clip(theta + h gamma s xi)."""
    g = FuzzySmcGains(
        lam=6.0,
        k=2.0,
        boundary=0.1,
        switching="sat",
        gamma=500.0,
        theta_max=1.0,
        e_range=0.1,
        ed_range=0.6,
        membership=membership,
        width=0.7,
    )
    rng = np.random.default_rng(3)
    X0 = rng.uniform(-1.0, 1.0, (N, 25, NV))
    e, ed, zdd, X0, X, u, s = _step(FuzzySmc, g, X0)
    for n in range(N):
        for c in COLS:
            if membership == "triangular":
                mu, nu = _tri(e[n, c], 0.1, 5), _tri(ed[n, c], 0.6, 5)
            else:
                mu, nu = _gauss(e[n, c], 0.1, 5, 0.7), _gauss(ed[n, c], 0.6, 5, 0.7)
            xi = np.outer(mu, nu).ravel() / (mu.sum() * nu.sum())
            ss = ed[n, c] + 6.0 * e[n, c]
            ref = zdd[n, c] - 6.0 * ed[n, c] - X0[n, :, c] @ xi - 2.0 * _sat(ss / 0.1)
            np.testing.assert_allclose(u[n, c], ref, rtol=1e-12)
            th = np.clip(X0[n, :, c] + H * 500.0 * ss * xi, -1.0, 1.0)
            np.testing.assert_allclose(X[n, :, c], th, rtol=1e-13, atol=1e-16)
    assert np.abs(X).max() <= 1.0


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: TerminalSmcGains(gamma=2.0), r"gamma must be in \(1, 2\)"),
        (lambda: TerminalSmcGains(gamma=(1.5, 0.9)), r"gamma must be in \(1, 2\)"),
        (lambda: SuperTwistingGains(L=0.0), "L must be > 0"),
        (lambda: AdaptiveSmcGains(k0=0.0, k_min=0.5), "k_min <= k0 <= k_max"),
        (lambda: AdaptiveSmcGains(k_max=0.5), "k_min <= k0 <= k_max"),
        (lambda: AdaptiveSmcGains(eps=-1.0), "eps must be >= 0"),
        (lambda: IntegralSmcGains(kd=0.0), "kd must be > 0"),
        (lambda: IntegralSmcGains(switching="relay"), "valid: arctan, sat, sigmoid, sign, tanh"),
        (lambda: FuzzySmcGains(membership="trapezoid"), "valid: triangular, gaussian"),
        (lambda: FuzzySmcGains(theta_max=-1.0), "theta_max must be > 0"),
    ],
)
def test_bad_gains_are_refused_at_construction(make, match):
    """Each law's gains are validated when built; the message names the value and the range."""
    with pytest.raises(ConfigError, match=match):
        make()


def test_wrong_length_gain_is_refused_against_nv():
    """A per-coordinate gain of the wrong length fails in params, naming the length."""
    with pytest.raises(ConfigError, match="list of 3 numbers"):
        SuperTwisting.params(SuperTwistingGains(L=(1.0, 2.0)), 3)


def test_registry_names_and_state_shapes():
    """The family is registered by scenario name, and initial_state matches state_names."""
    for name in ("integral_smc", "terminal_smc", "super_twisting", "adaptive_smc", "fuzzy_smc"):
        law = LAWS[name]
        assert law.name == name
        P = law.lanes([law.gains_type()] * 2, NV)
        X = law.initial_state(P, np.zeros((2, NV)), np.zeros((2, NV)))
        assert X.shape == (2, len(law.state_names), NV)
