r"""The replay scene of one result: robot, paths, saturation marker and camera.

Paths below the viewer's root (``/meshcat``):

- ``smc_mm/robot/<link>``: the robot's links (see :mod:`smc_mm.viewer.geometry`);
- ``smc_mm/paths/ee_ref``, ``ee``, ``base``: the end-effector reference path, the actual
  end-effector path and the actual base path, as polylines;
- ``smc_mm/saturation``: a translucent red sphere around the end effector, shown at the frames
  where some actuator saturates, :math:`\exists i: |\tau_{cmd,i}| > \tau_{limit,i}`.
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError, ResultFileError
from .backend import require_meshcat
from .geometry import RobotVisuals

__all__ = ["COLORS", "ReplayScene", "frame_indices", "saturation_mask"]

COLORS = {"ee_ref": 0x2CA02C, "ee": 0xD62728, "base": 0x7B3FB0, "saturation": 0xFF2020}
"""Line and marker colours (0xRRGGBB): green reference, red actual, purple base path."""

MAX_LINE_POINTS = 2000
SATURATION_RADIUS = 0.07  # [m]


def saturation_mask(result, rtol: float = 1e-9) -> np.ndarray:
    """Frames where some commanded force exceeds its actuator envelope.

    Returns:
        Boolean array (N,): ``any_i |tau_cmd[k, i]| > tau_limit[k, i] (1 + rtol)`` (coordinates
        with an infinite or NaN limit never count).
    """
    tau = np.abs(np.asarray(result.tau_cmd, dtype=float))
    limit = np.asarray(result.tau_limit, dtype=float)
    if tau.shape != limit.shape or tau.ndim != 2:
        return np.zeros(len(result.t), dtype=bool)
    with np.errstate(invalid="ignore"):
        over = np.isfinite(limit) & (tau > limit * (1.0 + rtol))
    return over.any(axis=1)


def frame_indices(t: np.ndarray, fps: float) -> np.ndarray:
    """Sample indices to show at ``fps`` frames per second of simulated time.

    Frame j shows the last sample at or before ``t[0] + j / fps`` (j = 0 .. floor(T fps), with
    T = t[-1] - t[0]); the last sample is always included, so the replay ends on the final state.

    Raises:
        ConfigError: fps is not a positive finite number.
    """
    if not np.isfinite(fps) or fps <= 0:
        raise ConfigError(f"fps must be a positive number of frames per second, got {fps!r}")
    t = np.asarray(t, dtype=float)
    if t.size == 0:
        return np.zeros(0, dtype=np.intp)
    span = t[-1] - t[0]
    grid = t[0] + np.arange(int(np.floor(span * fps + 1e-9)) + 1) / fps
    idx = np.searchsorted(t, grid + 1e-9 * max(1.0, abs(t[-1])), side="right") - 1
    idx = np.unique(np.clip(idx, 0, t.size - 1))
    if idx[-1] != t.size - 1:
        idx = np.append(idx, t.size - 1)
    return idx.astype(np.intp)


def _check_result(result, robot) -> None:
    n = len(result.t)
    if n == 0:
        raise ResultFileError("result holds no samples; nothing to replay")
    q = np.asarray(result.q)
    if q.ndim != 2 or q.shape != (n, robot.nq):
        raise ResultFileError(
            f"result q has shape {q.shape}; the rebuilt robot needs ({n}, {robot.nq})"
        )


def _polyline(points: np.ndarray, color: int):
    mg = require_meshcat().geometry
    pts = np.asarray(points, dtype=float)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    if len(pts) > MAX_LINE_POINTS:
        pts = pts[np.linspace(0, len(pts) - 1, MAX_LINE_POINTS).round().astype(int)]
    geometry = mg.PointsGeometry(pts.T.astype(np.float32))
    return mg.Line(geometry, mg.LineBasicMaterial(color=color, linewidth=2.0))


class ReplayScene:
    """Everything drawn for one result; poses it at any sample index.

    Args:
        viewer: A ``meshcat.Visualizer``.
        result: The :class:`smc_mm.result.SimulationResult` to show.
        robot: Its :class:`smc_mm.robot.RobotModel` (default: ``result.rebuild_robot()``).
        prefix: Root path of everything drawn.

    Attributes:
        visuals: The drawn robot (:class:`~smc_mm.viewer.geometry.RobotVisuals`).
        saturated: :func:`saturation_mask` of the result, (N,).
        offset: Horizontal shift [m] applied to the drawing, grid and axes to centre the view.

    Raises:
        ResultFileError: the robot cannot be rebuilt, or q does not fit it.
        ViewerError: a visual of the URDF cannot be drawn.
    """

    def __init__(self, viewer, result, robot=None, prefix: str = "smc_mm") -> None:
        mg = require_meshcat().geometry
        self.viewer = viewer
        self.result = result
        self.robot = robot if robot is not None else result.rebuild_robot()
        _check_result(result, self.robot)
        self.prefix = prefix
        self.root = viewer[prefix]
        self.visuals = RobotVisuals(self.root, self.robot, prefix="robot")
        self.saturated = saturation_mask(result)
        self._shown_saturated: bool | None = None
        paths = self.root["paths"]
        for name, points in (("ee_ref", result.ee_ref), ("ee", result.ee_pos)):
            paths[name].set_object(_polyline(points, COLORS[name]))
        base = np.asarray(result.base_pose, dtype=float)
        if base.ndim == 2 and base.shape[1] >= 2 and np.ptp(base[:, :2], axis=0).max() > 0:
            ground = np.column_stack([base[:, 0], base[:, 1], np.full(len(base), 0.002)])
            paths["base"].set_object(_polyline(ground, COLORS["base"]))
        marker = mg.MeshPhongMaterial(color=COLORS["saturation"], opacity=0.45, transparent=True)
        self.root["saturation"].set_object(mg.Sphere(SATURATION_RADIUS), marker)
        self._set_camera()
        self.show(0)

    @property
    def n_samples(self) -> int:
        """Number of samples N of the result."""
        return len(self.result.t)

    def _ee_pose(self, k: int) -> np.ndarray:
        """Translation to the end effector at sample k (forward kinematics of q[k])."""
        pose = np.eye(4)
        pose[:3, 3] = self.robot.frame_position(self.result.q[k])
        return pose

    def _set_camera(self) -> None:
        """Centre the view on all paths, seen from the front-left, above (z up, base along +x).

        meshcat 0.3.2's orbit controls always look at the world origin, so instead of moving
        the camera's target the drawn content, the grid and the axes are all shifted by
        ``-centre`` (horizontally); the camera then sits at a fixed offset from the origin.
        """
        r = self.result
        pts = [np.asarray(r.ee_ref, float), np.asarray(r.ee_pos, float)]
        base = np.asarray(r.base_pose, float)
        if base.ndim == 2 and base.shape[1] >= 2:
            pts.append(np.column_stack([base[:, :2], np.zeros(len(base))]))
        allp = np.vstack([p for p in pts if p.ndim == 2 and p.shape[1] == 3])
        allp = allp[np.all(np.isfinite(allp), axis=1)]
        lo, hi = (allp.min(axis=0), allp.max(axis=0)) if len(allp) else (np.zeros(3), np.ones(3))
        center = 0.5 * (lo + hi)
        self.offset = np.array([-center[0], -center[1], 0.0])
        size = max(float(np.linalg.norm(hi - lo)), 1.0)
        eye = size * np.array([0.2, -0.75, 0.5]) + [0.0, 0.0, center[2]]  # from -y, above
        tf = require_meshcat().transformations
        shift = tf.translation_matrix(self.offset)
        for path in (self.prefix, "/Grid", "/Axes"):
            self.viewer[path].set_transform(shift)
        # the camera's parent frame "rotated" has y up: world (x, y, z) is local (x, z, -y)
        local = [float(eye[0]), float(eye[2]), float(-eye[1])]
        self.viewer["/Cameras/default/rotated/<object>"].set_property("position", local)

    def show(self, k: int) -> None:
        """Pose the scene at sample k (live viewers)."""
        self.visuals.display(self.result.q[k])
        self.root["saturation"].set_transform(self._ee_pose(k))
        sat = bool(self.saturated[k])
        if sat != self._shown_saturated:
            self.root["saturation"].set_property("visible", sat)
            self._shown_saturated = sat

    def keyframe(self, frame, k: int, previous: int | None = None) -> None:
        """Record sample k into an animation frame (``Animation.at_frame(viewer, f)``).

        ``previous`` is the sample recorded in the frame before; the saturation marker gets a
        visibility key only on the first frame and where its state changes.
        """
        node = frame[self.prefix]
        self.visuals.keyframe(node, self.result.q[k])
        marker = node["saturation"]
        marker.set_transform(self._ee_pose(k))
        sat = bool(self.saturated[k])
        if previous is None or sat != bool(self.saturated[previous]):
            marker.set_property("visible", "boolean", sat)
