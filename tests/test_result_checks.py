"""Result files are validated field by field on load; each bad field is named in one line.

Every case copies one valid result file with one array or header field replaced, removed or
added (``bad_files.write_result``); the unchanged copy loads (``test_the_copy_loads``), so each
refusal is its change's.  The classes are generated from the rules themselves (every array of
``ARRAY_RULES``, every key of ``HEADER_KEYS``, ``ROBOT_KEYS`` and ``VARIANT_KEYS``).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from bad_files import good_result, write_result

from smc_mm import ModelVariant, ResultFileError, SimulationResult
from smc_mm.errors import ArgumentTypeError
from smc_mm.result_checks import ARRAY_RULES, HEADER_KEYS, ROBOT_KEYS, VARIANT_KEYS


@pytest.fixture(scope="module")
def good(tmp_path_factory):
    """A valid result file (50 ms of the paper's robot)."""
    path = tmp_path_factory.mktemp("good") / "good.npz"
    good_result().save(path)
    return path


def _refused(good, tmp_path, mutate, *words) -> str:
    path = write_result(good, tmp_path / "bad.npz", mutate)
    with pytest.raises(ResultFileError) as info:
        SimulationResult.load(path)
    assert isinstance(info.value, OSError) and isinstance(info.value, ValueError)
    msg = str(info.value)
    assert "\n" not in msg and str(path) in msg, msg
    msg = msg.replace(str(path), "FILE")  # the words must not come from the tmp folder's name
    for word in words:
        assert word in msg, (word, msg)
    return msg


def test_the_copy_loads(good, tmp_path):
    """An unchanged copy loads and equals the original, array by array."""
    a = SimulationResult.load(good)
    b = SimulationResult.load(write_result(good, tmp_path / "copy.npz", lambda arr, hdr: None))
    for f in dataclasses.fields(SimulationResult):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray):
            np.testing.assert_array_equal(x, y)
        else:
            assert x == y


def test_the_tables_cover_the_result_and_the_variant():
    """ARRAY_RULES lists every array of SimulationResult, VARIANT_KEYS every ModelVariant field."""
    arrays = {
        f.name
        for f in dataclasses.fields(SimulationResult)
        if f.name not in ("coordinate_names", "arm_index", "metadata", "controller_state")
    }
    assert set(ARRAY_RULES) == arrays
    assert set(VARIANT_KEYS) == {f.name for f in dataclasses.fields(ModelVariant)}


ARRAYS = list(ARRAY_RULES)
FINITE = [n for n, (_, rule) in ARRAY_RULES.items() if rule == "finite"]


@pytest.mark.parametrize("name", [*ARRAYS, "arm_index"])
def test_missing_array(good, tmp_path, name):
    """A result file without one of its arrays names it."""
    _refused(good, tmp_path, lambda arr, hdr: arr.pop(name), f"lacks the array {name!r}")


@pytest.mark.parametrize("name", ARRAYS)
def test_array_of_strings(good, tmp_path, name):
    """An array of strings instead of numbers names the array and its dtype."""

    def mutate(arr, hdr):
        arr[name] = np.full(arr[name].shape, "x")

    _refused(good, tmp_path, mutate, f"array {name} must hold real numbers", "<U1")


@pytest.mark.parametrize("name", [n for n in ARRAYS if n != "t"])
def test_array_with_a_row_missing(good, tmp_path, name):
    """An array with N - 1 rows names the array and the N of t."""

    def mutate(arr, hdr):
        arr[name] = arr[name][:-1]

    _refused(good, tmp_path, mutate, f"array {name} must have shape (N, ", "N = len(t) = 51")


@pytest.mark.parametrize("name", [n for n in ARRAYS if n != "t"])
def test_array_with_a_column_too_many(good, tmp_path, name):
    """An array one column too wide names the array and the width it must have."""

    def mutate(arr, hdr):
        arr[name] = np.hstack([arr[name], arr[name][:, :1]])

    msg = _refused(good, tmp_path, mutate, f"array {name}")
    assert "shape" in msg or "columns" in msg


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("name", FINITE)
def test_non_finite_entry(good, tmp_path, name, value):
    """A NaN or infinite entry where a finite value must be names the array and the sample."""

    def mutate(arr, hdr):
        arr[name] = arr[name].astype(float)
        arr[name].reshape(len(arr["t"]), -1)[7, 0] = value

    _refused(good, tmp_path, mutate, f"array {name} must hold finite numbers", "at sample 7")


@pytest.mark.parametrize(("value", "ok"), [(np.inf, True), (np.nan, False), (-1.0, False)])
def test_tau_limit_may_be_inf_but_not_nan_or_negative(good, tmp_path, value, ok):
    """tau_limit is >= 0 or +inf (an unlimited actuator); NaN and negatives are refused."""

    def mutate(arr, hdr):
        arr["tau_limit"][3, 1] = value

    if ok:
        loaded = SimulationResult.load(write_result(good, tmp_path / "r.npz", mutate))
        assert loaded.tau_limit[3, 1] == np.inf
    else:
        _refused(good, tmp_path, mutate, "array tau_limit must hold numbers >= 0 or inf")


@pytest.mark.parametrize(("value", "ok"), [(np.nan, True), (np.inf, False)])
def test_s_may_be_nan_but_not_inf(good, tmp_path, value, ok):
    """The sliding variables may be NaN (a law without a surface), never infinite."""

    def mutate(arr, hdr):
        arr["s"][:, 2] = value

    if ok:
        assert np.isnan(
            SimulationResult.load(write_result(good, tmp_path / "r.npz", mutate)).s[0, 2]
        )
    else:
        _refused(good, tmp_path, mutate, "array s must hold finite numbers or NaN")


@pytest.mark.parametrize("where", ["repeat", "backwards"])
def test_t_must_increase_strictly(good, tmp_path, where):
    """Times that repeat or go back are refused, naming the two samples."""

    def mutate(arr, hdr):
        arr["t"][10] = arr["t"][9] if where == "repeat" else arr["t"][8]

    _refused(good, tmp_path, mutate, "array t must be strictly increasing", "t[9]")


@pytest.mark.parametrize(
    ("value", "words"),
    [
        ([3, 5], ["arm_index holds 5", "0 .. 4"]),
        ([-1, 4], ["arm_index holds -1"]),
        ([3, 3], ["repeats"]),
        ([3.0, 4.0], ["arm_index must be a 1-D array of integers"]),
        ([[3, 4]], ["arm_index must be a 1-D array of integers"]),
    ],
    ids=["too_large", "negative", "repeated", "floats", "2d"],
)
def test_arm_index(good, tmp_path, value, words):
    """arm_index holds distinct integer indices into the nv coordinates."""

    def mutate(arr, hdr):
        arr["arm_index"] = np.array(value)

    _refused(good, tmp_path, mutate, *words)


@pytest.mark.parametrize("key", list(HEADER_KEYS))
def test_missing_header_field(good, tmp_path, key):
    """A header without one of its fields names it."""
    msg = _refused(good, tmp_path, lambda arr, hdr: hdr.pop(key))
    assert key in msg


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("coordinate_names", "x"),
        ("coordinate_names", [1, 2, 3, 4, 5]),
        ("coordinate_names", []),
        ("coordinate_names", ["x", "x", "yaw", "joint_1", "joint_2"]),
        ("metadata", "robot"),
        ("format_version", "1"),
    ],
)
def test_header_field_of_the_wrong_type(good, tmp_path, key, value):
    """A header field of the wrong type, empty or repeating names the field."""

    def mutate(arr, hdr):
        hdr[key] = value

    msg = _refused(good, tmp_path, mutate)
    assert key in msg or "version" in msg


def test_one_coordinate_name(good, tmp_path):
    """A header with one coordinate name for five columns names the mismatch."""

    def mutate(arr, hdr):
        hdr["coordinate_names"] = ["x"]

    _refused(good, tmp_path, mutate, "must have shape (N, nv = 1)")


def test_coordinate_names_that_do_not_match_the_robot(good, tmp_path):
    """Renamed coordinates are refused against the rebuilt robot."""

    def mutate(arr, hdr):
        hdr["coordinate_names"] = ["a", "b", "c", "d", "e"]

    _refused(good, tmp_path, mutate, "coordinate_names", "does not match the result's robot")


@pytest.mark.parametrize("key", [k for k, (_, required) in ROBOT_KEYS.items() if required])
def test_missing_robot_field(good, tmp_path, key):
    """metadata.robot without a required key names metadata.robot.<key>."""
    _refused(
        good, tmp_path, lambda arr, hdr: hdr["metadata"]["robot"].pop(key), f"metadata.robot.{key}"
    )


@pytest.mark.parametrize("key", list(ROBOT_KEYS))
def test_robot_field_of_the_wrong_type(good, tmp_path, key):
    """Each metadata.robot key with a number where it needs text or a table is named."""

    def mutate(arr, hdr):
        hdr["metadata"]["robot"][key] = 12345

    _refused(good, tmp_path, mutate, f"metadata.robot.{key} must be", "12345")


def test_robot_as_a_string(good, tmp_path):
    """metadata.robot given as a string is named."""

    def mutate(arr, hdr):
        hdr["metadata"]["robot"] = "mm2link"

    _refused(good, tmp_path, mutate, "metadata.robot must be a table", "'mm2link'")


def test_unknown_robot_key(good, tmp_path):
    """A metadata.robot key that RobotModel does not take is refused, listing the known ones."""

    def mutate(arr, hdr):
        hdr["metadata"]["robot"]["colour"] = "red"

    _refused(good, tmp_path, mutate, "metadata.robot.colour", "known: urdf")


def test_unknown_variant_key(good, tmp_path):
    """An unknown key in metadata.robot.variant is refused, listing the valid ones."""

    def mutate(arr, hdr):
        hdr["metadata"]["robot"]["variant"]["mass_scal"] = 1.0

    _refused(good, tmp_path, mutate, "metadata.robot.variant.mass_scal", "mass_scale")


@pytest.mark.parametrize("key", list(VARIANT_KEYS))
def test_variant_field_of_the_wrong_type(good, tmp_path, key):
    """Each variant key with text where a number (or a table of numbers) belongs is named."""

    def mutate(arr, hdr):
        hdr["metadata"]["robot"]["variant"][key] = "much"

    _refused(good, tmp_path, mutate, f"metadata.robot.variant.{key} must be")


def test_a_robot_that_does_not_rebuild(good, tmp_path):
    """A description whose URDF exists but whose frame does not is named as metadata.robot."""

    def mutate(arr, hdr):
        hdr["metadata"]["robot"]["ee_frame"] = "tool0"

    _refused(good, tmp_path, mutate, "metadata.robot", "unknown frame 'tool0'")


def test_planar_cos_sin_must_be_unit(good, tmp_path):
    """A planar base's (cos, sin) of norm != 1 in q is refused, naming the columns and sample."""

    def mutate(arr, hdr):
        arr["q"][4, 2:4] = (5.0, 5.0)

    _refused(good, tmp_path, mutate, "array q columns 2, 3", "norm 7.07107 at sample 4")


def test_all_nan_q_and_ee(good, tmp_path):
    """The reproductions of the issue: q all NaN, ee_pos all NaN."""
    for name in ("q", "ee_pos"):

        def mutate(arr, hdr, name=name):
            arr[name][:] = np.nan

        _refused(good, tmp_path, mutate, f"array {name} must hold finite numbers", "at sample 0")


@pytest.mark.parametrize("path", [123, None, b"x.npz"])
def test_load_needs_a_path(path):
    """SimulationResult.load of a non-path raises ArgumentTypeError (also a TypeError)."""
    with pytest.raises(ArgumentTypeError, match="result path must be a file path") as info:
        SimulationResult.load(path)
    assert isinstance(info.value, TypeError)


def test_load_of_a_directory(tmp_path):
    """A directory given as the result file says it is a directory."""
    with pytest.raises(ResultFileError, match="is a directory"):
        SimulationResult.load(tmp_path)


def _swap(arr, hdr):
    arr["ee_pos"], arr["ee_ref"] = arr["ee_ref"].copy(), arr["ee_pos"].copy()


def _shift(name, sample, dx):
    def mutate(arr, hdr):
        arr[name][sample if sample is not None else slice(None), 0] += dx

    return mutate


@pytest.mark.parametrize(
    ("mutate", "words"),
    [
        (_swap, ["arrays ee_pos and ee_ref are swapped", "ee_ref is the forward kinematics of q"]),
        (
            _shift("ee_pos", None, 1.0),
            ["array ee_pos is not the end effector's forward kinematics of q: 1 m", "1e-06 m"],
        ),
        (
            _shift("ee_pos", 30, 1e-3),
            ["ee_pos", "forward kinematics of q: 0.001 m from it at sample 30 (t = 0.03 s)"],
        ),
    ],
    ids=["swapped", "ee_pos+1m", "ee_pos+1mm-at-one-sample"],
)
def test_end_effector_arrays_must_be_the_forward_kinematics(good, tmp_path, mutate, words):
    """ee_pos must be FK(q) to 1 um (EE_TOLERANCE), computed on load; a swap is named."""
    _refused(good, tmp_path, mutate, *words)


def test_end_effector_within_the_tolerance_loads(good, tmp_path):
    """A 1e-9 m change of ee_pos (far inside EE_TOLERANCE = 1e-6 m) still loads."""
    from smc_mm.result_checks import EE_TOLERANCE

    assert EE_TOLERANCE == 1e-6
    SimulationResult.load(write_result(good, tmp_path / "ok.npz", _shift("ee_pos", None, 1e-9)))
