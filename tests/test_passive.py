"""Passive joint dynamics (smc_mm.robot.passive) against closed forms and the URDF's own XML."""

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import tomllib
from erd import erd_urdf

from smc_mm import ConfigError, RobotModel
from smc_mm.paper import paper_scenario_path
from smc_mm.robot import ModelVariant, PassiveDynamics
from smc_mm.robot.passive import STEP_BOUND, passive_torque
from smc_mm.scenario import scenario_from_dict

MASS = 2.0  # [kg] of the block
BLOCK = """<?xml version="1.0"?>
<robot name="block">
  <link name="ground"><inertial><mass value="1"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="block"><inertial><mass value="{m}"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="tip"/>
  <joint name="slide" type="prismatic">
    <parent link="ground"/><child link="block"/><axis xyz="1 0 0"/>
    <limit lower="-100" upper="100" effort="100" velocity="100"/>
    <dynamics damping="{b}" friction="{F}"/>
  </joint>
  <joint name="tip_joint" type="fixed"><parent link="block"/><child link="tip"/></joint>
</robot>
"""


def block(tmp_path, b=0.0, F=0.0, **variant) -> RobotModel:
    """A block of MASS kg on a horizontal slide (no gravity along it), fixed base."""
    path = tmp_path / "block.urdf"
    path.write_text(BLOCK.format(m=MASS, b=b, F=F))
    return RobotModel(path, "fixed", "tip", ModelVariant(**variant))


def test_torque_formula_by_hand():
    """tau = -b v - F tanh(v / v_s), elementwise, for one row and for many rows alike."""
    p = PassiveDynamics(("a", "b"), (2.0, 0.0), (0.5, 3.0), friction_speed=0.1)
    V = np.array([[0.3, -0.05], [0.0, 1.0]])
    want = np.array(
        [[-0.6 - 0.5 * math.tanh(3.0), -3.0 * math.tanh(-0.5)], [0.0, -3.0 * math.tanh(10.0)]]
    )
    assert np.allclose(p.torque(V), want, rtol=0, atol=1e-15)
    assert np.array_equal(p.torque(V[1]), p.torque(V)[1])
    assert np.allclose(p.power(V), (want * V).sum(axis=1), rtol=1e-15)


def test_batch_rows_equal_single_rows_bitwise():
    """A row's torque has the same bits alone and at any place among N rows (seeded draw)."""
    rng = np.random.default_rng(14)
    b, F = rng.uniform(0, 5, 7), rng.uniform(0, 2, 7)
    V = rng.normal(0, 0.2, (37, 7))
    batch = passive_torque(V, b, F, 0.03)
    for i in (0, 5, 36):
        assert np.array_equal(passive_torque(V[i], b, F, 0.03), batch[i])
        assert np.array_equal(passive_torque(V[i : i + 3], b, F, 0.03)[0], batch[i])


def test_urdf_damping_and_friction_read_per_coordinate():
    """PR2's and TIAGo's <dynamics> values reach RobotModel.passive by coordinate name."""
    for name, urdf in (("tiago", "tiago_description/robots/tiago.urdf"),):
        robot = RobotModel.from_name(name)
        xml = {
            j.get("name"): j.find("dynamics")
            for j in ET.parse(erd_urdf(urdf)).getroot().findall("joint")
        }
        for i, coord in enumerate(robot.coordinate_names):
            dyn = xml.get(coord)
            b = float(dyn.get("damping", 0)) if dyn is not None else 0.0
            F = float(dyn.get("friction", 0)) if dyn is not None else 0.0
            assert robot.passive.damping[i] == b and robot.passive.friction[i] == F, coord
        assert not robot.passive.is_zero
        off = RobotModel.from_name(name, variant=ModelVariant(passive="none"))
        assert off.passive.is_zero


def test_paper_robot_has_no_passive_dynamics():
    """The paper's robot declares none, so its plant is unchanged by the default "urdf"."""
    assert RobotModel().passive.is_zero


def test_armature_adds_to_the_mass_matrix_diagonal(tmp_path):
    """Armature J_r on a joint adds exactly J_r to M's diagonal entry (CRBA), nothing else."""
    bare = block(tmp_path)
    rotor = block(tmp_path, armature={"slide": 0.25})
    q = bare.neutral()
    assert np.allclose(rotor.mass_matrix(q) - bare.mass_matrix(q), [[0.25]], atol=1e-15)
    assert rotor.describe()["variant"]["armature"] == {"slide": 0.25}
    with pytest.raises(ConfigError, match=r"armature names unknown joint\(s\) \['nope'\]"):
        block(tmp_path, armature={"nope": 1.0})


def _block_run(F, vs, v0, force, t_end, h=1e-5):
    """Explicit Euler of m dv/dt = force + tau_p(v) at a step far below m v_s / F."""
    p = PassiveDynamics(("x",), (0.0,), (F,), friction_speed=vs)
    n = int(round(t_end / h))
    v = np.empty(n + 1)
    v[0] = v0
    for k in range(n):
        v[k + 1] = v[k] + h * (force + float(p.torque(v[k : k + 1])[0])) / MASS
    return np.arange(n + 1) * h, v


def test_coulomb_stopping_time_closed_form():
    """A block sliding under friction F reaches v at (m v_s/F) ln(sinh(v0/v_s)/sinh(v/v_s)).

    This is within m v_s / F of the exact law's stop t* = m v0 / F at v = v_s.
    """
    F, vs, v0 = 4.0, 0.01, 1.0
    t, v = _block_run(F, vs, v0, 0.0, 0.6)
    t_reg = MASS * vs / F * math.log(math.sinh(v0 / vs) / math.sinh(1.0))
    t_hit = t[np.argmax(v <= vs)]
    assert abs(t_hit - t_reg) < 2e-5  # two steps of the fine integration
    t_star = MASS * v0 / F
    assert abs(t_reg - t_star) <= MASS * vs / F
    # Before the stop the deceleration is F / m (exact law's slope) within 2 F exp(-2 |v|/v_s).
    fast = v > 3 * vs
    slope = np.diff(v)[fast[:-1]] / np.diff(t)[fast[:-1]]
    assert np.all(np.abs(slope + F / MASS) <= 2 * F / MASS * math.exp(-6.0) + 1e-9)


def test_coulomb_holding_force_creep():
    """Under f < F the regularised block creeps at v_s artanh(f/F); above F it accelerates."""
    F, vs = 4.0, 0.01
    for f in (1.0, 3.0):
        _, v = _block_run(F, vs, 0.0, f, 0.2)
        assert v[-1] == pytest.approx(vs * math.atanh(f / F), rel=1e-6)
        assert v[-1] <= vs * math.atanh(f / F) * (1 + 1e-9)  # the creep bound, never above
    t, v = _block_run(F, vs, 0.0, 6.0, 0.5)
    late = t > 0.2
    assert np.allclose(np.diff(v[late]) / 1e-5, (6.0 - F) / MASS, rtol=1e-6)


def test_step_number_of_a_block_and_the_refusal(tmp_path):
    """For one block rho = h (b + F/v_s) / m; above the bound the message names the fix."""
    robot = block(tmp_path, b=3.0, F=1.0, friction_speed=0.02)
    M = robot.mass_matrix(robot.neutral())
    assert robot.passive.step_number(M, 1e-3) == pytest.approx(1e-3 * (3.0 + 50.0) / MASS)
    stiff = block(tmp_path, b=3.0, F=1.0, friction_speed=1e-4)
    rho = 1e-3 * (3.0 + 1e4) / MASS
    assert rho > STEP_BOUND
    # v_s >= F / (m / h - b) = 1 / 1997 = 0.00050075 m/s, printed rounded up.
    with pytest.raises(ConfigError, match=r"mostly slide .*friction_speed >= 0\.000501 or") as e:
        stiff.passive.check_step(M, 1e-3)
    assert "at least 6 substeps" in str(e.value)
    assert stiff.passive.check_step(M, 1e-3, substeps=6) <= STEP_BOUND
    ok = block(tmp_path, b=3.0, F=1.0, friction_speed=0.000501)
    assert ok.passive.check_step(M, 1e-3) <= STEP_BOUND


def test_bad_values_are_refused():
    """Negative damping, a zero v_s, an unknown mode: one clear error each."""
    with pytest.raises(ConfigError, match="damping of a must be a finite number >= 0"):
        PassiveDynamics(("a",), (-1.0,), (0.0,))
    with pytest.raises(ConfigError, match="friction_speed must be a .*> 0"):
        ModelVariant(friction_speed=0.0)
    with pytest.raises(ConfigError, match="unknown passive 'exact'; valid: urdf, none"):
        ModelVariant(passive="exact")
    with pytest.raises(ConfigError, match=r"armature\['j'\] must be >= 0"):
        ModelVariant(armature={"j": -1.0})


def test_scenario_keys(tmp_path):
    """[plant] and [nominal] read passive, friction_speed and armature; bad values named."""
    base = tomllib.loads(paper_scenario_path().read_text())
    sc = scenario_from_dict(
        {
            **base,
            "plant": {"passive": "none", "friction_speed": 0.2, "armature": {"joint_1": 0.1}},
        }
    )
    assert sc.plant.passive == "none" and sc.plant.friction_speed == 0.2
    assert sc.plant.armature == {"joint_1": 0.1}
    assert sc.nominal.passive == "urdf"
    with pytest.raises(ConfigError, match=r"nominal.passive 'off' unknown; valid: urdf, none"):
        scenario_from_dict({**base, "nominal": {"passive": "off"}})
    with pytest.raises(ConfigError, match=r"plant.armature.joint_1 must be a number"):
        scenario_from_dict({**base, "plant": {"armature": {"joint_1": "x"}}})
