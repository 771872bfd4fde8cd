"""Builders of bad input files for the bad-input tests (a helper of the test modules, not a test).

- :func:`urdf`: a small inline URDF, a planar 2R arm (``base`` -> ``link_1`` -> ``link_2`` ->
  ``ee``) whose links, joints and extra elements a test overrides one by one.
- :func:`good_result` and :func:`write_result`: a valid result file and copies of it with
  arrays or header fields replaced, removed or added.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np

ROD = {"mass": "1.0", "ixx": "0.001", "iyy": "0.02", "izz": "0.02"}  # a rod along x


def link(name: str, inertial: dict | None = ROD, **override) -> str:
    """A ``<link>``; ``inertial=None`` leaves the ``<inertial>`` element out."""
    if inertial is None:
        return f'<link name="{name}"/>'
    v = {"ixy": "0", "ixz": "0", "iyz": "0", **inertial, **override}
    return (
        f'<link name="{name}"><inertial><origin xyz="0.25 0 0"/><mass value="{v["mass"]}"/>'
        f'<inertia ixx="{v["ixx"]}" iyy="{v["iyy"]}" izz="{v["izz"]}" ixy="{v["ixy"]}" '
        f'ixz="{v["ixz"]}" iyz="{v["iyz"]}"/></inertial></link>'
    )


def joint(
    name: str, parent: str, child: str, kind: str = "revolute", axis="0 0 1", xyz="0.5 0 0"
) -> str:
    """A ``<joint>`` (by default 0.5 m along the parent's x axis)."""
    ax = f'<axis xyz="{axis}"/>' if axis is not None else ""
    lim = '<limit lower="-3" upper="3" effort="10" velocity="3"/>' if kind != "fixed" else ""
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{xyz}"/>{ax}{lim}</joint>'
    )


def urdf(links: dict | None = None, joints: dict | None = None, extra: str = "") -> str:
    """The 2R arm with some links or joints replaced (name -> element text, ``""`` to drop)."""
    parts = {
        "base": link("base", {"mass": "10", "ixx": "1", "iyy": "1", "izz": "1"}),
        "link_1": link("link_1"),
        "link_2": link("link_2"),
        "ee": link("ee", None),
        "joint_1": joint("joint_1", "base", "link_1"),
        "joint_2": joint("joint_2", "link_1", "link_2"),
        "ee_fixed": joint("ee_fixed", "link_2", "ee", "fixed"),
    }
    parts.update(links or {})
    parts.update(joints or {})
    body = "".join(v for v in parts.values() if v)
    return f'<?xml version="1.0"?><robot name="bad">{body}{extra}</robot>'


def good_result():
    """A valid 50 ms result of the paper's robot (planar base)."""
    from smc_mm import (
        CirclePath,
        RobotModel,
        SimulationConfig,
        SlidingModeController,
        SmcGains,
        StraightLinePath,
        initial_state,
        joint_reference,
        simulate,
    )

    robot = RobotModel()
    config = SimulationConfig(duration=0.05)
    ref = joint_reference(
        robot,
        config.time_grid(),
        StraightLinePath(speed=0.1),
        CirclePath(center=(0.85, 0.0, 0.3), radius=0.15, period=5.0),
    )
    q0, v0 = initial_state(robot, ref, z_offset=[0, 0, 0, 0.1, 0.1])
    ctrl = SlidingModeController(robot, SmcGains())
    return simulate(robot, ctrl, ref, config=config, q0=q0, v0=v0)


def read_npz(path: Path) -> tuple[dict, dict]:
    """(arrays without the header, decoded header) of a result file."""
    with np.load(path, allow_pickle=False) as npz:
        arrays = {k: npz[k] for k in npz.files if k != "header"}
        header = json.loads(bytes(npz["header"]).decode("utf-8"))
    return arrays, header


def write_result(src: Path, dst: Path, mutate) -> Path:
    """Copy the result ``src`` to ``dst`` after ``mutate(arrays, header)`` changed them in place."""
    arrays, header = read_npz(src)
    arrays = {k: v.copy() for k, v in arrays.items()}
    header = copy.deepcopy(header)
    mutate(arrays, header)
    payload = dict(arrays)
    payload["header"] = np.frombuffer(json.dumps(header).encode("utf-8"), dtype=np.uint8)
    with open(dst, "wb") as fh:
        np.savez(fh, **payload)
    return dst
