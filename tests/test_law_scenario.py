"""Every law in a scenario: ``[controller] law``, gains by coordinate name, refusals, sweeps."""

from __future__ import annotations

import dataclasses
import re
import sys

import pytest
from sweep_files import paper_body

from smc_mm import ConfigError
from smc_mm.laws import LAWS
from smc_mm.scenario import load_scenario
from smc_mm.scenario.controller import gain_fields, option_fields
from smc_mm.scenario.sweep import read_sweep
from smc_mm.scenario.table import Table
from smc_mm.sweep.cases import SweepCase, batch_case, check_parameters

if sys.version_info >= (3, 11):
    import tomllib
else:
    import tomli as tomllib

COORDS = ("base_x", "base_y", "base_yaw", "joint_1", "joint_2")


def _scenario_text(controller: str, sweep: str = "") -> str:
    body = paper_body()
    start = body.index("[controller]")
    end = body.index("\n[", start + 1)
    return body[:start] + "[controller]\n" + controller + body[end:] + sweep


def _load(tmp_path, controller: str, sweep: str = ""):
    path = tmp_path / "s.toml"
    path.write_text(_scenario_text(controller, sweep), encoding="utf-8")
    return load_scenario(path)


def _value(field, default):
    """A valid non-default value of a gains field (numbers: scaled; strings: another choice)."""
    if isinstance(default, str):
        return {"switching": "tanh", "membership": "gaussian"}[field]
    if field == "gamma" and default < 2.0:  # the terminal exponent lives in (1, 2)
        return 1.5
    if field in ("k0", "k_min"):
        return default  # held between the bounds
    return 1.25 * default


@pytest.mark.parametrize("law", sorted(LAWS))
def test_every_gain_of_every_law_is_read_by_name(tmp_path, law):
    """Each numeric gain accepts a table by coordinate name with a default; options are read."""
    kind = LAWS[law].gains_type()
    lines = [f'law = "{law}"']
    want = {}
    for key, attr in gain_fields(law).items():
        base = getattr(kind, attr)
        v = _value(attr, base)
        lines.append(f"{key} = {{ joint_2 = {v!r}, default = {base!r} }}")
        want[attr] = (base, base, base, base, v)
    for key, attr in option_fields(law).items():
        v = _value(attr, getattr(kind, attr))
        lines.append(f'{key} = "{v}"')
        want[attr] = v
    sc = _load(tmp_path, "\n".join(lines) + "\n")
    spec = sc.controller.resolved(COORDS)
    assert spec.law == law and isinstance(spec.gains, LAWS[law].gains_type)
    for attr, v in want.items():
        assert getattr(spec.gains, attr) == v, attr


def test_unknown_law_lists_the_family(tmp_path):
    """An unknown law is one line naming it and every registered law."""
    with pytest.raises(
        ConfigError,
        match="'pid' unknown; valid: adaptive_smc, computed_torque, "
        "fuzzy_smc, integral_smc, smc, super_twisting, terminal_smc",
    ):
        _load(tmp_path, 'law = "pid"\n')


def test_a_gain_of_another_law_is_refused_with_the_valid_keys(tmp_path):
    """``kp`` under super-twisting names the laws that have it and super-twisting's keys."""
    with pytest.raises(
        ConfigError,
        match=re.escape(
            "controller.kp is a gain of computed_torque, integral_smc, not of law "
            "'super_twisting'; its keys: lambda, L, alpha, margin"
        ),
    ):
        _load(tmp_path, 'law = "super_twisting"\nkp = 10.0\n')


def test_a_key_of_no_law_is_refused_with_the_valid_keys(tmp_path):
    """A misspelt key is an unknown key, listed with the keys that were valid there."""
    with pytest.raises(ConfigError, match="unknown key 'controller.lamda'.*valid keys here: "):
        _load(tmp_path, 'law = "adaptive_smc"\nlamda = 10.0\n')


def test_bad_gain_value_is_refused_at_load(tmp_path):
    """A value out of a law's range fails when the scenario is read, naming it."""
    with pytest.raises(ConfigError, match=r"gamma must be in \(1, 2\)"):
        _load(tmp_path, 'law = "terminal_smc"\ngamma = 2.5\n')


@pytest.mark.parametrize("law", sorted(LAWS))
def test_every_gain_of_every_law_is_sweepable(tmp_path, law):
    """A [sweep] over each gain and option of the law reaches that field of the batch case."""
    kind = LAWS[law].gains_type()
    fields = {**gain_fields(law), **option_fields(law)}
    sweep = "\n[sweep]\n" + "".join(
        f'{key} = ["{_value(a, getattr(kind, a))}"]\n'
        if isinstance(getattr(kind, a), str)
        else f"{key} = [{_value(a, getattr(kind, a))!r}]\n"
        for key, a in fields.items()
    )
    sc = _load(tmp_path, f'law = "{law}"\n', sweep)
    spec = read_sweep(Table(tomllib.loads(sweep)["sweep"], "sweep", "<test>"))
    check_parameters(sc, spec, COORDS, ())
    params = {axis.name: axis.values[0] for axis in spec.grid}
    case = batch_case(sc, SweepCase(0, params), COORDS)
    for key, attr in fields.items():
        assert getattr(case.gains, attr) == params[key], key
    assert dataclasses.asdict(case.gains) != dataclasses.asdict(kind) or not fields


def test_sweeping_a_gain_of_another_law_is_refused(tmp_path):
    """``sweep.L`` on an SMC scenario names super-twisting and the scenario law's gains."""
    sweep = "\n[sweep]\nL = [10.0]\n"
    sc = _load(tmp_path, 'law = "smc"\n', sweep)
    spec = read_sweep(Table(tomllib.loads(sweep)["sweep"], "sweep", "<test>"))
    with pytest.raises(
        ConfigError,
        match=r"sweep\.L is a gain of another law \(super_twisting\)"
        r".*law 'smc' has gains lambda, k, boundary, switching",
    ):
        check_parameters(sc, spec, COORDS, ())
