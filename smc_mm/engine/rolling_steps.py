r"""A differential drive's control loop as ONE compiled call: every step to the end or a runaway.

The diff-drive sibling of :mod:`.steps`: when every active lane runs one law with the
semi-implicit Euler step and the compiled dynamics, :func:`run_rolling_steps` performs, per
control instant, exactly the kernel calls of :mod:`.loop`'s per-step path for a rolling base, in
the same order on the same arrays: the law's ``step`` (steps 1-2 of :mod:`.loop`), Eq. 12 in
reduced coordinates (:func:`~.rolling_kernels.rolling_command`, 3), the clip (4), the
constrained plant (:func:`~.rolling_kernels.rolling_plant`) and :func:`~.kernels.advance` (5),
then :func:`~.kernels.measure` and :func:`~.rolling_kernels.rolling_errors` at the next
sample.  So a lane's bits are those of the per-step path, alone or in any batch.

The law's kernel comes in as a first-class function of the fixed signature
:func:`~.steps.law_type`, so this function is compiled once, cached on disk, and serves every
law.
"""

from __future__ import annotations

from .._jit import njit
from .kernels import ACC, APP, ED, TAU, ZDD, E, S, U, advance, clip, measure
from .rolling_kernels import rolling_command, rolling_errors, rolling_plant
from .steps import law_type

__all__ = ["run_rolling_steps"]


def _signature():
    from numba import types

    f1, f2, f3, f4 = (types.Array(types.float64, d, "C") for d in (1, 2, 3, 4))
    i1, i2 = (types.Array(types.int64, d, "C") for d in (1, 2))
    i8, f8 = types.int64, types.float64
    args = (
        i8, i8, law_type(), f3, f3, f3, f4, i1, f8, i1, f2, i2,  # k .. lay
        i2, f2, f2, f2, i2, f2, f2, f2, i1, f8,  # nominal, plant, tables, implicit h
        f2, f2, f1, f2, f3, i2, f3, f3, f3, f3, f3,  # Q, V, cfg, lim, IN, inp, R, Th, Sh, Qh, Vh
    )  # fmt: skip
    return types.UniTuple(i8, 2)(*args)


@njit(signature=_signature)
def run_rolling_steps(k, last, step, W, P, X, Xh, gids, h, cols, Qm, lay, nji, nG, nP, FG,
                      pji, pG, pP, PG, ri, ih, Q, V, cfg, lim, IN, inp, R, Th, Sh, Qh,
                      Vh):  # fmt: skip
    """Control steps from sample k (measured and its errors taken) to the last or a runaway.

    Returns (k, bad): the sample reached and the runaway count there (0 at the last sample).
    ``FG``, ``PG``: the nominal and plant lanes' projection tables; ``ri`` their indices
    (:func:`~.rolling_kernels.rolling_table`); ``Xh`` as in :func:`~.steps.run_steps`.
    """
    record_state = Xh.shape[0] > 0
    while True:
        if record_state:
            for j in range(gids.shape[0]):
                Xh[gids[j], k] = X[j]
        step(W[E], W[ED], W[ZDD], P, X, h, cols, W[U], W[S])
        rolling_command(Qm, W, FG, ri, nji, nG, nP)
        clip(k, W[TAU], V, W, lim, IN, inp, Th, Sh)
        if k == last:
            return k, 0
        rolling_plant(pji, pG, pP, PG, ri, ih, Q, V, W[APP], W[ACC])
        bad = advance(k, Q, V, W[ACC], cfg, lay, lim, inp, Qh, Vh)
        k += 1
        if k < Qh.shape[0]:
            measure(k, Q, V, Qm, W, IN, inp, R, lay)
            rolling_errors(k, Qm, W, R, FG, ri)
        if bad:
            return k, bad
