"""Shared fixtures of the end-to-end tests: the console script, scenario files, example runs."""

from __future__ import annotations

import copy
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from smc_mm.paper import paper_scenario_path

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

REPO = Path(__file__).resolve().parents[1]
EXAMPLES = REPO / "examples"


def _console_script() -> str:
    """The installed ``smc-mm`` next to this interpreter (the venv), else the one on PATH."""
    here = Path(sys.executable).parent / "smc-mm"
    found = str(here) if here.exists() else shutil.which("smc-mm")
    if found is None:
        pytest.fail("the smc-mm console script is not installed (pip install -e .)")
    return found


@pytest.fixture(scope="session", autouse=True)
def _engine_kernels_compiled():
    """Compile the engine's kernels (or load them from numba's cache) once, in this process.

    On a cold cache (a fresh clone, as on CI) they take tens of seconds to compile on a loaded
    machine; compiled here first, a test that runs ``smc-mm`` in a subprocess under a timeout
    finds them cached instead of spending that timeout compiling.
    """
    import dataclasses

    import numpy as np

    from smc_mm.engine.compiled_dynamics import lane_dynamics, passive_plant_lanes
    from smc_mm.runner import make_controller, prepare
    from smc_mm.scenario import load_scenario
    from smc_mm.simulator import simulate

    scenario = load_scenario(paper_scenario_path())
    sim = dataclasses.replace(scenario.simulation, duration=0.01)
    p = prepare(dataclasses.replace(scenario, simulation=sim))
    ctrl = make_controller(scenario.case_list()[0].controller, p.nominal)
    simulate(p.plant, ctrl, p.reference, p.actuators, sim, p.q0, p.v0)
    lanes = lane_dynamics(["plant"], {"plant": p.plant}, implicit_h=sim.dt)
    P = lanes.P.copy()
    P[:, -2:] = (0.05, 1.0)  # v_s and the passive flag: the kernel of robots with damping
    Q, V = p.q0.reshape(1, -1).copy(), p.v0.reshape(1, -1).copy()
    passive_plant_lanes(lanes.ji, lanes.G, P, sim.dt, Q, V, np.zeros_like(V), np.empty_like(V))


@pytest.fixture(scope="session")
def cli():
    """Run ``smc-mm ARGS...`` as a subprocess; returns the CompletedProcess (text mode)."""
    exe = _console_script()
    env = {**os.environ, "MPLBACKEND": "Agg"}  # headless matplotlib

    def run(*args, cwd: Path | None = None, timeout: float = 120) -> subprocess.CompletedProcess:
        return subprocess.run(
            [exe, *map(str, args)],
            cwd=cwd,
            env=env,
            capture_output=True,
            text=True,
            timeout=timeout,
        )

    return run


# -- scenario files ----------------------------------------------------------------------
def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else ("nan" if v != v else ("inf" if v > 0 else "-inf"))
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(k)} = {_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"cannot write {v!r} as TOML")


def _is_table_array(v) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)


def to_toml(data: dict) -> str:
    """TOML text of a scenario dict: top-level keys, [tables] of values, [[cases]] arrays."""
    lines = [f"{k} = {_value(v)}" for k, v in data.items() if not isinstance(v, (dict, list))]
    lines += [
        f"{k} = {_value(v)}"
        for k, v in data.items()
        if isinstance(v, list) and not _is_table_array(v)
    ]
    for k, v in data.items():
        if isinstance(v, dict):
            lines.append(f"\n[{k}]")
            lines += [f"{json.dumps(kk)} = {_value(vv)}" for kk, vv in v.items()]
    for k, v in data.items():
        if isinstance(v, list) and _is_table_array(v):
            for entry in v:
                lines.append(f"\n[[{k}]]")
                lines += [f"{json.dumps(kk)} = {_value(vv)}" for kk, vv in entry.items()]
    text = "\n".join(lines) + "\n"
    same = json.dumps(tomllib.loads(text), sort_keys=True) == json.dumps(data, sort_keys=True)
    assert same, "to_toml did not round-trip"  # (json: NaN equals NaN)
    return text


@pytest.fixture
def short_scenario() -> dict:
    """The packaged paper scenario as a dict: one case (lambda=50, k=10), 0.5 s, no sweep."""
    data = tomllib.loads(paper_scenario_path().read_text(encoding="utf-8"))
    data.pop("cases")
    data["simulation"]["duration"] = 0.5
    data["metrics"]["transient"] = 0.2
    return copy.deepcopy(data)


@pytest.fixture
def write_scenario(tmp_path):
    """Write a scenario dict as ``tmp_path/<name>.toml``; returns the path."""

    def write(data: dict, name: str = "scenario") -> Path:
        path = tmp_path / f"{name}.toml"
        path.write_text(to_toml(data), encoding="utf-8")
        return path

    return write


# -- example scenario runs, shared between test_examples and test_cli ---------------------
@pytest.fixture(scope="session")
def example_toml_run(cli, tmp_path_factory):
    """``smc-mm run examples/NAME --out DIR [--no-replay]``, run once per session and argument.

    Returns a function ``(name, replay) -> (CompletedProcess, DIR)``.
    """
    cache: dict[tuple[str, bool], tuple[subprocess.CompletedProcess, Path]] = {}

    def run(name: str, replay: bool):
        key = (name, replay)
        if key not in cache:
            out = tmp_path_factory.mktemp(Path(name).stem) / "out"
            args = ["run", EXAMPLES / name, "--out", out] + ([] if replay else ["--no-replay"])
            cache[key] = (cli(*args), out)
        return cache[key]

    return run
