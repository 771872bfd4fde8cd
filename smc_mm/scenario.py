"""Scenarios: everything one run needs, as a TOML file a user can edit.

A scenario names the robot (URDF, base kind, end-effector frame), the base and end-effector
paths, the inverse kinematics, the controller and its gains, the actuator limits, the initial
offset from the reference, the timing, the plant and nominal model variants, and the
metrics window.  Optional ``[[cases]]`` tables run the same scenario with other controller gains
(the paper's four cases are such a list).  Unknown keys are errors naming the key's path.
See ``smc_mm/scenarios/paper.toml`` for a commented example of every section.
"""

from __future__ import annotations

import dataclasses
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .actuators import TorqueSpeedLimit
from .controllers import PDGains, SmcGains
from .errors import ConfigError, ScenarioFileError
from .resources import resolve_packaged
from .robot import ModelVariant
from .simulator import SimulationConfig
from .trajectories import CirclePath, StraightLinePath

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = ["CaseSpec", "ControllerSpec", "Scenario", "load_scenario", "scenario_from_dict"]

LAWS = ("computed_torque", "smc")
IK_METHODS = ("analytic", "auto", "pinocchio")


@dataclass(frozen=True)
class ControllerSpec:
    """Which control law, with which gains.

    Attributes:
        law: ``"smc"`` or ``"computed_torque"``.
        gains: :class:`~smc_mm.controllers.SmcGains` or :class:`~smc_mm.controllers.PDGains`.
    """

    law: str
    gains: SmcGains | PDGains

    def describe(self) -> dict:
        """Plain data."""
        return {"law": self.law, **dataclasses.asdict(self.gains)}


@dataclass(frozen=True)
class CaseSpec:
    """One entry of a gain sweep: a label and the controller it runs."""

    label: str
    controller: ControllerSpec


@dataclass(frozen=True)
class Scenario:
    """A complete, validated run description (see the module docs and ``paper.toml``)."""

    name: str
    description: str
    urdf: Path
    base: str
    ee_frame: str
    base_path: StraightLinePath | None
    ee_path: CirclePath
    ik: str
    elbow: str
    controller: ControllerSpec
    actuators: Mapping[str, TorqueSpeedLimit]
    initial_offset: Mapping[str, float]
    initial_rate_offset: Mapping[str, float]
    simulation: SimulationConfig
    plant: ModelVariant
    nominal: ModelVariant
    transient: float
    cases: tuple[CaseSpec, ...] = ()
    source: str = "<dict>"
    raw: Mapping[str, Any] = field(default_factory=dict, compare=False, hash=False, repr=False)

    def describe(self) -> dict:
        """Plain data of the scenario as it was read (for metrics.json and result files)."""
        return {"name": self.name, "source": self.source, **_jsonable(self.raw)}

    def case_list(self) -> tuple[CaseSpec, ...]:
        """The scenario's ``[[cases]]``, or its single controller as one case."""
        if self.cases:
            return self.cases
        return (CaseSpec(_default_label(self.controller), self.controller),)

    def with_controller(self, controller: ControllerSpec) -> Scenario:
        """The same scenario with another controller (and no sweep)."""
        return dataclasses.replace(self, controller=controller, cases=())


def _jsonable(x):
    if isinstance(x, Mapping):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    return x


# -- strict table reading ------------------------------------------------------------------
_KIND_NAMES = {
    float: "a number",
    int: "an integer",
    str: "a string",
    bool: "true or false",
    dict: "a table",
    list: "a list",
}


class _Table:
    """A TOML table whose keys are consumed one by one; leftovers are errors."""

    def __init__(self, data: Any, path: str, source: str) -> None:
        if not isinstance(data, Mapping):
            raise ConfigError(f"{source}: {path or 'top level'} must be a table, got {data!r}")
        self.data = dict(data)
        self.path = path
        self.source = source
        self.seen: set[str] = set()

    def key(self, name: str) -> str:
        return f"{self.path}.{name}" if self.path else name

    def get(self, name: str, kind, default=dataclasses.MISSING):
        self.seen.add(name)
        if name not in self.data:
            if default is dataclasses.MISSING:
                raise ConfigError(f"{self.source}: missing key {self.key(name)!r}")
            return default
        value = self.data[name]
        if kind is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        wrong_type = kind is not None and not isinstance(value, kind)
        bool_for_number = isinstance(value, bool) and kind in (float, int)  # bool is an int
        if wrong_type or bool_for_number:
            kinds = kind if isinstance(kind, tuple) else (kind,)
            want = " or ".join(
                _KIND_NAMES.get(k, k.__name__) for k in kinds if not (k is int and float in kinds)
            )
            raise ConfigError(f"{self.source}: {self.key(name)} must be {want}, got {value!r}")
        return value

    def floats(self, name: str, n: int | None = None, default=dataclasses.MISSING):
        value = self.get(name, (list, float, int), default)
        if value is default and default is not dataclasses.MISSING:
            return value
        seq = value if isinstance(value, list) else [value]
        if not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in seq) or (
            n is not None and len(seq) != n
        ):
            want = f"a list of {n} numbers" if n else "a number or a list of numbers"
            raise ConfigError(f"{self.source}: {self.key(name)} must be {want}, got {value!r}")
        floats = tuple(float(x) for x in seq)
        return floats if isinstance(value, list) else floats[0]

    def sub(self, name: str, required: bool = False) -> _Table:
        self.seen.add(name)
        if name not in self.data:
            if required:
                raise ConfigError(f"{self.source}: missing table [{self.key(name)}]")
            return _Table({}, self.key(name), self.source)
        return _Table(self.data[name], self.key(name), self.source)

    def finish(self) -> None:
        unknown = sorted(set(self.data) - self.seen)
        if unknown:
            valid = ", ".join(sorted(self.seen)) or "(none)"
            raise ConfigError(
                f"{self.source}: unknown key {self.key(unknown[0])!r}; valid keys here: {valid}"
            )


def _checked(source: str, where: str, build):
    try:
        return build()
    except ConfigError as exc:
        if str(exc).startswith(f"{source}: "):  # a _Table error: already names file and key
            raise
        raise ConfigError(f"{source}: [{where}] {exc}") from None


def _controller(tab: _Table, defaults: ControllerSpec | None) -> ControllerSpec:
    law = tab.get("law", str, defaults.law if defaults else "smc")
    if law not in LAWS:
        raise ConfigError(
            f"{tab.source}: {tab.key('law')} {law!r} unknown; valid: {', '.join(LAWS)}"
        )
    base = defaults.gains if defaults is not None and defaults.law == law else None
    if law == "smc":
        d = base if isinstance(base, SmcGains) else SmcGains()
        gains = _checked(
            tab.source,
            tab.path,
            lambda: SmcGains(
                lam=tab.floats("lambda", default=d.lam),
                k=tab.floats("k", default=d.k),
                boundary=tab.floats("boundary", default=d.boundary),
                switching=tab.get("switching", str, d.switching),
            ),
        )
    else:
        d = base if isinstance(base, PDGains) else PDGains()
        gains = _checked(
            tab.source,
            tab.path,
            lambda: PDGains(kp=tab.floats("kp", default=d.kp), kd=tab.floats("kd", default=d.kd)),
        )
    return ControllerSpec(law, gains)


def _limit(tab: _Table) -> TorqueSpeedLimit:
    kind = tab.get("kind", str, "torque_speed")
    if kind == "unlimited":
        lim = TorqueSpeedLimit()
    elif kind == "constant":
        lim = _checked(
            tab.source, tab.path, lambda: TorqueSpeedLimit.constant(tab.get("max", float))
        )
    elif kind == "torque_speed":
        lim = _checked(
            tab.source,
            tab.path,
            lambda: TorqueSpeedLimit(tab.get("stall", float), tab.get("slope", float)),
        )
    else:
        raise ConfigError(
            f"{tab.source}: {tab.key('kind')} {kind!r} unknown; "
            "valid: constant, torque_speed, unlimited"
        )
    tab.finish()
    return lim


def _variant(tab: _Table) -> ModelVariant:
    scales = tab.get("joint_mass_scale", dict, {})
    for joint, x in scales.items():
        if isinstance(x, bool) or not isinstance(x, (int, float)):
            raise ConfigError(
                f"{tab.source}: {tab.key('joint_mass_scale')}.{joint} must be a number, got {x!r}"
            )
    v = _checked(
        tab.source,
        tab.path,
        lambda: ModelVariant(
            mass_scale=tab.get("mass_scale", float, 1.0),
            joint_mass_scale={str(k): float(x) for k, x in scales.items()},
            payload_mass=tab.get("payload_mass", float, 0.0),
            payload_radius=tab.get("payload_radius", float, 0.0),
        ),
    )
    tab.finish()
    return v


def _offsets(tab: _Table) -> dict[str, float]:
    out = {}
    for name in list(tab.data):
        out[name] = tab.get(name, float)
    tab.finish()
    return out


def scenario_from_dict(
    data: Mapping, base_dir: Path | None = None, source: str = "<dict>"
) -> Scenario:
    """Validate a parsed scenario table (see ``paper.toml`` for the keys).

    Raises:
        ConfigError: unknown or missing key (with its path), or an invalid value.
    """
    top = _Table(data, "", source)
    name = top.get("name", str, Path(source).stem)
    description = top.get("description", str, "")

    rob = top.sub("robot")
    urdf = resolve_packaged(rob.get("urdf", str, "package://smc_mm/urdf/mm2link.urdf"), base_dir)
    base = rob.get("base", str, "planar")
    ee_frame = rob.get("ee_frame", str, "ee")
    rob.finish()

    bp = top.sub("base_path")
    base_path = None
    if base != "fixed":
        kind = bp.get("kind", str, "line")
        if kind != "line":
            raise ConfigError(f"{source}: base_path.kind {kind!r} unknown; valid: line")
        base_path = _checked(
            source,
            "base_path",
            lambda: StraightLinePath(
                start=bp.floats("start", 2, (0.0, 0.0)),
                heading=bp.get("heading", float, 0.0),
                speed=bp.get("speed", float, 0.1),
                ramp_time=bp.get("ramp_time", float, 0.0),
            ),
        )
    bp.finish()

    ep = top.sub("ee_path", required=True)
    kind = ep.get("kind", str, "circle")
    if kind != "circle":
        raise ConfigError(f"{source}: ee_path.kind {kind!r} unknown; valid: circle")
    ee_path = _checked(
        source,
        "ee_path",
        lambda: CirclePath(
            center=ep.floats("center", 3),
            radius=ep.get("radius", float),
            period=ep.get("period", float),
            plane=ep.get("plane", str, "xy"),
            phase=ep.get("phase", float, 0.0),
            direction=ep.get("direction", int, 1),
            moves_with_base=ep.get("moves_with_base", bool, base != "fixed"),
        ),
    )
    ep.finish()

    ikt = top.sub("ik")
    ik = ikt.get("method", str, "auto")
    if ik not in IK_METHODS:
        raise ConfigError(f"{source}: ik.method {ik!r} unknown; valid: {', '.join(IK_METHODS)}")
    elbow = ikt.get("elbow", str, "up")
    ikt.finish()

    ct = top.sub("controller")
    controller = _controller(ct, None)
    ct.finish()

    act = top.sub("actuators")
    actuators = {n: _limit(act.sub(n)) for n in list(act.data)}
    act.finish()

    ini = top.sub("initial")
    initial_offset = _offsets(ini.sub("offset"))
    initial_rate = _offsets(ini.sub("rate_offset"))
    ini.finish()

    st = top.sub("simulation")
    simulation = _checked(
        source,
        "simulation",
        lambda: SimulationConfig(
            duration=st.get("duration", float, 10.0),
            control_rate=st.get("control_rate", float, 1000.0),
            integrator=st.get("integrator", str, "semi_implicit_euler"),
            substeps=st.get("substeps", int, 1),
        ),
    )
    st.finish()

    plant = _variant(top.sub("plant"))
    nominal = _variant(top.sub("nominal"))

    mt = top.sub("metrics")
    transient = mt.get("transient", float, 1.0)
    if not transient >= 0:
        raise ConfigError(f"{source}: metrics.transient must be >= 0 s, got {transient!r}")
    # The metrics need two samples t_k >= transient (as in compute_metrics): check before any run.
    last_but_one = (simulation.n_steps - 1) * simulation.dt
    if last_but_one < transient - 1e-12:
        raise ConfigError(
            f"{source}: metrics.transient = {transient:g} s leaves fewer than 2 samples of the "
            f"{simulation.duration:g} s run; use a transient <= {last_but_one:g} s or a longer "
            "simulation.duration"
        )
    mt.finish()

    cases = []
    raw_cases = top.get("cases", list, [])
    for i, entry in enumerate(raw_cases):
        ctab = _Table(entry, f"cases[{i}]", source)
        label = ctab.get("label", str, "")
        spec = _controller(ctab, controller)
        ctab.finish()
        cases.append(CaseSpec(label or _default_label(spec), spec))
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
        cases=tuple(cases),
        source=source,
        raw=data,
    )


def _default_label(spec: ControllerSpec) -> str:
    g = spec.gains
    if isinstance(g, SmcGains):
        return f"lambda={_fmt(g.lam)}, k={_fmt(g.k)}"
    return f"kp={_fmt(g.kp)}, kd={_fmt(g.kd)}"


def _fmt(x) -> str:
    if isinstance(x, tuple):
        return "[" + ", ".join(f"{v:g}" for v in x) + "]"
    return f"{x:g}"


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario TOML file.

    Raises:
        ScenarioFileError: missing file or malformed TOML (names the file, line and column).
        ConfigError: unknown or missing key, invalid value.
    """
    path = Path(path)
    if not path.is_file():
        raise ScenarioFileError(f"scenario file not found: {path}")
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioFileError(f"{path}: malformed TOML: {exc}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioFileError(f"cannot read scenario file {path}: {exc}") from None
    return scenario_from_dict(data, base_dir=path.parent, source=str(path))
