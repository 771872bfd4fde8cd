"""The replay of a result inside a Jupyter cell, with no server.

The standalone page of :func:`smc_mm.viewer.html.render_html_replay` (meshcat's viewer and
the animation clip, every script inside it) goes into an ``<iframe srcdoc=...>``, the way
meshcat's own notebook display embeds its viewer.  Outside a notebook kernel the page is
written to a file instead.
"""

from __future__ import annotations

import html as _html
import tempfile
from pathlib import Path

from ..atomic import atomic_path
from .html import DEFAULT_FPS, render_html_replay

__all__ = ["in_notebook", "replay_iframe", "show_replay"]


def in_notebook() -> bool:
    """True inside a Jupyter (IPython) kernel; False in a plain interpreter or terminal IPython."""
    try:
        from IPython import get_ipython
    except ImportError:
        return False
    shell = get_ipython()
    return shell is not None and getattr(shell, "kernel", None) is not None


def replay_iframe(result, fps: float = DEFAULT_FPS, height: int = 480, robot=None) -> str:
    """An ``<iframe>`` holding the replay page of ``result`` (escaped into ``srcdoc``).

    Args:
        result: A :class:`smc_mm.result.SimulationResult`.
        fps: Frames per second of simulated time kept in the animation [1/s].
        height: Height of the frame in the cell [px].
        robot: Its :class:`smc_mm.robot.RobotModel` (default: rebuilt from the result).
    """
    page = render_html_replay(result, fps=fps, robot=robot)
    return (
        f'<div class="smc-mm-replay"><iframe srcdoc="{_html.escape(page, quote=True)}" '
        f'style="width: 100%; height: {int(height)}px; border: none"></iframe></div>'
    )


def show_replay(result, path=None, fps: float = DEFAULT_FPS, height: int = 480):
    """Show the replay in the current notebook cell, or write it as an HTML file.

    Returns:
        None when shown in a notebook; otherwise the path of the HTML file written
        (``path``, default a fresh file in the system's temporary folder).
    """
    if path is None and in_notebook():
        from IPython.display import HTML, display

        display(HTML(replay_iframe(result, fps=fps, height=height)))
        return None
    if path is None:
        path = Path(tempfile.mkdtemp(prefix="smc_mm_replay_")) / "replay.html"
    path = Path(path)
    page = render_html_replay(result, fps=fps)
    with atomic_path(path) as tmp:
        tmp.write_text(page, encoding="utf-8")
    return path
