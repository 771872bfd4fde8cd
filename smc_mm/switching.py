r"""Switching functions :math:`\varphi` of the sliding-mode law.

Each maps the normalised sliding variable :math:`x = s / \Phi` to :math:`[-1, 1]`, is odd,
non-decreasing, and tends to :math:`\operatorname{sign}(x)` as :math:`|x| \to \infty`:

========== ====================================================== =====================
name       :math:`\varphi(x)`                                     slope at 0
========== ====================================================== =====================
sign       :math:`\operatorname{sign}(x)`                          (discontinuous)
sat        :math:`\min(1, \max(-1, x))` (boundary layer)           1
tanh       :math:`\tanh(x)`                                        1
sigmoid    :math:`2 / (1 + e^{-x}) - 1 = \tanh(x/2)`               1/2
arctan     :math:`(2/\pi) \arctan(x)` (the paper's choice)         2/pi
========== ====================================================== =====================

Plain numpy; vectorised over any array shape.  :data:`SCALAR_SWITCHING` holds the same
functions on Python floats, for the per-step control loop (where numpy's per-call overhead on
5-element vectors would dominate).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from .errors import ConfigError

__all__ = [
    "SCALAR_SWITCHING",
    "SWITCHING_FUNCTIONS",
    "scalar_form",
    "switching_function",
    "vector_form",
]

_TWO_OVER_PI = 2.0 / np.pi


def _sign(x):
    return np.sign(x)


def _sat(x):
    return np.clip(x, -1.0, 1.0)


def _tanh(x):
    return np.tanh(x)


def _sigmoid(x):
    # 2 / (1 + exp(-x)) - 1 == tanh(x / 2), written without overflow for large |x|.
    return np.tanh(0.5 * np.asarray(x))


def _arctan(x):
    return _TWO_OVER_PI * np.arctan(x)


#: The switching functions by scenario name (``[controller] switching = ...``).
SWITCHING_FUNCTIONS: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "arctan": _arctan,
    "sat": _sat,
    "sigmoid": _sigmoid,
    "sign": _sign,
    "tanh": _tanh,
}


def _sign_scalar(x: float) -> float:
    return (x > 0.0) - (x < 0.0) + 0.0


def _sat_scalar(x: float) -> float:
    return 1.0 if x > 1.0 else (-1.0 if x < -1.0 else x)


def _sigmoid_scalar(x: float) -> float:
    return math.tanh(0.5 * x)


def _arctan_scalar(x: float) -> float:
    return _TWO_OVER_PI * math.atan(x)


SCALAR_SWITCHING: dict[str, Callable[[float], float]] = {
    "arctan": _arctan_scalar,
    "sat": _sat_scalar,
    "sigmoid": _sigmoid_scalar,
    "sign": _sign_scalar,
    "tanh": math.tanh,
}


_SCALAR_FORMS: dict[str, tuple[Callable[[float], float], float, float]] = {
    "arctan": (math.atan, 1.0, _TWO_OVER_PI),
    "sat": (_sat_scalar, 1.0, 1.0),
    "sigmoid": (math.tanh, 0.5, 1.0),
    "sign": (_sign_scalar, 1.0, 1.0),
    "tanh": (math.tanh, 1.0, 1.0),
}


def scalar_form(name: str) -> tuple[Callable[[float], float], float, float]:
    """``(f, a, b)`` with phi(x) = b * f(a * x) and f a builtin where possible.

    The control loop folds ``a`` and ``b`` into its gains, so each coordinate costs one call to
    a C function (``math.atan``, ``math.tanh``) instead of a Python wrapper.

    Raises:
        ConfigError: unknown name (the message lists the valid ones).
    """
    switching_function(name)
    return _SCALAR_FORMS[name]


_VECTOR_FORMS: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "arctan": np.arctan,
    "sat": _sat,
    "sigmoid": np.tanh,
    "sign": np.sign,
    "tanh": np.tanh,
}


def vector_form(name: str) -> tuple[Callable[[np.ndarray], np.ndarray], float, float]:
    """``(f, a, b)`` of :func:`scalar_form` with ``f`` a numpy ufunc (for batches of states).

    Raises:
        ConfigError: unknown name (the message lists the valid ones).
    """
    _, a, b = scalar_form(name)
    return _VECTOR_FORMS[name], a, b


def switching_function(name: str) -> Callable[[np.ndarray], np.ndarray]:
    """The switching function called ``name``.

    Raises:
        ConfigError: unknown name (the message lists the valid ones).
    """
    try:
        return SWITCHING_FUNCTIONS[name]
    except (KeyError, TypeError):
        raise ConfigError(
            f"unknown switching function {name!r}; valid: {', '.join(sorted(SWITCHING_FUNCTIONS))}"
        ) from None
