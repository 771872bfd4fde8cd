"""smc_mm: sliding-mode trajectory tracking of URDF mobile manipulators on Pinocchio.

Layers, each importing only those below it:

0. used by every layer: :mod:`~smc_mm.errors`, :mod:`~smc_mm.atomic` (whole-or-nothing file
   writes), :mod:`~smc_mm.signals` (SIGINT/SIGTERM/SIGHUP as exceptions),
   :mod:`~smc_mm._validate` (argument checks), :mod:`~smc_mm.memory` (memory of a run);
1. plain numpy: :mod:`~smc_mm.switching`, :mod:`~smc_mm.actuators`, :mod:`~smc_mm.trajectories`,
   :mod:`~smc_mm.metrics`, :mod:`~smc_mm.result` with :mod:`~smc_mm.result_checks` (on load it
   rebuilds the result's robot, a lazy import of layer 2, to check the arrays against it),
   :mod:`~smc_mm.robustness`;
2. robot model (Pinocchio): :mod:`~smc_mm.robot` (with ``robot.checks``: URDF physics;
   ``reduction`` to the controlled joints, ``mount`` for arms on a base, ``presets`` of
   example-robot-data), :mod:`~smc_mm.bases` (the diff-drive projection and Kanayama's law
   among them), :mod:`~smc_mm.ik`, :mod:`~smc_mm.reference`
   (with :mod:`~smc_mm.reference_inputs`);
3. control and simulation: :mod:`~smc_mm.controllers`, :mod:`~smc_mm.integrators`,
   :mod:`~smc_mm.rolling_plant` (the diff-drive plant),
   :mod:`~smc_mm.simulator` (with :mod:`~smc_mm.simulation_inputs`), and beside it the batched
   lockstep engine :mod:`~smc_mm.batch` (both on the law engine :mod:`~smc_mm.engine`);
4. scenarios and reports: :mod:`~smc_mm.scenario`, :mod:`~smc_mm.templates` (``smc-mm init``),
   :mod:`~smc_mm.runner`, :mod:`~smc_mm.output_dir` (transactional output folders),
   :mod:`~smc_mm.report`, :mod:`~smc_mm.paper`, :mod:`~smc_mm.sweep` (sweeps: case lists, the
   chunked resumable store, executors, ``smc-mm payload``; like ``report`` it draws its
   figures through :mod:`~smc_mm.plotting`, imported when they are written);
5. display: :mod:`~smc_mm.plotting` (matplotlib), :mod:`~smc_mm.viewer` (meshcat),
   :mod:`~smc_mm.report_html` (``report.html``: the viewer's recorded scenes and plotly plots
   in one page, written by ``report`` and ``sweep``), :mod:`~smc_mm.cli`.
"""

from __future__ import annotations

from .actuators import PAPER_ARM_LIMITS, ActuatorLimits, TorqueSpeedLimit
from .batch import BatchCase, simulate_batch
from .controllers import (
    ComputedTorqueController,
    Controller,
    PDGains,
    SlidingModeController,
    SmcGains,
)
from .errors import (
    ArgumentTypeError,
    ConfigError,
    ExecutorError,
    FrameError,
    OutputFolderError,
    ResultFileError,
    ScenarioFileError,
    SimulationDivergedError,
    SmcMmError,
    UnreachableError,
    UrdfError,
    ViewerError,
)
from .ik import IKOptions
from .laws import (
    LAWS,
    AdaptiveSmcGains,
    FuzzySmcGains,
    IntegralSmcGains,
    SuperTwistingGains,
    TerminalSmcGains,
)
from .metrics import TrackingMetrics, compute_metrics
from .reference import JointReference, joint_reference
from .result import SimulationResult
from .robot import ModelVariant, RobotModel
from .robustness import Disturbance, MeasurementNoise
from .scenario import Scenario, load_scenario
from .simulator import SimulationConfig, initial_state, simulate
from .switching import SWITCHING_FUNCTIONS, switching_function
from .trajectories import (
    ArcPath,
    CirclePath,
    FigureEightPath,
    LineSegmentPath,
    PathSample,
    SplinePath,
    StraightLinePath,
    WaypointPath,
)

__version__ = "0.1.0"

__all__ = [
    "LAWS",
    "PAPER_ARM_LIMITS",
    "SWITCHING_FUNCTIONS",
    "ActuatorLimits",
    "AdaptiveSmcGains",
    "ArcPath",
    "ArgumentTypeError",
    "BatchCase",
    "CirclePath",
    "ComputedTorqueController",
    "ConfigError",
    "Controller",
    "Disturbance",
    "ExecutorError",
    "FigureEightPath",
    "FrameError",
    "FuzzySmcGains",
    "IKOptions",
    "IntegralSmcGains",
    "JointReference",
    "LineSegmentPath",
    "MeasurementNoise",
    "ModelVariant",
    "OutputFolderError",
    "PDGains",
    "PathSample",
    "ResultFileError",
    "RobotModel",
    "Scenario",
    "ScenarioFileError",
    "SimulationConfig",
    "SimulationDivergedError",
    "SimulationResult",
    "SlidingModeController",
    "SmcGains",
    "SmcMmError",
    "SplinePath",
    "StraightLinePath",
    "SuperTwistingGains",
    "TerminalSmcGains",
    "TorqueSpeedLimit",
    "TrackingMetrics",
    "UnreachableError",
    "UrdfError",
    "ViewerError",
    "WaypointPath",
    "__version__",
    "compute_metrics",
    "initial_state",
    "joint_reference",
    "load_scenario",
    "simulate",
    "simulate_batch",
    "switching_function",
]
