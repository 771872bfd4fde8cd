r"""The law engine: N lanes stepped in lockstep, the same code for a single run (N = 1).

Per control instant :math:`t_k`, for every active lane (:mod:`smc_mm.engine.kernels`):

1. measured state (noise) and tracking errors on the manifold (:func:`~.kernels.measure`); on a
   differential drive the reduced-coordinate errors of
   :mod:`smc_mm.controllers.rolling` replace them (:func:`~.rolling_kernels.rolling_errors`);
2. the law's kernel per law group (:meth:`smc_mm.laws.Law.step`): u, s and the controller
   state at :math:`t_{k+1}` (zero-order hold);
3. the tangent acceleration (:func:`~.kernels.tangent`) and the nominal RNEA per model-variant
   group (:mod:`smc_mm.engine.dynamics`): :math:`\tau = \hat M \dot v(u) + \hat h` (Eq. 12);
   on a differential drive Eq. 12 in reduced coordinates
   (:func:`~.rolling_kernels.rolling_command`);
4. the actuator clip of Eq. 23 plus the disturbance (:func:`~.kernels.clip`);
5. the plant's ABA (WORLD convention) per group and one step on the manifold: semi-implicit
   Euler in one kernel (:func:`~.kernels.advance`), or :func:`smc_mm.integrators.advance`
   (RK4, substeps) with the compiled :func:`~.kernels.integrate`; the runaway check every 16
   steps and at the end, as :func:`smc_mm.simulator.simulate` documents.

On a differential drive the plant is the constrained forward dynamics
(:func:`~.rolling_kernels.rolling_plant`), and a run of one law under Euler is one compiled call
(:mod:`.rolling_steps`).  Every diff-drive kernel runs over all lanes in one call wherever the
compiled dynamics support the models (:func:`~.compiled_dynamics.lane_dynamics`); otherwise
(mimic joints, models of different structure) the errors and Eq. 12 run lane by lane through
:class:`~smc_mm.controllers.rolling.RollingFeedback` and Pinocchio's RNEA, and the plant through
Pinocchio's constrained forward dynamics (:class:`~.dynamics.RollingGroup`).

A lane found running away is dropped from the lockstep at that sample; the others go on.  No
operation mixes lanes, so a lane's bits do not depend on N or on the lanes around it.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Hashable
from dataclasses import dataclass, field

import numpy as np

from .._jit import compiled
from . import kernels as kn
from .compiled_dynamics import LaneDynamics, nominal_lanes
from .dynamics import DynamicsGroup, groups
from .layout import layout
from .rolling_kernels import (
    RollingLanes,
    lane_tables,
    rolling_command,
    rolling_errors,
    rolling_lanes,
)
from .rolling_steps import run_rolling_steps
from .steps import run_steps

__all__ = ["EngineRun", "Lane", "run"]


@dataclass
class Lane:
    """One case for the engine.

    Attributes:
        law: The :class:`~smc_mm.laws.Law` class, or ``None`` for a generic controller.
        params: The law's parameter block (n_params, nv) (``Law.params``).
        compute: A generic controller's ``compute(q, v, z_ref, zd_ref, zdd_ref)`` (law ``None``).
        plant: Key of the plant model in ``run``'s ``plants``.
        nominal: Key of the nominal model in ``run``'s ``nominals``.
        q0, v0: Initial state (nq,), (nv,).
        dq, dv: Measurement-noise series (n, nv) or ``None``.
        d: Disturbance series (n, nv) [N, N m] or ``None``.
    """

    law: type | None
    params: np.ndarray | None
    compute: Callable | None
    plant: Hashable
    nominal: Hashable
    q0: np.ndarray
    v0: np.ndarray
    dq: np.ndarray | None = None
    dv: np.ndarray | None = None
    d: np.ndarray | None = None


@dataclass
class EngineRun:
    """What the engine recorded (time-major histories: a step's writes are adjacent in memory).

    Attributes:
        Q, V: States (n, N, nq), (n, N, nv).
        TAU: Commanded forces (n, N, nv).
        S: Sliding variables (n, N, nv) (NaN where the law has none).
        X: Per lane, the controller state history by name: {name: (n, nv)}.
        stopped: Lane -> the sample at which it was found running away.
        loop_s: Wall time of the loop [s].
    """

    Q: np.ndarray
    V: np.ndarray
    TAU: np.ndarray
    S: np.ndarray
    X: list = field(default_factory=list)
    stopped: dict = field(default_factory=dict)
    loop_s: float = 0.0

    def lane(self, i: int) -> tuple:
        """Lane i's (Q, V, TAU, S) histories as fresh contiguous arrays."""
        return tuple(np.ascontiguousarray(x[:, i]) for x in (self.Q, self.V, self.TAU, self.S))


class _LawGroup:
    """The active lanes of one law: their rows, parameters, state and state history."""

    def __init__(self, law, lanes, rows, P, X, Xh, gids, compute=None) -> None:
        self.law, self.lanes, self.rows = law, lanes, rows
        self.P, self.X, self.Xh, self.gids = P, X, Xh, gids
        self.compute = compute


def run(robot, lanes, reference, actuators, config, plants, nominals, threads=1) -> EngineRun:
    """Simulate the lanes (see module docs).

    Args:
        robot: The :class:`~smc_mm.robot.RobotModel` (structure shared by every lane).
        lanes: The :class:`Lane` list.
        reference: Joint reference sampled on ``config.time_grid()``.
        actuators: :class:`~smc_mm.actuators.ActuatorLimits` of every lane's plant.
        config: :class:`~smc_mm.simulator.SimulationConfig`.
        plants: Plant models: key -> :class:`~smc_mm.robot.RobotModel`.
        nominals: Nominal (controller) models: key -> :class:`~smc_mm.robot.RobotModel`.
        threads: Threads of Pinocchio's parallel calls.
    """
    t = config.time_grid()
    n, N, nq, nv = len(t), len(lanes), robot.nq, robot.nv
    rolling = robot.rolling is not None
    lay = layout(robot.model, robot.coords)
    R = np.ascontiguousarray(np.stack([reference.z, reference.zd, reference.zdd]), dtype=float)
    series, inp = [], np.full((N, 5), -1, dtype=np.int64)
    for i, lane in enumerate(lanes):
        for j, x in enumerate((lane.dq, lane.dv, lane.d)):
            if x is not None:
                inp[i, j] = len(series)
                series.append(np.asarray(x, dtype=float))
        inp[i, 3], inp[i, 4] = i, 0
    IN = np.ascontiguousarray(np.stack(series)) if series else np.zeros((1, 1, nv))
    lim = np.empty((4, nv))
    lim[0] = [x.stall for x in actuators.limits]
    lim[1] = [x.slope for x in actuators.limits]
    lim[2] = 1.0
    if rolling:
        lim[2, :3] = 0.0  # the unactuated root
    with np.errstate(invalid="ignore"):
        cap = config.velocity_limit_factor * np.asarray(robot.joint_limits.velocity, float)
    lim[3] = np.where(np.isnan(cap), np.inf, cap)
    cfg = np.array([config.dt, config.max_speed**2])
    out = EngineRun(
        Q=np.empty((n, N, nq)), V=np.empty((n, N, nv)), TAU=np.empty((n, N, nv)),
        S=np.empty((n, N, nv)), X=[{} for _ in lanes],
    )  # fmt: skip
    cols = (robot.actuated_v_index if rolling else np.arange(nv)).astype(np.int64)
    feedback, tables = {}, None
    if rolling:
        from ..controllers.rolling import RollingFeedback

        for key, m in nominals.items():
            known = None if m.passive.is_zero else m.passive
            feedback[key] = RollingFeedback(m, m.model, m.model.createData(), passive=known)
        tables = lane_tables([lane.nominal for lane in lanes], nominals)
        # the reference as floats for the per-lane fallback only (1.2 us a step to convert)
        ref_rows = [R[j].tolist() for j in range(3)] if tables is None else ()
    euler = config.integrator == "semi_implicit_euler" and config.substeps == 1
    # Passive joint torques: linearly implicit under Euler (smc_mm.engine.dynamics), else explicit.
    implicit_h = config.dt / config.substeps if config.integrator == "semi_implicit_euler" else 0.0

    Q = np.array([lane.q0 for lane in lanes], dtype=float).reshape(N, nq)
    V = np.array([lane.v0 for lane in lanes], dtype=float).reshape(N, nv)
    active = np.arange(N)

    def build(active, Q, V, prev=None):
        """The buffers, groups and law state of the active lanes."""
        na = len(active)
        st = {"Q": Q, "V": V, "Qm": np.empty((na, nq)), "W": np.zeros((kn.N_WORK, na, nv))}
        st["inp"] = np.ascontiguousarray(inp[active])
        act = [lanes[i] for i in active]
        st["nom"] = (
            [] if act[0].law is None else groups([x.nominal for x in act], nominals, threads)
        )
        compiled_plant = (
            rolling_lanes([x.plant for x in act], plants, implicit_h) if rolling else None
        )
        if compiled_plant is not None:
            st["plant"] = [compiled_plant]
        else:
            st["plant"] = groups([x.plant for x in act], plants, threads, rolling, implicit_h)
        st["fb"] = [feedback[x.nominal] for x in act] if rolling else []
        # a diff drive's compiled errors and Eq. 12 (smc_mm.engine.rolling_kernels), or None
        st["fg"] = None
        if rolling and tables is not None:
            st["fg"] = (np.ascontiguousarray(tables[0][active]), tables[1])
        laws = {}
        for j, x in enumerate(act):
            laws.setdefault(x.law if x.law is not None else ("compute", id(x.compute)), []).append(
                j
            )
        st["laws"] = []
        for key, rows_l in laws.items():
            rows = slice(None) if len(rows_l) == na else np.asarray(rows_l, dtype=np.intp)
            cases = active[rows_l]
            if prev is not None and key in prev:
                old = prev[key]
                pos = np.searchsorted(old.lanes, cases)
                g = _LawGroup(old.law, cases, rows, old.P[pos], old.X[pos], old.Xh, old.gids[pos])
            elif isinstance(key, tuple):
                g = _LawGroup(None, cases, rows, None, None, None, None, act[rows_l[0]].compute)
            else:
                P = np.ascontiguousarray(np.stack([lanes[i].params for i in cases]))
                g = _LawGroup(key, cases, rows, P, None, None, np.arange(len(cases)))
            st["laws"].append((key, g))
        return st

    st = build(active, Q, V)
    W = st["W"]
    histories = []  # (state names, lanes, (lanes, n, n_state, nv) history) of each law group
    # The controller state at t_0 from the errors measured at t_0.
    _errors(0, st, IN, R, lay, ref_rows if rolling else None)
    for key, g in st["laws"]:
        if g.law is None:
            continue
        r = g.rows
        g.X = np.ascontiguousarray(g.law.initial_state(g.P, W[kn.E][r], W[kn.ED][r]), dtype=float)
        if g.X.shape[1]:
            g.Xh = np.empty((len(g.lanes), n) + g.X.shape[1:])
            histories.append((g.law.state_names, g.lanes.copy(), g.Xh))
    stopped = out.stopped
    wall = time.perf_counter()
    bad = kn.record(0, Q, V, cfg, lim, st["inp"], out.Q, out.V, True)
    k = 0
    while True:
        if bad:
            flags = st["inp"][:, 4]
            for lane in active[flags == 1].tolist():
                stopped[lane] = k
            keep = flags == 0
            active = active[keep]
            if not len(active):
                break
            prev = dict(st["laws"])
            st = build(active, st["Q"][keep], st["V"][keep], prev)
            W = st["W"]
        Q, V, inp_a = st["Q"], st["V"], st["inp"]
        if euler and _streamlined(st):
            k, bad, done = _fast(k, st, n, IN, R, lay, cfg, lim, cols, out)
            if done:
                break
            continue
        T = _command(k, st, IN, R, lay, cfg, cols, rolling, ref_rows if rolling else None)
        kn.clip(k, T, V, W, lim, IN, inp_a, out.TAU, out.S)
        if k == n - 1:
            break
        if euler:
            for g in st["plant"]:
                g.aba(Q, V, W[kn.APP], W[kn.ACC])
            bad = kn.advance(k, Q, V, W[kn.ACC], cfg, lay, lim, inp_a, out.Q, out.V)
        else:
            _substeps(k, T, st, IN, lim, lay, config, out)
            check = (k + 1) % 16 == 0 or k + 1 == n - 1
            bad = kn.record(k + 1, Q, V, cfg, lim, inp_a, out.Q, out.V, check)
        k += 1
    out.loop_s = time.perf_counter() - wall
    for names, cases, Xh in histories:
        for j, lane in enumerate(cases.tolist()):
            out.X[lane] = {name: Xh[j, :, r] for r, name in enumerate(names)}
    return out


def _substeps(k, T, st, IN, lim, lay, config, out) -> None:
    """The plant over one control period in ``config.substeps`` steps of RK4 or Euler.

    The torque T is held; the clip of Eq. 23 is evaluated at each stage's velocity.
    """
    W, Q, V, inp = st["W"], st["Q"], st["V"], st["inp"]
    dt = config.dt / config.substeps
    rk4 = config.integrator == "rk4"
    if rk4:
        if "rk4" not in st:  # stage buffers, kept with the lanes
            st["rk4"] = (np.empty((4,) + V.shape), np.empty((4,) + V.shape),
                         np.empty_like(Q), np.empty_like(V))  # fmt: skip
        As, Ks, Qs, Vs = st["rk4"]
    for _ in range(config.substeps):
        if not rk4:
            kn.clip(k, T, V, W, lim, IN, inp, out.TAU, out.S)
            for g in st["plant"]:
                g.aba(Q, V, W[kn.APP], W[kn.ACC])
            kn.euler(Q, V, W[kn.ACC], dt, lay)
            continue
        for i in range(4):
            q, v = (Q, V) if i == 0 else (Qs, Vs)
            kn.clip(k, T, v, W, lim, IN, inp, out.TAU, out.S)
            for g in st["plant"]:
                g.aba(q, v, W[kn.APP], As[i])
            kn.rk4_stage(i, dt, Q, V, As, Ks, Qs, Vs, lay)


def _streamlined(st) -> bool:
    """True when :func:`_fast` can step these lanes: one law; a rolling base compiled."""
    if len(st["laws"]) != 1:
        return False
    if st["fb"] and not _compiled_rolling(st):
        return False
    g = st["laws"][0][1]
    return g.law is not None and isinstance(g.rows, slice)


def _compiled_nominal(st) -> bool:
    """True when the nominal RNEA of every active lane is one compiled call."""
    nom = st["nom"]
    return len(nom) == 1 and isinstance(nom[0], LaneDynamics)


def _compiled_rolling(st) -> bool:
    """True when a diff drive's errors, Eq. 12 and plant are all compiled over lanes."""
    plant = st["plant"]
    return (
        st["fg"] is not None
        and _compiled_nominal(st)
        and len(plant) == 1
        and isinstance(plant[0], RollingLanes)
    )


def _fast(k, st, n, IN, R, lay, cfg, lim, cols, out):
    """Steps 1-5 with every name bound locally, from sample k to the end or a runaway.

    The same kernels and Pinocchio calls as the general loop, in the same order (so the same
    bits); with one lane and one model the RNEA and ABA results are read in place from
    Pinocchio's data (``data.tau``, ``data.ddq``), with no copy.  Returns (k, bad, done).
    """
    W, Q, V, Qm, inp = st["W"], st["Q"], st["V"], st["Qm"], st["inp"]
    g = st["laws"][0][1]
    nom, plant = st["nom"], st["plant"]
    if st["fb"]:  # a diff drive, every kernel compiled (_streamlined): one compiled call
        FG, ri = st["fg"]
        compiled(kn.measure)(k, Q, V, Qm, W, IN, inp, R, lay)
        compiled(rolling_errors)(k, Qm, W, R, FG, ri)
        Xh = g.Xh if g.Xh is not None else np.empty((0, 0, 0, 0))
        n_, p_ = nom[0], plant[0]
        k, bad = compiled(run_rolling_steps)(
            k, n - 1, compiled(g.law.step), W, g.P, g.X, Xh, g.gids, cfg[0], cols, Qm, lay,
            n_.ji, n_.G, n_.P, FG, p_.ji, p_.G, p_.P, p_.RG, ri, p_.implicit_h, Q, V, cfg, lim,
            IN, inp, R, out.TAU, out.S, out.Q, out.V,
        )  # fmt: skip
        return k, bad, bad == 0
    if len(nom) == len(plant) == 1 and all(isinstance(x, LaneDynamics) for x in nom + plant):
        # the whole loop in one compiled call (smc_mm.engine.steps): the same kernels
        compiled(kn.measure)(k, Q, V, Qm, W, IN, inp, R, lay)
        Xh = g.Xh if g.Xh is not None else np.empty((0, 0, 0, 0))
        n_, p_ = nom[0], plant[0]
        k, bad = compiled(run_steps)(
            k, n - 1, compiled(g.law.step), W, g.P, g.X, Xh, g.gids, cfg[0], cols, Qm, lay,
            compiled(nominal_lanes), n_.ji, n_.G, n_.P, compiled(p_.plant_kernel), p_.ji, p_.G,
            p_.P, p_.implicit_h, Q, V, cfg, lim, IN, inp, R, out.TAU, out.S, out.Q, out.V,
        )  # fmt: skip
        return k, bad, bad == 0
    import pinocchio as pin

    step, control, P, X = compiled(g.law.step), g.law.control, g.P, g.X
    control = None if control is None else compiled(control)
    E, ED, ZDD, U, S, VM, APP, ACC = (W[j] for j in (kn.E, kn.ED, kn.ZDD, kn.U, kn.S, kn.VM,
                                                      kn.APP, kn.ACC))  # fmt: skip
    planar = lay[0, 1] >= 0
    a = W[kn.A] if planar or control is not None else U
    h = cfg[0]
    measure, tangent, clip, advance = (compiled(f) for f in (kn.measure, kn.tangent, kn.clip,
                                                              kn.advance_measure))  # fmt: skip
    Th, Sh, Qh, Vh = out.TAU, out.S, out.Q, out.V
    last = n - 1
    single = len(Q) == 1 and len(nom) == 1 and len(plant) == 1
    single = single and all(isinstance(x, DynamicsGroup) for x in nom + plant)
    single = single and nom[0].passive is None and plant[0].passive is None
    if single:  # read Pinocchio's results in place: views of data.tau and data.ddq
        rnea, aba, world = pin.rnea, pin.aba, pin.Convention.WORLD
        mn, dn, mp, dp = nom[0].model, nom[0].data, plant[0].model, plant[0].data
        qm, vm, a0, q, v, app = Qm[0], VM[0], a[0], Q[0], V[0], APP[0]
        T = dn.tau.reshape(1, -1)
        Acc = dp.ddq.reshape(1, -1)
    else:
        T, Acc = W[kn.TAU], ACC
    Xh, gids = g.Xh, g.gids
    measure(k, Q, V, Qm, W, IN, inp, R, lay)
    while True:
        if Xh is not None:  # the controller state at t_k
            Xh[gids, k] = X
        if control is not None:
            control(W, P, X, h, cols, Qm, lay)
        else:
            step(E, ED, ZDD, P, X, h, cols, U, S)
            if planar:
                tangent(Qm, W, lay)
        if single:
            rnea(mn, dn, qm, vm, a0)
        else:
            for gr in nom:
                gr.rnea(Qm, VM, a, T)
        clip(k, T, V, W, lim, IN, inp, Th, Sh)
        if k == last:
            return k, 0, True
        if single:
            aba(mp, dp, q, v, app, world)
        else:
            for gr in plant:
                gr.aba(Q, V, APP, Acc)
        bad = advance(k, Q, V, Acc, cfg, lay, lim, inp, Qh, Vh, Qm, W, IN, R)
        k += 1
        if bad:
            return k, bad, False


def _errors(k, st, IN, R, lay, ref_rows) -> None:
    """Measured state and errors into the work rows (step 1 of the module docs)."""
    W, Qm = st["W"], st["Qm"]
    kn.measure(k, st["Q"], st["V"], Qm, W, IN, st["inp"], R, lay)
    if ref_rows is not None and st["fg"] is not None:
        rolling_errors(k, Qm, W, R, *st["fg"])
    elif ref_rows is not None:
        zr, zdr, zddr = ref_rows[0][k], ref_rows[1][k], ref_rows[2][k]
        for j, fb in enumerate(st["fb"]):
            e, ed, zdd = fb.errors(Qm[j], W[kn.VM, j], zr, zdr, zddr)
            W[kn.E, j], W[kn.ED, j], W[kn.ZDD, j] = e, ed, zdd


def _command(k, st, IN, R, lay, cfg, cols, rolling, ref_rows):
    """The commanded forces of every active lane at sample k (steps 1-3 of the module docs)."""
    W, Qm = st["W"], st["Qm"]
    _errors(k, st, IN, R, lay, ref_rows)
    h = cfg[0]
    for _, g in st["laws"]:
        if g.law is None:  # a generic controller (simulate only: one lane)
            W[kn.TAU, 0] = g.compute(Qm[0].copy(), W[kn.VM, 0].copy(), R[0, k], R[1, k], R[2, k])
            owner = getattr(g.compute, "__self__", None)
            W[kn.S, 0] = np.asarray(getattr(owner, "sliding", np.nan), dtype=float)
            return W[kn.TAU]
        if g.Xh is not None:
            g.Xh[g.gids, k] = g.X
        r = g.rows
        if isinstance(r, slice):
            g.law.step(W[kn.E], W[kn.ED], W[kn.ZDD], g.P, g.X, h, cols, W[kn.U], W[kn.S])
        else:
            u = np.empty((len(r), W.shape[2]))
            s = np.empty_like(u)
            e, ed, zdd = (np.ascontiguousarray(W[j][r]) for j in (kn.E, kn.ED, kn.ZDD))
            g.law.step(e, ed, zdd, g.P, g.X, h, cols, u, s)
            W[kn.U][r] = u
            W[kn.S][r] = s
    if rolling and st["fg"] is not None and _compiled_nominal(st):
        n_ = st["nom"][0]
        rolling_command(Qm, W, *st["fg"], n_.ji, n_.G, n_.P)
        return W[kn.TAU]
    if rolling:
        for j, fb in enumerate(st["fb"]):
            W[kn.TAU, j] = fb.inverse_dynamics(Qm[j], W[kn.VM, j], W[kn.U, j].tolist())
        return W[kn.TAU]
    if lay[0, 1] >= 0:
        kn.tangent(Qm, W, lay)
        a = W[kn.A]
    else:
        a = W[kn.U]
    for g in st["nom"]:
        g.rnea(Qm, W[kn.VM], a, W[kn.TAU])
    return W[kn.TAU]
