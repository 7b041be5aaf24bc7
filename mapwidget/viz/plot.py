"""Matplotlib images for the widget: the singular-value plot and the colour bar.

Rendered off-screen (Agg) to PNG bytes and shown in ``ipywidgets.Image``, so
no front-end extension beyond ipywidgets is needed.
"""

from __future__ import annotations

import io

from .static import plot_singular_values

__all__ = ["singular_value_png", "colorbar_png"]


def _png(fig, dpi=96):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def singular_value_png(singular_values, selected=None, width=360, height=260, title=None):
    """PNG bytes of the singular-value plot with the selected index marked."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width / 96, height / 96))
    ax = fig.add_subplot(1, 1, 1)
    plot_singular_values(ax, singular_values, selected=selected)
    if title:
        ax.set_title(title, fontsize=9)
    fig.tight_layout()
    return _png(fig)


def colorbar_png(vmin, vmax, cmap, label, width=420, height=70):
    """PNG bytes of a horizontal colour bar with its numeric range."""
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width / 96, height / 96))
    ax = fig.add_axes([0.05, 0.55, 0.9, 0.3])
    fig.colorbar(ScalarMappable(norm=Normalize(vmin, vmax), cmap=cmap), cax=ax, orientation="horizontal")
    ax.set_title(label, fontsize=8, pad=2)
    ax.tick_params(labelsize=7)
    return _png(fig)
