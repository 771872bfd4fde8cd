"""Scenario files: one TOML file describes a run; one reader module per section.

- :mod:`.table`: strict key-by-key reading (unknown keys are errors naming their path);
- :mod:`.robot`: ``[robot]``;  :mod:`.ik`: ``[ik]``;  :mod:`.paths`: ``[base_path]``, ``[ee_path]``;
- :mod:`.controller`: ``[controller]``, ``[[cases]]``;
- :mod:`.plant`: ``[actuators]``, ``[plant]``, ``[nominal]``, ``[initial]``;
- :mod:`.simulation`: ``[simulation]``, ``[metrics]``;
- :mod:`.robustness`: ``[disturbance]``, ``[noise]``;
- :mod:`.core`: the :class:`Scenario` they build, and :func:`load_scenario`.
"""

from __future__ import annotations

from .controller import LAWS, CaseSpec, ControllerSpec
from .core import Scenario, load_scenario, scenario_from_dict
from .ik import IK_METHODS

__all__ = [
    "IK_METHODS",
    "LAWS",
    "CaseSpec",
    "ControllerSpec",
    "Scenario",
    "load_scenario",
    "scenario_from_dict",
]
