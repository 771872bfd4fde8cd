"""The compiled switching functions of the law engine against the numpy reference."""

import numpy as np
import pytest

from smc_mm.errors import ConfigError
from smc_mm.laws.switching import SWITCHING_CODES, phi, switching_code
from smc_mm.switching import SWITCHING_FUNCTIONS


@pytest.mark.parametrize("name", SWITCHING_CODES)
def test_phi_matches_numpy_reference(name):
    """phi(code, x) is the switching function of smc_mm.switching (to rounding)."""
    x = np.linspace(-6.0, 6.0, 241)
    got = np.array([phi(switching_code(name), float(xi)) for xi in x])
    np.testing.assert_allclose(got, SWITCHING_FUNCTIONS[name](x), rtol=0, atol=1e-15)


def test_every_switching_function_has_a_code():
    """No switching function of smc_mm.switching is missing from the kernel."""
    assert sorted(SWITCHING_CODES) == sorted(SWITCHING_FUNCTIONS)


def test_unknown_switching_name_lists_valid():
    """An unknown name is refused with the valid list."""
    with pytest.raises(ConfigError, match="valid: arctan, sat, sigmoid, sign, tanh"):
        switching_code("relay")
