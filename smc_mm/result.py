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

from .atomic import atomic_path
from .errors import ResultFileError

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
        s: Sliding variables, (N, nv) (NaN for controllers that have none).
        ee_pos: End-effector world position [m], (N, 3).
        ee_ref: End-effector reference position [m], (N, 3).
        base_pose: Base world pose (x [m], y [m], yaw [rad]), (N, 3) (zeros for a fixed base).
        base_ref: Base reference pose, (N, 3).
        coordinate_names: Names of the nv tracked coordinates.
        arm_index: v indices of the arm joints.
        metadata: JSON-serialisable description: ``robot`` (rebuilds the model), ``controller``,
            ``actuators``, ``simulation``, ``scenario``, library versions.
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
        """Write the result to one ``.npz`` file, atomically.  Returns the path."""
        path = Path(path)
        arrays = {name: np.asarray(getattr(self, name)) for name in _ARRAYS}
        arrays["arm_index"] = np.asarray(self.arm_index, dtype=np.int64)
        header = {
            "format": "smc_mm.SimulationResult",
            "format_version": FORMAT_VERSION,
            "coordinate_names": list(self.coordinate_names),
            "metadata": self.metadata,
        }
        arrays["header"] = np.frombuffer(json.dumps(header).encode("utf-8"), dtype=np.uint8)
        with atomic_path(path) as tmp:
            with open(tmp, "wb") as fh:
                np.savez_compressed(fh, **arrays)
        return path

    @classmethod
    def load(cls, path: str | Path) -> SimulationResult:
        """Read a result written by :meth:`save`.

        Raises:
            ResultFileError: missing file, not an smc_mm result, or a damaged file.
        """
        path = Path(path)
        if not path.is_file():
            raise ResultFileError(f"result file not found: {path}")
        if not zipfile.is_zipfile(path):
            raise ResultFileError(f"{path} is not an smc_mm result file (not an .npz archive)")
        try:
            with np.load(path, allow_pickle=False) as npz:
                header = json.loads(bytes(npz["header"]).decode("utf-8"))
                if (
                    not isinstance(header, dict)
                    or header.get("format") != "smc_mm.SimulationResult"
                ):
                    raise ResultFileError(f"{path} is not an smc_mm result file")
                if header.get("format_version") != FORMAT_VERSION:
                    raise ResultFileError(
                        f"{path} has result format version {header.get('format_version')!r}; "
                        f"this smc_mm reads version {FORMAT_VERSION}"
                    )
                arrays = {name: npz[name] for name in _ARRAYS}
                arm_index = npz["arm_index"].astype(np.intp)
        except ResultFileError:
            raise
        except (OSError, ValueError, KeyError, zipfile.BadZipFile, EOFError) as exc:
            raise ResultFileError(f"cannot read result file {path}: {exc}") from None
        try:
            return cls(
                **arrays,
                coordinate_names=tuple(header["coordinate_names"]),
                arm_index=arm_index,
                metadata=dict(header["metadata"]),
            )
        except (KeyError, TypeError, ValueError) as exc:
            raise ResultFileError(f"{path} has a damaged result header: {exc}") from None

    def __repr__(self) -> str:
        n = len(self.t)
        span = f"{self.t[0]:.3f}..{self.t[-1]:.3f} s" if n else "empty"
        return f"SimulationResult(N={n}, t={span}, coordinates={list(self.coordinate_names)})"
