"""Matplotlib images for the widget: a picture's chart and the colour bar.

Rendered off-screen (Agg) to PNG bytes and shown in ``ipywidgets.Image``, so
no front-end extension beyond ipywidgets is needed. The chart is drawn by the
matplotlib renderer (:func:`mapwidget.viz.mpl.draw_chart`); a selection change
of the singular values only moves the marker: the plot's background is drawn
once per set of singular values and the marker is blitted onto it (a few
milliseconds instead of a full redraw's ~80 ms).
"""

from __future__ import annotations

import io
from typing import Any

import numpy as np

from .mpl import draw_chart
from .picture import Chart
from .theme import THEME

__all__ = ["ChartImage", "colorbar_png", "png_bytes", "agg_figure", "canvas_png"]


def png_bytes(rgb):
    """Fast PNG encoding of an (h, w, 3) uint8 array."""
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(rgb)).save(buf, format="png", compress_level=1)
    return buf.getvalue()


def agg_figure(width, height):
    """An off-screen matplotlib figure of ``width`` x ``height`` pixels and its Agg canvas."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(width / 100, height / 100), dpi=100)
    return figure, FigureCanvasAgg(figure)


def canvas_png(canvas):
    """PNG bytes of what an Agg canvas holds now (after ``draw`` or a blit)."""
    return png_bytes(np.asarray(canvas.buffer_rgba())[..., :3])


class ChartImage:
    """A picture's :class:`~mapwidget.viz.picture.Chart` as PNG bytes, with a movable selection marker.

    Parameters
    ----------
    width, height : int
        Image size in pixels.
    """

    def __init__(self, width=360, height=260):
        self.figure, self.canvas = agg_figure(width, height)
        self.ax = self.figure.add_subplot(1, 1, 1)
        self._drawn: tuple | None = None  # what the background shows
        self._background: Any = None
        self._marker: Any = None
        self._png: tuple[tuple, bytes] | None = None

    def _draw_background(self, chart: Chart, key: tuple) -> None:
        self.ax.clear()
        # the singular values without their selection (it is blitted on); bars with theirs
        draw_chart(self.ax, chart if chart.kind == "bars" else Chart(chart.kind, chart.values, None, chart.title), 9)
        self.figure.tight_layout()
        self.canvas.draw()
        self._background = self.canvas.copy_from_bbox(self.figure.bbox)
        self._marker = self.ax.scatter(
            [1], [chart.values[0]], s=130, facecolors="none", edgecolors=THEME.selection, linewidths=1.6, animated=True
        )
        self._drawn = key

    def render(self, chart: Chart) -> bytes:
        """PNG bytes of the chart (the same bytes object again while the chart shows the same)."""
        values = np.asarray(chart.values)
        key = (chart.kind, values.tobytes(), chart.title, chart.selected if chart.kind == "bars" else None)
        full = (*key, chart.selected)
        if self._png is not None and self._png[0] == full:
            return self._png[1]
        if self._drawn != key:
            self._draw_background(chart, key)
        self.canvas.restore_region(self._background)
        if chart.kind != "bars" and chart.selected is not None:
            self._marker.set_offsets([[chart.selected + 1, values[chart.selected]]])
            self.ax.draw_artist(self._marker)
        self._png = (full, canvas_png(self.canvas))
        return self._png[1]


def colorbar_png(cmap, width=420, height=18):
    """PNG bytes of a horizontal colour gradient (the range is shown as text beside it)."""
    from matplotlib import colormaps

    x = np.linspace(0.0, 1.0, width)
    rgb = (colormaps[cmap](x)[:, :3] * 255).astype(np.uint8)
    return png_bytes(np.repeat(rgb[None], height, axis=0))
