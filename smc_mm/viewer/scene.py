r"""The replay scene of one result: robot, paths, saturation marker and camera.

Paths below the viewer's root (``/meshcat``):

- ``smc_mm/robot/<link>``: the robot's links (see :mod:`smc_mm.viewer.geometry`);
- ``smc_mm/paths/ee_ref``, ``ee``, ``base``: the end-effector reference path, the actual
  end-effector path and the actual base path, as polylines;
- ``smc_mm/saturation``: a translucent red sphere on the joint at its torque limit, shown at
  the frames where some actuator saturates, :math:`\exists i: |\tau_{cmd,i}| > \tau_{limit,i}`;
  when several do, on the one of largest ratio :math:`|\tau_{cmd,i}| / \tau_{limit,i}`
  (:func:`saturated_joint`).
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError, ResultFileError
from .backend import require_meshcat
from .geometry import RobotVisuals

__all__ = [
    "COLORS",
    "ReplayScene",
    "camera_eye",
    "frame_indices",
    "saturated_joint",
    "saturation_mask",
]

COLORS = {"ee_ref": 0x2CA02C, "ee": 0xD62728, "base": 0x7B3FB0, "saturation": 0xFF2020}
"""Line and marker colours (0xRRGGBB): green reference, red actual, purple base path."""

MAX_LINE_POINTS = 2000
SATURATION_RADIUS = 0.07  # [m]
CAMERA_SAMPLES = 40
"""Instants of the run whose link positions enter the camera's bounding box."""
CAMERA_PAD = 0.2  # [m] added around the box: link geometry reaches beyond the link origins
FOV_DEG = 75.0  # meshcat's default camera: vertical field of view [deg]
MIN_ASPECT = 0.8  # narrowest width / height of a pane the camera must fill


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


CAMERA_DIRECTION = (0.2, -0.75, 0.5)
"""Where the camera sits as seen from the scene's centre (world frame): front-left, above."""


def camera_eye(size, direction=CAMERA_DIRECTION, fov_deg: float = FOV_DEG, aspect=MIN_ASPECT):
    r"""The closest camera position on a ray from the origin that sees a whole centred box.

    The camera at :math:`d\,u` (:math:`u` the unit ``direction``) looks at the origin with z up:
    forward :math:`f = -u`, right :math:`r = f \times z / \|\cdot\|`, up :math:`w = r \times f`.
    A corner :math:`c` of the box is in view when its depth :math:`d - c \cdot u` is positive
    and :math:`|c \cdot r| \le (d - c \cdot u) \tan\alpha_h`,
    :math:`|c \cdot w| \le (d - c \cdot u) \tan\alpha_v`, with :math:`\alpha_v` half the
    vertical field of view and :math:`\tan\alpha_h = a \tan\alpha_v` at aspect ratio a, so

    .. math:: d = \max_c \left(c \cdot u + \max\left(\frac{|c \cdot r|}{\tan\alpha_h},
              \frac{|c \cdot w|}{\tan\alpha_v}\right)\right) \cdot 1.05.

    Args:
        size: Edge lengths of the box [m], (3,).
        direction: The ray (any length), not vertical.
        fov_deg: Vertical field of view [deg].
        aspect: Narrowest width / height of the view.

    Returns:
        The camera position [m], (3,).
    """
    u = np.asarray(direction, dtype=float)
    u = u / np.linalg.norm(u)
    f = -u
    r = np.cross(f, [0.0, 0.0, 1.0])
    r /= np.linalg.norm(r)
    w = np.cross(r, f)
    tan_v = np.tan(np.radians(fov_deg) / 2)
    tan_h = aspect * tan_v
    half = 0.5 * np.asarray(size, dtype=float)
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half
    need = corners @ u + np.maximum(np.abs(corners @ r) / tan_h, np.abs(corners @ w) / tan_v)
    return 1.05 * float(max(need.max(), 1e-3)) * u


def saturated_joint(result, rtol: float = 1e-9) -> np.ndarray:
    """Per sample, the coordinate most over its envelope, or -1 where none saturates.

    Returns:
        Integer array (N,): ``argmax_i |tau_cmd[k, i]| / tau_limit[k, i]`` over the coordinates
        that saturate at sample k (:func:`saturation_mask`), -1 where none does.
    """
    tau = np.abs(np.asarray(result.tau_cmd, dtype=float))
    limit = np.asarray(result.tau_limit, dtype=float)
    n = len(result.t)
    if tau.shape != limit.shape or tau.ndim != 2:
        return np.full(n, -1, dtype=np.intp)
    with np.errstate(invalid="ignore", divide="ignore"):
        over = np.isfinite(limit) & (tau > limit * (1.0 + rtol))
        ratio = np.where(over, tau / np.where(limit > 0, limit, np.nan), -np.inf)
    ratio = np.where(over & ~np.isfinite(ratio), np.inf, ratio)  # a zero envelope, exceeded
    out = np.argmax(ratio, axis=1).astype(np.intp)
    out[~over.any(axis=1)] = -1
    return out


def frame_indices(t: np.ndarray, fps: float) -> np.ndarray:
    """Sample indices to show at ``fps`` frames per second of simulated time.

    Frame j shows the last sample at or before ``t[0] + j / fps`` (j = 0 .. floor(T fps), with
    T = t[-1] - t[0]); the last sample is always included, so the replay ends on the final state.
    An ``fps`` of more frames than there are samples shows every sample: the frame grid is never
    larger than the run (``--fps 1e12`` allocates nothing more than ``--fps`` at the control rate).

    Raises:
        ConfigError: fps is not a positive finite number.
    """
    if not np.isfinite(fps) or fps <= 0:
        raise ConfigError(f"fps must be a positive number of frames per second, got {fps!r}")
    t = np.asarray(t, dtype=float)
    if t.size == 0:
        return np.zeros(0, dtype=np.intp)
    span = t[-1] - t[0]
    if span * fps + 1.0 >= t.size:  # at least one frame per sample: every sample
        return np.arange(t.size, dtype=np.intp)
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
        self.saturated_joint = saturated_joint(result)
        model = self.robot.model
        # Pinocchio joint of each velocity index (the coordinate order of tau and tau_limit)
        self._joint_of_v = np.zeros(model.nv, dtype=np.intp)
        for j in range(1, model.njoints):
            idx, nv = model.joints[j].idx_v, model.joints[j].nv
            self._joint_of_v[idx : idx + nv] = j
        self._data = model.createData()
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

    def _marker_pose(self, k: int) -> np.ndarray:
        """Translation to the joint at its limit at sample k (else the end effector)."""
        import pinocchio as pin

        pose = np.eye(4)
        i = int(self.saturated_joint[k])
        if 0 <= i < len(self._joint_of_v):
            model = self.robot.model
            pin.forwardKinematics(model, self._data, np.asarray(self.result.q[k], dtype=float))
            pose[:3, 3] = self._data.oMi[int(self._joint_of_v[i])].translation
        else:
            pose[:3, 3] = self.robot.frame_position(self.result.q[k])
        return pose

    def bounding_points(self, samples: int = CAMERA_SAMPLES) -> np.ndarray:
        """World points the camera must see: the paths and the drawn links over the run.

        The link origins are taken at ``samples`` instants spread over the run (forward
        kinematics of q), so a tall robot (PR2, TIAGo, a mounted arm) is framed whole, not only
        its end-effector path.
        """
        r = self.result
        pts = [np.asarray(r.ee_ref, float), np.asarray(r.ee_pos, float)]
        base = np.asarray(r.base_pose, float)
        if base.ndim == 2 and base.shape[1] >= 2:
            pts.append(np.column_stack([base[:, :2], np.zeros(len(base))]))
        n = self.n_samples
        for k in np.unique(np.linspace(0, n - 1, min(samples, n)).round().astype(int)):
            pts.append(np.array([T[:3, 3] for T in self.visuals.placements(r.q[k]).values()]))
        allp = np.vstack([p for p in pts if p.ndim == 2 and p.shape[1] == 3 and len(p)])
        return allp[np.all(np.isfinite(allp), axis=1)]

    def _set_camera(self) -> None:
        r"""Frame the robot and its paths over the whole run, seen from the front-left, above.

        The box of :meth:`bounding_points`, padded by :data:`CAMERA_PAD`, is centred on the
        origin: meshcat 0.3.2's orbit controls look at the world origin, so the drawn content,
        the grid and the axes are all shifted by ``-centre``.  The camera looks at the origin
        from :data:`CAMERA_DIRECTION`, as close as :func:`camera_eye` allows with every corner
        of the box in view.
        """
        allp = self.bounding_points()
        lo, hi = (allp.min(axis=0), allp.max(axis=0)) if len(allp) else (np.zeros(3), np.ones(3))
        lo, hi = lo - CAMERA_PAD, hi + CAMERA_PAD
        center = 0.5 * (lo + hi)
        self.offset = -center
        eye = camera_eye(hi - lo, CAMERA_DIRECTION)
        self.camera_distance = float(np.linalg.norm(eye))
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
        self.root["saturation"].set_transform(self._marker_pose(k))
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
        marker.set_transform(self._marker_pose(k))
        sat = bool(self.saturated[k])
        if previous is None or sat != bool(self.saturated[previous]):
            marker.set_property("visible", "boolean", sat)
