"""Every JSON the package writes is strict: non-finite numbers become null or strings."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from smc_mm import strict_json


def strict_load(text: str):
    """json.loads that refuses the NaN / Infinity tokens Python's json accepts."""

    def refuse(token):
        raise AssertionError(f"non-JSON token {token}")

    return json.loads(text, parse_constant=refuse)


def assert_strict_files(folder: Path) -> int:
    """Every *.json under folder parses strictly; returns how many there were."""
    files = sorted(folder.rglob("*.json"))
    for f in files:
        strict_load(f.read_text(encoding="utf-8"))
    return len(files)


def test_non_finite_numbers_are_encoded_and_decoded_back():
    """NaN -> null, +-inf -> "inf"/"-inf", nested in dicts and lists; decode_number inverts."""
    doc = {"a": math.nan, "b": [math.inf, -math.inf, 1.5], "c": {"d": np.float64("nan")}, "e": 2}
    text = strict_json.dumps(doc)
    assert strict_load(text) == {"a": None, "b": ["inf", "-inf", 1.5], "c": {"d": None}, "e": 2}
    assert math.isnan(strict_json.decode_number(None))
    assert strict_json.decode_number("inf") == math.inf
    assert strict_json.decode_number("-inf") == -math.inf
    assert strict_json.decode_number(1.5) == 1.5 and strict_json.decode_number("x") == "x"


def test_a_non_finite_number_the_encoder_cannot_see_is_an_error():
    """allow_nan=False stays on: a float subclass hidden in a custom type is not written."""

    class Box:
        pass

    with pytest.raises(TypeError):
        strict_json.dumps({"x": Box()})
    with pytest.raises(ValueError):
        strict_json.dumps({"x": np.float32("nan")}, default=float)


def test_result_header_is_strict_json(tmp_path):
    """A result whose metadata holds inf and NaN writes a strict header and loads back."""
    from bad_files import good_result, read_npz

    from smc_mm import SimulationResult

    res = good_result()
    res.metadata["probe"] = {"bound": math.inf, "missing": math.nan}
    path = res.save(tmp_path / "r.npz")
    _, header = read_npz(path)
    assert header["metadata"]["probe"] == {"bound": "inf", "missing": None}
    with np.load(path) as npz:
        strict_load(bytes(npz["header"]).decode("utf-8"))
    assert SimulationResult.load(path).metadata["probe"]["bound"] == "inf"
