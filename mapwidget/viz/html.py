"""The offline page: a list of :class:`~mapwidget.viz.picture.Picture` s in WebGL, ``save_html`` and the ``"html"`` renderer.

The page's script is the viewer module (:func:`mapwidget.viz.viewer.module`:
``viewer.js`` with the vendored three.js r160 inlined, the same module the live
widget runs), the data are embedded as base64 typed arrays, and nothing is
fetched: a page works from ``file://`` without a network, and inline in a
notebook output (an ``<iframe srcdoc>``, :func:`iframe`). Names from files are
set as text (``textContent``), never parsed as markup.

A page holds each shape once (in its view frame) and a menu of pictures:
each picture's colours per shape, labels, colour bar, notes, readout, chart
and marks, as :mod:`mapwidget.viz.display` composed them, so a page shows
what every other renderer shows. Orbit cameras are linked (drag to turn,
wheel to zoom). The look comes from :data:`mapwidget.viz.theme.THEME`,
written into the page's data.
"""

from __future__ import annotations

import base64
import html
import json
import os
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..analysis import MapAnalysis
from .colors import DEFAULT_CMAP
from .display import DEFAULT_FUNCTIONS, VIEWS, Selection, Subject, menu_positions
from .paints import frames_of, indicator_position, needs_shapes
from .picture import Picture
from .viewer import Shapes, cmaps_of, lut, module, picture_json, setup_json, shape_json

__all__ = [
    "save_html",
    "page",
    "document",
    "page_data",
    "figure",
    "figures_script",
    "FIGURE_CLASS",
    "write_page",
    "iframe",
    "pair_title",
]


def _b64(array: np.ndarray) -> str:
    return base64.b64encode(np.ascontiguousarray(array).tobytes()).decode("ascii")


def page_data(title: str, pictures: Sequence[Picture], *, start: int = 0) -> dict:
    """The JSON data of a page of ``pictures`` (what ``viewer.js``'s ``mountPage`` draws).

    Each shape is written once per pane and view frame (``shapes``, by id: the
    id of the first pane that shows it); each picture names, per pane, the
    shape it shows and carries its colours, labels, marks, bar, notes,
    readout, legend and chart (:func:`mapwidget.viz.viewer.picture_json`).
    """
    if not pictures:
        raise ValueError("a page needs at least one picture")
    shapes, written = Shapes(), {}
    for pic in pictures:
        for pane in pic.panes:
            sid = shapes.id(pane)
            if sid not in written:
                written[sid] = shape_json(pane, sid, _b64)
    cmaps = sorted(set().union(*(cmaps_of(p) for p in pictures)))
    return {
        "title": title,
        **setup_json(max(len(p.panes) for p in pictures)),
        "shapes": list(written.values()),
        "pictures": [picture_json(pic, shapes.id, _b64) for pic in pictures],
        "start": int(start),
        "luts": {c: _b64(lut(c)) for c in cmaps},
    }


def _script_json(data: dict) -> str:
    # JSON inside <script>: "<" escaped so that no name can close the element
    return json.dumps(data).replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def document(title: str, pictures: Sequence[Picture], *, start: int = 0) -> str:
    """The HTML text of one self-contained page of ``pictures`` (see the module docstring)."""
    data = page_data(title, pictures, start=start)
    return _TEMPLATE.format(title=html.escape(title), data=_script_json(data), viewer=module())


#: The class of a figure's element (:func:`figure`), which ``viewer.js``'s ``mountFigures`` draws.
FIGURE_CLASS = "mapwidget-figure"


def figure(title: str, pictures: Sequence[Picture], *, start: int = 0, png: bytes | None = None) -> str:
    """A page of ``pictures`` as one figure of a longer HTML page, without the viewer.

    The figure's data (:func:`page_data`) and its PNG, in a ``<div class="mapwidget-figure">``;
    the page that holds one or more figures loads the viewer once (:func:`figures_script`), which
    draws each figure where the PNG was. Without the viewer, or without WebGL, the PNG shows.
    What :attr:`mapwidget.viz.rendering.Renderers.offline_page` puts in an inspector's output,
    and what the docs' tutorials show (``docs/conf.py``).
    """
    data = page_data(title, pictures, start=start)
    img = ""
    if png is not None:
        img = (
            f'<img class="mw-fallback" alt="{html.escape(title, quote=True)}" '
            f'src="data:image/png;base64,{base64.b64encode(png).decode("ascii")}">'
        )
    return f'<div class="{FIGURE_CLASS}"><script type="application/json">{_script_json(data)}</script>{img}</div>'


def figures_script() -> str:
    """The viewer, once, for a page of figures (:func:`figure`): an inline module, so that it runs
    from ``file://`` too (a module loaded from a file is refused there), drawing every figure."""
    return f'<script type="module">{module()}\nmountFigures();\n</script>'


def pair_title(source, target) -> str:
    """A page's title: "source -> target", by the shapes' names."""
    return f"{source.name or 'source'} -> {target.name or 'target'}"


def page(
    analysis: MapAnalysis,
    *,
    n_functions: int = DEFAULT_FUNCTIONS,
    cmap: str = DEFAULT_CMAP,
    index: int = 0,
    up: Any = None,
    color_range: tuple[float, float] | None = None,
) -> str:
    """The HTML text of :func:`save_html`: the indicators from both ends, the global view and the texture."""
    source, target = needs_shapes(analysis, "save_html")
    if analysis.map is None:
        raise ValueError("save_html needs the point map for its global view (an analysis from analyze_map)")
    subject = Subject(source, target, analysis.map, frames_of(analysis, up=up), analysis=analysis)
    start = indicator_position(analysis, index)
    positions = menu_positions(analysis.k, start, n_functions)
    selections = [Selection(position=j, cmap=cmap, color_range=color_range) for j in positions]
    pictures = [VIEWS["indicators"].picture(subject, sel) for sel in selections]
    pictures.append(VIEWS["indicators"].picture(subject, Selection(position=start, global_view=True)))
    pictures.append(VIEWS["texture"].picture(subject, Selection(position=start)))
    return document(pair_title(source, target), pictures, start=positions.index(start))


def write_page(text: str, path: str | os.PathLike) -> None:
    """Write a page next to ``path`` and move it into place (no half-written file); its folder must exist."""
    folder = os.path.dirname(os.path.abspath(os.fspath(path)))
    if not os.path.isdir(folder):
        raise ValueError(f"cannot write {path}: the folder {folder} does not exist")
    tmp = f"{os.fspath(path)}.partial"
    with open(tmp, "w", encoding="utf-8") as fh:
        fh.write(text)
    os.replace(tmp, path)


def save_html(
    analysis: MapAnalysis,
    path: str | os.PathLike,
    *,
    n_functions: int = DEFAULT_FUNCTIONS,
    cmap: str = DEFAULT_CMAP,
    index: int = 0,
    up: Any = None,
) -> None:
    """Write one self-contained, offline HTML file of an analysis.

    Parameters
    ----------
    analysis : MapAnalysis
    path : str or path-like
        The ``.html`` file; its folder must exist.
    n_functions : int
        Indicators from each end (default 5 stretch and 5 shrink).
    cmap : str
        A matplotlib colour map.
    index : int
        The indicator shown first (0 = top stretch, -1 = top shrink).
    up : str or 3 numbers, optional
        The source's up (:mod:`mapwidget.axes`); default the configured one.
        The target is laid beside it by the map (:mod:`mapwidget.viz.camera`).
    """
    folder = os.path.dirname(os.path.abspath(os.fspath(path)))
    if not os.path.isdir(folder):
        raise ValueError(f"cannot write {path}: the folder {folder} does not exist")
    write_page(page(analysis, n_functions=n_functions, cmap=cmap, index=index, up=up), path)


def iframe(text: str, height: int = 720) -> str:
    """A page inline, as notebook HTML: an ``<iframe srcdoc>`` whose scripts run in a sandbox of their own."""
    return (
        f'<iframe srcdoc="{html.escape(text, quote=True)}" sandbox="allow-scripts" '
        f'style="width: 100%; height: {int(height)}px; border: 0"></iframe>'
    )


_TEMPLATE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{title}</title>
<style>
body {{ margin: 12px; }}
h2 {{ font-family: sans-serif; font-size: 17px; margin: 4px 0 8px; color: #222; }}
</style></head>
<body>
<script type="application/json" id="data">{data}</script>
<script type="module">{viewer}
mountPage(JSON.parse(document.getElementById("data").textContent));
</script>
</body></html>
"""
