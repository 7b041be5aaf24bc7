"""The live view: an anywidget that draws pictures with the offline page's own viewer.

:class:`LiveView` is an ``anywidget.AnyWidget`` whose ``_esm`` is the viewer
module (:func:`mapwidget.viz.viewer.module`, the same text for every display;
three.js inlined, nothing from a CDN). It is live in every host that renders
anywidgets: JupyterLab and Notebook 7 (without pythreejs' front end), VS Code,
Colab and marimo. Its state is traits:

================ ==============================================================
``shapes``       the meshes in their view frames (float32 and uint32 binary
                 buffers), sent once, and again only when a frame changes
``colors``       one uint8 buffer per pane (a byte a vertex naming a row of its
                 colour map's table, or 3 bytes a vertex or face): the only large
                 data a change of indicator, view or colour map sends
``picture``      the rest of the picture as text: labels, bar, notes, readout,
                 legend, chart, marks
``luts``         the colour maps' tables (RGB rows), each sent once
``orbit``        the linked cameras' pose (theta, phi, distance), both ways
``linked``       one camera for all panes, or one each
``wireframe``    the mesh edges over the surfaces
``picked``       the vertex a double click picked on a pickable pane
``strip``        controls drawn inside the view (for hosts without ipywidgets'
                 controls: marimo); a choice there arrives as ``request``
================ ==============================================================

The inspectors draw their 3D panes through it where the ``"anywidget"``
renderer is chosen or detected (:mod:`mapwidget.viz.rendering`).
"""

from __future__ import annotations

import anywidget
import numpy as np
from traitlets import Bool, Bytes, Dict, Float, Int, List

from .picture import Picture
from .viewer import Shapes, cmaps_of, lut, module, picture_json, setup_json, shape_json

__all__ = ["LiveView"]


def _bytes(array: np.ndarray) -> bytes:
    return np.ascontiguousarray(array).tobytes()


class LiveView(anywidget.AnyWidget):
    """Pictures drawn live in any notebook host (see :mod:`mapwidget.viz.live`).

    Parameters
    ----------
    panes : int
        How many panes its pictures have (sets the default canvas size).
    canvas : (int, int), optional
        The size of each pane's canvas in pixels.
    """

    _esm = module()

    setup = Dict().tag(sync=True)
    shapes = List(Dict()).tag(sync=True)
    colors = List(Bytes()).tag(sync=True)
    picture = Dict().tag(sync=True)
    luts = Dict().tag(sync=True)
    orbit = List(Float()).tag(sync=True)
    linked = Bool(True).tag(sync=True)
    wireframe = Bool(False).tag(sync=True)
    picked = Int(None, allow_none=True).tag(sync=True)
    strip = List(Dict()).tag(sync=True)
    request = Dict().tag(sync=True)

    def __init__(self, panes: int = 2, canvas: tuple[int, int] | None = None, **kwargs):
        setup = setup_json(panes)
        if canvas is not None:
            setup["canvas"] = [int(canvas[0]), int(canvas[1])]
        super().__init__(setup=setup, **kwargs)
        self._shapes = Shapes()
        self._shown: tuple = ()

    def show(self, picture: Picture) -> None:
        """Draw ``picture``: its meshes where they are new, its colours where they changed, its text."""
        shapes = Shapes()
        data = picture_json(picture, shapes.id, _bytes)
        colours = [pane.pop("colors") for pane in data["panes"]]
        keys = tuple(Shapes.key(pane) for pane in picture.panes)
        missing = sorted(cmaps_of(picture) - set(self.luts))
        with self.hold_sync():
            if keys != self._shown:
                ids = [shapes.id(pane) for pane in picture.panes]
                self.shapes = [shape_json(pane, sid, _bytes) for pane, sid in zip(picture.panes, ids)]
                self._shown = keys
            if missing:
                self.luts = {**self.luts, **{c: _bytes(lut(c)) for c in missing}}
            if len(colours) != len(self.colors) or any(a != b for a, b in zip(colours, self.colors)):
                self.colors = colours
            self.picture = data
