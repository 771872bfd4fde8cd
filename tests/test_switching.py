"""Switching functions: odd, non-decreasing, bounded, tend to sign, slopes at 0 as documented."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from smc_mm.errors import ConfigError
from smc_mm.switching import SCALAR_SWITCHING, SWITCHING_FUNCTIONS, switching_function

NAMES = sorted(SWITCHING_FUNCTIONS)
SMOOTH = [n for n in NAMES if n != "sign"]
# Slope at x = 0 as the module documents it (sign is discontinuous there).
SLOPE_AT_ZERO = {"sat": 1.0, "tanh": 1.0, "sigmoid": 0.5, "arctan": 2.0 / math.pi}

rng = np.random.default_rng(20240501)
SAMPLES = np.concatenate(
    [rng.normal(0.0, 3.0, 400), rng.uniform(-50.0, 50.0, 100), [0.0, 1.0, -1.0]]
)


def test_the_five_documented_functions_exist():
    """Exactly sign, sat, tanh, sigmoid and arctan are offered, in both forms."""
    assert set(SWITCHING_FUNCTIONS) == {"sign", "sat", "tanh", "sigmoid", "arctan"}
    assert set(SCALAR_SWITCHING) == set(SWITCHING_FUNCTIONS)


@pytest.mark.parametrize("name", NAMES)
def test_odd(name):
    """phi(-x) = -phi(x) for every sample."""
    phi = switching_function(name)
    np.testing.assert_array_equal(phi(-SAMPLES), -phi(SAMPLES))


@pytest.mark.parametrize("name", NAMES)
def test_non_decreasing(name):
    """phi is non-decreasing on a fine sorted grid spanning [-60, 60]."""
    x = np.linspace(-60.0, 60.0, 24001)
    assert np.all(np.diff(switching_function(name)(x)) >= 0.0)


@pytest.mark.parametrize("name", NAMES)
def test_bounded_in_unit_interval(name):
    """-1 <= phi(x) <= 1, including very large arguments."""
    x = np.concatenate([SAMPLES, [1e6, -1e6, 1e300, -1e300]])
    y = switching_function(name)(x)
    assert np.all(np.abs(y) <= 1.0)


@pytest.mark.parametrize("name", NAMES)
def test_tends_to_sign_for_large_arguments(name):
    """|phi(x) - sign(x)| < 1e-4 once |x| >= 1e5 (arctan is the slowest: 2/(pi x))."""
    x = np.array([1e5, -1e5, 3e7, -3e7])
    np.testing.assert_allclose(switching_function(name)(x), np.sign(x), atol=1e-4, rtol=0)


@pytest.mark.parametrize("name", SMOOTH)
def test_slope_at_zero(name):
    """Central difference at 0 gives the documented slope (1, 1, 1/2, 2/pi)."""
    h = 1e-6
    phi = switching_function(name)
    slope = (phi(np.array(h)) - phi(np.array(-h))) / (2 * h)
    assert slope == pytest.approx(SLOPE_AT_ZERO[name], rel=1e-9)


def test_sign_is_discontinuous_at_zero():
    """Sign(0) = 0 and sign(+-eps) = +-1: a jump of 2 however small eps is."""
    phi = switching_function("sign")
    assert phi(np.array(0.0)) == 0.0
    for eps in (1e-300, 1e-12, 1.0):
        assert phi(np.array(eps)) == 1.0
        assert phi(np.array(-eps)) == -1.0


def test_sat_is_identity_inside_the_boundary_layer():
    """Sat(x) = x for |x| <= 1 and sign(x) outside."""
    x = np.linspace(-3.0, 3.0, 601)
    expected = np.where(np.abs(x) <= 1.0, x, np.sign(x))
    np.testing.assert_array_equal(switching_function("sat")(x), expected)


def test_arctan_is_normalised_atan():
    """Arctan switching = (2/pi) atan(x) (the paper's law with its 2/pi restored)."""
    np.testing.assert_allclose(
        switching_function("arctan")(SAMPLES), 2.0 / math.pi * np.arctan(SAMPLES), rtol=1e-15
    )


def test_sigmoid_matches_its_definition():
    """Sigmoid = 2 / (1 + exp(-x)) - 1 where the literal formula does not overflow."""
    x = np.linspace(-30.0, 30.0, 1201)
    np.testing.assert_allclose(
        switching_function("sigmoid")(x), 2.0 / (1.0 + np.exp(-x)) - 1.0, rtol=1e-12, atol=1e-15
    )


def test_sigmoid_has_no_overflow_at_large_arguments():
    """Sigmoid(+-1e4) = +-1 exactly without an overflow warning (exp(1e4) would overflow)."""
    with warnings.catch_warnings(), np.errstate(all="raise"):
        warnings.simplefilter("error")
        y = switching_function("sigmoid")(np.array([1e4, -1e4]))
        ys = [SCALAR_SWITCHING["sigmoid"](1e4), SCALAR_SWITCHING["sigmoid"](-1e4)]
    np.testing.assert_array_equal(y, [1.0, -1.0])
    assert ys == [1.0, -1.0]


@pytest.mark.parametrize("name", NAMES)
def test_vectorised_over_any_shape(name):
    """The array form keeps the input's shape (here (4, 5, 2)) and acts elementwise."""
    x = rng.normal(size=(4, 5, 2))
    phi = switching_function(name)
    y = phi(x)
    assert y.shape == x.shape
    np.testing.assert_array_equal(y.ravel(), phi(x.ravel()))


@pytest.mark.parametrize("name", NAMES)
def test_scalar_versions_equal_vectorised(name):
    """SCALAR_SWITCHING[name](x) == SWITCHING_FUNCTIONS[name](x) to 1 ulp, and returns a float."""
    x = np.concatenate([SAMPLES, [0.0, -0.0, 1e-300, 1e4, -1e4, 1e300, -1e300]])
    vec = SWITCHING_FUNCTIONS[name](x)
    sca = np.array([SCALAR_SWITCHING[name](float(xi)) for xi in x])
    assert all(isinstance(SCALAR_SWITCHING[name](float(xi)), float) for xi in x[:5])
    np.testing.assert_allclose(sca, vec, rtol=0, atol=2.3e-16)


@pytest.mark.parametrize("bad", ["atan", "Sign", "", None, ["sat"]])
def test_unknown_name_lists_valid_names(bad):
    """An unknown name (or a non-string) raises ConfigError naming it and every valid name."""
    with pytest.raises(ConfigError) as info:
        switching_function(bad)
    msg = str(info.value)
    assert repr(bad) in msg
    assert "\n" not in msg
    for name in NAMES:
        assert name in msg
    assert isinstance(info.value, ValueError)
