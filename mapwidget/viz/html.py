"""The offline page: a list of :class:`~mapwidget.viz.picture.Picture` s in WebGL, ``save_html`` and the ``"html"`` renderer.

three.js (r160, MIT, vendored from the npm package ``three`` with its licence
in ``vendor/``) and the viewer (``viewer.js``, beside this module) are
inlined, the data are embedded as base64 typed arrays, and nothing is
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
from importlib import resources
from typing import Any

import numpy as np

from ..analysis import MapAnalysis
from ..geometry import vertex_normals
from .camera import FOV, VIEW, camera_position, unit_frame
from .colors import DEFAULT_CMAP, hex_colour
from .deps import require
from .display import DEFAULT_FUNCTIONS, VIEWS, Selection, Subject, menu_positions
from .paints import frames_of, indicator_position, needs_shapes
from .picture import Chart, Pane, Picture
from .theme import THEME

__all__ = ["save_html", "page", "document", "page_data", "write_page", "iframe", "pair_title"]

_THREE_WARNING = 'console.warn(\'Scripts "build/three.js" and "build/three.min.js" are deprecated'


def _b64(array, dtype):
    return base64.b64encode(np.ascontiguousarray(array, dtype=dtype).tobytes()).decode("ascii")


def _bytes(rgb):
    return _b64(np.rint(np.clip(rgb, 0, 1) * 255), "u1")


def _viewer_js():
    return (resources.files("mapwidget.viz") / "viewer.js").read_text(encoding="utf-8")


def _three_js():
    code = (resources.files("mapwidget.viz") / "vendor" / "three.min.js").read_text(encoding="utf-8")
    # r160's classic build announces its own deprecation on the console; the page should be quiet
    if code.startswith(_THREE_WARNING):
        code = "void 0" + code[code.index("),") + 1 :]
    return code


def _chart(chart: Chart | None):
    if chart is None:
        return None
    return {
        "kind": chart.kind,
        "values": [float(x) for x in chart.values],
        "selected": None if chart.selected is None else int(chart.selected),
        "title": chart.title,
        "xlabel": chart.xlabel,
        "ylabel": chart.ylabel,
    }


def page_data(title: str, pictures: Sequence[Picture], *, start: int = 0, canvas=None) -> dict:
    """The JSON data of a page of ``pictures`` (what ``viewer.js`` draws).

    Each shape is written once per view frame (``shapes``, by id: the id of the
    first pane that shows it); each picture names, per pane, the shape it
    shows and carries its colours, labels, marks, bar, notes, readout and chart.
    """
    if not pictures:
        raise ValueError("a page needs at least one picture")
    shapes: dict[tuple, dict] = {}

    def shape_of(pane: Pane) -> str:
        # one canvas per pane and shape: side-by-side maps show one shape in several colours
        key = (pane.id, id(pane.shape), np.asarray(pane.frame, dtype=np.float64).tobytes())
        if key not in shapes:
            used = {s["id"] for s in shapes.values()}
            sid = pane.id if pane.id not in used else f"{pane.id}~{len(shapes)}"
            positions = unit_frame(pane.shape.vertices, pane.frame)
            shapes[key] = {
                "id": sid,
                "name": pane.shape.name or "",
                "n": int(pane.shape.n_vertices),
                "positions": _b64(positions, "<f4"),
                "normals": _b64(vertex_normals(positions, pane.shape.faces), "<f4"),
                "index": _b64(pane.shape.faces.ravel(), "<u4"),
            }
        return shapes[key]["id"]

    colormaps = require("matplotlib", "an HTML page").colormaps
    cmaps = sorted({p.bar.cmap for p in pictures if p.bar.cmap is not None and p.bar.scaled})
    out = []
    for pic in pictures:
        panes = []
        for pane in pic.panes:
            entry: dict[str, Any] = {
                "shape": shape_of(pane),
                "title": pane.title,
                "label": pane.label,
                "marks": [int(x) for x in pane.marks],
                "mark_colors": [hex_colour(c) for c in pane.mark_rgb],
                "picked": pane.picked,
            }
            if pane.face_rgb is not None:
                entry["face_colors"] = _bytes(pane.face_rgb)
            else:
                entry["colors"] = _bytes(pane.vertex_rgb)
            panes.append(entry)
        index = {pane.id: i for i, pane in enumerate(pic.panes)}
        out.append(
            {
                "title": pic.title,
                "group": pic.group,
                "view": pic.view,
                "panes": panes,
                "bar": {
                    "label": pic.bar.label,
                    **(
                        {"cmap": pic.bar.cmap, "lo": float(pic.bar.range[0]), "hi": float(pic.bar.range[1])}
                        if pic.bar.scaled and pic.bar.range is not None
                        else {}
                    ),
                },  # fmt: skip
                "notes": list(pic.notes),
                "readout": list(pic.readout),
                "legend": [[text, hex_colour(rgb)] for text, rgb in pic.legend],
                "chart": _chart(pic.chart),
                "columns": [
                    {
                        "name": c.name,
                        "panes": [index[p] for p in c.panes],
                        "notes": list(c.notes),
                        "readout": list(c.readout),
                        "legend": [[text, hex_colour(rgb)] for text, rgb in c.legend],
                    }
                    for c in pic.columns
                ],
            }
        )
    many = max(len(p.panes) for p in pictures) > 2
    return {
        "title": title,
        "canvas": list(canvas or ((300, 270) if many else (420, 380))),
        "shapes": list(shapes.values()),
        "pictures": out,
        "start": int(start),
        "luts": {c: _b64(np.rint(colormaps[c](np.linspace(0, 1, 256))[:, :3] * 255), "u1") for c in cmaps},
        "camera": {"fov": FOV, "view": list(VIEW), "distance": float(np.linalg.norm(camera_position()))},
        "theme": THEME.to_json(),
    }


def document(title: str, pictures: Sequence[Picture], *, start: int = 0, canvas=None) -> str:
    """The HTML text of one self-contained page of ``pictures`` (see the module docstring)."""
    data = page_data(title, pictures, start=start, canvas=canvas)
    # JSON inside <script>: "<" escaped so that no name can close the element
    payload = json.dumps(data).replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")
    return _TEMPLATE.format(
        title=html.escape(title),
        background=THEME.background,
        three=_three_js(),
        data=payload,
        viewer=_viewer_js(),
    )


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
body {{ font-family: sans-serif; margin: 12px; color: #222; }}
h2 {{ font-size: 17px; margin: 4px 0 8px; }}
.row {{ display: flex; gap: 10px; align-items: flex-start; flex-wrap: wrap; }}
.column {{ display: flex; flex-direction: column; gap: 4px; }}
.view canvas {{ background: {background}; display: block; cursor: grab; }}
.label {{ font-size: 13px; margin: 4px 0; max-width: 420px; }}
.notes {{ font-size: 12px; margin: 2px 0; }}
.readout {{ font-size: 12px; margin: 6px 0; line-height: 1.4; }}
#bar {{ display: flex; align-items: center; gap: 6px; font-size: 12px; margin: 8px 0; }}
#controls {{ font-size: 13px; display: flex; gap: 16px; align-items: center; }}
</style></head>
<body>
<h2 id="title"></h2>
<div class="notes" id="notes"></div>
<div class="row" id="panes"></div>
<div id="bar"><span id="lo"></span><canvas id="colorbar" width="420" height="16"></canvas><span id="hi"></span>
<span id="barlabel"></span></div>
<div class="readout" id="readout"></div>
<div id="controls">
  <label>show <select id="which"></select></label>
  <span>drag to turn the shapes together, wheel to zoom</span>
</div>
<script>{three}</script>
<script type="application/json" id="data">{data}</script>
<script>{viewer}</script>
</body></html>
"""
