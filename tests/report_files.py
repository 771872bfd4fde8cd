"""Small results of any robot for the report tests: the robot standing still, arm swaying.

``posed_result(robot)`` is a consistent SimulationResult (q, ee_pos from forward kinematics)
of ``duration`` seconds: the base drives along x at ``base_speed``, every arm coordinate sways
by ``amplitude`` rad around the neutral posture, the first arm joint's command exceeds its
envelope over ``saturate``.
"""

from __future__ import annotations

import numpy as np

from smc_mm.result import SimulationResult


def posed_result(
    robot,
    duration: float = 1.0,
    dt: float = 0.02,
    base_speed: float = 0.1,
    amplitude: float = 0.3,
    saturate: tuple[float, float] | None = (0.4, 0.6),
) -> SimulationResult:
    t = np.arange(int(round(duration / dt)) + 1) * dt
    n = len(t)
    arm = np.asarray(robot.arm_v_index, dtype=int)
    nv = len(robot.coordinate_names)
    q0 = np.asarray(robot.neutral(), dtype=float)
    planar = robot.nq == nv + 1  # planar root: (x, y, cos, sin) for (x, y, yaw)
    z = np.zeros((n, nv))
    if planar:
        z[:, 0] = base_speed * t
    z[:, arm] = amplitude * np.sin(2 * np.pi * t / max(duration, 1e-9))[:, None]
    q = np.tile(q0, (n, 1))
    if planar:
        q[:, 0] = z[:, 0]
        q[:, 4 + arm - 3] = q0[4 + arm - 3] + z[:, arm]
    else:
        q[:, arm] = q0[arm] + z[:, arm]
    zd = np.gradient(z, t, axis=0)
    limit = np.full((n, nv), np.inf)
    limit[:, arm] = 10.0
    tau = np.zeros((n, nv))
    tau[:, arm] = 5.0 * np.sin(2 * np.pi * t)[:, None]
    if saturate is not None:
        inside = (t >= saturate[0]) & (t <= saturate[1])
        tau[inside, arm[0]] = 15.0
    ee = robot.frame_positions(q)
    base = np.column_stack([z[:, 0], np.zeros(n), np.zeros(n)]) if planar else np.zeros((n, 3))
    return SimulationResult(
        t=t,
        q=q,
        v=zd.copy(),
        z=z,
        zd=zd,
        z_ref=z,
        zd_ref=zd,
        zdd_ref=np.zeros_like(z),
        tau_cmd=tau,
        tau_applied=np.clip(tau, -limit, limit),
        tau_limit=limit,
        s=np.full_like(z, np.nan),
        ee_pos=ee,
        ee_ref=ee + 0.01,
        base_pose=base,
        base_ref=base,
        coordinate_names=robot.coordinate_names,
        arm_index=arm,
        metadata={"robot": robot.describe(), "scenario": {"name": "posed"}},
    )
