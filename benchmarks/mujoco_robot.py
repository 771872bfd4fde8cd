"""The paper robot in MuJoCo (hand-built MJCF) with a Python SMC: the speed reference of issue 13.

The MJCF follows ``urdf/mm2link.urdf`` / robot_spec.md: a planar base (slide x, slide y, hinge
yaw; 52 kg, yaw inertia 1.2 kg m^2 with the wheels fixed to it), joint 1 at (0.25, 0, 0.3) and
joint 2 at the tip of link 1 (0.5 m), links of 5 kg and 3 kg with their COM at mid-length and
COM inertias 0.1035 and 0.0625 kg m^2 about z; one motor per joint; semi-implicit Euler
(MuJoCo's ``Euler``) at the control period.  The controller is the paper's sliding-mode law
written in plain Python floats, with MuJoCo's own inverse dynamics (``mj_inverse``) for Eq. 12.
"""

from __future__ import annotations

import math
import time

import mujoco
import numpy as np

MJCF = """
<mujoco model="mm2link">
  <option timestep="{dt}" integrator="Euler" gravity="0 0 -9.81"/>
  <worldbody>
    <body name="base" pos="0 0 0">
      <joint name="base_x" type="slide" axis="1 0 0"/>
      <joint name="base_y" type="slide" axis="0 1 0"/>
      <joint name="base_yaw" type="hinge" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="52" diaginertia="1.2 1.2 1.2"/>
      <body name="link_1" pos="0.25 0 0.3">
        <joint name="joint_1" type="hinge" axis="0 0 1"/>
        <inertial pos="0.25 0 0" mass="5" diaginertia="0.001 0.1035 0.1035"/>
        <body name="link_2" pos="0.5 0 0">
          <joint name="joint_2" type="hinge" axis="0 0 1"/>
          <inertial pos="0.25 0 0" mass="3" diaginertia="0.001 0.0625 0.0625"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="base_x"/> <motor joint="base_y"/> <motor joint="base_yaw"/>
    <motor joint="joint_1"/> <motor joint="joint_2"/>
  </actuator>
</mujoco>
"""


def run_mujoco(z_ref, zd_ref, zdd_ref, z0, zd0, lam, k, boundary, dt) -> tuple[float, np.ndarray]:
    """Wall seconds of the closed loop over the reference, and the joint trajectory (n, 5).

    The slide joints' rates are world rates already, so the errors need no rotation; the yaw
    error is wrapped to [-pi, pi).
    """
    model = mujoco.MjModel.from_xml_string(MJCF.format(dt=dt))
    data = mujoco.MjData(model)
    data.qpos[:] = z0
    data.qvel[:] = zd0
    zr, zdr, zddr = (np.asarray(x, dtype=float).tolist() for x in (z_ref, zd_ref, zdd_ref))
    n = len(zr)
    out = np.empty((n, 5))
    atan, pi, two_pi = math.atan, math.pi, 2.0 * math.pi
    c = 2.0 / math.pi
    ib = 1.0 / boundary
    rng = range(5)
    t0 = time.perf_counter()
    for i in range(n):
        q = data.qpos.tolist()
        v = data.qvel.tolist()
        out[i] = q
        r, rd, rdd = zr[i], zdr[i], zddr[i]
        u = [0.0] * 5
        for j in rng:
            e = q[j] - r[j]
            if j == 2:
                e = (e + pi) % two_pi - pi
            ed = v[j] - rd[j]
            s = ed + lam * e
            u[j] = rdd[j] - lam * ed - k * c * atan(s * ib)
        data.qacc[:] = u
        mujoco.mj_inverse(model, data)
        data.ctrl[:] = data.qfrc_inverse
        mujoco.mj_step(model, data)
    return time.perf_counter() - t0, out
