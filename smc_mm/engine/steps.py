r"""The control loop of the common case as ONE compiled call: every step to the end or a runaway.

When every active lane runs one law with the semi-implicit Euler step and the compiled dynamics
(:mod:`.compiled_dynamics`), :func:`run_steps` performs, per control instant, exactly the
kernel calls of :mod:`.loop`'s per-step path, in the same order on the same arrays: the law's
``step`` and :func:`~.kernels.tangent` (steps 1-2), the nominal RNEA (3), the clip (4), the
plant's ABA and :func:`~.kernels.advance_measure` (5).  So a lane's bits are those of the
per-step path, alone or in any batch; only the Python work between the calls is gone (the
dispatch of five compiled calls a step, about 0.1 us per argument each).

The law's kernel and the two dynamics kernels come in as first-class functions of fixed
signatures (:func:`law_type`: ``step(e, ed, zdd, P, X, h, cols, u, s)``, :mod:`smc_mm.laws.base`;
:func:`nominal_type`, :func:`plant_type`), so this function is compiled once, cached on disk,
and serves every law and model; it calls them, compiled and cached on their own, rather than
compiling their code again inside itself (a cold start compiles each kernel once).
"""

from __future__ import annotations

from .._jit import njit
from .kernels import ACC, APP, ED, TAU, VM, ZDD, A, E, S, U, advance_measure, clip, tangent

__all__ = ["law_type", "nominal_type", "plant_type", "run_steps"]


def law_type():
    """Numba's type of a law's ``step`` kernel (see :mod:`smc_mm.laws.base`)."""
    from numba import types

    f2, f3 = (types.Array(types.float64, d, "C") for d in (2, 3))
    i1 = types.Array(types.int64, 1, "C")
    return types.FunctionType(types.void(f2, f2, f2, f3, f3, types.float64, i1, f2, f2))


def nominal_type():
    """Numba's type of :func:`~.compiled_dynamics.nominal_lanes` (ji, G, P, Q, V, A, out)."""
    from numba import types

    f2, i2 = types.Array(types.float64, 2, "C"), types.Array(types.int64, 2, "C")
    return types.FunctionType(types.void(i2, f2, f2, f2, f2, f2, f2))


def plant_type():
    """Numba's type of :func:`~.compiled_dynamics.plant_lanes` (ji, G, P, h, Q, V, T, out)."""
    from numba import types

    f2, i2 = types.Array(types.float64, 2, "C"), types.Array(types.int64, 2, "C")
    return types.FunctionType(types.void(i2, f2, f2, types.float64, f2, f2, f2, f2))


def _signature():
    from numba import types

    f1, f2, f3, f4 = (types.Array(types.float64, d, "C") for d in (1, 2, 3, 4))
    i1, i2 = (types.Array(types.int64, d, "C") for d in (1, 2))
    i8, f8 = types.int64, types.float64
    args = (
        i8, i8, law_type(), f3, f3, f3, f4, i1, f8, i1, f2, i2,  # k .. lay
        nominal_type(), i2, f2, f2, plant_type(), i2, f2, f2, f8,  # nominal, plant kernels
        f2, f2, f1, f2, f3, i2, f3, f3, f3, f3, f3,  # Q, V, cfg, lim, IN, inp, R, Th, Sh, Qh, Vh
    )  # fmt: skip
    return types.UniTuple(i8, 2)(*args)


@njit(signature=_signature)
def run_steps(k, last, step, W, P, X, Xh, gids, h, cols, Qm, lay, nominal, nji, nG, nP, plant,
              pji, pG, pP, ih, Q, V, cfg, lim, IN, inp, R, Th, Sh, Qh, Vh):  # fmt: skip
    """Control steps from sample k (measured already) to the last sample or a runaway.

    Returns (k, bad): the sample reached and the runaway count there (0 at the last sample).
    ``Xh`` (lanes, n, n_state, nv) takes the law state at each t_k (empty: no state).
    """
    record_state = Xh.shape[0] > 0
    while True:
        if record_state:
            for j in range(gids.shape[0]):
                Xh[gids[j], k] = X[j]
        step(W[E], W[ED], W[ZDD], P, X, h, cols, W[U], W[S])
        tangent(Qm, W, lay)
        nominal(nji, nG, nP, Qm, W[VM], W[A], W[TAU])
        clip(k, W[TAU], V, W, lim, IN, inp, Th, Sh)
        if k == last:
            return k, 0
        plant(pji, pG, pP, ih, Q, V, W[APP], W[ACC])
        bad = advance_measure(k, Q, V, W[ACC], cfg, lay, lim, inp, Qh, Vh, Qm, W, IN, R)
        k += 1
        if bad:
            return k, bad
