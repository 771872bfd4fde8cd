"""The diff drive's compiled kernels over lanes against independent truths.

- the plant (smc_mm.engine.rolling_kernels.rolling_plant: CRBA, RNEA and a reduced Cholesky
  solve) equals Pinocchio's KKT solve of M a + h = f + A^T lambda, A a = 0 (and, with passive
  dynamics under Euler, the dense KKT system with M + h C of smc_mm.engine.dynamics), lane by
  lane with per-lane inertias, to 1e-12 relative; its accelerations keep the rolling (A a = 0);
- Eq. 12 in reduced coordinates (rolling_command) equals RollingFeedback.inverse_dynamics
  (Pinocchio's RNEA), and the reduced errors (rolling_errors) equal RollingFeedback.errors;
- a batch run on the compiled loop keeps the wheels rolling without slip (|A v| < 1e-12) under
  root disturbances, and the one-call loop is the one that ran;
- the compiled path and the Pinocchio path (what the engine falls back to) give the same run.

Geometries: the packaged robot, an axle off the base origin, wheels turned by 90 deg (forward
along the base's y), a left wheel whose frame is flipped (roll sign -1), non-default Kanayama
gains, URDF damping and friction.
"""

from __future__ import annotations

import numpy as np
import pytest

from smc_mm import (
    BatchCase,
    Disturbance,
    ModelVariant,
    SimulationConfig,
    SmcGains,
    initial_state,
    joint_reference,
    simulate,
    simulate_batch,
)
from smc_mm.bases import DiffDriveBase, KanayamaLaw
from smc_mm.controllers import SlidingModeController
from smc_mm.controllers.rolling import RollingFeedback
from smc_mm.engine import kernels as kn
from smc_mm.engine import loop
from smc_mm.engine.compiled_dynamics import lane_dynamics
from smc_mm.engine.dynamics import RollingGroup
from smc_mm.engine.layout import layout
from smc_mm.engine.rolling_kernels import (
    lane_tables,
    rolling_command,
    rolling_errors,
    rolling_lanes,
)
from smc_mm.resources import packaged_urdf
from smc_mm.robot import RobotModel
from smc_mm.trajectories import ArcPath, CirclePath

DD_URDF = packaged_urdf("mm2link_diffdrive.urdf")
GEOMETRIES = ("packaged", "offset", "turned", "flipped", "gains", "damped")
CIRCLE = CirclePath(center=(0.85, 0.0, 0.3), radius=0.1, period=5.0)


def _robot(tmp_path, kind: str, variant: ModelVariant | None = None) -> RobotModel:
    text = DD_URDF.read_text()
    base = DiffDriveBase()
    if kind == "offset":  # the axle 0.15 m ahead of the base origin
        for y in ("0.3", "-0.3"):
            text = text.replace(f'xyz="0 {y} 0"', f'xyz="0.15 {y} 0"')
    elif kind == "turned":  # the wheels on the base's x axis: forward is the base's -y or +y
        for a, b in (("0 -0.3 0", "0.3 0.05 0"), ("0 0.3 0", "-0.3 0.05 0")):
            text = text.replace(
                f'<origin xyz="{a}" rpy="0 0 0"/>', f'<origin xyz="{b}" rpy="0 0 0"/>'
            )
        for name in ("wheel_right_joint", "wheel_left_joint"):
            at = text.index(f'<joint name="{name}"')
            text = text[:at] + text[at:].replace('<axis xyz="0 1 0"/>', '<axis xyz="1 0 0"/>', 1)
    elif kind == "flipped":  # the left wheel's frame turned by pi: it rolls forward at -rate
        old = '<origin xyz="0 0.3 0" rpy="0 0 0"/>'
        assert old in text
        text = text.replace(old, '<origin xyz="0 0.3 0" rpy="0 0 3.141592653589793"/>')
    elif kind == "gains":
        base = DiffDriveBase(tracking=KanayamaLaw(kx=3.0, ky=40.0, ktheta=9.0))
    elif kind == "damped":
        text = text.replace(
            '<limit effort="20.0" velocity="20.0"/>',
            '<limit effort="20.0" velocity="20.0"/><dynamics damping="0.4" friction="0.3"/>',
        )
        text = text.replace('type="revolute">', 'type="revolute"><dynamics damping="0.2"/>')
    path = tmp_path / f"{kind}.urdf"
    path.write_text(text)
    robot = RobotModel(path, base, variant=variant)
    if kind == "flipped":
        assert robot.rolling.signs[1] == -1.0
    if kind == "turned":
        assert abs(robot.rolling.forward[0]) < 1e-12 and robot.rolling.axle[1] == 0.05
    if kind == "damped":
        assert not robot.passive.is_zero
    return robot


def _states(robot, rng, n):
    """n random configurations and rolling velocities v = S nu (seeded)."""
    Q = np.stack([robot.coords.configuration(rng.uniform(-2.0, 2.0, robot.nv)) for _ in range(n)])
    V = rng.normal(0.0, 2.0, (n, robot.nv - 3)) @ robot.rolling.S.T
    return np.ascontiguousarray(Q), np.ascontiguousarray(V)


def _models(tmp_path, kind):
    """Two variants of one geometry (per-lane inertias), keyed 0 and 1."""
    return {0: _robot(tmp_path, kind), 1: _robot(tmp_path, kind, ModelVariant(mass_scale=1.4))}


@pytest.mark.parametrize("implicit_h", [0.0, 1e-3], ids=["explicit", "implicit"])
@pytest.mark.parametrize("kind", GEOMETRIES)
def test_plant_equals_the_kkt_solve_and_keeps_the_rolling(tmp_path, kind, implicit_h):
    """Compiled S^T M S nu_dot = S^T (f - h) equals Pinocchio's constrained dynamics, A a = 0."""
    models = _models(tmp_path, kind)
    keys = [0, 1, 1, 0, 1] * 7 + [1, 0]  # 37: a block of lanes (vectorised RNEA) and a tail
    rng = np.random.default_rng(11)
    Q, V = _states(models[0], rng, len(keys))
    T = rng.normal(0.0, 5.0, V.shape)  # root entries too: a disturbance the constraint projects
    plant = rolling_lanes(keys, models, implicit_h)
    out = np.empty_like(V)
    plant.aba(Q, V, T, out)
    for lane, key in enumerate(keys):
        robot = models[key]
        passive = None if robot.passive.is_zero else robot.passive
        ref = RollingGroup([lane], robot.model, robot.rolling, passive, implicit_h)
        want = np.empty_like(V)
        ref.aba(Q, V, T, want)
        scale = np.abs(want[lane]).max()
        assert np.abs(out[lane] - want[lane]).max() <= 1e-12 * scale, (lane, out[lane], want)
        assert np.abs(robot.rolling.A @ out[lane]).max() < 1e-12 * scale
    assert not np.allclose(out[0], out[3])  # the lanes' states differ


@pytest.mark.parametrize("kind", GEOMETRIES)
def test_command_equals_rolling_feedback(tmp_path, kind):
    """Compiled tau = S^T (RNEA(q, v, S u) - tau_p) equals RollingFeedback's (Pinocchio's RNEA)."""
    models = _models(tmp_path, kind)
    keys = [1, 0, 1]
    rng = np.random.default_rng(5)
    Q, V = _states(models[0], rng, len(keys))
    V = V + rng.normal(0.0, 0.1, V.shape)  # a measured velocity may leave the range of S
    nv = V.shape[1]
    W = np.zeros((kn.N_WORK, len(keys), nv))
    W[kn.VM] = V
    W[kn.U] = rng.normal(0.0, 3.0, V.shape)
    nominal = lane_dynamics(keys, models)
    RG, ri = lane_tables(keys, models)
    rolling_command(Q, W, RG, ri, nominal.ji, nominal.G, nominal.P)
    for lane, key in enumerate(keys):
        m = models[key]
        known = None if m.passive.is_zero else m.passive
        fb = RollingFeedback(m, m.model, m.model.createData(), passive=known)
        want = fb.inverse_dynamics(Q[lane], V[lane], W[kn.U, lane].tolist())
        scale = np.abs(want).max()
        assert np.abs(W[kn.TAU, lane] - want).max() <= 1e-12 * scale, (lane, W[kn.TAU, lane])
        assert np.all(W[kn.TAU, lane, :3] == 0.0)


@pytest.mark.parametrize("kind", GEOMETRIES)
def test_errors_equal_rolling_feedback(tmp_path, kind):
    """Compiled reduced errors (wheel rates against Kanayama's law) equal RollingFeedback's."""
    models = _models(tmp_path, kind)
    robot = models[0]
    keys = [0, 1, 0, 1]
    rng = np.random.default_rng(8)
    Q, V = _states(robot, rng, len(keys))
    nv, n_t = robot.nv, 3
    R = rng.normal(0.0, 0.5, (3, n_t, len(keys), nv))[:, :, 0]  # (3, n, nv) reference rows
    R = np.ascontiguousarray(R)
    W = np.zeros((kn.N_WORK, len(keys), nv))
    Qm = np.empty_like(Q)
    inp = np.full((len(keys), 5), -1, dtype=np.int64)
    inp[:, 3], inp[:, 4] = np.arange(len(keys)), 0
    lay = layout(robot.model, robot.coords)
    RG, ri = lane_tables(keys, models)
    k = 2
    kn.measure(k, Q, V, Qm, W, np.zeros((1, 1, nv)), inp, R, lay)
    rolling_errors(k, Qm, W, R, RG, ri)
    for lane, key in enumerate(keys):
        m = models[key]
        fb = RollingFeedback(m, m.model, m.model.createData())
        want = fb.errors(Q[lane], V[lane], R[0, k], R[1, k], R[2, k])
        for row, w in zip((kn.E, kn.ED, kn.ZDD), want):
            w = np.asarray(w)
            assert np.abs(W[row, lane] - w).max() <= 1e-12 * (1.0 + np.abs(w).max()), row
    wheels = list(robot.rolling.wheel_v)
    assert np.abs(W[kn.ED][:, wheels]).min() > 0.0  # the wheel terms are really there


def _config_ref(robot, duration=0.4):
    config = SimulationConfig(duration=duration)
    ref = joint_reference(robot, config.time_grid(), ArcPath(radius=0.8, speed=0.15), CIRCLE)
    return config, ref


def test_a_batch_keeps_rolling_without_slip_on_the_one_call_loop(monkeypatch):
    """Every lane's velocity stays in the range of S (|A v| < 1e-12) under root disturbances."""
    robot = RobotModel(DD_URDF, "diff_drive")
    config, ref = _config_ref(robot)
    calls = []
    real = loop.compiled(loop.run_rolling_steps)

    def spy(*args):
        calls.append(args[0])
        return real(*args)

    monkeypatch.setattr(loop, "run_rolling_steps", spy)
    off = tuple([0.0] * (robot.nv - 2) + [0.1, -0.05])
    cases = [
        BatchCase("smc", SmcGains(lam, 20.0, 0.05, "arctan"), z_offset=off,
                  disturbance=Disturbance(amplitude=5.0, frequency=3.0, seed=i))
        for i, lam in enumerate((20.0, 50.0, 80.0))
    ]  # fmt: skip
    results = simulate_batch(robot, ref, None, config, cases)
    assert calls == [0]  # the whole run in one compiled call
    for res in results:
        slip = res.v @ robot.rolling.A.T
        assert np.abs(slip).max() < 1e-12
        assert np.ptp(res.v[:, 0]) > 0.01  # the base did move


def test_the_compiled_path_and_the_pinocchio_path_give_the_same_run(monkeypatch):
    """With the kernels refused (the fallback), the same case runs the same to 1e-9."""
    robot = RobotModel(DD_URDF, "diff_drive")
    config, ref = _config_ref(robot)
    off = np.zeros(robot.nv)
    off[robot.arm_v_index] = 0.1
    q0, v0 = initial_state(robot, ref, z_offset=off)
    ctrl = SlidingModeController(robot, SmcGains(50.0, 10.0, 0.05, "arctan"))
    fast = simulate(robot, ctrl, ref, None, config, q0, v0)
    monkeypatch.setattr(loop, "lane_tables", lambda keys, models: None)
    monkeypatch.setattr(loop, "rolling_lanes", lambda keys, models, h: None)
    slow = simulate(robot, ctrl, ref, None, config, q0, v0)
    assert not np.array_equal(fast.q, slow.q)  # two paths (different RNEA code), not one
    for name in ("q", "v", "tau_cmd"):
        a, b = getattr(fast, name), getattr(slow, name)
        assert np.abs(a - b).max() <= 1e-9 * (1.0 + np.abs(b).max()), name


@pytest.mark.parametrize("kind", GEOMETRIES)
def test_on_the_reference_the_wheel_references_are_its_rolling_rates(tmp_path, kind):
    """At the reference pose and twist, Kanayama's errors vanish: eta_d = the rates of v = S nu.

    The reference twist is the world rate of a rolling motion v = S nu (random wheel rates),
    so the wheel-rate errors are 0 and eta_d is nu's wheel entries, on every geometry.
    """
    models = _models(tmp_path, kind)
    robot = models[0]
    keys = [0, 1, 0]
    rng = np.random.default_rng(3)
    Q, V = _states(robot, rng, len(keys))
    nv, wheels = robot.nv, list(robot.rolling.wheel_v)
    R = np.zeros((3, len(keys), nv))  # sample n is lane n's reference
    for n in range(len(keys)):
        x, y, c, s = Q[n, :4]
        R[0, n, :3] = x, y, np.arctan2(s, c)
        R[1, n, :3] = c * V[n, 0] - s * V[n, 1], s * V[n, 0] + c * V[n, 1], V[n, 2]
    RG, ri = lane_tables(keys, models)
    lay = layout(robot.model, robot.coords)
    inp = np.full((1, 5), -1, dtype=np.int64)
    inp[0, 3:] = 0, 0
    for n in range(len(keys)):
        W = np.zeros((kn.N_WORK, 1, nv))
        Qm = np.empty((1, Q.shape[1]))
        kn.measure(n, Q[n : n + 1], V[n : n + 1], Qm, W, np.zeros((1, 1, nv)), inp, R, lay)
        rolling_errors(n, Qm, W, R, RG[n : n + 1], ri)
        assert np.abs(W[kn.ED, 0, wheels]).max() < 1e-12 * (1.0 + np.abs(V[n, wheels]).max())
        assert np.abs(V[n, wheels]).min() > 1e-3  # non-trivial rates
