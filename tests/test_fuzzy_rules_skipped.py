"""Fuzzy SMC's kernel skips rules that do not fire without changing a bit of the formula.

The reference is the module docs' formula evaluated rule by rule over EVERY rule, in plain
IEEE double arithmetic in the order the formula reads (sums from a = 0, b = 0 up): triangular
sets and ``sat`` use no transcendental function, so the kernel must give exactly these bits
on any machine, also for weights and inputs where skipping would show (NaN, outside the box,
-0, an input outside its universe or on a set's centre).
"""

from __future__ import annotations

import numpy as np
import pytest

from smc_mm.laws import FuzzySmc, FuzzySmcGains

H = 1e-3
N, NV = 6, 4
GAINS = FuzzySmcGains(
    lam=6.0, k=2.0, boundary=0.1, switching="sat", gamma=500.0, theta_max=1.0,
    e_range=0.1, ed_range=0.6,
)  # fmt: skip


def _f(x):
    return np.float64(x)


def _grades(x, r, k):
    d = _f(2.0) * r / (_f(k) - _f(1.0))
    xc = r if x > r else (-r if x < -r else x)
    out = []
    for a in range(k):
        m = _f(1.0) - abs((xc - (-r + _f(a) * d)) / d)
        out.append(m if m > 0.0 else _f(0.0))
    return out


def _reference(e, ed, zdd, X, cols):
    """u, s and the next weights by the formula over every rule (see module docs)."""
    g = GAINS
    u = np.zeros((N, NV))
    s = np.full((N, NV), np.nan)
    X = X.copy()
    lam, k, inv_phi, gamma, tmax = (_f(x) for x in (g.lam, g.k, 1.0 / g.boundary, g.gamma,
                                                     g.theta_max))  # fmt: skip
    with np.errstate(all="ignore"):
        for n in range(N):
            for c in cols:
                mu = _grades(_f(e[n, c]), _f(g.e_range), 5)
                nu = _grades(_f(ed[n, c]), _f(g.ed_range), 5)
                se = sd = _f(0.0)
                for m in mu:
                    se = se + m
                for m in nu:
                    sd = sd + m
                inv = _f(1.0) / (se * sd)
                si = _f(ed[n, c]) + lam * _f(e[n, c])
                fhat = _f(0.0)
                for a in range(5):
                    for b in range(5):
                        fhat = fhat + _f(X[n, 5 * a + b, c]) * (mu[a] * nu[b] * inv)
                x = si * inv_phi
                sat = _f(1.0) if x > 1.0 else (_f(-1.0) if x < -1.0 else x)
                s[n, c] = si
                u[n, c] = _f(zdd[n, c]) - lam * _f(ed[n, c]) - fhat - k * sat
                step = _f(H) * gamma * si * inv
                for a in range(5):
                    for b in range(5):
                        th = _f(X[n, 5 * a + b, c]) + step * (mu[a] * nu[b])
                        X[n, 5 * a + b, c] = tmax if th > tmax else (-tmax if th < -tmax else th)
    return u, s, X


def _weights(kind, rng):
    X = rng.uniform(-1.0, 1.0, (N, 25, NV))
    X[:, ::3] = 0.0  # +0 weights, as at t_0
    if kind == "nan":
        X[2, 7, 1] = np.nan
    elif kind == "outside":
        X[3, 0, 2] = 1.5
        X[4, 24, 0] = -np.inf
    elif kind == "negative_zero":
        X[1, 12, 3] = -0.0
    return X


@pytest.mark.parametrize("kind", ["in_box", "nan", "outside", "negative_zero"])
@pytest.mark.parametrize("cols", [[0, 1, 2, 3], [1, 3]])
def test_kernel_equals_every_rule_formula_bit_for_bit(kind, cols):
    """u, s and the weights equal the all-rules formula exactly (NaN where it gives NaN)."""
    rng = np.random.default_rng(11)
    e = rng.normal(0.0, 0.08, (N, NV))
    ed = rng.normal(0.0, 0.5, (N, NV))
    zdd = rng.normal(0.0, 2.0, (N, NV))
    e[0] = [0.1, -0.05, 0.0, 0.025]  # on the outer set, on centres, half-way between two
    ed[0] = [0.9, -0.3, 0.0, 0.15]  # outside the universe (clipped), on centres, half-way
    e[5, 2] = np.nan  # a non-finite input
    X = _weights(kind, rng)
    cols = np.asarray(cols, dtype=np.int64)
    ref_u, ref_s, ref_X = _reference(e, ed, zdd, X, cols)
    P = FuzzySmc.lanes([GAINS] * N, NV)
    u, s = np.empty((N, NV)), np.empty((N, NV))
    FuzzySmc.step(e, ed, zdd, P, X, H, cols, u, s)
    for got, want in ((u, ref_u), (s, ref_s), (X, ref_X)):
        assert got.tobytes() == want.tobytes()
