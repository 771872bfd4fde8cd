"""Microseconds per control step with and without continuous joints (TIAGo's wheels).

Usage: python benchmarks/continuous_joints.py [--repeat N] [--steps S]

Times one closed-loop control step in a Python loop (SMC ``compute`` on the nominal model, then
the plant's ABA, semi-implicit Euler and ``pin.integrate``), as ``simulate`` runs it, for:

- TIAGo's reduced model: planar base + torso + 7 arm joints (hand, head and wheels locked);
- the same with both wheels controlled, as continuous joints (nq = 2, nv = 1 each);
- the same with both wheels controlled but declared revolute (nq = nv = 1): the same dynamics
  size, so the difference to the line above is what the continuous joints themselves cost;
- the paper robot, for scale.

Runs are interleaved (one run of each model in turn) so that load on the shared machine hits
them alike.

The reference holds the robot's posture, with a 0.1 rad offset on every joint so the law has
work to do.  Prints medians over N runs of S steps, measured in this one process, and the ratio
with/without the wheels (issue 7, item 10: a continuous joint must not send the controller off its
float fast path).
"""

from __future__ import annotations

import argparse
import re
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

from smc_mm.controllers import SlidingModeController, SmcGains
from smc_mm.robot import RobotModel


def revolute_wheels(urdf: Path, folder: Path) -> Path:
    """A copy of TIAGo's URDF whose continuous wheel joints are revolute (limits +-1e4 rad)."""
    text = urdf.read_text()
    for name in ("wheel_left_joint", "wheel_right_joint"):
        pattern = rf'(<joint name="{name}" type=")continuous(">)'
        text, n = re.subn(pattern, r"\1revolute\2", text)
        assert n == 1, name
        text = re.sub(
            rf'(<joint name="{name}" type="revolute">.*?<limit )',
            r'\1lower="-1e4" upper="1e4" ',
            text,
            count=1,
            flags=re.S,
        )
    out = folder / "tiago_revolute_wheels.urdf"
    out.write_text(text)
    return out


def step_times(robot: RobotModel, steps: int, repeat: int) -> list[float]:
    """Seconds per control step of `repeat` runs of `steps` steps."""
    controller = SlidingModeController(robot, SmcGains(lam=20.0, k=5.0, boundary=0.05))
    z_ref = robot.coords.coordinates(robot.posture)
    zd_ref = [0.0] * robot.nv
    zdd_ref = [0.0] * robot.nv
    z_list = z_ref.tolist()
    q0 = robot.integrate(robot.posture, np.full(robot.nv, 0.1))
    model, data = robot.model, robot.model.createData()
    h = 1e-3
    out = []
    for _ in range(repeat):
        q, v = q0.copy(), np.zeros(robot.nv)
        t0 = time.perf_counter()
        for _k in range(steps):
            tau = controller.compute(q, v, z_list, zd_ref, zdd_ref)
            a = pin.aba(model, data, q, v, tau)
            a *= h
            v = v + a
            q = pin.integrate(model, q, v * h)
        out.append((time.perf_counter() - t0) / steps)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=9)
    parser.add_argument("--steps", type=int, default=2000)
    args = parser.parse_args()
    tiago = RobotModel.from_name("tiago")
    joints = [*tiago.controlled_joints, "wheel_left_joint", "wheel_right_joint"]
    wheels = RobotModel.from_name("tiago", joints=joints)
    with tempfile.TemporaryDirectory() as tmp:
        revolute = RobotModel.from_name(
            "tiago", urdf=revolute_wheels(tiago.source_urdf, Path(tmp)), joints=joints
        )
    paper = RobotModel()
    rows = [
        ("paper robot (planar + 2R)", paper),
        ("TIAGo base+torso+arm, wheels locked", tiago),
        ("TIAGo + 2 wheels, continuous", wheels),
        ("TIAGo + 2 wheels, declared revolute", revolute),
    ]
    runs: dict[str, list[float]] = {label: [] for label, _ in rows}
    for _ in range(args.repeat):
        for label, robot in rows:
            runs[label] += step_times(robot, args.steps, 1)
    print(f"{'model':40s} {'nq':>3s} {'nv':>3s} {'us/step':>8s}")
    med = {}
    for label, robot in rows:
        med[label] = statistics.median(runs[label]) * 1e6
        print(f"{label:40s} {robot.nq:3d} {robot.nv:3d} {med[label]:8.1f}")
    cont, rev, locked = (med[rows[i][0]] for i in (2, 3, 1))
    print(
        f"continuous / revolute wheels: {cont / rev:.2f}x; continuous wheels / wheels locked: "
        f"{cont / locked:.2f}x; TIAGo / paper robot: {locked / med[rows[0][0]]:.2f}x "
        f"(medians of {args.repeat} interleaved runs of {args.steps} steps)"
    )


if __name__ == "__main__":
    main()
