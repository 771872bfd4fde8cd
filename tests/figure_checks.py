"""Readability checks of a matplotlib figure (not a test module itself).

- :func:`drawn_texts`: every text artist the renderer actually draws (tick labels outside the
  view and empty strings are not drawn), with its tight bounding box on the canvas [px].
- :func:`text_overlaps`: pairs of drawn texts whose boxes intersect by more than ``tol`` px.
- :func:`texts_outside`: drawn texts whose box leaves the figure's canvas.
- :func:`colour_clashes`: per axes (and per figure legend), two legend entries with the same
  style: a line's (colour, line style, marker), a bar's or patch's face colour.
"""

from __future__ import annotations

from contextlib import contextmanager

import numpy as np
from matplotlib.colors import to_rgba
from matplotlib.container import Container
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.text import Text


@contextmanager
def recording():
    """Collect ``(text, bbox, (width, height))`` of each text drawn inside the block.

    Wraps :meth:`matplotlib.text.Text.draw`: a text that is drawn (visible, not empty) is
    recorded with its box in the renderer's pixels and the renderer's canvas size, so a
    ``savefig`` inside the block is checked exactly as it is written, at its own dpi.
    """
    seen: list = []
    original = Text.draw

    def draw(self, renderer):
        original(self, renderer)
        if self.get_visible() and self.get_text().strip():
            size = (renderer.width, renderer.height)
            seen.append((self, self.get_window_extent(renderer), size))

    Text.draw = draw
    try:
        yield seen
    finally:
        Text.draw = original


def drawn_texts(fig) -> list:
    """``[(text, bbox, canvas size)]`` of the texts drawn when the figure is rendered (Agg)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    if not isinstance(fig.canvas, FigureCanvasAgg):
        FigureCanvasAgg(fig)
    with recording() as seen:
        fig.canvas.draw()
    return seen


def _unique(records) -> list:
    last = {}
    for text, box, size in records:  # a text drawn twice (a layout pass): its last box
        last[id(text)] = (text, box, size)
    return list(last.values())


def text_overlaps(records, tol: float = 1.0) -> list[tuple[str, str]]:
    """Pairs of drawn texts (their strings) whose boxes overlap by more than ``tol`` px.

    Args:
        records: A figure (drawn here) or the records of :func:`recording`.
        tol: Overlap allowed in both directions [px].
    """
    texts = _unique(drawn_texts(records) if hasattr(records, "canvas") else records)
    clashes = []
    for i, (ta, a, _) in enumerate(texts):
        for tb, b, _ in texts[i + 1 :]:
            dx = min(a.x1, b.x1) - max(a.x0, b.x0)
            dy = min(a.y1, b.y1) - max(a.y0, b.y0)
            if dx > tol and dy > tol:
                clashes.append((ta.get_text(), tb.get_text()))
    return clashes


def texts_outside(records, tol: float = 1.0) -> list[str]:
    """Drawn texts whose box reaches beyond the canvas by more than ``tol`` px."""
    texts = _unique(drawn_texts(records) if hasattr(records, "canvas") else records)
    out = []
    for text, b, (w, h) in texts:
        if b.x0 < -tol or b.y0 < -tol or b.x1 > w + tol or b.y1 > h + tol:
            out.append(text.get_text())
    return out


def _style(handle):
    if isinstance(handle, Container):
        handle = next(iter(handle.get_children()), None)
    if isinstance(handle, Line2D):
        return ("line", to_rgba(handle.get_color()), handle.get_linestyle(), handle.get_marker())
    if isinstance(handle, Patch):
        return ("patch", to_rgba(handle.get_facecolor()))
    if handle is not None and hasattr(handle, "get_facecolor"):
        colours = np.atleast_2d(handle.get_facecolor())
        return ("collection", tuple(colours[0]) if len(colours) else None)
    return None


def colour_clashes(fig) -> list[tuple[str, str]]:
    """Pairs of legend entries of one axes (or one figure legend) drawn in the same style."""
    groups = [ax.get_legend_handles_labels() for ax in fig.get_axes()]
    for legend in fig.legends:
        groups.append((legend.legend_handles, [t.get_text() for t in legend.get_texts()]))
    clashes = []
    for handles, labels in groups:
        by_style: dict = {}
        for handle, label in zip(handles, labels):
            style = _style(handle)
            if style is None:
                continue
            other = by_style.setdefault(style, label)
            if other != label:
                clashes.append((other, label))
    return clashes
