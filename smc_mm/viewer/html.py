"""One self-contained HTML replay of a result: meshcat's viewer with an animation clip.

The page plays offline in any browser with WebGL.  meshcat's "Open Controls" panel gives
play, pause, reset, a time scrubber and a time scale under *Animations / default*.  Frames are
subsampled to ``fps`` per second of simulated time (see :func:`smc_mm.viewer.scene.frame_indices`);
the clip's time is simulated time, so it plays in real time at time scale 1.
"""

from __future__ import annotations

import html as _html
import json
from pathlib import Path

import numpy as np

from ..atomic import atomic_path
from .backend import require_meshcat
from .follow import base_nodes, follow_script
from .recorder import recording_visualizer
from .scene import COLORS, ReplayScene, frame_indices

__all__ = [
    "DEFAULT_FPS",
    "case_title",
    "record_replay",
    "replay_page",
    "render_html_replay",
    "write_case_replay",
    "write_html_replay",
]

DEFAULT_FPS = 30.0

_STYLE = """
#smc-mm-legend { position: absolute; left: 8px; bottom: 8px; padding: 6px 10px;
  background: rgba(255, 255, 255, 0.82); border-radius: 4px; color: #222;
  font: 13px/1.45 "Liberation Sans", "DejaVu Sans", Arial, sans-serif; pointer-events: none; }
#smc-mm-legend b { display: block; margin-bottom: 2px; }
#smc-mm-legend span { display: inline-block; width: 22px; height: 3px; margin-right: 6px;
  vertical-align: middle; }
#smc-mm-follow { position: absolute; left: 8px; top: 8px; padding: 4px 8px;
  background: rgba(255, 255, 255, 0.82); border-radius: 4px; color: #222;
  font: 13px "Liberation Sans", "DejaVu Sans", Arial, sans-serif; }
"""

_FOLLOW = """<label id="smc-mm-follow"><input id="follow" type="checkbox"{checked}>
follow the base</label>
<script>
{script}
</script>
<script>
(function () {{
  var box = document.getElementById("follow");
  var names = {names};
  var follower = null;
  function tick() {{
    if (window.viewer) {{
      follower = follower || window.smcFollower(window.viewer);
      follower.step(box.checked, names);
    }}
    requestAnimationFrame(tick);
  }}
  requestAnimationFrame(tick);
}})();
</script>"""


def _hex(color: int) -> str:
    return f"#{color:06x}"


def _legend(title: str) -> str:
    rows = [
        ("ee_ref", "end-effector reference (under the path where they agree)"),
        ("ee", "end-effector path"),
        ("base", "base path"),
        ("saturation", "red ball: a torque at its limit"),
    ]
    lines = "".join(
        f'<div><span style="background:{_hex(COLORS[key])}"></span>{_html.escape(text)}</div>'
        for key, text in rows
    )
    return f'<div id="smc-mm-legend"><b>{_html.escape(title)}</b>{lines}</div>'


def case_title(result) -> str:
    """A short title from the result's metadata: scenario name and case label (or control law)."""
    meta = result.metadata if isinstance(result.metadata, dict) else {}

    def entry(key: str, *fields: str) -> str:
        value = meta.get(key)
        if isinstance(value, dict):
            value = next((value[f] for f in fields if value.get(f)), None)
        return str(value) if isinstance(value, (str, int, float)) and value != "" else ""

    parts = [entry("scenario", "name"), entry("case", "label", "name")]
    if not parts[1]:
        parts[1] = entry("controller", "name", "law")
    parts = [p for p in parts if p]
    return "smc_mm replay" + (": " + ", ".join(parts) if parts else "")


def record_replay(result, fps: float = DEFAULT_FPS, robot=None, autoplay: bool = True):
    """Record the replay of ``result`` (scene and animation clip) into a fresh recorder.

    Returns:
        The :class:`~smc_mm.viewer.recorder.SceneRecorder` holding the scene; its
        :meth:`~smc_mm.viewer.recorder.SceneRecorder.packed_commands` rebuild it in a page
        (the replay files and ``report.html`` share them).
    """
    animation = require_meshcat().animation
    frames = frame_indices(result.t, fps)
    vis = recording_visualizer()
    scene = ReplayScene(vis, result, robot)
    clip = animation.Animation(default_framerate=fps)
    t = np.asarray(result.t, dtype=float)
    previous = None
    for k in frames:
        # keyframe times in frames of the clip: (t_k - t_0) * fps, so clip time = simulated time
        with clip.at_frame(vis, float((t[k] - t[0]) * fps)) as frame:
            scene.keyframe(frame, int(k), previous)
        previous = int(k)
    scene.show(int(frames[0]))
    vis.set_animation(clip, play=autoplay, repetitions=1)
    vis.window.base_nodes = base_nodes(result, scene.robot)
    return vis.window


def render_html_replay(
    result,
    fps: float = DEFAULT_FPS,
    robot=None,
    autoplay: bool = True,
    title: str | None = None,
    follow_base: bool = False,
) -> str:
    """The HTML replay of ``result`` as a string (see :func:`write_html_replay`)."""
    window = record_replay(result, fps=fps, robot=robot, autoplay=autoplay)
    title = case_title(result) if title is None else title
    return replay_page(window, title, follow_base=follow_base)


def replay_page(window, title: str, follow_base: bool = False) -> str:
    """The standalone replay page of a recorded scene (:func:`record_replay`).

    A scene whose base moves gets a "follow the base" checkbox (ticked if ``follow_base``):
    while ticked, the camera moves with the base (:mod:`smc_mm.viewer.follow`).
    """
    overlay = _legend(title)
    names = getattr(window, "base_nodes", None)
    if names:
        overlay += _FOLLOW.format(
            checked=" checked" if follow_base else "",
            script=follow_script(),
            names=json.dumps(names),
        )
    return window.get_scene(title=title, overlay=overlay, style=_STYLE)


def write_html_replay(
    result,
    path: str | Path,
    fps: float = DEFAULT_FPS,
    robot=None,
    autoplay: bool = True,
    title: str | None = None,
    follow_base: bool = False,
) -> Path:
    """Write one self-contained HTML replay of ``result``, atomically.

    Args:
        result: A :class:`smc_mm.result.SimulationResult`.
        path: Output file (parent directories are created).
        fps: Frames per second of simulated time kept in the animation [1/s].  A 10 s run at
            the default 30 fps holds 301 frames (about 1.3 MB with the paper's robot, most of it
            meshcat's viewer script).
        robot: Its :class:`smc_mm.robot.RobotModel` (default: ``result.rebuild_robot()``).
        autoplay: Start playing when the page opens.
        title: Legend and page title (default: :func:`case_title`).
        follow_base: Open with "follow the base" ticked: the camera moves with a moving base
            (the checkbox is there either way when the base moves).

    Returns:
        The path written.

    Raises:
        ConfigError: fps is not positive.
        ResultFileError: the robot cannot be rebuilt, or the result does not fit it.
        ViewerError: meshcat is missing, or a URDF visual cannot be drawn.
    """
    text = render_html_replay(
        result, fps=fps, robot=robot, autoplay=autoplay, title=title, follow_base=follow_base
    )
    path = Path(path)
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return path


def write_case_replay(
    result, path: str | Path, fps: float = DEFAULT_FPS, window=None, follow_base: bool = False
) -> Path:
    """Write the HTML replay of one case of ``smc-mm paper`` / ``smc-mm run``.

    Same as :func:`write_html_replay` with the title taken from the result's metadata;
    ``window`` is a scene already recorded by :func:`record_replay` (recorded here if None);
    ``follow_base`` ticks "follow the base" (a scene whose base moves).
    """
    if window is None:
        return write_html_replay(
            result, path, fps=fps, title=case_title(result), follow_base=follow_base
        )
    path = Path(path)
    with atomic_path(path) as tmp:
        page = replay_page(window, case_title(result), follow_base=follow_base)
        tmp.write_text(page, encoding="utf-8")
    return path
