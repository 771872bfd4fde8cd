"""URDF physics and tree shape are checked when a RobotModel is built; messages name the culprit.

Each bad URDF is the small inline 2R arm of ``bad_files.urdf`` with one element changed; the
unchanged arm builds (``test_the_inline_arm_builds``), so each refusal is its change's.  The
physics truths: a rigid body's principal moments are >= 0 and obey the triangle inequalities;
a joint that moves neither mass nor inertia gives a zero row of M(q); a URDF is a tree.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from bad_files import joint, link, urdf
from erd import erd_urdf

from smc_mm import RobotModel, UrdfError
from smc_mm.robot.checks import check_model_physics, check_urdf_file

ZERO = {"mass": "0", "ixx": "0", "iyy": "0", "izz": "0"}

# (id, urdf(...) keyword arguments, words the message must contain)
BAD_URDFS = [
    (
        "massless_leaf",
        {"links": {"link_2": link("link_2", ZERO)}},
        ["joint_2", "link_2", "singular"],
    ),
    ("no_inertial_leaf", {"links": {"link_2": link("link_2", None)}}, ["link_2", "no mass"]),
    (
        "massless_leaf_with_massless_frame",
        {"links": {"link_2": link("link_2", ZERO), "ee": link("ee", ZERO)}},
        ["link_2", "singular"],
    ),
    ("negative_mass", {"links": {"link_1": link("link_1", mass="-2")}}, ["link_1", "-2"]),
    ("nan_mass", {"links": {"link_1": link("link_1", mass="nan")}}, ["link_1", "mass", "nan"]),
    ("inf_mass", {"links": {"link_1": link("link_1", mass="inf")}}, ["link_1", "mass", "inf"]),
    ("text_mass", {"links": {"link_1": link("link_1", mass="heavy")}}, ["link_1", "'heavy'"]),
    ("negative_izz", {"links": {"link_1": link("link_1", izz="-0.02")}}, ["link_1", "izz=-0.02"]),
    ("nan_ixy", {"links": {"link_1": link("link_1", ixy="nan")}}, ["link_1", "ixy", "nan"]),
    (
        "not_positive_definite",  # |ixy| > sqrt(ixx iyy): one principal moment < 0
        {"links": {"link_2": link("link_2", ixx="0.02", ixy="0.05")}},
        ["link_2", "not all >= 0"],
    ),
    (
        "triangle_inequality",  # ixx + iyy < izz on principal moments
        {"links": {"link_2": link("link_2", ixx="0.001", iyy="0.002", izz="0.02")}},
        ["link_2", "triangle inequality"],
    ),
    (
        "triangle_after_lumping",  # a fixed child's bad inertia is lumped into link_2
        {"links": {"ee": link("ee", {"mass": "0.5", "ixx": "0.1", "iyy": "0.1", "izz": "1"})}},
        ["link_2", "joint_2", "triangle inequality", "lumping"],
    ),
    ("zero_axis", {"joints": {"joint_1": joint("joint_1", "base", "link_1", axis="0 0 0")}}, []),
    ("nan_axis", {"joints": {"joint_2": joint("joint_2", "link_1", "link_2", axis="0 nan 1")}}, []),
    ("short_axis", {"joints": {"joint_2": joint("joint_2", "link_1", "link_2", axis="0 1")}}, []),
    (
        "zero_prismatic_axis",
        {"joints": {"joint_2": joint("joint_2", "link_1", "link_2", "prismatic", "0 0 0")}},
        [],
    ),
    (
        "two_parents",
        {"extra": joint("joint_3", "base", "link_2")},
        ["closed kinematic loop", "'link_2' has two parents", "joint_2", "joint_3"],
    ),
    (
        "cycle",  # link_1 -> link_2 -> link_1, and base's child replaced: no link has two parents
        {
            "joints": {
                "joint_1": joint("joint_1", "link_2", "link_1"),
                "ee_fixed": joint("ee_fixed", "base", "ee", "fixed"),
            }
        },
        ["closed kinematic loop", "link_1", "link_2"],
    ),
]
AXIS_WORDS = {
    "zero_axis": ["joint_1", "zero axis", "0 0 0"],
    "nan_axis": ["joint_2", "0 nan 1", "3 finite numbers"],
    "short_axis": ["joint_2", "'0 1'", "3 finite numbers"],
    "zero_prismatic_axis": ["joint_2", "zero axis"],
}


def _write(tmp_path, text: str):
    path = tmp_path / "robot.urdf"
    path.write_text(text, encoding="utf-8")
    return path


def test_the_inline_arm_builds(tmp_path):
    """The unchanged inline arm builds on both bases with a positive definite M(q)."""
    path = _write(tmp_path, urdf())
    for base in ("fixed", "planar"):
        robot = RobotModel(path, base=base)
        assert np.linalg.eigvalsh(robot.mass_matrix(robot.neutral()))[0] > 0


@pytest.mark.parametrize(("case", "kwargs", "words"), BAD_URDFS, ids=[c[0] for c in BAD_URDFS])
def test_bad_urdf_is_refused_naming_the_culprit(tmp_path, case, kwargs, words):
    """Each bad URDF raises UrdfError (a ValueError) naming the file, the link or joint."""
    path = _write(tmp_path, urdf(**kwargs))
    with pytest.raises(UrdfError) as info:
        RobotModel(path, base="fixed")
    assert isinstance(info.value, ValueError)
    msg = str(info.value)
    assert "\n" not in msg and str(path) in msg
    for word in words or AXIS_WORDS[case]:
        assert word in msg, (word, msg)


def test_a_massless_leaf_really_makes_m_singular(tmp_path):
    """Truth for the refusal: Pinocchio's own M(q) of that URDF has a zero row for joint_2."""
    path = _write(tmp_path, urdf(links={"link_2": link("link_2", ZERO)}))
    model = pin.buildModelFromUrdf(str(path))
    M = pin.crba(model, model.createData(), pin.neutral(model))
    assert np.allclose(M[1], 0.0) and np.allclose(M[:, 1], 0.0)
    with pytest.raises(UrdfError, match="singular"):
        check_model_physics(model, path)


def test_massless_intermediate_links_are_accepted(tmp_path):
    """Massless links used as frames (link_1 carrying a fixed weight, the ee) are accepted."""
    text = urdf(
        links={"link_1": link("link_1", None)},  # no <inertial>; its fixed child has mass
        extra=link("weight") + joint("weight_fixed", "link_1", "weight", "fixed"),
    )
    robot = RobotModel(_write(tmp_path, text), base="planar")
    assert np.linalg.eigvalsh(robot.mass_matrix(robot.neutral()))[0] > 0


def test_kinematic_alignment_is_not_refused(tmp_path):
    """A z-x-z gimbal on one point: M is singular at q = 0 only (axes 1 and 3 align); accepted."""
    gimbal = link("g3", {"mass": "1", "ixx": "0.01", "iyy": "0.02", "izz": "0.025"})
    text = (
        '<?xml version="1.0"?><robot name="gimbal">'
        + link("base", {"mass": "10", "ixx": "1", "iyy": "1", "izz": "1"})
        + link("g1", None)
        + link("g2", None)
        + gimbal.replace('<origin xyz="0.25 0 0"/>', '<origin xyz="0 0 0"/>')
        + joint("j1", "base", "g1", axis="0 0 1", xyz="0 0 0")
        + joint("j2", "g1", "g2", axis="1 0 0", xyz="0 0 0")
        + joint("j3", "g2", "g3", axis="0 0 1", xyz="0 0 0")
        + "</robot>"
    )
    path = _write(tmp_path, text)
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    at_zero = np.linalg.eigvalsh(pin.crba(model, data, pin.neutral(model)))
    elsewhere = np.linalg.eigvalsh(pin.crba(model, data, np.array([0.3, 0.7, -0.2])))
    assert abs(at_zero[0]) < 1e-12 < elsewhere[0]  # the independent truth of the premise
    robot = RobotModel(path, base="fixed", ee_frame="g3")
    assert robot.nv == 3


def test_a_directory_as_urdf(tmp_path):
    """A directory given as the URDF says it is a directory."""
    with pytest.raises(UrdfError, match="is a directory"):
        RobotModel(tmp_path, base="fixed")


@pytest.mark.parametrize(
    "relative",
    [
        "tiago_description/robots/tiago.urdf",
        "ur_description/urdf/ur5_robot.urdf",
        "panda_description/urdf/panda.urdf",
    ],
)
def test_real_robots_pass_the_checks(relative):
    """TIAGo, UR5 and Panda (tiny unphysical fixed links lumped into heavy bodies) pass."""
    path = erd_urdf(relative)
    check_urdf_file(path)
    for root in (None, pin.JointModelPlanar()):
        args = (str(path),) if root is None else (str(path), root)
        model = pin.buildModelFromUrdf(*args)
        check_model_physics(model, path)
