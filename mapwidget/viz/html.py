"""One self-contained HTML file of an analysis: both shapes in WebGL, offline.

three.js (r160, MIT, vendored from the npm package ``three`` with its licence
in ``vendor/``) and a small viewer are inlined, the data are embedded as
base64 typed arrays, and nothing is fetched: the page works from ``file://``
without a network. Names from files are set as text (``textContent``), never
parsed as markup.

The page offers what the inspector's main view does: both shapes under one
colour scale with its bar, linked orbit cameras (drag to turn, wheel to zoom),
a menu over the top and bottom indicators with their singular values, the
global view (XYZ colour transfer) and the singular-value plot.
"""

from __future__ import annotations

import base64
import html
import json
import os
from importlib import resources

import numpy as np

from ..analysis import MapAnalysis
from ..geometry import vertex_normals
from .camera import checked_up, unit_frame, up_axis
from .colors import DEFAULT_CMAP
from .deps import require
from .display import global_paint, indicator_paint, indicator_position, needs_shapes

__all__ = ["save_html", "DEFAULT_FUNCTIONS"]

#: Indicators written from each end of the spectrum (stretch and shrink).
DEFAULT_FUNCTIONS = 5
_THREE_WARNING = 'console.warn(\'Scripts "build/three.js" and "build/three.min.js" are deprecated'


def _b64(array, dtype):
    return base64.b64encode(np.ascontiguousarray(array, dtype=dtype).tobytes()).decode("ascii")


def _three_js():
    code = (resources.files("mapwidget.viz") / "vendor" / "three.min.js").read_text(encoding="utf-8")
    # r160's classic build announces its own deprecation on the console; the page should be quiet
    if code.startswith(_THREE_WARNING):
        code = "void 0" + code[code.index("),") + 1 :]
    return code


def _shape_data(shape, up):
    positions = unit_frame(shape.vertices, up)
    return {
        "name": shape.name or "",
        "n": int(shape.n_vertices),
        "positions": _b64(positions, "<f4"),
        "normals": _b64(vertex_normals(positions, shape.faces), "<f4"),
        "index": _b64(shape.faces.ravel(), "<u4"),
    }


def page(
    analysis: MapAnalysis,
    *,
    n_functions: int = DEFAULT_FUNCTIONS,
    cmap: str = DEFAULT_CMAP,
    index: int = 0,
    up: str | None = None,
) -> str:
    """The HTML text of :func:`save_html`."""
    source, target = needs_shapes(analysis, "save_html")
    if analysis.map is None:
        raise ValueError("save_html needs the point map for its global view (an analysis from analyze_map)")
    up = up_axis(source, target) if up is None else checked_up(up)
    colormaps = require("matplotlib", "save_html").colormaps
    start = indicator_position(analysis, index)
    r = min(int(n_functions), analysis.k)
    positions = list(dict.fromkeys([*range(r), *range(analysis.k - 1, analysis.k - 1 - r, -1)]))
    functions = []
    for j in positions:
        paint = indicator_paint(analysis, j, cmap=cmap)
        assert paint.range is not None
        lo, hi = paint.range
        end = "stretch" if analysis.singular_values[j] >= 1 else "shrink"
        functions.append(
            {
                "label": f"{end}: #{j + 1}, s = {analysis.singular_values[j]:.3f}",
                "position": j,
                "source_label": paint.source_label,
                "target_label": paint.target_label,
                "lo": lo,
                "hi": hi,
                "source": _b64(paint.source, "<f4"),
                "target": _b64(paint.target, "<f4"),
            }
        )
    xyz = global_paint(analysis)
    src_rgb, tgt_rgb = xyz.colors()
    lut = np.rint(colormaps[cmap](np.linspace(0, 1, 256))[:, :3] * 255)
    data = {
        "title": f"{source.name or 'source'} -> {target.name or 'target'}",
        "k": analysis.k,
        "operator": analysis.operator,
        "singular_values": [float(x) for x in analysis.singular_values],
        "source": _shape_data(source, up),
        "target": _shape_data(target, up),
        "functions": functions,
        "selected": positions.index(start) if start in positions else 0,
        "xyz": {"source": _b64(np.rint(src_rgb * 255), "u1"), "target": _b64(np.rint(tgt_rgb * 255), "u1")},
        "lut": _b64(lut, "u1"),
        "cmap": cmap,
    }
    # JSON inside <script>: "<" escaped so that no name can close the element
    payload = json.dumps(data).replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")
    title = html.escape(data["title"])
    return _TEMPLATE.format(title=title, three=_three_js(), data=payload, viewer=_VIEWER)


def save_html(
    analysis: MapAnalysis,
    path: str | os.PathLike,
    *,
    n_functions: int = DEFAULT_FUNCTIONS,
    cmap: str = DEFAULT_CMAP,
    index: int = 0,
    up: str | None = None,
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
        A matplotlib colour map, sampled into the page.
    index : int
        The indicator shown first (0 = top stretch, -1 = top shrink).
    up : str, optional
        The shapes' up axis (:data:`mapwidget.viz.camera.UP_AXES`); default
        detected (:func:`mapwidget.viz.camera.up_axis`).
    """
    folder = os.path.dirname(os.path.abspath(os.fspath(path)))
    if not os.path.isdir(folder):
        raise ValueError(f"cannot write {path}: the folder {folder} does not exist")
    text = page(analysis, n_functions=n_functions, cmap=cmap, index=index, up=up)
    tmp = f"{os.fspath(path)}.partial"
    with open(tmp, "w", encoding="utf-8") as fh:
        fh.write(text)
    os.replace(tmp, path)


_TEMPLATE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{title}</title>
<style>
body {{ font-family: sans-serif; margin: 16px; color: #222; }}
.row {{ display: flex; gap: 12px; align-items: flex-start; flex-wrap: wrap; }}
.view canvas {{ background: #e9ebef; display: block; cursor: grab; }}
.label {{ font-size: 13px; margin: 4px 0; }}
#bar {{ display: flex; align-items: center; gap: 6px; font-size: 12px; margin: 8px 0; }}
#controls {{ font-size: 13px; display: flex; gap: 16px; align-items: center; }}
</style></head>
<body>
<h2 id="title"></h2>
<div class="row">
  <div class="view"><div class="label" id="label-source"></div><canvas id="canvas-source" width="420" height="380"></canvas></div>
  <div class="view"><div class="label" id="label-target"></div><canvas id="canvas-target" width="420" height="380"></canvas></div>
  <div><div class="label">singular values</div><canvas id="sv" width="360" height="260"></canvas></div>
</div>
<div id="bar"><span id="lo"></span><canvas id="colorbar" width="420" height="16"></canvas><span id="hi"></span>
<span id="barlabel"></span></div>
<div id="controls">
  <label>indicator <select id="which"></select></label>
  <label><input type="checkbox" id="global"> global view (XYZ colour transfer)</label>
  <span>drag to turn both shapes, wheel to zoom</span>
</div>
<script>{three}</script>
<script type="application/json" id="data">{data}</script>
<script>{viewer}</script>
</body></html>
"""

_VIEWER = r"""
(function () {
  "use strict";
  const data = JSON.parse(document.getElementById("data").textContent);
  function decode(b64, Type) {
    const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
    return new Type(bytes.buffer);
  }
  const lut = decode(data.lut, Uint8Array);
  const orbit = { theta: 0.37, phi: 1.28, dist: 2.9 };
  const views = {};
  function makeView(role) {
    const shape = data[role];
    const canvas = document.getElementById("canvas-" + role);
    const renderer = new THREE.WebGLRenderer({ canvas: canvas, antialias: true, preserveDrawingBuffer: true });
    renderer.setClearColor(0xe9ebef, 1);
    const scene = new THREE.Scene();
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute("position", new THREE.BufferAttribute(decode(shape.positions, Float32Array), 3));
    geometry.setAttribute("normal", new THREE.BufferAttribute(decode(shape.normals, Float32Array), 3));
    const colors = new THREE.BufferAttribute(new Uint8Array(3 * shape.n).fill(204), 3, true);
    geometry.setAttribute("color", colors);
    geometry.setIndex(new THREE.BufferAttribute(decode(shape.index, Uint32Array), 1));
    const material = new THREE.MeshLambertMaterial({ vertexColors: true, side: THREE.DoubleSide });
    scene.add(new THREE.Mesh(geometry, material));
    scene.add(new THREE.HemisphereLight(0xffffff, 0x1a1a1a, 2.8));
    scene.add(new THREE.AmbientLight(0xffffff, 0.45));
    const camera = new THREE.PerspectiveCamera(36, canvas.width / canvas.height, 0.01, 100);
    views[role] = { renderer, scene, camera, colors, n: shape.n };
    let drag = null;
    canvas.addEventListener("pointerdown", (e) => { drag = [e.clientX, e.clientY]; canvas.setPointerCapture(e.pointerId); });
    canvas.addEventListener("pointerup", () => { drag = null; });
    canvas.addEventListener("pointermove", (e) => {
      if (!drag) return;
      orbit.theta -= 0.01 * (e.clientX - drag[0]);
      orbit.phi = Math.min(3.1, Math.max(0.05, orbit.phi - 0.01 * (e.clientY - drag[1])));
      drag = [e.clientX, e.clientY];
      renderAll();
    });
    canvas.addEventListener("wheel", (e) => {
      e.preventDefault();
      orbit.dist = Math.min(20, Math.max(1.2, orbit.dist * (e.deltaY > 0 ? 1.1 : 0.9)));
      renderAll();
    }, { passive: false });
  }
  function renderAll() {
    for (const role of ["source", "target"]) {
      const v = views[role];
      v.camera.position.set(
        orbit.dist * Math.sin(orbit.phi) * Math.sin(orbit.theta),
        orbit.dist * Math.cos(orbit.phi),
        orbit.dist * Math.sin(orbit.phi) * Math.cos(orbit.theta)
      );
      v.camera.lookAt(0, 0, 0);
      v.renderer.render(v.scene, v.camera);
    }
  }
  function paint(role, values, lo, hi) {
    const out = views[role].colors.array;
    for (let i = 0; i < values.length; i++) {
      let t = (values[i] - lo) / (hi - lo);
      t = Math.min(1, Math.max(0, t));
      const j = 3 * Math.round(255 * t);
      out[3 * i] = lut[j]; out[3 * i + 1] = lut[j + 1]; out[3 * i + 2] = lut[j + 2];
    }
    views[role].colors.needsUpdate = true;
  }
  function paintRgb(role, rgb) {
    views[role].colors.array.set(rgb);
    views[role].colors.needsUpdate = true;
  }
  function drawBar(show) {
    const c = document.getElementById("colorbar");
    const g = c.getContext("2d");
    g.clearRect(0, 0, c.width, c.height);
    c.style.visibility = show ? "visible" : "hidden";
    for (let x = 0; x < c.width; x++) {
      const j = 3 * Math.round((255 * x) / (c.width - 1));
      g.fillStyle = "rgb(" + lut[j] + "," + lut[j + 1] + "," + lut[j + 2] + ")";
      g.fillRect(x, 0, 1, c.height);
    }
  }
  function drawSv(selected) {
    const s = data.singular_values;
    const c = document.getElementById("sv");
    const g = c.getContext("2d");
    const pad = 34, w = c.width - pad - 8, h = c.height - pad - 8;
    const lo = Math.min(...s, 1) * 0.95, hi = Math.max(...s, 1) * 1.05;
    const X = (i) => pad + (s.length > 1 ? (w * i) / (s.length - 1) : w / 2);
    const Y = (v) => 8 + h - (h * (v - lo)) / (hi - lo);
    g.clearRect(0, 0, c.width, c.height);
    g.strokeStyle = "#888"; g.setLineDash([4, 3]);
    g.beginPath(); g.moveTo(pad, Y(1)); g.lineTo(pad + w, Y(1)); g.stroke(); g.setLineDash([]);
    g.strokeStyle = "#bbb"; g.beginPath();
    s.forEach((v, i) => (i ? g.lineTo(X(i), Y(v)) : g.moveTo(X(i), Y(v)))); g.stroke();
    s.forEach((v, i) => {
      g.fillStyle = v >= 1 ? "#d62728" : "#1f77b4";
      g.beginPath(); g.arc(X(i), Y(v), 3, 0, 2 * Math.PI); g.fill();
    });
    if (selected !== null) {
      g.strokeStyle = "#000"; g.lineWidth = 1.5;
      g.beginPath(); g.arc(X(selected), Y(s[selected]), 7, 0, 2 * Math.PI); g.stroke(); g.lineWidth = 1;
    }
    g.fillStyle = "#333"; g.font = "11px sans-serif";
    g.fillText(hi.toFixed(2), 2, 14); g.fillText(lo.toFixed(2), 2, 8 + h);
    g.fillText("i = 1 .. " + s.length + " (k = " + data.k + ")", pad, c.height - 6);
  }
  function update() {
    const global = document.getElementById("global").checked;
    const f = data.functions[Number(document.getElementById("which").value)];
    if (global) {
      paintRgb("source", decode(data.xyz.source, Uint8Array));
      paintRgb("target", decode(data.xyz.target, Uint8Array));
      document.getElementById("lo").textContent = "";
      document.getElementById("hi").textContent = "";
      document.getElementById("barlabel").textContent = "global view: target XYZ as RGB, pulled back to the source";
      document.getElementById("label-source").textContent = "source M: " + data.source.name + " (XYZ of T(x))";
      document.getElementById("label-target").textContent = "target N: " + data.target.name + " (XYZ)";
      drawBar(false); drawSv(null);
    } else {
      paint("source", decode(f.source, Float32Array), f.lo, f.hi);
      paint("target", decode(f.target, Float32Array), f.lo, f.hi);
      document.getElementById("lo").textContent = f.lo.toPrecision(3);
      document.getElementById("hi").textContent = f.hi.toPrecision(3);
      document.getElementById("barlabel").textContent = f.target_label + " on N and " + f.source_label + " on M, one scale (" + data.cmap + ")";
      document.getElementById("label-source").textContent = "source M: " + data.source.name + " — " + f.source_label;
      document.getElementById("label-target").textContent = "target N: " + data.target.name + " — " + f.target_label;
      drawBar(true); drawSv(f.position);
    }
    renderAll();
  }
  document.getElementById("title").textContent = data.title + " (k = " + data.k + (data.operator === "area" ? "" : ", " + data.operator) + ")";
  document.title = data.title;
  const menu = document.getElementById("which");
  data.functions.forEach((f, i) => {
    const option = document.createElement("option");
    option.value = String(i);
    option.textContent = f.label;
    menu.appendChild(option);
  });
  menu.value = String(data.selected);
  makeView("source");
  makeView("target");
  menu.addEventListener("change", update);
  document.getElementById("global").addEventListener("change", update);
  update();
})();
"""
