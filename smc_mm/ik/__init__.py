"""Inverse kinematics: analytic for the planar 2R arm, damped least squares on Pinocchio else."""

from __future__ import annotations

from .pinocchio_ik import PinocchioIK
from .two_link import ELBOWS, TwoLinkIK

__all__ = ["ELBOWS", "PinocchioIK", "TwoLinkIK"]
