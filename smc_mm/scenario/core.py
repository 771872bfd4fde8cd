"""Scenarios: everything one run needs, as a TOML file a user can edit.

A scenario names the robot (URDF, base kind, end-effector frame), the base and end-effector
paths, the inverse kinematics, the controller and its gains, the actuator limits, the initial
offset from the reference, the timing, the plant and nominal model variants, and the
metrics window.  Optional ``[[cases]]`` tables run the same scenario with other controller gains
(the paper's four cases are such a list).  Unknown keys are errors naming the key's path.
See ``smc_mm/scenarios/paper.toml`` for a commented example of every section.

Each section has its own reader module beside this one (:mod:`.robot` with
:mod:`.diff_drive` for a differential-drive base's keys, :mod:`.ik`, :mod:`.paths`,
:mod:`.controller`, :mod:`.plant`, :mod:`.simulation`, :mod:`.robustness`), all built on
:class:`.table.Table`.
"""

from __future__ import annotations

import dataclasses
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .._validate import check_path
from ..actuators import TorqueSpeedLimit, UrdfLimit
from ..errors import ScenarioFileError
from ..ik import IKOptions
from ..robot import ModelVariant
from ..robustness import Disturbance, MeasurementNoise
from ..simulator import SimulationConfig
from ..trajectories import EndEffectorPath
from .compare import CompareSpec, read_compare
from .controller import CaseSpec, ControllerSpec, default_label, read_cases, read_controller
from .diff_drive import read_diff_drive
from .ik import read_ik
from .paths import read_base_path, read_ee_path
from .payload import PayloadSpec, read_payload
from .plant import read_actuators, read_initial, read_variant
from .robot import RobotSpec, read_robot_spec
from .robustness import read_disturbance, read_noise
from .simulation import read_metrics, read_simulation
from .sweep import SweepSpec, read_sweep
from .table import Table, check_depth, check_toml_depth, jsonable

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = ["Scenario", "load_scenario", "scenario_from_dict"]


@dataclass(frozen=True)
class Scenario:
    """A complete, validated run description (see the module docs and ``paper.toml``)."""

    name: str
    description: str
    urdf: Path
    base: str
    ee_frame: str
    base_path: Any  # StraightLinePath | ArcPath | WaypointPath | None (scenario.paths)
    ee_path: EndEffectorPath
    ik: str
    elbow: str
    controller: ControllerSpec
    actuators: Mapping[str, TorqueSpeedLimit | UrdfLimit]
    initial_offset: Mapping[str, float] | tuple[float, ...]
    initial_rate_offset: Mapping[str, float] | tuple[float, ...]
    simulation: SimulationConfig
    plant: ModelVariant
    nominal: ModelVariant
    transient: float
    cases: tuple[CaseSpec, ...] = ()
    sweep: SweepSpec | None = None
    payload: PayloadSpec | None = None
    compare: CompareSpec | None = None
    base_dir: Path | None = None
    robot: RobotSpec | None = None
    source: str = "<dict>"
    ik_options: IKOptions = field(default_factory=IKOptions)
    raw: Mapping[str, Any] = field(default_factory=dict, compare=False, hash=False, repr=False)
    disturbance: Disturbance | None = None
    noise: MeasurementNoise | None = None
    base_options: Mapping[str, Any] = field(default_factory=dict, hash=False)

    def describe(self) -> dict:
        """Plain data of the scenario as it was read (for metrics.json and result files)."""
        return {"name": self.name, "source": self.source, **jsonable(self.raw)}

    def robot_spec(self) -> RobotSpec:
        """The ``[robot]`` section; ``urdf``, ``base`` and ``ee_frame`` win if replaced."""
        if self.robot is None:
            return RobotSpec(
                urdf=self.urdf,
                base=self.base,
                ee_frame=self.ee_frame,
                base_options=dict(self.base_options),
            )
        return dataclasses.replace(
            self.robot,
            urdf=self.urdf,
            base=self.base,
            ee_frame=self.ee_frame,
            base_options=dict(self.base_options),
        )

    def notes(self) -> list[str]:
        """Defaults this scenario relies on without saying so (for ``note:`` lines).

        A diff-drive base without ``[robot] wheels`` drives the default wheel joints
        (TIAGo's names), which are controlled besides ``robot.joints``.
        """
        rob = self.raw.get("robot") if isinstance(self.raw, Mapping) else None
        rob = rob if isinstance(rob, Mapping) else {}
        if self.base != "diff_drive" or "wheels" in rob:
            return []
        left = self.base_options.get("left_wheel_joint", "wheel_left_joint")
        right = self.base_options.get("right_wheel_joint", "wheel_right_joint")
        return [
            f"{self.source}: [robot] wheels not given: the default wheel joints {left}, "
            f"{right} (TIAGo's) drive the base and are controlled besides robot.joints"
        ]

    def case_list(self) -> tuple[CaseSpec, ...]:
        """The scenario's ``[[cases]]``, or its single controller as one case."""
        if self.cases:
            return self.cases
        return (CaseSpec(default_label(self.controller), self.controller),)

    def with_controller(self, controller: ControllerSpec) -> Scenario:
        """The same scenario with another controller (and no sweep)."""
        return dataclasses.replace(self, controller=controller, cases=(), sweep=None)


def scenario_from_dict(
    data: Mapping, base_dir: Path | None = None, source: str = "<dict>"
) -> Scenario:
    """Validate a parsed scenario table (see ``paper.toml`` for the keys).

    Raises:
        ConfigError: unknown or missing key (with its path), or an invalid value.
    """
    check_depth(data, source)
    top = Table(data, "", source)
    name = top.get("name", str, Path(source).stem)
    description = top.get("description", str, "")
    rob = top.sub("robot")
    base_options = read_diff_drive(rob)  # wheels, radius, track, tracking gains
    robot = read_robot_spec(rob, base_dir)
    urdf, base, ee_frame = robot.urdf, robot.base, robot.ee_frame
    base_path = read_base_path(top.sub("base_path"), base)
    ee_path = read_ee_path(top.sub("ee_path", required=True), base)
    ik, elbow, ik_options = read_ik(top.sub("ik"))
    ct = top.sub("controller")
    controller = read_controller(ct, None)
    ct.finish()
    actuators = read_actuators(top.sub("actuators"))
    initial_offset, initial_rate = read_initial(top.sub("initial"))
    simulation = read_simulation(top.sub("simulation"))
    plant = read_variant(top.sub("plant"))
    nominal = read_variant(top.sub("nominal"))
    transient = read_metrics(top.sub("metrics"), simulation)
    disturbance = read_disturbance(top.sub("disturbance"))
    noise = read_noise(top.sub("noise"))
    cases = read_cases(top, controller)
    sweep = read_sweep(top.sub("sweep"), n_samples=simulation.n_steps + 1)
    payload = read_payload(top.sub("payload"), simulation)
    compare = read_compare(top.sub("compare"))
    top.finish()
    return Scenario(
        name=name,
        description=description,
        urdf=urdf,
        base=base,
        ee_frame=ee_frame,
        base_path=base_path,
        ee_path=ee_path,
        ik=ik,
        elbow=elbow,
        controller=controller,
        actuators=actuators,
        initial_offset=initial_offset,
        initial_rate_offset=initial_rate,
        simulation=simulation,
        plant=plant,
        nominal=nominal,
        transient=transient,
        cases=cases,
        sweep=sweep,
        payload=payload,
        compare=compare,
        base_dir=base_dir,
        robot=robot,
        source=source,
        ik_options=ik_options,
        raw=data,
        disturbance=disturbance,
        noise=noise,
        base_options=base_options,
    )


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario TOML file.

    Raises:
        ScenarioFileError: missing file or malformed TOML (names the file, line and column).
        ConfigError: unknown or missing key, invalid value.
    """
    path = check_path("scenario path", path)
    if path.is_dir():
        raise ScenarioFileError(f"scenario {path} is a directory; give a scenario TOML file")
    if not path.is_file():
        raise ScenarioFileError(f"scenario file not found: {path}")
    try:
        text = path.read_text(encoding="utf-8")
        check_toml_depth(text, str(path))
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioFileError(f"{path}: malformed TOML: {exc}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioFileError(f"cannot read scenario file {path}: {exc}") from None
    except RecursionError:  # the depth scan should have caught it; never show the traceback
        raise ScenarioFileError(f"{path}: arrays and tables nest too deeply to parse") from None
    try:
        return scenario_from_dict(data, base_dir=path.parent, source=str(path))
    except RecursionError:
        raise ScenarioFileError(f"{path}: arrays and tables nest too deeply to read") from None
