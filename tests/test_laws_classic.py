"""The classic laws' kernels against their formulas, and the engine's controller state.

- Classic SMC (smc_mm.laws.smc): s = ed + lam e, u = zdd - lam ed - k phi(s / Phi) for every
  switching function, checked against the numpy reference phi of smc_mm.switching on random
  errors; every term (feed-forward, lam ed, k phi, the surface) changes u, so dropping one fails.
- Computed torque: u = zdd - kd ed - kp e.
- Both: zero u and NaN s outside the coordinates the law acts on.
- A law with state (a test law: X' = e, u = -ki X): the engine integrates X on the control grid
  with the zero-order hold (explicit Euler: X_{k+1} = X_k + h e_k, checked against the recorded
  errors), stores it in the result by name, saves and loads it, and a batch reproduces it bit
  for bit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from smc_mm import (
    BatchCase,
    CirclePath,
    RobotModel,
    SimulationConfig,
    SimulationResult,
    StraightLinePath,
    joint_reference,
    simulate,
    simulate_batch,
)
from smc_mm._jit import njit
from smc_mm.controllers import LawController
from smc_mm.laws import LAWS, ComputedTorque, Law, PDGains, SlidingMode, SmcGains
from smc_mm.switching import SWITCHING_FUNCTIONS

RNG = np.random.default_rng(11)


def _lanes(N=7, nv=5):
    e = RNG.normal(0.0, 0.05, (N, nv))
    ed = RNG.normal(0.0, 0.5, (N, nv))
    zdd = RNG.normal(0.0, 2.0, (N, nv))
    return e, ed, zdd


@pytest.mark.parametrize("switching", sorted(SWITCHING_FUNCTIONS))
def test_smc_kernel_is_the_law(switching):
    """u and s of the kernel equal the formula per lane, with gains per coordinate and lane."""
    e, ed, zdd = _lanes()
    N, nv = e.shape
    gains = [
        SmcGains(tuple(RNG.uniform(10, 100, nv)), tuple(RNG.uniform(1, 50, nv)), 0.05, switching)
        for _ in range(N)
    ]
    P = SlidingMode.lanes(gains, nv)
    u, s = np.empty((N, nv)), np.empty((N, nv))
    cols = np.arange(nv, dtype=np.int64)
    SlidingMode.step(e, ed, zdd, P, np.zeros((N, 0, nv)), 1e-3, cols, u, s)
    lam = np.array([g.lam for g in gains])
    k = np.array([g.k for g in gains])
    s_ref = ed + lam * e
    u_ref = zdd - lam * ed - k * SWITCHING_FUNCTIONS[switching](s_ref / 0.05)
    np.testing.assert_allclose(s, s_ref, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(u, u_ref, rtol=1e-12, atol=1e-12)


def test_computed_torque_kernel_is_the_law():
    """U = zdd - kd ed - kp e."""
    e, ed, zdd = _lanes()
    N, nv = e.shape
    gains = [PDGains(tuple(RNG.uniform(100, 900, nv)), tuple(RNG.uniform(5, 60, nv)))] * N
    P = ComputedTorque.lanes(gains, nv)
    u, s = np.empty((N, nv)), np.empty((N, nv))
    ComputedTorque.step(e, ed, zdd, P, np.zeros((N, 0, nv)), 1e-3, np.arange(nv), u, s)
    kp, kd = np.array(gains[0].kp), np.array(gains[0].kd)
    np.testing.assert_allclose(u, zdd - kd * ed - kp * e, rtol=1e-13, atol=1e-12)
    assert np.isnan(s).all()


@pytest.mark.parametrize("law", [SlidingMode, ComputedTorque])
def test_coordinates_outside_cols_get_no_command(law):
    """Only the listed coordinates are acted on (a diff drive's unactuated root is not)."""
    e, ed, zdd = _lanes(3)
    P = law.lanes([law.gains_type()] * 3, 5)
    u, s = np.full((3, 5), 7.0), np.full((3, 5), 7.0)
    law.step(e, ed, zdd, P, np.zeros((3, 0, 5)), 1e-3, np.array([3, 4]), u, s)
    assert np.all(u[:, :3] == 0.0) and np.isnan(s[:, :3]).all()
    assert np.all(u[:, 3:] != 0.0)


def test_registry_and_description():
    """Both classic laws are registered; describe gives gains by scenario key per coordinate."""
    assert LAWS["smc"] is SlidingMode and LAWS["computed_torque"] is ComputedTorque
    d = SlidingMode.describe(SmcGains(lam=(1, 2, 3), k=4.0, switching="sat"), 3)
    assert d == {
        "law": "smc",
        "lambda": [1.0, 2.0, 3.0],
        "k": [4.0] * 3,
        "boundary": [0.05] * 3,
        "switching": "sat",
    }


# -- a law with state, for the engine's controller-state machinery -------------------------
@dataclass(frozen=True)
class _IGains:
    ki: float = 50.0


@njit
def _istep(e, ed, zdd, P, X, h, cols, u, s):
    for n in range(e.shape[0]):
        for i in range(e.shape[1]):
            u[n, i] = 0.0
            s[n, i] = np.nan
        for c in range(cols.shape[0]):
            i = cols[c]
            u[n, i] = zdd[n, i] - 40.0 * ed[n, i] - 400.0 * e[n, i] - P[n, 0, i] * X[n, 0, i]
            X[n, 0, i] = X[n, 0, i] + h * e[n, i]


class _Integral(Law):
    name = "test_integral"
    gains_type = _IGains
    gain_keys = {"ki": "ki"}
    state_names = ("integral",)

    @classmethod
    def params(cls, gains, nv):
        return np.full((1, nv), gains.ki)

    step = staticmethod(_istep)


class _IntegralController(LawController):
    law = _Integral


@pytest.fixture
def integral_law(monkeypatch):
    monkeypatch.setitem(LAWS, "test_integral", _Integral)
    return _Integral


def test_controller_state_is_integrated_stored_and_batched(integral_law, tmp_path):
    """X_{k+1} = X_k + h e_k from X_0 = 0; in the result by name; saved; batch = single."""
    robot = RobotModel()
    config = SimulationConfig(duration=0.2)
    ref = joint_reference(
        robot, config.time_grid(), StraightLinePath(speed=0.1), CirclePath((0.85, 0, 0.3), 0.15, 5)
    )
    from smc_mm import initial_state

    q0, v0 = initial_state(robot, ref, z_offset=(0.02, 0.0, 0.0, 0.1, -0.05))
    res = simulate(robot, _IntegralController(robot, _IGains()), ref, None, config, q0, v0)
    X = res.controller_state["integral"]
    assert X.shape == (len(res.t), robot.nv)
    e = res.error
    np.testing.assert_array_equal(X[0], 0.0)
    np.testing.assert_allclose(X[1:], np.cumsum(e[:-1], axis=0) * config.dt, rtol=1e-10, atol=1e-14)
    loaded = SimulationResult.load(res.save(tmp_path / "run.npz"))
    np.testing.assert_array_equal(loaded.controller_state["integral"], X)
    case = BatchCase("test_integral", _IGains(), z_offset=(0.02, 0.0, 0.0, 0.1, -0.05))
    other = BatchCase("smc", SmcGains(), z_offset=(0.0, 0.0, 0.0, 0.05, 0.0))
    batch = simulate_batch(robot, ref, None, config, [other, case, other])
    np.testing.assert_array_equal(batch[1].controller_state["integral"], X)
    np.testing.assert_array_equal(batch[1].q, res.q)
    assert batch[0].controller_state == {}
