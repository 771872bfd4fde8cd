"""The results table names joints, stays within 100 columns and says which joints it shows."""

from __future__ import annotations

import numpy as np

from smc_mm.report import format_table


def _record(label: str, names, sat=None, chat=None, above=None) -> dict:
    n = len(names)
    return {
        "label": label,
        "ee_rms_error_m": 1.234e-6,
        "ee_max_error_m": 2.5e-6,
        "joint_names": list(names),
        "chattering_index": list(chat if chat is not None else np.linspace(0.1, 0.2, n)),
        "saturation_margin": [0.5] * n,
        "saturated_fraction": list(sat if sat is not None else [0.0] * n),
        "velocity_limit": [2.0] * n,
        "time_above_velocity_limit_s": list(above if above is not None else [0.0] * n),
        "peak_speed_ratio": [1.5] * n,
        "position_limit_excursion": [0.0] * n,
        "time_outside_position_limits_s": [0.0] * n,
    }


def test_two_joints_get_named_columns():
    """Two joints: a column per joint and metric, headed joint_1, joint_2, one row per case."""
    table = format_table(
        [_record("a", ["joint_1", "joint_2"]), _record("b", ["joint_1", "joint_2"])]
    )
    lines = table.splitlines()
    assert "chattering [-]" in lines[0] and "saturated [%]" in lines[0]
    assert lines[1].split() == ["case", "ee", "RMS", "ee", "max"] + ["joint_1", "joint_2"] * 3
    rows = [ln for ln in lines if ln.startswith(("a ", "b "))]
    assert [r.split()[1:3] for r in rows] == [["0.0012", "0.0025"]] * 2
    assert max(len(ln) for ln in lines) <= 100


def test_long_names_fall_back_to_one_row_per_joint():
    """Eight joints with long names: every joint on its own row, no line beyond 100 columns."""
    names = [f"very_long_joint_name_{i}" for i in range(8)]
    table = format_table([_record("case one", names)])
    lines = table.splitlines()
    assert max(len(ln) for ln in lines) <= 100
    assert [ln.split()[-4] for ln in lines[3:]] == names
    assert "showing" not in table


def test_many_joints_show_the_worst_and_say_so():
    """Twelve joints: the eight with the largest saturated share (then chattering) are shown."""
    names = [f"j{i:02d}" for i in range(12)]
    sat = [0.0] * 12
    for i, j in enumerate((11, 3, 7, 0, 5)):
        sat[j] = 0.5 - 0.1 * i
    chat = [float(i) for i in range(12)]  # breaks the tie among the unsaturated: highest index
    table = format_table([_record("x", names, sat=sat, chat=chat)])
    expected = sorted([11, 3, 7, 0, 5, 10, 9, 8])
    first = table.splitlines()[0]
    assert first.startswith("showing 8 of 12 joints")
    assert first.split(": ")[1].split(";")[0] == ", ".join(names[j] for j in expected)
    shown = [ln.split()[-4] for ln in table.splitlines()[4:]]
    assert shown == [names[j] for j in expected]


def test_limit_violations_follow_the_table():
    """A joint above its velocity limit gets one line after the table, naming it and the time."""
    table = format_table([_record("fast", ["joint_1", "joint_2"], above=[0.0, 0.25])])
    last = table.splitlines()[-1]
    assert last == "limits (fast): joint_2 above its velocity limit 2 for 0.250 s (peak 1.50 x)"
