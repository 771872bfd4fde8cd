r"""The switching functions of :mod:`smc_mm.switching` as one compiled scalar function.

A law's parameter block holds the switching function as a float code (its index in
:data:`SWITCHING_CODES`); :func:`phi` evaluates :math:`\varphi(x)` for that code:

====== ========== ======================================================
code   name       :math:`\varphi(x)`
====== ========== ======================================================
0      sign       :math:`\operatorname{sign}(x)`
1      sat        :math:`\min(1, \max(-1, x))`
2      tanh       :math:`\tanh(x)`
3      sigmoid    :math:`\tanh(x / 2) = 2 / (1 + e^{-x}) - 1`
4      arctan     :math:`(2/\pi) \arctan(x)`
====== ========== ======================================================

The same formulas as :mod:`smc_mm.switching` (the numpy reference, tested against this one).
"""

from __future__ import annotations

import math

from .._jit import njit
from ..switching import switching_function

__all__ = ["SWITCHING_CODES", "phi", "switching_code"]

SWITCHING_CODES = ("sign", "sat", "tanh", "sigmoid", "arctan")

_TWO_OVER_PI = 2.0 / math.pi


def switching_code(name: str) -> float:
    """The float code of switching function ``name`` (for a law's parameter block).

    Raises:
        ConfigError: unknown name (the message lists the valid ones).
    """
    switching_function(name)  # raises with the list of valid names
    return float(SWITCHING_CODES.index(name))


@njit
def phi(code: float, x: float) -> float:
    r""":math:`\varphi(x)` of the switching function with float code ``code``."""
    if code == 0.0:
        return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)
    if code == 1.0:
        return 1.0 if x > 1.0 else (-1.0 if x < -1.0 else x)
    if code == 2.0:
        return math.tanh(x)
    if code == 3.0:
        return math.tanh(0.5 * x)
    return _TWO_OVER_PI * math.atan(x)
