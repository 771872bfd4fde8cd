"""RobotModel and ModelVariant API: sizes, variants against closed-form truths, and errors.

Truths: a point payload m at the end effector adds m J^T J to M (and m J^T Jdot v to h);
scaling every arm body by s scales a fixed-base arm's M and h by s; the base-only part of
the planar M is diag(52, 52, 1.2, 0, 0) in Pinocchio's local base velocities.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pinocchio as pin
import pytest

from smc_mm.bases import PlanarBase
from smc_mm.errors import ConfigError, FrameError, SmcMmError, UrdfError
from smc_mm.resources import packaged_urdf
from smc_mm.robot import ModelVariant, RobotModel

URDF = packaged_urdf()
M_BASE_ONLY = np.diag([52.0, 52.0, 1.2, 0.0, 0.0])


def _planar_states(seed: int, n: int):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        x, y, psi, t1, t2 = rng.uniform(
            [-3, -3, -np.pi, -np.pi, -np.pi], [3, 3, np.pi, np.pi, np.pi]
        )
        yield np.array([x, y, np.cos(psi), np.sin(psi), t1, t2]), rng.uniform(-2.0, 2.0, 5)


def _arm_states(seed: int, n: int):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        yield rng.uniform(-np.pi, np.pi, 2), rng.uniform(-2.0, 2.0, 2)


@pytest.fixture(scope="module")
def robot() -> RobotModel:
    return RobotModel(URDF)


@pytest.fixture(scope="module")
def fixed() -> RobotModel:
    return RobotModel(URDF, base="fixed")


def test_default_urdf_is_the_packaged_robot():
    """RobotModel() loads the packaged mm2link.urdf with a planar base and the ee frame."""
    default = RobotModel()
    assert default.urdf_path == packaged_urdf()
    assert (default.base.kind, default.ee_frame) == ("planar", "ee")


def test_planar_sizes_names_and_indices(robot):
    """The planar robot has nq = 6, nv = 5 and base-then-arm coordinate names and indices."""
    assert (robot.nq, robot.nv) == (6, 5)
    assert robot.coordinate_names == ("base_x", "base_y", "base_yaw", "joint_1", "joint_2")
    assert robot.arm_joint_names == ("joint_1", "joint_2")
    np.testing.assert_array_equal(robot.base_v_index, [0, 1, 2])
    np.testing.assert_array_equal(robot.arm_v_index, [3, 4])
    assert (robot.joint_q_index("joint_1"), robot.joint_v_index("joint_2")) == (4, 4)
    assert {"ee", "base_link", "link_1", "link_2"} <= set(robot.frame_names)


def test_fixed_base_has_two_coordinates(fixed):
    """A fixed base leaves nq = nv = 2, only the arm joints, and no base indices."""
    assert (fixed.nq, fixed.nv) == (2, 2)
    assert fixed.coordinate_names == ("joint_1", "joint_2")
    assert fixed.base_v_index.size == 0
    np.testing.assert_array_equal(fixed.arm_v_index, [0, 1])


def test_fixed_base_dynamics_equal_planar_arm_block(robot, fixed):
    """M_fixed(th) = M_planar(q)[3:, 3:] and h_fixed = h_planar[3:] when the base is at rest."""
    for q, v in _planar_states(1, 20):
        v[:3] = 0.0
        th = q[4:]
        np.testing.assert_allclose(fixed.mass_matrix(th), robot.mass_matrix(q)[3:, 3:], atol=1e-12)
        np.testing.assert_allclose(
            fixed.nonlinear_effects(th, v[3:]), robot.nonlinear_effects(q, v)[3:], atol=1e-12
        )


@pytest.mark.parametrize("mass,radius", [(1.5, 0.0), (0.7, 0.05)])
def test_payload_adds_point_mass_inertia(robot, mass, radius):
    """A payload adds m to the total mass and m J_lin^T J_lin + 2/5 m r^2 J_ang^T J_ang to M."""
    loaded = robot.with_variant(ModelVariant(payload_mass=mass, payload_radius=radius))
    assert pin.computeTotalMass(loaded.model) == pytest.approx(60.0 + mass, abs=1e-12)
    for q, _ in _planar_states(2, 20):
        J = robot.frame_jacobian(q)
        added = mass * J[:3].T @ J[:3] + 0.4 * mass * radius**2 * J[3:].T @ J[3:]
        np.testing.assert_allclose(loaded.mass_matrix(q) - robot.mass_matrix(q), added, atol=1e-12)


def test_payload_adds_point_mass_bias_force(robot):
    """A point payload adds m J_lin^T (Jdot v)_lin to h(q, v)."""
    mass = 2.0
    loaded = robot.with_variant(ModelVariant(payload_mass=mass))
    for q, v in _planar_states(3, 20):
        J, Jdot = robot.frame_jacobian(q), robot.frame_jacobian_dot(q, v)
        added = mass * J[:3].T @ (Jdot[:3] @ v)
        delta = loaded.nonlinear_effects(q, v) - robot.nonlinear_effects(q, v)
        np.testing.assert_allclose(delta, added, atol=1e-10)


@pytest.mark.parametrize("scale", [0.5, 2.0, 3.7])
def test_mass_scale_scales_fixed_arm_dynamics(fixed, scale):
    """With the base fixed, M(scale s) == s M(1) and h(scale s) == s h(1)."""
    scaled = fixed.with_variant(ModelVariant(mass_scale=scale))
    for th, thd in _arm_states(4, 20):
        np.testing.assert_allclose(
            scaled.mass_matrix(th), scale * fixed.mass_matrix(th), rtol=1e-12
        )
        np.testing.assert_allclose(
            scaled.nonlinear_effects(th, thd), scale * fixed.nonlinear_effects(th, thd), atol=1e-12
        )


def test_mass_scale_leaves_the_base_alone(robot):
    """On the planar robot M(s) - M_base == s (M(1) - M_base), M_base = diag(52, 52, 1.2, 0, 0)."""
    s = 2.0
    scaled = robot.with_variant(ModelVariant(mass_scale=s))
    assert pin.computeTotalMass(scaled.model) == pytest.approx(52.0 + 8.0 * s, abs=1e-12)
    for q, _ in _planar_states(5, 20):
        arm = robot.mass_matrix(q) - M_BASE_ONLY
        np.testing.assert_allclose(scaled.mass_matrix(q) - M_BASE_ONLY, s * arm, atol=1e-12)


@pytest.mark.parametrize(
    "variant,total",
    [
        (ModelVariant(joint_mass_scale={"joint_2": 2.0}), 63.0),
        (ModelVariant(mass_scale=2.0, joint_mass_scale={"joint_1": 1.0}), 63.0),
        (ModelVariant(joint_mass_scale={"root_joint": 2.0}), 112.0),
    ],
)
def test_joint_mass_scale_overrides_per_joint(robot, variant, total):
    """joint_mass_scale scales only the named joint's bodies and overrides mass_scale."""
    assert pin.computeTotalMass(robot.with_variant(variant).model) == pytest.approx(total)


def test_with_variant_keeps_urdf_base_and_frame(robot):
    """with_variant rebuilds the same URDF, base kind and frame with the new variant."""
    variant = ModelVariant(payload_mass=1.0)
    other = robot.with_variant(variant)
    assert (other.urdf_path, other.base.kind, other.ee_frame) == (URDF, "planar", "ee")
    assert other.variant == variant and robot.variant.is_identity


def test_describe_round_trips_through_json(robot):
    """from_description(json(describe())) rebuilds a model with the same description and M."""
    variant = ModelVariant(1.3, {"joint_2": 0.8}, payload_mass=0.5, payload_radius=0.02)
    original = RobotModel(URDF, "planar", "link_2", variant)
    desc = json.loads(json.dumps(original.describe()))
    rebuilt = RobotModel.from_description(desc)
    assert rebuilt.describe() == original.describe()
    assert rebuilt.variant == variant and rebuilt.ee_frame == "link_2"
    for q, _ in _planar_states(6, 5):
        np.testing.assert_array_equal(rebuilt.mass_matrix(q), original.mass_matrix(q))


def test_base_object_is_accepted():
    """A Base instance works like its kind string."""
    model = RobotModel(URDF, base=PlanarBase())
    assert (model.nq, model.nv, model.base.kind) == (6, 5, "planar")


def test_repr_names_urdf_base_and_sizes(robot):
    """repr(RobotModel) names the URDF, base kind, frame and sizes."""
    assert repr(robot) == (
        f"RobotModel(urdf={str(URDF)!r}, base='planar', ee_frame='ee', nq=6, nv=5)"
    )


def test_missing_urdf_raises_urdf_error(tmp_path):
    """A missing URDF path raises UrdfError (a ValueError) whose message contains the path."""
    path = tmp_path / "nowhere" / "robot.urdf"
    with pytest.raises(UrdfError, match="URDF file not found") as info:
        RobotModel(path)
    assert str(path) in str(info.value) and isinstance(info.value, ValueError)


@pytest.mark.parametrize("text", ["<robot name='x'><link name='a'></robot", "not xml", ""])
def test_malformed_urdf_raises_one_line_urdf_error(tmp_path, text):
    """A malformed URDF raises UrdfError 'cannot parse URDF <path>: ...' on one line."""
    path = tmp_path / "broken.urdf"
    path.write_text(text)
    with pytest.raises(UrdfError, match="cannot parse URDF") as info:
        RobotModel(path)
    assert str(path) in str(info.value) and "\n" not in str(info.value)


def test_unknown_frame_raises_frame_error_listing_frames(robot):
    """An unknown frame raises FrameError (a KeyError) whose plain message lists 'ee'."""
    with pytest.raises(FrameError, match=r"^unknown frame 'tool0'; frames: .*\bee\b") as info:
        RobotModel(URDF, ee_frame="tool0")
    assert isinstance(info.value, KeyError) and "base_link" in str(info.value)
    with pytest.raises(FrameError, match="unknown frame 'tool0'"):
        robot.frame_position(robot.neutral(), "tool0")
    with pytest.raises(FrameError, match="unknown frame 'tool0'"):
        robot.frame_id("tool0")


def test_unknown_base_kind_raises_config_error():
    """An unknown base kind raises ConfigError listing the valid kinds."""
    valid = "valid kinds: diff_drive, fixed, planar"
    with pytest.raises(ConfigError, match=f"unknown base kind 'omni'; {valid}"):
        RobotModel(URDF, base="omni")


def test_unknown_joint_raises_config_error(robot):
    """An unknown joint (index lookup or joint_mass_scale) raises ConfigError listing joints."""
    with pytest.raises(ConfigError, match="unknown joint 'joint_3'; joints: root_joint, joint_1"):
        robot.joint_q_index("joint_3")
    with pytest.raises(ConfigError, match=r"unknown joint\(s\) \['joint_3'\]; joints: root_joint"):
        robot.with_variant(ModelVariant(joint_mass_scale={"joint_3": 2.0}))


@pytest.mark.parametrize(
    "kwargs,message",
    [
        ({"mass_scale": 0}, "mass_scale must be a positive number, got 0"),
        ({"mass_scale": -1.0}, "mass_scale must be a positive number, got -1.0"),
        ({"mass_scale": float("nan")}, "mass_scale must be a positive number, got nan"),
        ({"joint_mass_scale": {"joint_1": 0.0}}, "joint_mass_scale['joint_1'] must be a positive"),
        ({"payload_mass": -1.0}, "payload_mass must be >= 0 kg, got -1.0"),
        ({"payload_radius": float("inf")}, "payload_radius must be >= 0 m, got inf"),
    ],
)
def test_invalid_variant_raises_config_error(kwargs, message):
    """ModelVariant rejects non-positive scales and negative or non-finite payloads when built."""
    with pytest.raises(ConfigError) as info:
        ModelVariant(**kwargs)
    assert message in str(info.value) and isinstance(info.value, SmcMmError)


def test_variant_is_frozen_and_copies_its_mapping():
    """ModelVariant is frozen and keeps its own copy of joint_mass_scale."""
    scales = {"joint_1": 2.0}
    variant = ModelVariant(joint_mass_scale=scales)
    scales["joint_1"] = 5.0
    assert variant.joint_mass_scale == {"joint_1": 2.0} and not variant.is_identity
    with pytest.raises(dataclasses.FrozenInstanceError):
        variant.mass_scale = 3.0  # type: ignore[misc]
    assert ModelVariant(payload_radius=0.1).is_identity


def test_index_map_matches_the_planar_layout():
    """index_map: planar root q[0:4] / v[0:3], joint_1 q[4] / v[3], joint_2 q[5] / v[4]."""
    robot = RobotModel()
    m = robot.index_map()
    assert m["root_joint"] == (slice(0, 4), slice(0, 3))
    assert m["joint_1"] == (slice(4, 5), slice(3, 4))
    assert m["joint_2"] == (slice(5, 6), slice(4, 5))
    assert robot.actuated_v_index.tolist() == [0, 1, 2, 3, 4]
    assert robot.arm_v_index.tolist() == [3, 4] and robot.base_v_index.tolist() == [0, 1, 2]
