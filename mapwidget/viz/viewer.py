"""The one JavaScript viewer of pictures: the live widget's module and the offline page's script.

``viewer.js`` (beside this module) is an ES module that draws
:class:`~mapwidget.viz.picture.Picture` s: one WebGL canvas per shape, linked
orbit cameras, the colour bar, notes, readout, chart and marks, in the look of
:data:`~mapwidget.viz.theme.THEME`. :func:`module` is that file with the
vendored three.js (r160, MIT, ``vendor/three.module.min.js``) inlined before it,
so nothing is ever fetched from a CDN. It is the ``_esm`` of the live widget
(:class:`mapwidget.viz.live.LiveView`) and the script of every offline page
(:mod:`mapwidget.viz.html`): one viewer, not two. The text is the same for
every display (data travel separately), so a host loads one module.

:func:`picture_json` writes a picture as the viewer reads it; the page encodes
its colour buffers as base64 text, the live widget as binary buffers.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from functools import lru_cache
from importlib import resources
from typing import Any

import numpy as np

from ..geometry import vertex_normals
from .camera import FOV, VIEW, camera_position, unit_frame
from .colors import DEFAULT_CMAP, hex_colour
from .picture import Chart, Pane, Picture
from .theme import THEME

__all__ = [
    "module",
    "viewer_source",
    "picture_json",
    "shape_json",
    "setup_json",
    "colour_bytes",
    "colour_indices",
    "lut",
    "cmaps_of",
    "Shapes",
]

#: ``export{a as B,c as D}`` at the end of three's ES module.
_EXPORTS = re.compile(r"export\s*\{([^}]*)\}\s*;?\s*$")


def viewer_source() -> str:
    """The text of ``viewer.js``."""
    return (resources.files("mapwidget.viz") / "viewer.js").read_text(encoding="utf-8")


@lru_cache(maxsize=1)
def _three() -> str:
    """three.js as one expression: its module body in a function that returns what the module exports."""
    code = (resources.files("mapwidget.viz") / "vendor" / "three.module.min.js").read_text(encoding="utf-8")
    found = _EXPORTS.search(code)
    if found is None:
        raise RuntimeError("the vendored three.module.min.js ends without its export list")
    pairs = [part.strip().split(" as ") for part in found.group(1).split(",") if part.strip()]
    names = ",".join(f"{outer}:{inner}" for inner, outer in (p if len(p) == 2 else (p[0], p[0]) for p in pairs))
    return f"(() => {{\n{code[: found.start()]}\nreturn {{{names}}};\n}})()"


def module() -> str:
    """The viewer as one ES module, three.js inlined: the live widget's ``_esm``, every page's script."""
    return f"// three.js r160 (MIT), vendored: mapwidget/viz/vendor\nconst THREE = {_three()};\n{viewer_source()}"


def colour_bytes(rgb) -> np.ndarray:
    """Colours in [0, 1] as the uint8 buffer the viewers draw (3 bytes per vertex or face)."""
    return np.ascontiguousarray(np.rint(np.clip(np.asarray(rgb), 0.0, 1.0) * 255.0), dtype=np.uint8)


def _colormap(cmap: str):
    from matplotlib import colormaps

    return colormaps[cmap]


def colour_indices(values, lo: float, hi: float, cmap: str) -> np.ndarray | None:
    """Values as the rows of their colour map's table (one byte a vertex), as matplotlib picks them
    (:func:`mapwidget.viz.colors.to_rgb`: ``x = (v - lo) / (hi - lo)`` clipped, row ``int(x N)``,
    the last at 1); None for a table longer than 256 rows, which a byte cannot name."""
    n = _colormap(cmap).N
    if n > 256:
        return None
    x = np.clip((np.asarray(values, dtype=np.float64) - lo) / (hi - lo), 0.0, 1.0) * n
    x[x == n] = n - 1
    return np.ascontiguousarray(x.astype(np.int64), dtype=np.uint8)


def lut(cmap: str) -> np.ndarray:
    """A colour map's table, one RGB row of uint8 per entry (what an indexed pane is drawn with)."""
    table = _colormap(cmap)
    return colour_bytes(table(np.arange(table.N))[:, :3])


def _pane_colours(pane: Pane) -> tuple[np.ndarray, dict]:
    """A pane's colours as the viewer takes them: per face (RGB), indices into its colour map's
    table (a third of the bytes), or per vertex (RGB)."""
    if pane.face_rgb is not None:
        return colour_bytes(pane.face_rgb), {"faceted": True}
    if pane.rgb is None and pane.values is not None and pane.range is not None:
        cmap = pane.cmap or DEFAULT_CMAP
        indices = colour_indices(pane.values, *pane.range, cmap)
        if indices is not None:
            return indices, {"cmap": cmap}
    return colour_bytes(pane.vertex_rgb), {}


def cmaps_of(picture: Picture) -> set[str]:
    """The colour maps a picture's bar and its indexed panes need."""
    found = {picture.bar.cmap} if picture.bar.scaled and picture.bar.cmap else set()
    return found | {c["cmap"] for c in (_pane_colours(p)[1] for p in picture.panes) if "cmap" in c}


def _shown(x) -> float:
    # a number the viewer only writes out (to 3 digits) or plots: 6 significant digits, so that a
    # saved page does not change with round-off (BLAS threads) in the last bits
    return float(f"{float(x):.6g}")


def _chart(chart: Chart | None) -> dict | None:
    if chart is None:
        return None
    return {
        "kind": chart.kind,
        "values": [_shown(x) for x in chart.values],
        "selected": None if chart.selected is None else int(chart.selected),
        "title": chart.title,
        "xlabel": chart.xlabel,
        "ylabel": chart.ylabel,
    }


def shape_json(pane: Pane, sid: str, encode: Callable[[np.ndarray], Any]) -> dict:
    """A pane's shape in its view frame, as the viewer reads it (each array through ``encode``)."""
    positions = unit_frame(pane.shape.vertices, pane.frame)
    return {
        "id": sid,
        "name": pane.shape.name or "",
        "n": int(pane.shape.n_vertices),
        "positions": encode(np.ascontiguousarray(positions, dtype="<f4")),
        "normals": encode(np.ascontiguousarray(vertex_normals(positions, pane.shape.faces), dtype="<f4")),
        "index": encode(np.ascontiguousarray(pane.shape.faces.ravel(), dtype="<u4")),
    }


class Shapes:
    """The shapes the viewer is given, each once per pane and view frame, with the id it goes by."""

    def __init__(self) -> None:
        self.entries: dict[tuple, str] = {}

    @staticmethod
    def key(pane: Pane) -> tuple:
        # one canvas per pane and shape: side-by-side maps show one shape in several colours
        return (pane.id, id(pane.shape), np.asarray(pane.frame, dtype=np.float64).tobytes())

    def id(self, pane: Pane) -> str:
        """The id of the shape a pane shows (made the first time: the pane's id, made unique)."""
        key = self.key(pane)
        if key not in self.entries:
            used = set(self.entries.values())
            self.entries[key] = pane.id if pane.id not in used else f"{pane.id}~{len(self.entries)}"
        return self.entries[key]


def picture_json(picture: Picture, shape_of: Callable[[Pane], str], encode: Callable[[np.ndarray], Any]) -> dict:
    """A picture as the viewer reads it: per pane the shape it shows (``shape_of``), its colours
    (uint8 RGB, or bytes naming rows of a colour map's table, through ``encode``), labels and marks; the bar, notes, readout, legend, chart and columns."""
    panes = []
    for pane in picture.panes:
        colours, kind = _pane_colours(pane)
        panes.append(
            {
                "shape": shape_of(pane),
                "title": pane.title,
                "label": pane.label,
                "faceted": False,
                **kind,
                "colors": encode(colours),
                "marks": [int(x) for x in pane.marks],
                "mark_colors": [hex_colour(c) for c in pane.mark_rgb],
                "picked": pane.picked,
                "pickable": pane.pickable,
            }
        )
    index = {pane.id: i for i, pane in enumerate(picture.panes)}
    bar: dict[str, Any] = {"label": picture.bar.label}
    if picture.bar.scaled and picture.bar.range is not None:
        bar.update(cmap=picture.bar.cmap, lo=_shown(picture.bar.range[0]), hi=_shown(picture.bar.range[1]))
    return {
        "title": picture.title,
        "group": picture.group,
        "view": picture.view,
        "panes": panes,
        "bar": bar,
        "notes": list(picture.notes),
        "readout": list(picture.readout),
        "legend": [[text, hex_colour(rgb)] for text, rgb in picture.legend],
        "chart": _chart(picture.chart),
        "columns": [
            {
                "name": c.name,
                "panes": [index[p] for p in c.panes],
                "notes": list(c.notes),
                "readout": list(c.readout),
                "legend": [[text, hex_colour(rgb)] for text, rgb in c.legend],
            }
            for c in picture.columns
        ],
    }


def setup_json(panes: int) -> dict:
    """What every viewer is set up with: canvas size (by the number of panes), camera, theme."""
    return {
        "canvas": [300, 270] if panes > 2 else [420, 380],
        "camera": {"fov": FOV, "view": list(VIEW), "distance": float(np.linalg.norm(camera_position()))},
        "theme": THEME.to_json(),
    }
