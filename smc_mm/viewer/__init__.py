"""Browser replay of simulation results: a live meshcat viewer and standalone HTML files.

- :func:`load_robot_visuals` draws a robot from its URDF visuals and poses it from Pinocchio
  configurations (:mod:`~smc_mm.viewer.geometry`);
- :class:`ReplayScene` adds the end-effector reference and actual paths, the base path and a
  torque-saturation marker (:mod:`~smc_mm.viewer.scene`);
- :class:`Replayer` / :func:`replay` play a result live (:mod:`~smc_mm.viewer.replay`) in a
  viewer served on 127.0.0.1 by :class:`MeshcatServer` (:mod:`~smc_mm.viewer.server`);
- :func:`write_html_replay` writes one self-contained HTML file with an animation clip
  (:mod:`~smc_mm.viewer.html`).

meshcat is imported only when one of these names is first used, so ``import smc_mm.viewer``
(and the ``smc-mm`` CLI) works without it and reports its absence as a
:class:`smc_mm.errors.ViewerError`.
"""

from __future__ import annotations

import importlib

__all__ = [
    "MeshcatServer",
    "Replayer",
    "ReplayScene",
    "RobotVisuals",
    "SceneRecorder",
    "add_replay_parser",
    "frame_indices",
    "load_robot_visuals",
    "replay",
    "resolve_resource",
    "run_replay",
    "saturation_mask",
    "write_case_replay",
    "write_html_replay",
]

_WHERE = {
    "MeshcatServer": "server",
    "Replayer": "replay",
    "ReplayScene": "scene",
    "RobotVisuals": "geometry",
    "SceneRecorder": "recorder",
    "add_replay_parser": "cli",
    "frame_indices": "scene",
    "load_robot_visuals": "geometry",
    "replay": "replay",
    "resolve_resource": "packages",
    "run_replay": "cli",
    "saturation_mask": "scene",
    "write_case_replay": "html",
    "write_html_replay": "html",
}


def __getattr__(name: str):
    if name in _WHERE:
        from .backend import require_meshcat

        if _WHERE[name] not in ("cli", "packages"):
            require_meshcat()
        return getattr(importlib.import_module(f".{_WHERE[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
