"""Inverse kinematics: analytic for the planar 2R arm, constrained (limits, posture) else.

:class:`ConstrainedIK` is the general solver (exact task, URDF limits with a margin, posture and
limit-avoidance objective, exact time derivatives, joint rates within the URDF velocity
limits); :class:`PinocchioIK` is the earlier damped least squares, kept for comparison.
"""

from __future__ import annotations

from .constrained import ConstrainedIK
from .options import ORIENTATIONS, IKOptions, JointBounds, joint_bounds
from .pinocchio_ik import PinocchioIK
from .two_link import ELBOWS, TwoLinkIK

__all__ = [
    "ELBOWS",
    "ORIENTATIONS",
    "ConstrainedIK",
    "IKOptions",
    "JointBounds",
    "PinocchioIK",
    "TwoLinkIK",
    "joint_bounds",
]
