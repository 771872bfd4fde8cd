"""Following a moving base in the browser: which node to follow, and the script that does it.

The replay pages (:mod:`smc_mm.viewer.html`, :mod:`smc_mm.report_html`) hold a "follow the
base" checkbox.  While it is ticked, ``follow.js`` shifts meshcat's camera and orbit target by
the displacement of the first drawn link on the robot's root joint since the previous frame, so
the robot keeps its place on the screen as the base drives away (the user can still orbit and
zoom).  A result whose base does not move gets no checkbox target (:func:`base_nodes` is
``None``).
"""

from __future__ import annotations

from importlib import resources

from .geometry import node_name

__all__ = ["base_nodes", "follow_script"]


def base_nodes(result, robot) -> list[str] | None:
    """Node names of the links on the root joint (the page follows the first drawn one).

    Returns:
        The names, or ``None`` when the base does not move in the x-y plane during the run.
    """
    base = getattr(result, "base_pose", None)
    if base is None or len(base) == 0 or float(abs(base[:, :2] - base[0, :2]).max()) == 0:
        return None
    import pinocchio as pin

    names = [
        node_name(f.name)
        for f in robot.model.frames
        if f.parentJoint == 1 and f.type == pin.FrameType.BODY
    ]
    return names or None


def follow_script() -> str:
    """The JavaScript of ``window.smcFollower(viewer)`` (``step(on, names)``, ``reset()``)."""
    return resources.files(__package__).joinpath("follow.js").read_text(encoding="utf-8")
