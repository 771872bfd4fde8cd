"""The [sweep] section: grids, draws, their product, and the deterministic case list."""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest
from sweep_files import TINY_SWEEP, paper_body, write

from smc_mm import ConfigError, load_scenario
from smc_mm.scenario.sweep import GridAxis, read_sweep
from smc_mm.scenario.table import Table
from smc_mm.sweep.cases import case_id, case_index, chunk_cases, n_chunks, sweep_cases

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


def spec_of(text: str):
    return read_sweep(Table(tomllib.loads(text).get("sweep", {}), "sweep", "<test>"))


def test_grids_are_the_closed_form_values():
    """linspace gives a + i (b - a)/(n - 1); logspace gives a (b/a)^(i/(n-1)) with exact ends."""
    spec = spec_of(
        "[sweep]\nlambda = { linspace = [10.0, 200.0, 20] }\nk = { logspace = [1.0, 1000.0, 4] }"
    )
    lam, k = spec.grid
    assert lam.values == tuple(10.0 + 10.0 * i for i in range(20))
    assert k.kind == "logspace" and k.values[0] == 1.0 and k.values[-1] == 1000.0
    assert np.allclose(k.values, [1.0, 10.0, 100.0, 1000.0], rtol=1e-14)
    assert spec.n_cases == 80


def test_dotted_and_quoted_keys_name_the_same_parameter():
    """`plant.mass_scale = ...` (a TOML dotted key) and `"plant.mass_scale" = ...` agree."""
    a = spec_of("[sweep]\nplant.mass_scale = [0.9, 1.1]")
    b = spec_of('[sweep]\n"plant.mass_scale" = [0.9, 1.1]')
    assert a == b and a.names == ("plant.mass_scale",)


def test_product_order_and_draws_follow_the_documented_rule():
    """Case i = (grid point i // S, sample i % S); draw axis a comes from default_rng([seed, a])."""
    spec = spec_of(TINY_SWEEP + "nominal.mass_scale = { normal = [1.0, 0.05] }\n")
    assert spec.n_cases == 2 * 3 * 2 and n_chunks(spec) == 4
    cases = sweep_cases(spec, spec.seed)
    u = np.random.default_rng([7, 0]).uniform(0.9, 1.1, 2)
    nrm = np.random.default_rng([7, 1]).normal(1.0, 0.05, 2)
    ks = [10.0, 10.0**1.5, 100.0]
    for i, case in enumerate(cases):
        g, s = divmod(i, 2)
        assert case.index == i and case.id == f"c{i}"
        assert case.params["lambda"] == [20.0, 50.0][g // 3]
        assert math.isclose(case.params["k"], ks[g % 3], rel_tol=1e-14)
        assert case.params["plant.mass_scale"] == u[s]
        assert case.params["nominal.mass_scale"] == nrm[s]


def test_a_case_depends_only_on_the_spec_and_its_index():
    """Case i built alone, in its chunk, or in the full list has the same parameters."""
    spec = spec_of(TINY_SWEEP)
    full = sweep_cases(spec, spec.seed)
    for i in (0, 5, 11):
        assert sweep_cases(spec, spec.seed, [i])[0] == full[i]
    assert [c.index for c in chunk_cases(spec, spec.seed, 3)] == [9, 10, 11]
    assert full[3] == chunk_cases(spec, spec.seed, 1)[0]


def test_loguniform_draws_stay_in_range_and_are_log_uniform():
    """exp(U(ln a, ln b)): every draw in [a, b]; the median is near sqrt(a b)."""
    spec = spec_of("[sweep]\nk = { loguniform = [1.0, 100.0] }\nsamples = 2000\nseed = 3")
    k = np.array([c.params["k"] for c in sweep_cases(spec, 3)])
    assert k.min() >= 1.0 and k.max() <= 100.0
    assert 8.0 < np.median(k) < 12.5


def test_case_ids_round_trip():
    """case_index(case_id(i)) == i; plain integers are ids too; out of range is refused."""
    assert case_index(case_id(17), 18) == 17 and case_index("3", 18) == 3
    with pytest.raises(ConfigError, match=r"valid: c0 \.\. c17"):
        case_index("c18", 18)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "masss = [1.0]",
            r"sweep\.masss is not a parameter.*valid: L, alpha, beta, boundary, "
            r"disturbance.amplitude",
        ),
        ("k = []", r"sweep\.k is an empty grid"),
        ("k = { linspace = [1.0, 2.0, 0] }", r"sweep\.k is an empty grid"),
        ("k = { logspace = [0.0, 2.0, 3] }", r"needs a, b > 0"),
        ("k = { gauss = [1.0, 2.0] }", r"unknown kind 'gauss'"),
        ("k = { uniform = [2.0, 1.0] }", r"needs a < b"),
        ("k = [1.0, nan]", r"finite numbers"),
        ("k = [1.0]\nsamples = 3", r"no parameter is a random draw"),
        ("samples = 2", r"names no parameter"),
        ("k = [1.0]\nchunk = 0", r"sweep\.chunk must be an integer >= 1"),
    ],
)
def test_bad_sweep_sections_are_one_line_errors(text, message):
    """Each malformed [sweep] is refused with one line naming the key and what is valid."""
    with pytest.raises(ConfigError, match=message) as info:
        spec_of("[sweep]\n" + text)
    assert "\n" not in str(info.value)


def test_scenario_carries_its_sweep(tmp_path):
    """load_scenario reads [sweep]; a scenario without one has sweep None."""
    s = load_scenario(write(tmp_path, paper_body() + TINY_SWEEP))
    assert s.sweep is not None and s.sweep.n_cases == 12
    assert load_scenario(write(tmp_path, paper_body(), "plain")).sweep is None


def test_batch_case_applies_every_kind_of_parameter(tmp_path):
    """Gains, variants, offsets (added to the file's), disturbance and noise reach the BatchCase."""
    from smc_mm.sweep.cases import SweepCase, batch_case

    text = paper_body() + "\n[disturbance]\nconstant = 0.5\n\n[sweep]\nk = [1.0]\n"
    scenario = load_scenario(write(tmp_path, text))
    names = ["base_x", "base_y", "base_yaw", "joint_1", "joint_2"]
    params = {
        "lambda": 30.0,
        "switching": "tanh",
        "plant.mass_scale": 1.2,
        "nominal.payload_mass": 0.3,
        "plant.joint_mass_scale.joint_2": 0.9,
        "initial.offset.joint_1": 0.05,
        "disturbance.constant.joint_2": 2.0,
        "disturbance.seed": 4.0,
        "noise.v_std": 1e-3,
    }
    b = batch_case(scenario, SweepCase(3, params), names)
    assert b.gains.lam == 30.0 and b.gains.switching == "tanh" and b.gains.k == 10.0
    assert b.plant.mass_scale == 1.2 and b.plant.joint_mass_scale == {"joint_2": 0.9}
    assert b.nominal.payload_mass == 0.3 and b.nominal.mass_scale == 1.0
    assert b.z_offset == (0.0, 0.0, 0.0, 0.1 + 0.05, 0.1)
    assert b.disturbance.constant == {
        "base_x": 0.5,
        "base_y": 0.5,
        "base_yaw": 0.5,
        "joint_1": 0.5,
        "joint_2": 2.0,
    }
    assert b.disturbance.seed == 4 and isinstance(b.disturbance.seed, int)
    assert b.noise.v_std == 1e-3 and b.label == "c3"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "disturbance.seed = [1.5]",
            r"sweep\.disturbance\.seed values must be integers >= 0 .* 1\.5",
        ),
        ("noise.seed = [2, 3.0]", r"sweep\.noise\.seed values must be integers >= 0 .* 3\.0"),
        ("noise.seed = [-1]", r"sweep\.noise\.seed values must be integers >= 0 .* -1"),
        (
            "noise.seed = [true]",
            r"sweep\.noise\.seed must be a list of finite numbers, got \[True\]",
        ),
        ('"disturbance.seed" = ["1"]', r"sweep\.disturbance\.seed must be a list of finite"),
        (
            "noise.seed = { uniform = [0, 10] }\nsamples = 2\nseed = 1",
            r"sweep\.noise\.seed is a seed and cannot be a uniform draw; give a list of integers",
        ),
        (
            "disturbance.seed = { normal = [5, 1] }",
            r"sweep\.disturbance\.seed is a seed and cannot be a normal draw",
        ),
        (
            "disturbance.seed = { linspace = [0, 1, 3] }",
            r"sweep\.disturbance\.seed values must be integers >= 0 .* 0\.5",
        ),
        (
            "noise.seed = { logspace = [1, 50, 3] }",
            r"sweep\.noise\.seed values must be integers >= 0 .* 7\.07",
        ),
    ],
)
def test_non_integer_seeds_are_refused_everywhere(text, message):
    """A seed is never rounded nor drawn: lists, grids and draws of seeds must be integers >= 0.

    `[disturbance] seed = 1.5` is refused by its section; a swept seed must be too, or the
    run would use int(1.5) = 1 while results.csv records 1.5.
    """
    with pytest.raises(ConfigError, match=message) as info:
        spec_of("[sweep]\n" + text)
    assert "\n" not in str(info.value)


def test_integer_seed_grids_are_kept_as_integers():
    """Seed lists and integral linspace grids give int values (what the run and the table use)."""
    spec = spec_of("[sweep]\nnoise.seed = [0, 7]\ndisturbance.seed = { linspace = [0, 10, 3] }")
    assert [a.values for a in spec.grid] == [(0, 7), (0, 5, 10)]
    assert all(type(x) is int for a in spec.grid for x in a.values)


def test_a_swept_seed_that_is_not_an_integer_is_refused_by_batch_case(tmp_path):
    """batch_case refuses a non-integer seed (a hand-made case) instead of rounding it."""
    from smc_mm.sweep.cases import SweepCase, batch_case

    scenario = load_scenario(write(tmp_path, paper_body() + "\n[sweep]\nk = [1.0]\n"))
    names = ["base_x", "base_y", "base_yaw", "joint_1", "joint_2"]
    with pytest.raises(ConfigError, match=r"disturbance\.seed must be an integer >= 0 .* 1\.5"):
        batch_case(scenario, SweepCase(0, {"disturbance.seed": 1.5}), names)


@pytest.mark.parametrize(
    "text",
    [
        "disturbance.constant.joint_1 = [0.5, 1.0]",
        '"disturbance.constant.joint_1" = [0.5, 1.0]',
        "[sweep.disturbance.constant]\njoint_1 = [0.5, 1.0]",
    ],
)
def test_documented_dotted_per_coordinate_names_are_accepted(text):
    """`disturbance.constant.joint_1 = [...]` (TOML dotted keys) is the quoted name's axis."""
    spec = spec_of("[sweep]\n" + text)
    assert spec.grid == (GridAxis("disturbance.constant.joint_1", (0.5, 1.0)),)


def test_every_per_coordinate_prefix_takes_dotted_keys():
    """noise.q_std, initial.offset, plant.joint_mass_scale, ... as dotted keys, grids or draws."""
    spec = spec_of(
        "[sweep]\nnoise.q_std.joint_1 = [1e-4, 1e-3]\nnoise.v_std.base_x = { uniform = [0, 1] }\n"
        "initial.offset.joint_2 = [0.1]\nplant.joint_mass_scale.joint_1 = [0.9, 1.1]\n"
        "disturbance.amplitude.joint_2 = { linspace = [0, 1, 2] }\nseed = 1"
    )
    assert spec.names == (
        "noise.q_std.joint_1",
        "initial.offset.joint_2",
        "plant.joint_mass_scale.joint_1",
        "disturbance.amplitude.joint_2",
        "noise.v_std.base_x",
    )


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "disturbance.constant.joint_9 = [0.5]",
            r"sweep\.disturbance\.constant\.joint_9: unknown coordinate 'joint_9'; "
            r"coordinates: base_x, base_y, base_yaw, joint_1, joint_2",
        ),
        (
            "noise.q_std.elbow = [1e-3]",
            r"sweep\.noise\.q_std\.elbow: unknown coordinate 'elbow'; coordinates: base_x",
        ),
        (
            "plant.joint_mass_scale.joint_7 = [1.1]",
            r"sweep\.plant\.joint_mass_scale\.joint_7: unknown joint 'joint_7'; joints: ",
        ),
    ],
)
def test_an_unknown_coordinate_is_named_with_the_valid_ones(tmp_path, text, message):
    """A dotted name with a coordinate the robot lacks: that coordinate and the valid ones."""
    from smc_mm.sweep.cases import check_parameters

    scenario = load_scenario(write(tmp_path, paper_body() + "\n[sweep]\n" + text + "\n"))
    names = ["base_x", "base_y", "base_yaw", "joint_1", "joint_2"]
    with pytest.raises(ConfigError, match=message):
        check_parameters(scenario, scenario.sweep, names, ["joint_1", "joint_2"])


@pytest.mark.parametrize("duration", [0.2, 2.0, 10.0, 60.0, 200.0])
def test_default_chunk_is_the_most_lanes_whose_histories_fit_the_budget(tmp_path, duration):
    """No sweep.chunk: B lanes of 24 floats per sample fit 128 MiB, B + 1 do not (8 <= B <= 128)."""
    from smc_mm.scenario.sweep import CHUNK_BYTES, LANE_FLOATS, MAX_CHUNK, MIN_CHUNK

    big = "[sweep]\nlambda = { linspace = [10.0, 200.0, 100] }\n"
    big += "k = { linspace = [5.0, 100.0, 100] }\n"
    text = paper_body(duration) + big
    spec = load_scenario(write(tmp_path, text)).sweep
    n = round(duration * 1000) + 1
    lane = 8 * LANE_FLOATS * n
    b = spec.chunk
    assert MIN_CHUNK <= b <= MAX_CHUNK
    assert b * lane <= CHUNK_BYTES or b == MIN_CHUNK
    assert (b + 1) * lane > CHUNK_BYTES or b == MAX_CHUNK
    if duration == 10.0:
        assert b == 69  # the paper's 10 s map: 69 lanes, 116 MB of histories


@pytest.mark.parametrize(("cases", "chunk"), [(12, 8), (64, 8), (512, 32), (2048, 128)])
def test_a_small_sweep_is_cut_into_at_least_16_chunks(tmp_path, cases, chunk):
    """No sweep.chunk on a 2 s run: at least 16 chunks where that leaves 8 cases each."""
    text = paper_body(2.0) + f"[sweep]\nlambda = {{ linspace = [10.0, 200.0, {cases}] }}\n"
    spec = load_scenario(write(tmp_path, text)).sweep
    assert spec.chunk == chunk
    assert -(-cases // chunk) >= 16 or chunk == 8


def test_an_explicit_chunk_is_kept(tmp_path):
    """sweep.chunk given: used as is, whatever the run length."""
    spec = load_scenario(write(tmp_path, paper_body(10.0) + TINY_SWEEP)).sweep
    assert spec.chunk == 3
