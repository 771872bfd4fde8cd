"""The result of one closed-loop simulation, and its one-file storage.

A :class:`SimulationResult` holds every sampled signal of a run at the control instants
``t[k] = k * Tc`` (k = 0 .. N-1), plus plain-data metadata that rebuilds the robot and
describes the controller, actuators and scenario.  It saves to one ``.npz`` file (arrays plus
a JSON metadata string) written atomically, and loads back with :meth:`SimulationResult.load`.
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import strict_json
from ._validate import check_path
from .atomic import atomic_path
from .errors import ConfigError, ResultFileError
from .result_checks import check_against_robot, check_angular, check_arrays, check_header

__all__ = ["FORMAT_VERSION", "SimulationResult"]

FORMAT_VERSION = 1

_ARRAYS = (
    "t",
    "q",
    "v",
    "z",
    "zd",
    "z_ref",
    "zd_ref",
    "zdd_ref",
    "tau_cmd",
    "tau_applied",
    "tau_limit",
    "s",
    "ee_pos",
    "ee_ref",
    "base_pose",
    "base_ref",
)


@dataclass
class SimulationResult:
    """Sampled signals of one run (all arrays have N rows, one per control instant).

    Attributes:
        t: Control instants [s], shape (N,).
        q: Configurations, (N, nq) (Pinocchio convention; planar base: x, y, cos, sin).
        v: Pinocchio velocities, (N, nv) (planar base: LOCAL-frame vx, vy, wz).
        z: Tracked coordinates [m or rad], (N, nv) (planar base: WORLD x, y, yaw).
        zd: Their rates, (N, nv).
        z_ref, zd_ref, zdd_ref: The joint-space reference and its derivatives, (N, nv).
        tau_cmd: Commanded generalized forces [N or N m], (N, nv), held over [t_k, t_k+1).
        tau_applied: Forces the actuators delivered at t_k after their limits, (N, nv).
        tau_limit: Actuator envelope at t_k, (N, nv) (``inf`` where unlimited).
        s: Sliding variables as the law computed them at each step (from the measured state;
            a diff drive's wheel-rate surfaces too), (N, nv) (NaN where the law has none).
        ee_pos: End-effector world position [m], (N, 3).
        ee_ref: End-effector reference position [m], (N, 3).
        base_pose: Base world pose (x [m], y [m], yaw [rad]), (N, 3) (zeros for a fixed base).
        base_ref: Base reference pose, (N, 3).
        coordinate_names: Names of the nv tracked coordinates.
        arm_index: v indices of the actuated joints (the arm; with a diff-drive base also its
            wheels).
        metadata: JSON-serialisable description: ``robot`` (rebuilds the model), ``controller``,
            ``actuators``, ``simulation``, ``scenario``, library versions.
        controller_state: The control law's state histories by name (integrals, adaptive
            gains, ...; :attr:`smc_mm.laws.Law.state_names`), each (N, nv) per coordinate;
            empty for a law without state.
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    z: np.ndarray
    zd: np.ndarray
    z_ref: np.ndarray
    zd_ref: np.ndarray
    zdd_ref: np.ndarray
    tau_cmd: np.ndarray
    tau_applied: np.ndarray
    tau_limit: np.ndarray
    s: np.ndarray
    ee_pos: np.ndarray
    ee_ref: np.ndarray
    base_pose: np.ndarray
    base_ref: np.ndarray
    coordinate_names: tuple[str, ...]
    arm_index: np.ndarray
    metadata: dict[str, Any] = field(default_factory=dict)
    controller_state: dict[str, np.ndarray] = field(default_factory=dict)

    # -- convenience -------------------------------------------------------------------
    @property
    def dt(self) -> float:
        """Control period Tc [s]."""
        return float(self.t[1] - self.t[0]) if len(self.t) > 1 else float("nan")

    @property
    def error(self) -> np.ndarray:
        """Tracking error z - z_ref (angles wrapped), (N, nv)."""
        from .robot.coordinates import wrap_angle

        e = self.z - self.z_ref
        ang = np.asarray(self.metadata.get("angular", []), dtype=bool)
        if ang.size == e.shape[1] and ang.any():
            e[:, ang] = wrap_angle(e[:, ang])
        return e

    @property
    def ee_error(self) -> np.ndarray:
        """End-effector position error norm [m], (N,)."""
        return np.linalg.norm(self.ee_pos - self.ee_ref, axis=1)

    def rebuild_robot(self):
        """Rebuild the simulated (true-plant) :class:`smc_mm.robot.RobotModel` from metadata.

        Raises:
            ResultFileError: the metadata holds no robot, or the robot cannot be rebuilt.
        """
        from .errors import SmcMmError
        from .robot import RobotModel

        desc = self.metadata.get("robot")
        if not desc:
            raise ResultFileError("result holds no robot description; cannot rebuild the robot")
        try:
            return RobotModel.from_description(desc)
        except SmcMmError as exc:
            raise ResultFileError(f"cannot rebuild the result's robot: {exc}") from None

    # -- storage -----------------------------------------------------------------------
    def save(self, path: str | Path) -> Path:
        """Write the result to one ``.npz`` file, atomically.  Returns the path.

        Raises:
            ArgumentTypeError: ``path`` is not a str or a path.
            ConfigError: the metadata is not plain JSON data.
            ResultFileError: the arrays do not form a valid result (names the array), or the
                file cannot be written (names ``path``, never the temporary file).
        """
        path = check_path("result path", path)
        arrays = {name: np.asarray(getattr(self, name)) for name in _ARRAYS}
        check_arrays(arrays, np.asarray(self.arm_index), len(self.coordinate_names), path)
        arrays["arm_index"] = np.asarray(self.arm_index, dtype=np.int64)
        state = {str(k): np.asarray(x, dtype=float) for k, x in self.controller_state.items()}
        _check_state(state, len(self.t), len(self.coordinate_names), path)
        arrays.update({_STATE_PREFIX + k: x for k, x in state.items()})
        header = {
            "format": "smc_mm.SimulationResult",
            "format_version": FORMAT_VERSION,
            "coordinate_names": list(self.coordinate_names),
            "metadata": self.metadata,
            "controller_state": list(state),
        }
        try:
            text = strict_json.dumps(header)
        except (TypeError, ValueError) as exc:
            raise ConfigError(f"result metadata is not plain JSON data: {exc}") from None
        arrays["header"] = np.frombuffer(text.encode("utf-8"), dtype=np.uint8)
        if path.is_dir():
            raise ResultFileError(f"cannot write result file {path}: it is a directory")
        try:
            with atomic_path(path) as tmp:
                with open(tmp, "wb") as fh:
                    np.savez_compressed(fh, **arrays)
        except OSError as exc:
            reason = exc.strerror or str(exc)
            raise ResultFileError(f"cannot write result file {path}: {reason}") from None
        return path

    @classmethod
    def load(cls, path: str | Path) -> SimulationResult:
        """Read a result written by :meth:`save`, validating every field (see result_checks).

        When the result's URDF is found on this machine the robot is rebuilt and the arrays
        are checked against it (nq, nv, coordinate names, unit (cos, sin) pairs).

        Raises:
            ArgumentTypeError: ``path`` is not a str or a path.
            ResultFileError: missing file, a directory, not an smc_mm result, or a damaged
                file (the message names the field).
        """
        path = check_path("result path", path)
        if path.is_dir():
            raise ResultFileError(f"result {path} is a directory; give a result file (.npz)")
        if not path.is_file():
            raise ResultFileError(f"result file not found: {path}")
        if not zipfile.is_zipfile(path):
            raise ResultFileError(f"{path} is not an smc_mm result file (not an .npz archive)")
        try:
            with np.load(path, allow_pickle=False) as npz:
                if "header" not in npz.files:
                    raise ResultFileError(f"{path} is not an smc_mm result file (no header)")
                raw = npz["header"]
                if raw.dtype != np.uint8 or raw.ndim != 1:
                    raise ResultFileError(f"{path}: header must be UTF-8 bytes, got {raw.dtype}")
                header = json.loads(bytes(raw).decode("utf-8"))
                if not isinstance(header, dict):
                    raise ResultFileError(f"{path} is not an smc_mm result file (bad header)")
                if header.get("format") != "smc_mm.SimulationResult":
                    raise ResultFileError(
                        f"{path} is not an smc_mm result file (header field format is "
                        f"{header.get('format')!r}, not 'smc_mm.SimulationResult')"
                    )
                if header.get("format_version") != FORMAT_VERSION:
                    raise ResultFileError(
                        f"{path} has result format version {header.get('format_version')!r} "
                        f"(header field format_version); this smc_mm reads version "
                        f"{FORMAT_VERSION}"
                    )
                names, metadata = check_header(header, path)
                missing = [n for n in (*_ARRAYS, "arm_index") if n not in npz.files]
                if missing:
                    raise ResultFileError(f"{path}: result file lacks the array {missing[0]!r}")
                arrays = {name: npz[name] for name in _ARRAYS}
                arm_raw = npz["arm_index"]
                state_names = header.get("controller_state", [])
                if not isinstance(state_names, list) or not all(
                    isinstance(x, str) and _STATE_PREFIX + x in npz.files for x in state_names
                ):
                    raise ResultFileError(
                        f"{path}: header field controller_state must list the file's "
                        f"controller-state arrays, got {state_names!r}"
                    )
                state = {x: npz[_STATE_PREFIX + x] for x in state_names}
        except ResultFileError:
            raise
        except (OSError, ValueError, KeyError, zipfile.BadZipFile, EOFError) as exc:
            raise ResultFileError(f"cannot read result file {path}: {exc}") from None
        except RecursionError:
            raise ResultFileError(f"{path}: header nests too deeply to read") from None
        arrays, arm_index = check_arrays(arrays, arm_raw, len(names), path)
        check_angular(metadata, len(names), path)
        _check_state(state, len(arrays["t"]), len(names), path)
        result = cls(
            **arrays,
            coordinate_names=names,
            arm_index=arm_index,
            metadata=metadata,
            controller_state={k: x.astype(float) for k, x in state.items()},
        )
        robot = _robot_if_available(result, path)
        if robot is not None:
            check_against_robot(result, robot, path)
        return result

    # -- notebooks ---------------------------------------------------------------------
    def to_dataframe(self):
        """The time series as a pandas DataFrame (:func:`~smc_mm.result_frames.result_dataframe`).

        One row per control instant; columns ``t``, ``z.<coordinate>``, ``z_ref.<coordinate>``,
        ``e.<coordinate>``, ``tau_applied.<coordinate>``, ..., ``ee.x`` .. ``ee.z``,
        ``ee_ref.*``, ``ee_error``, ``base.*``, ``base_ref.*``.
        """
        from .result_frames import result_dataframe

        return result_dataframe(self)

    def plot(self, kind: str = "errors", **kwargs):
        """Draw one figure of the run and return it (never shown; see :mod:`smc_mm.plotting`).

        Args:
            kind: ``"errors"`` (end-effector and joint errors, sliding variables),
                ``"paths"``, ``"torques"`` or ``"angles"``.
            **kwargs: Passed to the plotting function (``title``, ``fig`` / ``ax``, ...).

        Returns:
            The matplotlib figure.

        Raises:
            ConfigError: ``kind`` is not one of the four.
        """
        from .plotting import case

        makers = {
            "errors": case.plot_errors,
            "paths": case.plot_paths,
            "torques": case.plot_torques,
            "angles": case.plot_angles,
        }
        if kind not in makers:
            raise ConfigError(f"plot kind {kind!r} is not one of {sorted(makers)}")
        return makers[kind](self, **kwargs)

    def show(self, path: str | Path | None = None, fps: float = 30.0, height: int = 480):
        """Show the 3D replay in the current Jupyter cell, or write it as an HTML file.

        Inside a notebook kernel (and without ``path``) the standalone meshcat replay is
        displayed in an ``<iframe>`` and None is returned; otherwise the page is written to
        ``path`` (default: a fresh temporary file) and its path returned.  No server is
        started (see :mod:`smc_mm.viewer.notebook`).

        Raises:
            ResultFileError: the robot cannot be rebuilt.
            ViewerError: meshcat is missing, or a URDF visual cannot be drawn.
        """
        from .viewer.notebook import show_replay

        return show_replay(self, path=path, fps=fps, height=height)

    def _repr_html_(self) -> str:
        """The notebook summary: robot, law and gains, ee RMS error, limits hit."""
        from .result_frames import summary_html

        return summary_html(self)

    def __repr__(self) -> str:
        n = len(self.t)
        span = f"{self.t[0]:.3f}..{self.t[-1]:.3f} s" if n else "empty"
        return f"SimulationResult(N={n}, t={span}, coordinates={list(self.coordinate_names)})"


_STATE_PREFIX = "controller_state/"


def _check_state(state: dict, n: int, nv: int, path) -> None:
    """ResultFileError unless every controller-state history is a float (n, nv) array."""
    for name, x in state.items():
        if x.dtype.kind not in "fiu" or x.shape != (n, nv):
            raise ResultFileError(
                f"{path}: controller_state {name!r} must be an ({n}, {nv}) float array, got "
                f"{x.dtype} of shape {x.shape}"
            )


def _robot_if_available(result: SimulationResult, path: Path):
    """The result's robot, or None when it holds none or its URDF is not on this machine.

    Raises:
        ResultFileError: the description names a URDF that exists but does not rebuild.
    """
    from .resources import resolve_packaged

    desc = result.metadata.get("robot")
    if not desc or not resolve_packaged(desc["urdf"]).is_file():
        return None
    try:
        return result.rebuild_robot()
    except ResultFileError as exc:
        raise ResultFileError(f"{path}: header field metadata.robot: {exc}") from None
