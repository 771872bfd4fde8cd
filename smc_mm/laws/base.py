r"""The law engine's interface: a control law written once, evaluated on lanes.

A *lane* is one simulated case.  The engine (:mod:`smc_mm.engine`) steps N lanes in lockstep;
a single run (:func:`smc_mm.simulate`) is the same engine with N = 1, so a case gives the same
bits alone, in a batch, or anywhere in a batch.  Every law of :mod:`smc_mm.laws` maps, at each
control instant :math:`t_k`, the tracking errors of the tracked coordinates to a desired
coordinate acceleration :math:`u`, which the engine realises through the nominal inverse
dynamics (Eq. 12): :math:`\tau = \hat M(q)\,\dot v(u) + \hat h(q, v)`.

Arrays (float64, C-contiguous):

========= ================= ==========================================================
name      shape             meaning
========= ================= ==========================================================
``e``     (N, nv)           :math:`e = z - z_d` (angles wrapped to :math:`[-\pi, \pi)`)
``ed``    (N, nv)           :math:`\dot e = \dot z - \dot z_d`
``zdd``   (N, nv)           :math:`\ddot z_d`, the reference acceleration (rows may repeat)
``P``     (N, n_params, nv) each lane's parameters by coordinate (:meth:`Law.params`)
``X``     (N, n_state, nv)  the controller state at :math:`t_k` (:attr:`Law.state_names`)
``cols``  (m,) int64        the coordinates the law acts on (all of them, except the
                            unactuated root of a differential drive)
``u``     (N, nv) out       desired coordinate acceleration (0 outside ``cols``)
``s``     (N, nv) out       the sliding variable (NaN where the law has none)
========= ================= ==========================================================

The kernel :meth:`Law.step` is a compiled function (:func:`smc_mm._jit.njit`) with the
signature ``step(e, ed, zdd, P, X, h, cols, u, s)``.  It writes ``u`` and ``s`` for every lane
and replaces ``X`` by the state at :math:`t_{k+1}`, integrated on the control grid with the
zero-order hold (explicit Euler over :math:`h` unless the law's docstring says otherwise).  It
loops over lanes and coordinates; no operation mixes lanes.

Optionally, for speed, a law may also define :attr:`Law.control`: its kernel and the engine's
tangent acceleration in ONE compiled call (numba's dispatch costs ~0.1 us per argument and per
call, a good share of a single run's step), written in the law's module as

.. code-block:: python

    from ..engine.kernels import E, ED, S, U, ZDD, tangent

    @njit
    def _control(W, P, X, h, cols, Qm, lay):
        _step(W[E], W[ED], W[ZDD], P, X, h, cols, W[U], W[S])
        tangent(Qm, W, lay)

and assigned with ``control = staticmethod(_control)`` (``W`` is the engine's work array, see
:mod:`smc_mm.engine.kernels`).  It must be exactly ``step`` followed by ``tangent``; without it
the engine calls the two in turn, with the same bits.

Every kernel starts a lane by :func:`clear_outputs` (``u = 0``, ``s = NaN`` on every
coordinate, then it writes ``cols``); a gains dataclass derives from
:class:`smc_mm.laws.gains.LawGains`, which checks its gains from one table of limits.

Adding a law: one file in :mod:`smc_mm.laws` with a frozen gains dataclass and a :class:`Law`
subclass, plus its line in :data:`smc_mm.laws.LAWS`.
"""

from __future__ import annotations

import abc
import math
from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import numpy as np

from .._jit import njit

__all__ = ["Law", "clear_outputs"]


@njit
def clear_outputs(u, s, n):
    """Lane ``n``'s outputs before a kernel writes its coordinates: ``u = 0``, ``s = NaN``."""
    for i in range(u.shape[1]):
        u[n, i] = 0.0
        s[n, i] = math.nan


class Law(abc.ABC):
    """A control law of the engine (see module docs).

    Attributes:
        name: The registry key and the scenario's ``[controller] law``.
        gains_type: The frozen dataclass of the law's gains.
        gain_keys: Scenario key -> field of ``gains_type`` (``{"lambda": "lam", ...}``); every
            key is settable by coordinate name and sweepable.
        state_names: One name per row of ``X``; the result stores each row's history as an
            (n, nv) array under that name (per coordinate).
    """

    name: ClassVar[str] = ""
    gains_type: ClassVar[type] = object
    gain_keys: ClassVar[Mapping[str, str]] = {}
    state_names: ClassVar[tuple[str, ...]] = ()
    control: ClassVar[Any] = None

    @classmethod
    @abc.abstractmethod
    def params(cls, gains: Any, nv: int) -> np.ndarray:
        """One lane's parameter block (n_params, nv), validated and broadcast per coordinate.

        Raises:
            ConfigError: a gain of the wrong length or out of range (named, with the valid range).
        """

    @classmethod
    def initial_state(cls, P: np.ndarray, e0: np.ndarray, ed0: np.ndarray) -> np.ndarray:
        """The controller state X at t_0 (N, n_state, nv) from the errors measured at t_0.

        Default: zeros.
        """
        return np.zeros((P.shape[0], len(cls.state_names), P.shape[2]))

    @staticmethod
    @abc.abstractmethod
    def step(e, ed, zdd, P, X, h, cols, u, s) -> None:
        """The compiled kernel (see module docs).

        Implement it as a module-level :func:`smc_mm._jit.njit` function and assign it here with
        ``step = staticmethod(_step)``.
        """

    @classmethod
    def describe(cls, gains: Any, nv: int | None = None) -> dict:
        """Plain data: the law's name and its gains by scenario key (:attr:`gain_keys`).

        With ``nv`` each numeric gain is broadcast to one value per coordinate; the gains
        dataclass's other fields (a switching function's name, ...) follow as they are.
        """
        import dataclasses

        from .gains import per_coordinate

        out: dict = {"law": cls.name}
        fields = {f.name: getattr(gains, f.name) for f in dataclasses.fields(gains)}
        for key, attr in cls.gain_keys.items():
            value = fields.pop(attr)
            if nv is not None:
                value = per_coordinate(value, nv, key, positive=False).tolist()
            elif isinstance(value, tuple):
                value = list(value)
            out[key] = value
        out.update(fields)
        return out

    @classmethod
    def lanes(cls, gains: Sequence[Any], nv: int) -> np.ndarray:
        """The stacked parameter blocks (N, n_params, nv) of several lanes."""
        return np.ascontiguousarray(np.stack([cls.params(g, nv) for g in gains]))
