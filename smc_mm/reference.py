r"""Joint-space reference: from a base path and an end-effector path to tracked coordinates.

For a planar base the tracked coordinates are :math:`z = (x, y, \psi, \theta_1, \dots)`: the
base part comes straight from the base path, the arm part from inverse kinematics of the
end-effector target.  For a fixed base :math:`z = (\theta_1, \dots)` and the base pose is zero.

The analytic solver (:class:`~smc_mm.ik.TwoLinkIK`) needs the target relative to joint 1,
expressed in the base frame.  With :math:`b = (x, y, 0)`, :math:`R = R_z(\psi)`,
:math:`J_z = [e_z]_\times`, :math:`w = p - b`, :math:`u = R^T w` and :math:`o_1` the position
of joint 1 in the base frame (:math:`\dot R^T = -\dot\psi J_z R^T`):

.. math::
    r &= u - o_1,\\
    \dot r &= R^T \dot w - \dot\psi J_z u,\\
    \ddot r &= R^T \ddot w - 2\dot\psi J_z R^T \dot w - \ddot\psi J_z u - \dot\psi^2 u_{xy},

exact for a base that moves and turns.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .errors import ConfigError, UnreachableError
from .ik import ELBOWS, ConstrainedIK, IKOptions, TwoLinkIK
from .ik.two_link import where
from .reference_inputs import check_reference_inputs
from .trajectories.sample import PathSample

__all__ = [
    "IK_CHOICES",
    "JointReference",
    "TwoLinkGeometry",
    "joint_reference",
    "two_link_geometry",
]

IK_CHOICES = ("analytic", "auto", "pinocchio")


class TwoLinkGeometry(NamedTuple):
    r"""A planar 2R arm read off a Pinocchio model, in the base frame.

    With joint 1 at :math:`o_1` turned by :math:`\alpha_1` about z, joint 2 at :math:`d_2` in the
    link-1 frame turned by :math:`\alpha_2`, and the ee frame at :math:`d_3` in the link-2 frame,
    the ee position in the base frame is
    :math:`o_1 + l_1 (\cos\varphi_1, \sin\varphi_1) + l_2 (\cos\varphi_{12}, \sin\varphi_{12})`
    at height ``height``, with :math:`l_i = |d_{i+1,xy}|`, :math:`\beta_i` the angle of
    :math:`d_{i+1,xy}`, :math:`\varphi_1 = \theta_1 + \alpha_1 + \beta_1` and
    :math:`\varphi_2 = \varphi_{12} - \varphi_1 = \theta_2 + \alpha_2 + \beta_2 - \beta_1`.

    Attributes:
        joint1: Name of joint 1.
        origin: :math:`o_1` [m], (3,), in the base frame.
        l1: Link length [m] joint 1 to joint 2 in the plane.
        l2: Link length [m] joint 2 to the ee frame in the plane.
        height: z of the ee frame in the base frame [m] (constant).
        offsets: :math:`(\varphi_1 - \theta_1, \varphi_2 - \theta_2)` [rad].

    """

    joint1: str
    origin: np.ndarray
    l1: float
    l2: float
    height: float
    offsets: tuple[float, float]


_Z_JOINTS = ("JointModelRZ", "JointModelRUBZ")


def _yaw_only(rotation: np.ndarray) -> float | None:
    """Yaw angle of a rotation about z, or None if it tilts the z axis."""
    R = np.asarray(rotation)
    if abs(R[2, 2] - 1.0) > 1e-12 or np.any(np.abs(R[:2, 2]) > 1e-12):
        return None
    return float(np.arctan2(R[1, 0], R[0, 0]))


def two_link_geometry(robot) -> TwoLinkGeometry | str:
    """Read the planar 2R geometry off the model, or say why the analytic IK does not apply.

    It applies when the arm is exactly two revolute z joints in a chain from the base (their
    placements turn only about z) and the end-effector frame sits on link 2 off the joint-2
    axis, with link 1 of non-zero length in the plane.

    Returns:
        The geometry, or a one-line reason (str) why it does not apply.

    """
    model = robot.model
    names = robot.arm_joint_names
    if len(names) != 2:
        return f"the arm has {len(names)} joints ({', '.join(names)}), the analytic IK needs 2"
    j1, j2 = (model.getJointId(n) for n in names)
    root = model.getJointId("root_joint") if robot.coords.planar is not None else 0
    kinds = [model.joints[j].shortname() for j in (j1, j2)]
    if any(k not in _Z_JOINTS for k in kinds):
        return f"joints {names[0]}, {names[1]} are {kinds[0]}, {kinds[1]}; need revolute about z"
    if model.parents[j1] != root or model.parents[j2] != j1:
        return f"joints {names[0]}, {names[1]} do not form a chain from the base"
    a1 = _yaw_only(model.jointPlacements[j1].rotation)
    a2 = _yaw_only(model.jointPlacements[j2].rotation)
    if a1 is None or a2 is None:
        return "a joint placement tilts the z axis, the arm does not move in a horizontal plane"
    frame = model.frames[robot.ee_frame_id]
    if frame.parentJoint != j2:
        return f"the ee frame {robot.ee_frame!r} is not on the link of {names[1]}"
    o1 = np.array(model.jointPlacements[j1].translation, dtype=float)
    d2 = np.array(model.jointPlacements[j2].translation, dtype=float)
    d3 = np.array(frame.placement.translation, dtype=float)
    l1, l2 = float(np.hypot(d2[0], d2[1])), float(np.hypot(d3[0], d3[1]))
    if l1 < 1e-9 or l2 < 1e-9:
        return f"a link has zero length in the plane (l1 = {l1:.3g} m, l2 = {l2:.3g} m)"
    b1, b2 = np.arctan2(d2[1], d2[0]), np.arctan2(d3[1], d3[0])
    offsets = (float(a1 + b1), float(a2 + b2 - b1))
    return TwoLinkGeometry(names[0], o1, l1, l2, float(o1[2] + d2[2] + d3[2]), offsets)


@dataclass(frozen=True)
class JointReference:
    """Desired trajectory of every tracked coordinate, and the targets it came from.

    Attributes:
        t: Times [s], (N,), finite and never decreasing.
        z: Tracked coordinates [m or rad], (N, nv) (base x, y, yaw first for a planar base).
        zd: Their rates [m/s or rad/s], (N, nv).
        zdd: Their accelerations [m/s^2 or rad/s^2], (N, nv).
        ee: World end-effector target [m, m/s, m/s^2], (N, 3).
        base: Base pose (x, y, yaw) [m, m, rad] with derivatives, (N, 3); zeros for a fixed base.
        ik: The solver that produced the arm part (``"analytic"`` or ``"pinocchio"``).

    """

    t: np.ndarray
    z: np.ndarray
    zd: np.ndarray
    zdd: np.ndarray
    ee: PathSample
    base: PathSample
    ik: str = ""

    def __post_init__(self) -> None:
        n = np.shape(self.t)[0] if np.ndim(self.t) == 1 else -1
        if n < 0:
            raise ConfigError(f"t must be 1-D (N,), got shape {np.shape(self.t)}")
        shape = np.shape(self.z)
        if len(shape) != 2 or shape[0] != n:
            raise ConfigError(f"z must have shape ({n}, nv), got {shape}")
        for name in ("zd", "zdd"):
            if np.shape(getattr(self, name)) != shape:
                raise ConfigError(
                    f"{name} must have the shape of z {shape}, got {np.shape(getattr(self, name))}"
                )

    @functools.cached_property
    def rows(self) -> tuple[list[list[float]], list[list[float]], list[list[float]]]:
        """(z, zd, zdd) as lists of float rows, built on first use and kept.

        The control loop reads the reference as floats; converting once per reference (not
        once per run) saves ~0.5 us per control step in a gain sweep.  The arrays must not be
        modified after the first use.
        """
        return tuple(np.asarray(a, dtype=float).tolist() for a in (self.z, self.zd, self.zdd))

    @property
    def n(self) -> int:
        """Number of samples N."""
        return int(self.t.shape[0])


def _sample(name: str, s, n: int) -> PathSample:
    try:
        arrs = tuple(np.asarray(x, dtype=float) for x in s)
    except (TypeError, ValueError):
        raise ConfigError(f"{name} path must return a PathSample (p, v, a)") from None
    if len(arrs) != 3 or any(a.shape != (n, 3) for a in arrs):
        shapes = [a.shape for a in arrs]
        raise ConfigError(f"{name} path sample must be 3 arrays of shape ({n}, 3), got {shapes}")
    if not all(np.all(np.isfinite(a)) for a in arrs):
        raise ConfigError(f"{name} path sample has non-finite entries")
    return PathSample(*arrs)


def _base_sample(robot, t: np.ndarray, base_path) -> PathSample:
    kind = robot.base.kind
    n = t.size
    if kind == "fixed":
        if base_path is not None:
            raise ConfigError("robot has a fixed base: base_path must be None")
        zero = np.zeros((n, 3))
        return PathSample(zero, zero.copy(), zero.copy())
    if kind not in ("planar", "diff_drive") or robot.coords.planar is None:
        raise ConfigError(
            f"joint_reference supports bases 'planar', 'diff_drive' and 'fixed', got {kind!r}"
        )
    if base_path is None:
        raise ConfigError(f"robot has a {kind} base: give a base_path (x, y, yaw over time)")
    sample = _sample("base", base_path.evaluate(t), n)
    if getattr(robot, "rolling", None) is not None:  # the path is the axle midpoint's
        from .bases.diff_drive_reference import axle_path_to_root, check_base_path

        sample = axle_path_to_root(robot.rolling, sample)
        check_base_path(robot.rolling, t, sample)
    return sample


def _relative_target(ee: PathSample, base: PathSample, o1: np.ndarray) -> PathSample:
    """Target relative to joint 1 in base axes, with rate and acceleration (module formulas)."""
    psi, wz, az = base.p[:, 2], base.v[:, 2], base.a[:, 2]
    c, s = np.cos(psi), np.sin(psi)

    def rot_t(w: np.ndarray) -> np.ndarray:  # R^T w
        return np.column_stack([c * w[:, 0] + s * w[:, 1], -s * w[:, 0] + c * w[:, 1], w[:, 2]])

    def jz(w: np.ndarray) -> np.ndarray:  # e_z x w
        return np.column_stack([-w[:, 1], w[:, 0], np.zeros(len(w))])

    flat = lambda x: np.column_stack([x[:, 0], x[:, 1], np.zeros(len(x))])  # noqa: E731
    u = rot_t(ee.p - flat(base.p))
    rtwd = rot_t(ee.v - flat(base.v))
    u_xy = u * np.array([1.0, 1.0, 0.0])
    r = u - o1
    rd = rtwd - wz[:, None] * jz(u)
    rdd = (
        rot_t(ee.a - flat(base.a))
        - 2.0 * wz[:, None] * jz(rtwd)
        - az[:, None] * jz(u)
        - (wz * wz)[:, None] * u_xy
    )
    return PathSample(r, rd, rdd)


def _analytic(robot, geom, t, ee, base, elbow) -> PathSample:
    rel = _relative_target(ee, base, geom.origin)
    dz = rel.p[:, 2] + geom.origin[2] - geom.height
    tol = 1e-9 * max(1.0, abs(geom.height))
    bad = np.flatnonzero(np.abs(dz) > tol)
    if bad.size:
        k = int(bad[0])
        raise UnreachableError(
            f"end-effector target out of reach at {where(k, t)}: it is {dz[k]:+.4f} m off the "
            f"arm's plane (height {geom.height:.4f} m above the base frame)"
        )
    ik = TwoLinkIK(geom.l1, geom.l2, elbow, joint_name=geom.joint1)
    phi = ik.solve(rel.p[:, :2], rel.v[:, :2], rel.a[:, :2], t)
    q = phi.p - np.asarray(geom.offsets)
    q[:, 0] -= 2.0 * np.pi * np.round(q[0, 0] / (2.0 * np.pi)) if len(q) else 0.0
    return PathSample(q, phi.v, phi.a)


def joint_reference(
    robot,
    t,
    base_path,
    ee_path,
    ik: str = "auto",
    elbow: str = "up",
    options: IKOptions | None = None,
) -> JointReference:
    """Compute the reference of every tracked coordinate along a base path and an ee path.

    Args:
        robot: A :class:`smc_mm.robot.RobotModel` (planar or fixed base).
        t: Times [s], (N,), finite and never decreasing.
        base_path: Object with ``evaluate(t) -> PathSample`` of (x, y, yaw), e.g.
            :class:`~smc_mm.trajectories.StraightLinePath`; must be None for a fixed base.
        ee_path: Object with ``evaluate(t, base) -> PathSample`` of the world target, e.g.
            :class:`~smc_mm.trajectories.CirclePath`.
        ik: ``"auto"`` (analytic when the arm is a planar 2R about z with the ee on link 2
            and no orientation is asked for, else Pinocchio), ``"analytic"`` or
            ``"pinocchio"`` (:class:`~smc_mm.ik.ConstrainedIK`: URDF limits with a margin,
            posture and limit avoidance, optional orientation, exact derivatives).
        elbow: ``"up"`` or ``"down"`` (see :class:`~smc_mm.ik.TwoLinkIK`); for the Pinocchio
            solver it sets the rest posture and first guess of joints no posture places,
            +0.5 or -0.5 rad.
        options: Settings of the Pinocchio solver (:class:`~smc_mm.ik.IKOptions`; default
            margin 0.05, position only).

    Returns:
        The :class:`JointReference`.

    Raises:
        ConfigError: bad ``ik`` or ``elbow``, ``ik="analytic"`` on an arm it does not fit (or
            with an orientation), a base path given for a fixed base (or missing for a planar
            one), bad shapes, times that decrease or are not finite.
        UnreachableError: the target leaves the workspace or hits a singularity (names the
            time and the distance).

    """
    t = check_reference_inputs(robot, t, base_path, ee_path, ik, elbow)
    if ik not in IK_CHOICES:
        raise ConfigError(f"unknown ik {ik!r}; valid: {', '.join(IK_CHOICES)}")
    if elbow not in ELBOWS:
        raise ConfigError(f"unknown elbow {elbow!r}; valid: {', '.join(ELBOWS)}")
    options = options if options is not None else IKOptions()
    n = t.size
    base = _base_sample(robot, t, base_path)
    ee = _sample("end-effector", ee_path.evaluate(t, base), n)
    oriented = options.orientation != "none"
    geom = two_link_geometry(robot) if ik != "pinocchio" else None
    if ik == "analytic" and oriented:
        raise ConfigError("ik='analytic' solves positions only; use 'pinocchio' for an orientation")
    if ik == "analytic" and isinstance(geom, str):
        raise ConfigError(f"ik='analytic' does not fit this robot: {geom}; use 'pinocchio'")
    if geom is not None and not isinstance(geom, str) and not oriented:
        arm, solver = _analytic(robot, geom, t, ee, base, elbow), "analytic"
    else:
        init = np.full(robot.arm_v_index.size, 0.5 if elbow == "up" else -0.5)
        cik = ConstrainedIK(robot, options, q_arm_init=init)
        arm = cik.solve(ee, base if robot.base.nv else None, t)
        solver = "pinocchio"
    nb = robot.base.nv
    parts = [np.zeros((n, robot.nv)) for _ in range(3)]
    for part, b, a in zip(parts, base, arm):
        part[:, :nb] = b[:, :nb]
        part[:, robot.arm_v_index] = a
    if getattr(robot, "rolling", None) is not None:  # diff-drive wheels: the ideal rolling
        from .bases.diff_drive_reference import wheel_reference

        wheels = np.asarray(robot.rolling.wheel_v)
        for part, w in zip(parts, wheel_reference(robot.rolling, t, base)):
            part[:, wheels] = w
    return JointReference(t, parts[0], parts[1], parts[2], ee, base, solver)
