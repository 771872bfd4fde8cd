"""Scenario files: no NaN or infinity in any table, bounded nesting, a fixed base takes no path.

The non-finite class is generated: every number anywhere in a scenario that uses every section
(``FULL``) is replaced in turn by ``nan``, ``inf`` and ``-inf``, and the file must be refused
naming that number's dotted key.  The unchanged ``FULL`` scenario loads (``test_full_loads``).
"""

from __future__ import annotations

import copy
import gc
import math
import re
import sys
import tracemalloc

import pytest
from conftest import to_toml

from smc_mm import ConfigError, ScenarioFileError, load_scenario
from smc_mm.paper import paper_scenario_path
from smc_mm.runner import prepare, run_case
from smc_mm.scenario.table import MAX_DEPTH, check_depth, check_toml_depth

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


def _full() -> dict:
    """The paper scenario with every optional section and form used once."""
    data = tomllib.loads(paper_scenario_path().read_text(encoding="utf-8"))
    data["cases"] = data["cases"][:2]
    data["simulation"]["duration"] = 0.5
    data["metrics"]["transient"] = 0.2
    data["controller"]["lambda"] = {"joint_1": 40.0, "default": 50.0}
    data["actuators"]["default"] = {"kind": "constant", "max": 100.0}
    data["initial"]["rate_offset"] = {"joint_2": 0.01}
    data["plant"]["joint_mass_scale"] = {"joint_2": 1.1}
    data["plant"]["payload_radius"] = 0.02
    data["nominal"]["payload_mass"] = 0.1
    data["disturbance"] = {
        "constant": {"joint_1": 0.5},
        "amplitude": 0.2,
        "frequency": 2.0,
        "noise_std": 0.01,
        "bandwidth": 10.0,
    }
    data["noise"] = {"q_std": {"joint_1": 1e-4}, "v_std": 1e-3}
    return data


FULL = _full()


def _leaves(x, path=""):
    """(dotted path, container, key) of every number (not bool) inside x."""
    items = x.items() if isinstance(x, dict) else enumerate(x) if isinstance(x, list) else ()
    for k, v in items:
        where = (
            f"{path}.{k}"
            if isinstance(x, dict) and path
            else (str(k) if isinstance(x, dict) else f"{path}[{k}]")
        )
        if isinstance(v, (dict, list)):
            yield from _leaves(v, where)
        elif isinstance(v, (int, float)) and not isinstance(v, bool):
            yield where, x, k


LEAVES = [p for p, _, _ in _leaves(FULL)]


def _write(tmp_path, data, name="s"):
    path = tmp_path / f"{name}.toml"
    path.write_text(to_toml(data), encoding="utf-8")
    return path


def test_full_loads(tmp_path):
    """The scenario the non-finite cases derive from is valid and uses every section."""
    scenario = load_scenario(_write(tmp_path, FULL))
    assert scenario.name == "paper" and len(scenario.cases) == 2
    assert {"disturbance", "noise", "actuators", "initial", "cases"} <= set(FULL)
    assert len(LEAVES) >= 30


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf], ids=["nan", "inf", "-inf"])
@pytest.mark.parametrize("leaf", LEAVES)
def test_non_finite_number_is_refused_naming_its_key(tmp_path, leaf, value):
    """Any number replaced by nan, inf or -inf: a ConfigError naming its dotted key."""
    data = copy.deepcopy(FULL)
    _, container, key = next(x for x in _leaves(data) if x[0] == leaf)
    container[key] = value
    with pytest.raises(ConfigError) as info:
        load_scenario(_write(tmp_path, data))
    msg = str(info.value).split(": ", 1)[1]  # without the file name
    assert leaf in msg, (leaf, msg)
    assert "\n" not in msg


def _deep(kind: str, n: int) -> str:
    if kind == "arrays":
        return "x = " + "[" * n + "]" * n
    if kind == "inline_tables":
        return "x = " + "{ a = " * n + "1" + " }" * n
    if kind == "mixed":
        return "x = " + "[{ a = " * (n // 2) + "1" + " }]" * (n // 2)
    return "[robot]\nurdf = " + "[" * n + "1" + "]" * n  # inside a section


@pytest.mark.parametrize("kind", ["arrays", "inline_tables", "mixed", "in_a_section"])
def test_toml_nested_1000_deep(tmp_path, kind):
    """TOML nested 1000 deep: one ScenarioFileError naming the file and line, no RecursionError."""
    path = tmp_path / "deep.toml"
    path.write_text(_deep(kind, 1000), encoding="utf-8")
    with pytest.raises(ScenarioFileError, match=r"deep.toml: line \d+: .* deeper than 32"):
        load_scenario(path)


def test_depth_scan_ignores_brackets_in_strings_and_comments():
    """Brackets inside strings and comments do not count; the true depth is what tomllib sees."""
    text = (
        'a = "[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[["  # [[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[\n'
        "b = '{{{{{{{{{{{{{{{{{{{{{{{{{{{{{{{{{{{{'\n"
        'c = """\n[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[\n"""\n'
        'd = "\\"[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[["\n'
        "e = " + "[" * MAX_DEPTH + "]" * MAX_DEPTH + "\n"
    )
    tomllib.loads(text)  # valid TOML
    check_toml_depth(text, "t.toml")
    deeper = text + "f = " + "[" * (MAX_DEPTH + 1) + "]" * (MAX_DEPTH + 1) + "\n"
    with pytest.raises(ScenarioFileError, match="line 8"):
        check_toml_depth(deeper, "t.toml")


def test_depth_of_a_hand_made_table_is_bounded():
    """scenario_from_dict's depth check names where a hand-made dict passes the limit."""
    data: dict = {"x": {}}
    inner = data["x"]
    for _ in range(2000):
        inner["y"] = {}
        inner = inner["y"]
    with pytest.raises(ConfigError, match=r"x\.y\.y.* nests tables and lists deeper than 32"):
        check_depth(data, "<dict>")


def test_fixed_base_with_a_base_path(tmp_path):
    """A fixed base with a [base_path] table: a fixed base takes no base path."""
    data = copy.deepcopy(FULL)
    data["robot"]["base"] = "fixed"
    with pytest.raises(ConfigError, match="a fixed base takes no base path"):
        load_scenario(_write(tmp_path, data))


def test_scenario_is_a_directory(tmp_path):
    """A directory given as the scenario says it is a directory."""
    with pytest.raises(ScenarioFileError, match="is a directory"):
        load_scenario(tmp_path)


def test_duration_that_cannot_fit_is_refused_while_reading(tmp_path, monkeypatch):
    """duration = 2e5 s at 1 kHz on a 16 GB machine: refused on reading, the estimate named."""
    monkeypatch.setattr("smc_mm.simulator.available_memory", lambda: 16 * 2**30)
    data = copy.deepcopy(FULL)
    data["simulation"]["duration"] = 2.0e5
    with pytest.raises(ConfigError) as info:
        load_scenario(_write(tmp_path, data))
    msg = str(info.value)
    assert "simulation.duration = 200000 s at 1000 Hz" in msg and "16 GB are available" in msg
    need = float(re.search(r"needs about ([\d.]+) GB", msg).group(1))
    assert need > 16


def test_memory_estimate_bounds_the_measured_peak(tmp_path):
    """The estimate of a 2 s run is above the peak tracemalloc measures, and within 2x of it.

    A short run first compiles (or loads) the engine's kernels, a one-off cost per process that
    the estimate leaves out (see smc_mm.memory).
    """
    data = copy.deepcopy(FULL)
    data.pop("cases")
    warm_data = copy.deepcopy(data)
    warm_data["simulation"]["duration"] = 1.1  # just past the default 1 s metrics transient
    warm = load_scenario(_write(tmp_path, warm_data, "warm"))
    run_case(warm, warm.case_list()[0], prepare(warm))
    data["simulation"]["duration"] = 2.0
    scenario = load_scenario(_write(tmp_path, data))
    gc.collect()
    tracemalloc.start()
    try:
        prepared = prepare(scenario)
        run_case(scenario, scenario.case_list()[0], prepared)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    plant = prepared.plant
    estimate = scenario.simulation.memory_estimate(plant.nq, plant.nv)
    assert peak < estimate < 2.0 * peak, (peak, estimate)


def test_a_key_may_allow_infinity_but_never_nan():
    """Table.get(allow_inf=True) passes +-inf (e.g. an unlimited bound) and still refuses NaN."""
    from smc_mm.scenario.table import Table

    tab = Table({"a": math.inf, "b": [1.0, -math.inf], "c": math.nan}, "sec", "f.toml")
    assert tab.get("a", float, allow_inf=True) == math.inf
    assert tab.floats("b", 2, allow_inf=True) == (1.0, -math.inf)
    with pytest.raises(ConfigError, match=r"sec\.c must be a number, not NaN, got nan"):
        tab.get("c", float, allow_inf=True)
    with pytest.raises(ConfigError, match=r"sec\.a must be a finite number, got inf"):
        tab.get("a", float)
