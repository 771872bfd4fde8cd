r"""Scenario section ``[sweep]``: grids and random draws over controller and plant parameters.

A sweep runs the scenario once per *case*.  Each key of ``[sweep]`` other than the options
below names a parameter and says how it varies:

- a list ``k = [10, 50, 100]`` (numbers, or strings for ``switching`` and ``membership``);
- ``lambda = { linspace = [a, b, n] }``: ``n`` evenly spaced values from ``a`` to ``b``;
- ``lambda = { logspace = [a, b, n] }``: ``n`` values from ``a`` to ``b`` evenly spaced in
  :math:`\log_{10}` (the endpoints are the values themselves, not exponents);
- a random draw, one value per Monte Carlo sample: ``{ uniform = [a, b] }``,
  ``{ normal = [mu, sigma] }``, ``{ loguniform = [a, b] }`` (:math:`\exp U(\ln a, \ln b)`).

Options: ``samples`` (Monte Carlo draws per grid point, default 1), ``seed`` (of the draws),
``chunk`` (cases per result chunk, default :func:`default_chunk` of the run length: the
lanes of one lockstep batch), ``keep`` (cases whose full time series are
kept: ``"best"``, ``"worst"`` by end-effector RMS, or case ids; default best and worst).

The cases are the product grid x draws, in a fixed order: the grid axes in the order they
appear (the last varies fastest), then the sample index.  Case :math:`i` is grid point
:math:`g = \lfloor i / S \rfloor` and sample :math:`s = i \bmod S`, where :math:`S` is
``samples``; draw axis :math:`a` takes value :math:`x_{a}[s]` from the generator
``numpy.random.default_rng([seed, a])``, so case :math:`i`'s parameters depend only on the
spec and :math:`i` (every grid point sees the same draws: common random numbers).

Parameter names (dotted; TOML dotted keys such as ``plant.mass_scale = [...]`` work too):
every gain and option of the scenario's law by its scenario key (``lambda``, ``k``,
``boundary``, ``switching`` for ``smc``; ``kp``, ``kd`` for ``computed_torque``; ``L``,
``alpha``, ``margin`` for ``super_twisting``; ... see :data:`smc_mm.laws.LAWS`);
``plant.<p>`` and ``nominal.<p>`` for ``p`` in ``mass_scale``,
``payload_mass``, ``payload_radius``, ``joint_mass_scale.<joint>``; ``initial.offset.<coordinate>``
and ``initial.rate_offset.<coordinate>`` (added to the scenario's offsets);
``disturbance.<p>`` for ``p`` in ``constant``, ``amplitude``, ``frequency``, ``phase``,
``noise_std``, ``bandwidth``, ``seed``, and ``noise.<p>`` for ``q_std``, ``v_std``, ``seed``
(see :mod:`smc_mm.robustness`), the per-coordinate ones also by coordinate, as
``disturbance.constant.<coordinate>`` (replacing the scenario's value for that coordinate),
quoted or as TOML dotted keys.  A seed (``disturbance.seed``, ``noise.seed``) takes integers
>= 0 only: a list of integers or a grid whose values are all integers, never a random draw
(a seed is not rounded).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from ..memory import check_fits
from .controller import LAWS, gain_fields, option_fields
from .table import Table

__all__ = [
    "DISTRIBUTIONS",
    "GRIDS",
    "LAW_PARAMETERS",
    "PARAMETERS",
    "STRING_PARAMETERS",
    "Draw",
    "GridAxis",
    "SweepSpec",
    "default_chunk",
    "read_sweep",
]

#: Most lanes of a default chunk: past ~100 lanes a lockstep step's fixed costs (a few
#: Python and Pinocchio calls) are spread thin and more lanes buy little speed.
MAX_CHUNK = 128
#: Fewest lanes of a default chunk (a long run still batches).
MIN_CHUNK = 8
#: Chunks a default chunk size leaves at least (cases allowing): parallel workers get several
#: chunks each, so one that starts late or draws slow cases does not hold the others up.
MIN_CHUNKS = 16
#: Bytes a default chunk's histories may hold, per worker process [B].
CHUNK_BYTES = 128 * 2**20
#: Floats one lane's histories hold per sample: q (nq), v, tau, s (nv each) and the law's
#: state, 21-24 on the paper robot (nq = 6, nv = 5); a larger robot holds proportionally more.
LANE_FLOATS = 24


def default_chunk(n_samples: int, n_cases: int | None = None) -> int:
    r"""Cases per chunk when ``[sweep]`` gives no ``chunk``: lanes per batch within a memory budget.

    :math:`B = \min(128, \max(8, \lfloor 128\,\mathrm{MiB} / (8 \cdot 24\, n) \rfloor))` for
    runs of :math:`n` samples: 69 lanes (116 MB of histories) for the paper's 10 s at 1 kHz,
    128 for runs up to 5.4 s, 8 from 87 s on.  Past about 64 lanes a lane costs about the
    same, so the budget keeps two workers and the sweep's own process under 1 GB resident
    for the paper's 10 s map.  A sweep of ``n_cases`` cases is cut into at least
    :data:`MIN_CHUNKS` chunks where that leaves :data:`MIN_CHUNK` lanes each (512 cases: 32).
    """
    lanes = CHUNK_BYTES // (8 * LANE_FLOATS * max(1, int(n_samples)))
    if n_cases:
        lanes = min(lanes, -(-int(n_cases) // MIN_CHUNKS))
    return int(max(MIN_CHUNK, min(MAX_CHUNK, lanes)))


def _law_keys(strings: bool = False) -> set[str]:
    keys: set[str] = set()
    for law in LAWS:
        keys |= set(option_fields(law)) if strings else {*gain_fields(law), *option_fields(law)}
    return keys


GRIDS = ("linspace", "logspace")
DISTRIBUTIONS = ("loguniform", "normal", "uniform")
OPTIONS = ("chunk", "keep", "samples", "seed")

#: Estimated bytes per grid value (numpy array plus a tuple of Python floats), per case (its
#: parameters dict, results-table row and chunk record) and per swept parameter of a case.
BYTES_PER_VALUE, BYTES_PER_CASE, BYTES_PER_PARAMETER = 48, 512, 128

#: The controller's parameters: every gain and string option of every law of
#: :data:`smc_mm.laws.LAWS` (a sweep checks that the scenario's law has them).
LAW_PARAMETERS = tuple(sorted(_law_keys()))
#: The string-valued ones (``switching``, ``membership``).
STRING_PARAMETERS = tuple(sorted(_law_keys(strings=True)))
#: Fixed parameter names; the patterns below add per-joint and per-coordinate ones.
PARAMETERS = tuple(
    sorted(
        (
            *LAW_PARAMETERS,
            "disturbance.amplitude",
            "disturbance.bandwidth",
            "disturbance.constant",
            "disturbance.frequency",
            "disturbance.noise_std",
            "disturbance.phase",
            "disturbance.seed",
            "nominal.mass_scale",
            "nominal.payload_mass",
            "nominal.payload_radius",
            "plant.mass_scale",
            "plant.payload_mass",
            "noise.q_std",
            "noise.seed",
            "noise.v_std",
            "plant.payload_radius",
        )
    )
)
PATTERNS = (
    "plant.joint_mass_scale.<joint>",
    "nominal.joint_mass_scale.<joint>",
    "initial.offset.<coordinate>",
    "initial.rate_offset.<coordinate>",
    "disturbance.{constant,amplitude,noise_std}.<coordinate>",
    "noise.{q_std,v_std}.<coordinate>",
)
_PATTERN_RE = re.compile(
    r"^((plant|nominal)\.joint_mass_scale|initial\.(offset|rate_offset)"
    r"|disturbance\.(constant|amplitude|noise_std)|noise\.(q_std|v_std))\.[^.]+$"
)


def valid_names() -> str:
    """The parameter names a sweep accepts, for error messages."""
    return ", ".join((*PARAMETERS, *PATTERNS))


def is_parameter(name: str) -> bool:
    """True when ``name`` is a parameter a sweep may vary."""
    return name in PARAMETERS or bool(_PATTERN_RE.match(name))


@dataclass(frozen=True)
class GridAxis:
    """One grid axis: a parameter and its values (``kind``: list, linspace or logspace)."""

    name: str
    values: tuple
    kind: str = "list"


@dataclass(frozen=True)
class Draw:
    """One random axis: ``dist`` in :data:`DISTRIBUTIONS` with its two parameters."""

    name: str
    dist: str
    a: float
    b: float

    def sample(self, seed: int, axis: int, n: int) -> np.ndarray:
        """The ``n`` draws of this axis (generator ``default_rng([seed, axis])``)."""
        rng = np.random.default_rng([seed, axis])
        if self.dist == "uniform":
            return rng.uniform(self.a, self.b, n)
        if self.dist == "normal":
            return rng.normal(self.a, self.b, n)
        return np.exp(rng.uniform(math.log(self.a), math.log(self.b), n))


@dataclass(frozen=True)
class SweepSpec:
    """A validated ``[sweep]`` section (see the module docs).

    Attributes:
        grid: Grid axes, in file order (the last varies fastest).
        draws: Random axes; each gives ``samples`` values.
        samples: Monte Carlo samples per grid point (1 when there are no draws).
        seed: Seed of the draws, or ``None`` when the file gives none.
        chunk: Cases per result chunk (chunk c holds cases [c B, (c + 1) B)).
        keep: Cases whose time series are kept: ``"best"``, ``"worst"`` or case ids.
    """

    grid: tuple[GridAxis, ...] = ()
    draws: tuple[Draw, ...] = ()
    samples: int = 1
    seed: int | None = None
    chunk: int = MAX_CHUNK
    keep: tuple[str, ...] = ("best", "worst")

    @property
    def grid_shape(self) -> tuple[int, ...]:
        """Number of values of each grid axis."""
        return tuple(len(a.values) for a in self.grid)

    @property
    def n_grid(self) -> int:
        """Number of grid points (1 without grid axes)."""
        return math.prod(self.grid_shape)

    @property
    def n_cases(self) -> int:
        """Number of cases: grid points times samples."""
        return self.n_grid * self.samples

    @property
    def names(self) -> tuple[str, ...]:
        """Swept parameter names: grid axes, then draws."""
        return tuple(a.name for a in self.grid) + tuple(d.name for d in self.draws)


def _per_coordinate(name: str) -> bool:
    """True when ``name`` takes a coordinate or joint after it (``disturbance.constant``)."""
    return bool(_PATTERN_RE.match(name + ".x"))


def _flatten(data: dict, prefix: str = "") -> dict:
    """``{"plant": {"mass_scale": x}}`` -> ``{"plant.mass_scale": x}`` (spec tables stay).

    A table under a per-coordinate name (TOML's ``disturbance.constant.joint_1 = [...]``) is
    flattened to ``disturbance.constant.joint_1`` unless it names a grid or a distribution.
    """
    out = {}
    for key, value in data.items():
        name = f"{prefix}{key}"
        kinds = {*GRIDS, *DISTRIBUTIONS}
        is_spec = isinstance(value, dict) and (
            bool(set(value) & kinds) or (is_parameter(name) and not _per_coordinate(name))
        )
        if isinstance(value, dict) and not is_spec:
            out.update(_flatten(value, name + "."))
        else:
            out[name] = value
    return out


def _number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _is_seed(name: str) -> bool:
    return name.rsplit(".", 1)[-1] == "seed"


def _seed_axis(where: str, axis: GridAxis | Draw) -> GridAxis:
    """A seed axis with integer values >= 0 (a seed is not rounded, nor drawn at random)."""
    if isinstance(axis, Draw):
        raise ConfigError(
            f"{where}: sweep.{axis.name} is a seed and cannot be a {axis.dist} draw; "
            f"give a list of integers >= 0, e.g. [0, 1, 2]"
        )
    for x in axis.values:
        integral = isinstance(x, int) or (axis.kind != "list" and float(x).is_integer())
        if isinstance(x, bool) or not integral or x < 0:
            raise ConfigError(
                f"{where}: sweep.{axis.name} values must be integers >= 0 (seeds), got {x!r}"
            )
    return GridAxis(axis.name, tuple(int(x) for x in axis.values), axis.kind)


def _read_axis(where: str, name: str, value) -> GridAxis | Draw:
    axis = _read_values(where, name, value)
    return _seed_axis(where, axis) if _is_seed(name) else axis


def _read_values(where: str, name: str, value) -> GridAxis | Draw:
    if isinstance(value, list):
        if not value:
            raise ConfigError(f"{where}: sweep.{name} is an empty grid; give at least one value")
        strings = name in STRING_PARAMETERS
        ok = all(isinstance(x, str) for x in value) if strings else all(map(_number, value))
        if not ok:
            want = "strings" if strings else "finite numbers"
            raise ConfigError(f"{where}: sweep.{name} must be a list of {want}, got {value!r}")
        if _is_seed(name):
            return GridAxis(name, tuple(value))  # checked as integers by _seed_axis
        return GridAxis(name, tuple(value if strings else map(float, value)))
    if not isinstance(value, dict) or len(value) != 1:
        raise ConfigError(
            f"{where}: sweep.{name} must be a list, {{ linspace = [a, b, n] }}, "
            f"{{ logspace = [a, b, n] }} or one of {{ {' | '.join(DISTRIBUTIONS)} = [a, b] }}; "
            f"got {value!r}"
        )
    ((kind, args),) = value.items()
    if kind in GRIDS:
        if not (isinstance(args, list) and len(args) == 3 and all(map(_number, args))):
            raise ConfigError(f"{where}: sweep.{name}.{kind} must be [a, b, n], got {args!r}")
        a, b, n = args
        if isinstance(n, float) and not n.is_integer() or n < 0:
            raise ConfigError(f"{where}: sweep.{name}.{kind} n must be an integer >= 1, got {n!r}")
        if int(n) == 0:
            raise ConfigError(f"{where}: sweep.{name} is an empty grid ({kind} with n = 0)")
        check_fits(
            f"{where}: sweep.{name}.{kind} n = {int(n)}",
            BYTES_PER_VALUE * int(n),
            "use fewer values",
        )
        if kind == "logspace":
            if not (a > 0 and b > 0):
                raise ConfigError(
                    f"{where}: sweep.{name}.logspace needs a, b > 0 (values, not exponents), "
                    f"got {args!r}"
                )
            values = np.logspace(math.log10(a), math.log10(b), int(n))
            values[0], values[-1] = a, b  # the endpoints exactly, not 10**log10(a)
        else:
            values = np.linspace(a, b, int(n))
        return GridAxis(name, tuple(float(x) for x in values), kind)
    if kind in DISTRIBUTIONS:
        if not (isinstance(args, list) and len(args) == 2 and all(map(_number, args))):
            raise ConfigError(f"{where}: sweep.{name}.{kind} must be [a, b], got {args!r}")
        a, b = map(float, args)
        if kind == "uniform" and not a < b:
            raise ConfigError(f"{where}: sweep.{name}.uniform needs a < b, got {args!r}")
        if kind == "loguniform" and not 0 < a < b:
            raise ConfigError(f"{where}: sweep.{name}.loguniform needs 0 < a < b, got {args!r}")
        if kind == "normal" and not b >= 0:
            raise ConfigError(f"{where}: sweep.{name}.normal needs sigma >= 0, got {args!r}")
        return Draw(name, kind, a, b)
    raise ConfigError(
        f"{where}: sweep.{name} has unknown kind {kind!r}; valid: list, "
        f"{', '.join(GRIDS)}, {', '.join(DISTRIBUTIONS)}"
    )


def read_sweep(
    tab: Table, extra_names: tuple[str, ...] = (), n_samples: int | None = None
) -> SweepSpec | None:
    """The ``[sweep]`` section (``None`` when the scenario has none).

    Args:
        tab: The section.
        extra_names: Further dotted parameter prefixes accepted (e.g. ``"disturbance."``).
        n_samples: Samples per run (sets the default ``chunk``, :func:`default_chunk`).

    Raises:
        ConfigError: an unknown parameter (the message lists the valid ones), an empty grid,
            a malformed range or draw, or a bad option.
    """
    if not tab.data:
        tab.finish()
        return None
    where = tab.source
    samples = tab.get("samples", int, 1)
    seed = tab.get("seed", int, None)
    chunk = tab.get("chunk", int, None)
    keep = tab.get("keep", list, ["best", "worst"])
    if samples < 1:
        raise ConfigError(f"{where}: sweep.samples must be an integer >= 1, got {samples!r}")
    if chunk is not None and chunk < 1:
        raise ConfigError(f"{where}: sweep.chunk must be an integer >= 1, got {chunk!r}")
    if seed is not None and seed < 0:
        raise ConfigError(f"{where}: sweep.seed must be an integer >= 0, got {seed!r}")
    if not all(isinstance(x, (str, int)) and not isinstance(x, bool) for x in keep):
        raise ConfigError(
            f"{where}: sweep.keep must list 'best', 'worst' or case ids, got {keep!r}"
        )
    params = _flatten({k: v for k, v in tab.data.items() if k not in OPTIONS})
    tab.seen.update(tab.data)
    grid, draws = [], []
    for name, value in params.items():
        if not (is_parameter(name) or name.startswith(extra_names or ("\0",))):
            raise ConfigError(
                f"{where}: sweep.{name} is not a parameter a sweep can vary; valid: "
                f"{valid_names()}"
                + (f", {', '.join(p + '*' for p in extra_names)}" if extra_names else "")
            )
        axis = _read_axis(where, name, value)
        (grid if isinstance(axis, GridAxis) else draws).append(axis)
    if not grid and not draws:
        raise ConfigError(f"{where}: [sweep] names no parameter; valid: {valid_names()}")
    if samples > 1 and not draws:
        raise ConfigError(
            f"{where}: sweep.samples = {samples} but no parameter is a random draw "
            f"({', '.join(DISTRIBUTIONS)})"
        )
    tab.finish()
    n_cases = math.prod(len(a.values) for a in grid) * samples
    if chunk is None:
        chunk = default_chunk(n_samples, n_cases) if n_samples else MAX_CHUNK
    n_params = len(grid) + len(draws)
    check_fits(
        f"{where}: [sweep] of {n_cases} cases ({' x '.join(a.name for a in grid) or 'no grid'}"
        f"{f', samples = {samples}' if draws else ''})",
        n_cases * (BYTES_PER_CASE + BYTES_PER_PARAMETER * n_params),
        "use fewer values or samples",
    )
    return SweepSpec(
        grid=tuple(grid),
        draws=tuple(draws),
        samples=samples,
        seed=seed,
        chunk=chunk,
        keep=tuple(str(x) for x in keep),
    )
