"""Gains and offsets by coordinate name in a scenario, resolved on the robot's coordinates."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from smc_mm import ConfigError
from smc_mm.paper import paper_scenario_path
from smc_mm.report import case_record
from smc_mm.runner import make_controller, prepare
from smc_mm.scenario import load_scenario, scenario_from_dict

NAMES = ("base_x", "base_y", "base_yaw", "joint_1", "joint_2")


def _scenario(controller=None, cases=None, initial=None):
    data = copy.deepcopy(dict(load_scenario(paper_scenario_path()).raw))
    data["simulation"]["duration"] = 0.05
    data["metrics"]["transient"] = 0.0
    if (controller or {}).get("law") == "computed_torque":
        data["controller"] = {}
    data["controller"].update(controller or {})
    data["cases"] = cases or []
    if initial is not None:
        data["initial"] = initial
    return scenario_from_dict(data, base_dir=paper_scenario_path().parent)


@pytest.fixture(scope="module")
def nominal():
    return prepare(_scenario()).nominal


def _gains(spec, nominal):
    ctrl = make_controller(spec, nominal)
    return ctrl.gains


def test_named_gains_with_default(nominal):
    """lambda = {joint_2 = 20, default = 30}: 20 on joint_2, 30 elsewhere; k by name, rest 10."""
    s = _scenario({"lambda": {"joint_2": 20, "default": 30}, "k": {"base_yaw": 4}})
    resolved = s.controller.resolved(NAMES).gains
    assert resolved.lam == (30.0, 30.0, 30.0, 30.0, 20.0)
    assert resolved.k == (10.0, 10.0, 4.0, 10.0, 10.0)  # paper.toml's k = 10 elsewhere
    assert _gains(s.controller, nominal).lam == resolved.lam
    np.testing.assert_array_equal(make_controller(s.controller, nominal).lam, resolved.lam)


def test_positional_lists_keep_working(nominal):
    """A list of nv numbers is taken in coordinate order, as before."""
    s = _scenario({"lambda": [1.0, 2.0, 3.0, 4.0, 5.0]})
    np.testing.assert_array_equal(make_controller(s.controller, nominal).lam, [1, 2, 3, 4, 5])


def test_cases_extend_the_controller_table(nominal):
    """A case inherits [controller]'s table by name and may add to it or replace it."""
    s = _scenario(
        {"lambda": {"joint_1": 40, "default": 25}},
        cases=[{"k": 7.0}, {"lambda": {"joint_2": 60}}, {"lambda": 12.0}],
    )
    inherit, extend, replace = (c.controller.resolved(NAMES).gains for c in s.cases)
    assert inherit.lam == (25.0, 25.0, 25.0, 40.0, 25.0) and inherit.k == 7.0
    assert extend.lam == (25.0, 25.0, 25.0, 40.0, 60.0)
    assert replace.lam == 12.0
    assert s.cases[1].label == "lambda={joint_1=40, default=25, joint_2=60}, k=10"


def test_pd_gains_by_name(nominal):
    """kp and kd take tables by name too."""
    s = _scenario({"law": "computed_torque", "kp": {"joint_1": 900}, "kd": {"default": 30}})
    g = s.controller.resolved(NAMES).gains
    assert g.kp == (400.0, 400.0, 400.0, 900.0, 400.0) and g.kd == (30.0,) * 5


def test_unknown_name_lists_the_coordinates(nominal):
    """An unknown coordinate is named, with the valid ones, when the scenario is prepared."""
    s = _scenario({"lambda": {"torso_lift_joint": 20}})
    with pytest.raises(
        ConfigError,
        match=r"controller.lambda names unknown coordinate\(s\) "
        r"\['torso_lift_joint'\]; coordinates: base_x, base_y, base_yaw, joint_1",
    ):
        make_controller(s.controller, nominal)


@pytest.mark.parametrize(
    ("gain", "message"),
    [
        ({"joint_1": -1.0}, "lambda must be > 0"),
        ({"joint_1": "fast"}, "controller.lambda.joint_1 must be a number"),
    ],
)
def test_bad_named_values_are_refused_on_reading(gain, message):
    """Every number of a table by name is checked like a gain when the file is read."""
    with pytest.raises(ConfigError, match=message):
        _scenario({"lambda": gain})


def test_initial_offset_by_name_with_default_and_positional():
    """offset = {joint_1 = 0.1, default = 0.02} and a positional list give the same start."""
    named = prepare(_scenario(initial={"offset": {"joint_1": 0.1, "default": 0.02}}))
    listed = prepare(_scenario(initial={"offset": [0.02, 0.02, 0.02, 0.1, 0.02]}))
    z_ref = named.reference.z[0]
    z0 = named.plant.coords.coordinates(named.q0[None])[0]
    np.testing.assert_allclose(z0 - z_ref, [0.02, 0.02, 0.02, 0.1, 0.02], atol=1e-12)
    np.testing.assert_array_equal(named.q0, listed.q0)
    with pytest.raises(ConfigError, match=r"initial.offset must have 5 numbers"):
        prepare(_scenario(initial={"offset": [0.1, 0.1]}))


def test_metrics_record_shows_the_table_by_name():
    """metrics.json keeps the gain as written: the table by name."""
    from smc_mm.runner import run_cases

    s = _scenario({"lambda": {"joint_2": 20, "default": 30}})
    ((case, result),) = run_cases(s)
    rec = case_record(case, result, 0.0)
    assert rec["lambda"] == {"joint_2": 20.0, "default": 30.0}
    assert rec["k"] == 10.0
