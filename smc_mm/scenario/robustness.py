"""Scenario sections ``[disturbance]`` and ``[noise]``: the robustness inputs of a run.

.. code-block:: toml

    [disturbance]                # matched torque added to the actuators' output
    constant = { joint_1 = 0.5 } # [N m] a number (every coordinate) or a table by coordinate
    amplitude = 0.2              # sinusoid [N m], same forms
    frequency = 2.0              # [Hz]
    phase = 0.0                  # [rad]
    noise_std = { joint_2 = 0.1 }  # band-limited noise [N m]
    bandwidth = 10.0             # [Hz] first-order low-pass cutoff of that noise
    seed = 3

    [noise]                      # measurement noise on the state the controller reads
    q_std = { joint_1 = 1e-4 }   # [rad or m], in the tangent space
    v_std = 1e-3                 # [rad/s or m/s]
    seed = 1

Absent sections mean no disturbance and no noise.  See :mod:`smc_mm.robustness`.
"""

from __future__ import annotations

from ..errors import ConfigError
from ..robustness import Disturbance, MeasurementNoise
from .table import Table, checked

__all__ = ["read_disturbance", "read_noise"]


def _per_coordinate(tab: Table, name: str):
    """A number, or a table of numbers by coordinate name (absent: 0)."""
    value = tab.get(name, (float, int, dict), 0.0)
    if isinstance(value, dict):
        for coord, x in value.items():
            if isinstance(x, bool) or not isinstance(x, (int, float)):
                raise ConfigError(
                    f"{tab.source}: {tab.key(name)}.{coord} must be a number, got {x!r}"
                )
        return {str(k): float(x) for k, x in value.items()}
    return float(value)


def read_disturbance(tab: Table) -> Disturbance | None:
    """``[disturbance]``, or ``None`` when the section is absent or empty."""
    if not tab.data:
        return None
    d = Disturbance()
    spec = checked(
        tab.source,
        tab.path,
        lambda: Disturbance(
            constant=_per_coordinate(tab, "constant"),
            amplitude=_per_coordinate(tab, "amplitude"),
            frequency=tab.get("frequency", float, d.frequency),
            phase=tab.get("phase", float, d.phase),
            noise_std=_per_coordinate(tab, "noise_std"),
            bandwidth=tab.get("bandwidth", float, d.bandwidth),
            seed=tab.get("seed", int, d.seed),
        ),
    )
    tab.finish()
    return spec


def read_noise(tab: Table) -> MeasurementNoise | None:
    """``[noise]``, or ``None`` when the section is absent or empty."""
    if not tab.data:
        return None
    spec = checked(
        tab.source,
        tab.path,
        lambda: MeasurementNoise(
            q_std=_per_coordinate(tab, "q_std"),
            v_std=_per_coordinate(tab, "v_std"),
            seed=tab.get("seed", int, 0),
        ),
    )
    tab.finish()
    return spec
