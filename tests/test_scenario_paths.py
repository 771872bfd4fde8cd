"""Scenario sections [base_path], [ee_path] and [ik]: every kind and key, and bad input."""

from __future__ import annotations

import copy
import sys

import numpy as np
import pytest

from smc_mm.errors import ConfigError
from smc_mm.ik import IKOptions
from smc_mm.paper import paper_scenario_path
from smc_mm.scenario import load_scenario, scenario_from_dict
from smc_mm.trajectories import (
    ArcPath,
    CirclePath,
    FigureEightPath,
    LineSegmentPath,
    SplinePath,
    StraightLinePath,
    WaypointPath,
)

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


@pytest.fixture(scope="module")
def paper() -> dict:
    return tomllib.loads(paper_scenario_path().read_text(encoding="utf-8"))


def with_sections(paper: dict, **sections) -> dict:
    data = copy.deepcopy(paper)
    data.update(sections)
    return data


def test_paper_scenario_keeps_its_paths(paper):
    """paper.toml still loads to the line and the xy circle it always described."""
    s = load_scenario(paper_scenario_path())
    assert s.base_path == StraightLinePath(speed=0.1)
    assert s.ee_path == CirclePath((0.85, 0.0, 0.3), 0.15, 5.0)
    assert s.ik_options == IKOptions()


@pytest.mark.parametrize(
    "section, expected",
    [
        (
            {"kind": "arc", "center": [1, 2], "radius": 3, "speed": 0.2, "direction": -1},
            ArcPath((1.0, 2.0), 3.0, -np.pi / 2, 0.2, -1),
        ),
        (
            {"kind": "waypoints", "times": [0, 2], "poses": [[0, 0, 0], [1, 0.5, 1.0]]},
            WaypointPath((0.0, 2.0), ((0.0, 0.0, 0.0), (1.0, 0.5, 1.0))),
        ),
    ],
)
def test_base_path_kinds(paper, section, expected):
    """[base_path] kind = arc | waypoints builds the path with the keys given."""
    assert scenario_from_dict(with_sections(paper, base_path=section)).base_path == expected


@pytest.mark.parametrize(
    "section, expected",
    [
        (
            {
                "kind": "circle",
                "center": [0.8, 0, 0.4],
                "radius": 0.1,
                "period": 4,
                "normal": [1, 0, 1],
            },
            CirclePath((0.8, 0.0, 0.4), 0.1, 4.0, normal=(1.0, 0.0, 1.0)),
        ),
        (
            {
                "kind": "line",
                "start": [0.7, 0, 0.3],
                "end": [0.9, 0.1, 0.3],
                "duration": 2,
                "start_time": 1,
                "moves_with_base": False,
            },
            LineSegmentPath((0.7, 0, 0.3), (0.9, 0.1, 0.3), 2.0, 1.0, moves_with_base=False),
        ),
        (
            {
                "kind": "figure_eight",
                "center": [0.8, 0, 0.3],
                "half_width": 0.1,
                "half_height": 0.05,
                "period": 6,
                "plane": "xz",
            },
            FigureEightPath((0.8, 0.0, 0.3), 0.1, 0.05, 6.0, plane="xz"),
        ),
        (
            {
                "kind": "spline",
                "times": [0, 1, 3],
                "points": [[0.8, 0, 0.3], [0.9, 0, 0.3], [0.8, 0.1, 0.3]],
            },
            SplinePath((0, 1, 3), ((0.8, 0, 0.3), (0.9, 0, 0.3), (0.8, 0.1, 0.3))),
        ),
    ],
)
def test_ee_path_kinds(paper, section, expected):
    """[ee_path] kind = circle (by normal) | line | figure_eight | spline builds the path."""
    assert scenario_from_dict(with_sections(paper, ee_path=section)).ee_path == expected


@pytest.mark.parametrize(
    "table, section, message",
    [
        (
            "base_path",
            {"kind": "spiral"},
            "base_path.kind 'spiral' unknown; valid: arc, line, s_curve, waypoints",
        ),
        (
            "ee_path",
            {"kind": "helix"},
            "ee_path.kind 'helix' unknown; valid: circle, figure_eight, line, spline",
        ),
        (
            "ee_path",
            {"kind": "spline", "times": [0, 1], "points": [[0, 0], [1, 1]]},
            "ee_path.points must be a list of [3 numbers] rows",
        ),
        (
            "ee_path",
            {"kind": "spline", "times": [1, 0], "points": [[0, 0, 0], [1, 1, 1]]},
            "[ee_path] times must be strictly increasing",
        ),
        ("base_path", {"kind": "arc", "radius": -1.0}, "[base_path] radius must be > 0 m"),
        ("ik", {"orientation": "sideways"}, "[ik] unknown orientation 'sideways'"),
        ("ik", {"orientation": [1, 2]}, "ik.orientation must be a list of 3 numbers"),
        ("ik", {"posture": {"joint_1": "up"}}, "ik.posture.joint_1 must be a number"),
        ("ik", {"margin": -1}, "[ik] margin must be >= 0"),
        ("ik", {"method": "qp"}, "ik.method 'qp' unknown; valid: analytic, auto, pinocchio"),
        ("ik", {"damping": 1}, "unknown key 'ik.damping'"),
    ],
)
def test_bad_sections_say_what_is_valid(paper, table, section, message):
    """Unknown kinds list the valid ones; bad values name their key."""
    with pytest.raises(ConfigError) as info:
        scenario_from_dict(with_sections(paper, **{table: section}), source="s.toml")
    assert message in str(info.value)


def test_ik_table_reads_every_setting(paper):
    """[ik] margin, orientation, posture, weights, tol and max_iter reach IKOptions."""
    section = {
        "method": "pinocchio",
        "margin": 0.1,
        "orientation": [3.14, 0, 0],
        "posture": {"joint_1": 0.2},
        "posture_weight": 2.0,
        "limit_weight": 0.01,
        "tol": 1e-11,
        "max_iter": 12,
    }
    s = scenario_from_dict(with_sections(paper, ik=section))
    assert s.ik == "pinocchio"
    assert s.ik_options == IKOptions(0.1, (3.14, 0.0, 0.0), {"joint_1": 0.2}, 2.0, 0.01, 1e-11, 12)
    initial = scenario_from_dict(with_sections(paper, ik={"orientation": "initial"}))
    assert initial.ik_options.orientation == "initial"
    assert initial.ik_options.velocity_fraction == 0.9
    assert initial.ik_options.max_acceleration == {}


def test_ik_table_reads_the_rate_bounds(paper):
    """[ik] velocity_fraction and max_acceleration (by joint, with default) reach IKOptions."""
    section = {"velocity_fraction": 0.7, "max_acceleration": {"joint_1": 3.0, "default": 5}}
    opts = scenario_from_dict(with_sections(paper, ik=section)).ik_options
    assert opts.velocity_fraction == 0.7
    assert opts.max_acceleration == {"joint_1": 3.0, "default": 5.0}
    bad = {"max_acceleration": {"joint_1": "fast"}}
    with pytest.raises(ConfigError, match=r"ik.max_acceleration.joint_1 must be a number"):
        scenario_from_dict(with_sections(paper, ik=bad), source="s.toml")
    with pytest.raises(ConfigError, match=r"velocity_fraction must be > 0"):
        scenario_from_dict(with_sections(paper, ik={"velocity_fraction": -1.0}), source="s.toml")
