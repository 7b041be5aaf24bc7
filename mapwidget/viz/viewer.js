// The viewer of mapwidget's pictures: an ES module (mapwidget/viz/viewer.py inlines three.js before
// it, as `THREE`). It draws the pictures mapwidget.viz.display composes: one WebGL canvas per shape,
// orbit cameras that turn together, the colour bar, the notes, the readout, the chart and the marks,
// in the look of the theme (mapwidget.viz.theme.THEME).
//
// - createViewer(root, setup, hooks): the drawing, for any host.
// - mountPage(data, root): the offline page (mapwidget.viz.html): a menu over the page's pictures.
// - mountFigures(): every figure of a page that holds several (the docs' tutorials).
// - render({model, el}) (the default export): the live widget (mapwidget.viz.live.LiveView, an
//   anywidget): shapes, colours and text arrive as traits, picks and camera moves go back.
//
// Names from files are set as text (textContent), never parsed as markup.

// An array as a host gives it (a base64 string in a page, a DataView or ArrayBuffer from a widget
// host) as a typed array of `Type`.
function typed(value, Type) {
  if (value instanceof Type) return value;
  let bytes;
  if (typeof value === "string") bytes = Uint8Array.from(atob(value), (c) => c.charCodeAt(0));
  else if (value instanceof ArrayBuffer) bytes = new Uint8Array(value);
  else if (ArrayBuffer.isView(value)) bytes = new Uint8Array(value.buffer, value.byteOffset, value.byteLength);
  else throw new Error("mapwidget: an array of an unknown kind: " + Object.prototype.toString.call(value));
  // a copy: a view's offset need not be aligned for Float32Array and Uint32Array
  return new Type(bytes.slice().buffer);
}

// Multisampling, except where WebGL is drawn in software (SwiftShader, llvmpipe: headless browsers,
// machines without a GPU), where it triples the time of a frame; read once, from a probe context.
let multisample = null;
function antialias() {
  if (multisample === null) {
    const gl = document.createElement("canvas").getContext("webgl");
    const info = gl && gl.getExtension("WEBGL_debug_renderer_info");
    const name = info ? String(gl.getParameter(info.UNMASKED_RENDERER_WEBGL)) : "";
    multisample = !/swiftshader|llvmpipe|software/i.test(name);
    const lose = gl && gl.getExtension("WEBGL_lose_context");
    if (lose) lose.loseContext();
  }
  return multisample;
}

function element(tag, className, parent) {
  const e = document.createElement(tag);
  if (className) e.className = className;
  if (parent) parent.appendChild(e);
  return e;
}

function writeLines(box, texts, colour) {
  for (const text of texts) {
    const line = element("div", "", box);
    line.textContent = text;
    if (colour) line.style.color = colour;
  }
}

function writeLegend(box, entries) {
  for (const [text, colour] of entries) {
    const line = element("div", "", box);
    const swatch = element("span", "", line);
    swatch.textContent = "\u25a0 ";
    swatch.style.color = colour;
    line.appendChild(document.createTextNode(text));
  }
}

const STYLE = `
.mw-root { font-family: sans-serif; color: #222; }
.mw-row { display: flex; gap: 10px; align-items: flex-start; flex-wrap: wrap; }
.mw-column { display: flex; flex-direction: column; gap: 4px; }
.mw-view canvas { display: block; cursor: grab; }
.mw-label { font-size: 13px; margin: 4px 0; max-width: 420px; }
.mw-notes { font-size: 12px; margin: 2px 0; }
.mw-readout { font-size: 12px; margin: 6px 0; line-height: 1.4; }
.mw-bar { display: flex; align-items: center; gap: 6px; font-size: 12px; margin: 8px 0; }
.mw-strip { display: flex; gap: 12px; align-items: center; font-size: 13px; margin: 6px 0; flex-wrap: wrap; }
`;

// The viewer in `root`. `setup`: {theme, canvas: [w, h], camera: {fov, view, distance}, luts:
// {cmap: 256 RGB rows}, ids: give the page's elements ids}. `hooks`: onPick(vertex),
// onOrbit([theta, phi, dist]), onRequest(name, value), each optional.
export function createViewer(root, setup, hooks = {}) {
  const theme = setup.theme;
  const ids = !!setup.ids;
  const luts = {};
  const [W, H] = setup.canvas;
  // each shape is centred and scaled to radius 1: from this distance its bounding sphere fits the
  // canvas with a margin whichever way the orbit turns it (the narrower field of view decides);
  // the field of view, the first view and its distance are mapwidget.viz.camera's
  const FOV = setup.camera.fov, half = (FOV / 2) * Math.PI / 180;
  const narrow = Math.atan(Math.tan(half) * Math.min(1, W / H));
  const fit = (setup.camera.distance * Math.sin(half)) / Math.sin(narrow);
  const [elevation, azimuth] = setup.camera.view.map((deg) => (deg * Math.PI) / 180);
  const shared = { theta: azimuth, phi: Math.PI / 2 - elevation, dist: fit };
  let linked = true, wireframe = false;
  // three.js r155+ lights physically: the theme's legacy intensities times π give the same light;
  // and, as pythreejs' three.js (r97) did, colours are drawn as given: no colour management, no
  // sRGB output (otherwise every colour shows paler here than in the pythreejs widget)
  const light = (x) => x * Math.PI;
  THREE.ColorManagement.enabled = false;
  const grey = Math.round(255 * theme.placeholder);

  root.classList.add("mw-root");
  // the style inside the root: a host may draw widgets in a shadow root (marimo), where the
  // document's styles do not reach
  element("style", "", root).textContent = STYLE;
  const named = (e, id) => { if (ids) e.id = id; return e; };
  const strip = element("div", "mw-strip", root);
  const notes = named(element("div", "mw-notes", root), "notes");
  const row = named(element("div", "mw-row", root), "panes");
  const bar = element("div", "mw-bar", root);
  const lo = named(element("span", "", bar), "lo");
  const colorbar = named(element("canvas", "", bar), "colorbar");
  colorbar.width = 420; colorbar.height = 16;
  const hi = named(element("span", "", bar), "hi");
  const barLabel = named(element("span", "", bar), "barlabel");
  const readout = named(element("div", "mw-readout", root), "readout");
  const chartBox = element("div", "mw-chart");
  const chartTitle = element("div", "mw-label", chartBox);
  const chartCanvas = named(element("canvas", "", chartBox), "chart");
  chartCanvas.width = 360; chartCanvas.height = 260;
  let views = {};
  let shown = new Set(); // the shapes of the picture shown (a widget draws before it is attached)
  let picture = null;
  let draws = 0;

  function orbitOf(v) { return linked ? shared : v.orbit; }

  function makeView(shape) {
    const box = element("div", "mw-view");
    const label = named(element("div", "mw-label", box), "label-" + shape.id);
    const canvas = named(element("canvas", "", box), "canvas-" + shape.id);
    canvas.dataset.shape = shape.id;
    canvas.width = W; canvas.height = H;
    canvas.style.background = theme.background;
    const renderer = new THREE.WebGLRenderer({ canvas: canvas, antialias: antialias(), preserveDrawingBuffer: true });
    renderer.outputColorSpace = THREE.LinearSRGBColorSpace;
    renderer.setClearColor(new THREE.Color(theme.background), 1);
    const scene = new THREE.Scene();
    const geometry = new THREE.BufferGeometry();
    const positions = typed(shape.positions, Float32Array);
    const index = typed(shape.index, Uint32Array);
    geometry.setAttribute("position", new THREE.BufferAttribute(positions, 3));
    geometry.setAttribute("normal", new THREE.BufferAttribute(typed(shape.normals, Float32Array), 3));
    const colors = new THREE.BufferAttribute(new Uint8Array(3 * shape.n).fill(grey), 3, true);
    geometry.setAttribute("color", colors);
    geometry.setIndex(new THREE.BufferAttribute(index, 1));
    const material = new THREE.MeshLambertMaterial({ vertexColors: true, side: THREE.DoubleSide });
    const mesh = new THREE.Mesh(geometry, material);
    scene.add(mesh);
    const edges = new THREE.Mesh(geometry, new THREE.MeshBasicMaterial({
      color: new THREE.Color(theme.wireframe), wireframe: true, transparent: true, opacity: theme.wireframe_opacity,
    }));
    edges.visible = wireframe;
    scene.add(edges);
    const sky = new THREE.HemisphereLight(new THREE.Color(theme.sky), new THREE.Color(theme.ground), light(theme.hemisphere));
    sky.position.set(...theme.sky_position);
    scene.add(sky);
    scene.add(new THREE.AmbientLight(0xffffff, light(theme.ambient)));
    const points = new THREE.Points(
      new THREE.BufferGeometry(),
      new THREE.PointsMaterial({ size: theme.point_size, sizeAttenuation: false, vertexColors: true })
    );
    points.visible = false;
    scene.add(points);
    const marker = new THREE.Mesh(
      new THREE.SphereGeometry(theme.marker_radius, 12, 8),
      new THREE.MeshLambertMaterial({ color: new THREE.Color(theme.marker) })
    );
    marker.visible = false;
    scene.add(marker);
    const camera = new THREE.PerspectiveCamera(FOV, W / H, 0.01, 100);
    const v = {
      renderer, scene, camera, colors, box, label, shape, mesh, material, edges, positions, index, points,
      marker, canvas, faceted: null, pickable: false, orbit: { ...shared },
    };
    views[shape.id] = v;
    let drag = null, moved = false;
    canvas.addEventListener("pointerdown", (e) => {
      drag = [e.clientX, e.clientY]; moved = false; canvas.setPointerCapture(e.pointerId);
    });
    canvas.addEventListener("pointerup", () => {
      drag = null;
      if (moved && hooks.onOrbit) { const o = orbitOf(v); hooks.onOrbit([o.theta, o.phi, o.dist]); }
    });
    canvas.addEventListener("pointermove", (e) => {
      if (!drag) return;
      const o = orbitOf(v);
      o.theta -= 0.01 * (e.clientX - drag[0]);
      o.phi = Math.min(3.1, Math.max(0.05, o.phi - 0.01 * (e.clientY - drag[1])));
      drag = [e.clientX, e.clientY]; moved = true;
      renderAll();
    });
    canvas.addEventListener("wheel", (e) => {
      e.preventDefault();
      const o = orbitOf(v);
      o.dist = Math.min(5 * fit, Math.max(1.2, o.dist * (e.deltaY > 0 ? 1.1 : 0.9)));
      renderAll();
    }, { passive: false });
    canvas.addEventListener("dblclick", (e) => {
      if (!v.pickable || !hooks.onPick) return;
      const vertex = pick(v, e);
      if (vertex !== null) hooks.onPick(vertex);
    });
  }

  // the vertex of the face under the pointer nearest to where the ray meets it
  function pick(v, e) {
    const rect = v.canvas.getBoundingClientRect();
    const ndc = new THREE.Vector2(((e.clientX - rect.left) / rect.width) * 2 - 1, -((e.clientY - rect.top) / rect.height) * 2 + 1);
    const ray = new THREE.Raycaster();
    ray.setFromCamera(ndc, v.camera);
    const hit = ray.intersectObject(v.mesh, false)[0];
    if (!hit) return null;
    let best = null, distance = Infinity;
    for (const corner of [hit.face.a, hit.face.b, hit.face.c]) {
      const p = new THREE.Vector3(v.positions[3 * corner], v.positions[3 * corner + 1], v.positions[3 * corner + 2]);
      const d = p.distanceTo(hit.point);
      if (d < distance) { distance = d; best = corner; }
    }
    return best;
  }

  function dispose(v) {
    v.renderer.dispose();
    v.renderer.forceContextLoss();
    v.box.remove();
  }

  function renderAll() {
    for (const id of shown) {
      const v = views[id];
      if (!v) continue;
      const o = orbitOf(v);
      v.camera.position.set(
        o.dist * Math.sin(o.phi) * Math.sin(o.theta),
        o.dist * Math.cos(o.phi),
        o.dist * Math.sin(o.phi) * Math.cos(o.theta)
      );
      v.camera.lookAt(0, 0, 0);
      v.renderer.render(v.scene, v.camera);
    }
    // how many times the viewer has drawn: what a test (or a script driving it) waits on
    draws += 1;
    root.dataset.draws = String(draws);
  }

  function paint(v, pane) {
    let rgb = typed(pane.colors, Uint8Array);
    if (pane.cmap !== undefined) {
      // a byte a vertex, each naming a row of the colour map's table
      const lut = luts[pane.cmap], expanded = new Uint8Array(3 * rgb.length);
      for (let i = 0; i < rgb.length; i++) {
        const j = 3 * rgb[i];
        expanded[3 * i] = lut[j]; expanded[3 * i + 1] = lut[j + 1]; expanded[3 * i + 2] = lut[j + 2];
      }
      rgb = expanded;
    }
    if (pane.faceted) {
      // one colour per face: a copy of the mesh with corners of its own, made on first use
      if (!v.faceted) {
        v.faceted = new THREE.Mesh(v.mesh.geometry.toNonIndexed(), v.material);
        v.scene.add(v.faceted);
      }
      const corner = v.faceted.geometry.getAttribute("color");
      for (let f = 0; f < rgb.length / 3; f++)
        for (let c = 0; c < 3; c++) for (let j = 0; j < 3; j++) corner.array[9 * f + 3 * c + j] = rgb[3 * f + j];
      corner.needsUpdate = true;
    } else {
      v.colors.array.set(rgb);
      v.colors.needsUpdate = true;
    }
    v.mesh.visible = !pane.faceted;
    if (v.faceted) v.faceted.visible = !!pane.faceted;
    const at = (i) => [v.positions[3 * i], v.positions[3 * i + 1], v.positions[3 * i + 2]];
    if (pane.marks.length) {
      const xyz = new Float32Array(pane.marks.flatMap(at));
      const colour = new Float32Array(pane.mark_colors.flatMap((c) => new THREE.Color(c).toArray()));
      v.points.geometry.setAttribute("position", new THREE.BufferAttribute(xyz, 3));
      v.points.geometry.setAttribute("color", new THREE.BufferAttribute(colour, 3));
    }
    v.points.visible = pane.marks.length > 0;
    v.marker.visible = pane.picked !== null && pane.picked !== undefined;
    if (v.marker.visible) v.marker.position.set(...at(pane.picked));
    v.pickable = !!pane.pickable;
    v.label.textContent = pane.title + (pane.label ? " \u2014 " + pane.label : "");
  }

  function drawBar(spec) {
    const g = colorbar.getContext("2d");
    g.clearRect(0, 0, colorbar.width, colorbar.height);
    const scaled = spec.cmap !== undefined && luts[spec.cmap] !== undefined;
    colorbar.style.visibility = scaled ? "visible" : "hidden";
    lo.textContent = scaled ? spec.lo.toPrecision(3) : "";
    hi.textContent = scaled ? spec.hi.toPrecision(3) : "";
    barLabel.textContent = spec.label;
    if (!scaled) return;
    const lut = luts[spec.cmap], rows = lut.length / 3;
    for (let x = 0; x < colorbar.width; x++) {
      const j = 3 * Math.round(((rows - 1) * x) / (colorbar.width - 1));
      g.fillStyle = "rgb(" + lut[j] + "," + lut[j + 1] + "," + lut[j + 2] + ")";
      g.fillRect(x, 0, 1, colorbar.height);
    }
  }

  function drawChart(chart) {
    chartBox.style.display = chart ? "" : "none";
    if (!chart) return;
    chartTitle.textContent = chart.title.replace("\n", " ");
    const s = chart.values, c = chartCanvas, g = c.getContext("2d");
    const pad = 34, w = c.width - pad - 8, h = c.height - pad - 8;
    const bars = chart.kind === "bars";
    const low = bars ? 0 : Math.min(...s, 1) * 0.95, high = Math.max(...s, 1) * 1.05;
    const X = (i) => pad + (s.length > 1 ? (w * i) / (s.length - 1) : w / 2);
    const Y = (v) => 8 + h - (h * (v - low)) / (high - low);
    g.clearRect(0, 0, c.width, c.height);
    g.strokeStyle = theme.reference; g.setLineDash([4, 3]);
    g.beginPath(); g.moveTo(pad, Y(1)); g.lineTo(pad + w, Y(1)); g.stroke(); g.setLineDash([]);
    if (bars) {
      const width = Math.max(2, (0.7 * w) / s.length);
      s.forEach((v, i) => {
        g.fillStyle = i === chart.selected ? theme.highlight : theme.bar;
        g.fillRect(X(i) - width / 2, Y(v), width, Y(0) - Y(v));
      });
    } else {
      g.strokeStyle = theme.trace; g.beginPath();
      s.forEach((v, i) => (i ? g.lineTo(X(i), Y(v)) : g.moveTo(X(i), Y(v)))); g.stroke();
      s.forEach((v, i) => {
        g.fillStyle = v >= 1 ? theme.stretch : theme.shrink;
        g.beginPath(); g.arc(X(i), Y(v), 3, 0, 2 * Math.PI); g.fill();
      });
      if (chart.selected !== null && chart.selected !== undefined) {
        g.strokeStyle = theme.selection; g.lineWidth = 1.5;
        g.beginPath(); g.arc(X(chart.selected), Y(s[chart.selected]), 7, 0, 2 * Math.PI); g.stroke(); g.lineWidth = 1;
      }
    }
    g.fillStyle = "#333"; g.font = "11px sans-serif";
    g.fillText(high.toFixed(2), 2, 14); g.fillText(low.toFixed(2), 2, 8 + h);
    g.fillText(chart.xlabel + ": " + (bars ? "0 .. " + (s.length - 1) : "1 .. " + s.length), pad, c.height - 6);
  }

  // the panes of a row side by side: narrower than their canvases where the host's column is
  // (marimo's is about 700 px), drawn at full resolution and shown smaller
  function fitPanes() {
    if (!picture) return;
    const across = picture.columns.length || picture.panes.length;
    const room = root.clientWidth;
    if (room < 100) return; // not laid out yet
    const scale = Math.max(0.25, Math.min(1, (room - 12 * across) / (across * W)));
    for (const id of shown) {
      const v = views[id];
      if (!v) continue;
      v.canvas.style.width = scale < 1 ? Math.floor(scale * W) + "px" : "";
      v.canvas.style.height = scale < 1 ? Math.floor(scale * H) + "px" : "";
    }
  }
  if (typeof ResizeObserver !== "undefined") new ResizeObserver(fitPanes).observe(root);

  let layout = "";
  function show(pic) {
    picture = pic;
    shown = new Set(pic.panes.map((pane) => pane.shape));
    const boxes = pic.panes.map((pane) => {
      const v = views[pane.shape];
      paint(v, pane);
      return v.box;
    });
    // the canvases stay in the page while the layout is the same (moving a WebGL canvas
    // costs its compositing layer); the columns' text is written again
    const next = JSON.stringify([pic.panes.map((p) => p.shape), pic.columns]);
    if (next === layout && !pic.columns.length) {
      redrawText(pic);
      return;
    }
    layout = next;
    row.replaceChildren();
    if (pic.columns.length) {
      for (const column of pic.columns) {
        const box = element("div", "mw-column", row);
        element("b", "", box).textContent = column.name;
        writeLines(element("div", "mw-notes", box), column.notes, theme.note);
        for (const p of column.panes) box.appendChild(boxes[p]);
        const text = element("div", "mw-readout", box);
        writeLines(text, column.readout);
        writeLegend(text, column.legend);
      }
    } else {
      for (const box of boxes) row.appendChild(box);
    }
    row.appendChild(chartBox);
    // sizes are read only when the layout changes (a read forces the host page's layout)
    fitPanes();
    redrawText(pic);
  }

  function redrawText(pic) {
    notes.replaceChildren();
    writeLines(notes, pic.notes, theme.note);
    readout.replaceChildren();
    writeLines(readout, pic.readout);
    writeLegend(readout, pic.legend);
    drawBar(pic.bar);
    drawChart(pic.chart);
    renderAll();
  }

  function setStrip(entries) {
    strip.replaceChildren();
    strip.style.display = entries && entries.length ? "" : "none";
    for (const entry of entries || []) {
      const label = element("label", "", strip);
      label.appendChild(document.createTextNode(entry.label + " "));
      let input;
      if (entry.options) {
        input = element("select", "", label);
        for (const [value, text] of entry.options) {
          const option = element("option", "", input);
          option.value = JSON.stringify(value);
          option.textContent = text;
        }
        input.value = JSON.stringify(entry.value);
      } else {
        input = element("input", "", label);
        Object.assign(input, { type: "number", min: entry.min, max: entry.max, step: 1, value: entry.value });
        input.style.width = "4em";
      }
      input.dataset.name = entry.name;
      input.addEventListener("change", () => {
        const value = entry.options ? JSON.parse(input.value) : Number(input.value);
        if (hooks.onRequest) hooks.onRequest(entry.name, value);
      });
    }
  }

  return {
    setShapes(shapes) {
      for (const id in views) dispose(views[id]);
      views = {};
      layout = "";
      shapes.forEach(makeView);
      if (picture) show(picture);
    },
    setLuts(given) {
      for (const name in given) luts[name] = typed(given[name], Uint8Array);
    },
    show,
    setStrip,
    setOrbit(orbit) {
      if (!orbit || orbit.length !== 3) return;
      [shared.theta, shared.phi, shared.dist] = orbit;
      renderAll();
    },
    setLinked(on) {
      if (linked && !on) for (const id in views) views[id].orbit = { ...shared };
      linked = !!on;
      renderAll();
    },
    setWireframe(on) {
      wireframe = !!on;
      for (const id in views) views[id].edges.visible = wireframe;
      renderAll();
    },
    views: () => views,
    render: renderAll,
    destroy() {
      for (const id in views) dispose(views[id]);
      views = {};
      root.replaceChildren();
    },
  };
}

// The offline page: the data of mapwidget.viz.html.page_data (in the JSON element with id "data"),
// drawn in `root`: the whole page (the body, whose elements get ids for the page's tests), or one
// figure of a page that holds several (mountFigures).
export function mountPage(data, root = document.body) {
  const whole = root === document.body;
  const title = element(whole ? "h2" : "div", whole ? "" : "mw-label", root);
  if (whole) {
    title.id = "title";
    document.title = data.title;
  }
  title.textContent = data.title;
  // the root's count of draws is what the page's tests wait on
  const viewer = createViewer(root, { ...data, ids: whole });
  viewer.setLuts(data.luts);
  viewer.setShapes(data.shapes);
  const controls = element("div", "mw-strip", root);
  const label = element("label", "", controls);
  label.appendChild(document.createTextNode("show "));
  const menu = element("select", "", label);
  if (whole) {
    controls.id = "controls";
    menu.id = "which";
  }
  element("span", "", controls).textContent = "drag to turn the shapes together, wheel to zoom";
  const groups = {};
  data.pictures.forEach((pic, i) => {
    if (!(pic.group in groups)) {
      groups[pic.group] = element("optgroup", "", menu);
      groups[pic.group].label = pic.group;
    }
    const option = element("option", "", groups[pic.group]);
    option.value = String(i);
    option.textContent = pic.title;
  });
  menu.value = String(data.start);
  menu.addEventListener("change", () => viewer.show(data.pictures[Number(menu.value)]));
  viewer.show(data.pictures[data.start]);
  return viewer;
}

// Every figure of a page that is not drawn yet (mapwidget.viz.html.figure: the docs' tutorials): a
// <div class="mapwidget-figure"> holding its page data in a JSON script and its PNG, which stays
// where WebGL is missing and is hidden once the figure draws. The viewer is loaded once per page.
export function mountFigures(scope = document) {
  const viewers = [];
  for (const box of scope.querySelectorAll(".mapwidget-figure:not([data-mounted])")) {
    box.dataset.mounted = "1";
    const data = JSON.parse(box.querySelector('script[type="application/json"]').textContent);
    const root = element("div", "mw-figure", box);
    try {
      viewers.push(mountPage(data, root));
      for (const img of box.querySelectorAll("img.mw-fallback")) img.hidden = true;
    } catch (error) {
      root.remove(); // no WebGL here: the PNG stays
      console.warn("mapwidget: a figure is shown as its PNG:", error);
    }
  }
  return viewers;
}

// The live widget (anywidget): the traits of mapwidget.viz.live.LiveView.
function render({ model, el }) {
  const viewer = createViewer(el, model.get("setup"), {
    onPick(vertex) { model.set("picked", vertex); model.save_changes(); },
    onOrbit(orbit) { model.set("orbit", orbit); model.save_changes(); },
    onRequest(name, value) {
      model.set("request", { name, value, n: (model.get("request").n || 0) + 1 });
      model.save_changes();
    },
  });
  el.__mapwidget = viewer; // for scripts and benchmarks driving the page
  let queued = false;
  // a picture and its colours arrive together: draw once, after both
  function draw() {
    if (queued) return;
    queued = true;
    queueMicrotask(() => {
      queued = false;
      const pic = model.get("picture");
      if (!pic || !pic.panes) return;
      const colors = model.get("colors");
      viewer.show({ ...pic, panes: pic.panes.map((pane, i) => ({ ...pane, colors: colors[i] })) });
    });
  }
  viewer.setLuts(model.get("luts"));
  viewer.setShapes(model.get("shapes"));
  viewer.setStrip(model.get("strip"));
  viewer.setLinked(model.get("linked"));
  viewer.setWireframe(model.get("wireframe"));
  viewer.setOrbit(model.get("orbit"));
  draw();
  const on = (name, act) => model.on("change:" + name, act);
  on("shapes", () => { viewer.setShapes(model.get("shapes")); draw(); });
  on("luts", () => { viewer.setLuts(model.get("luts")); draw(); });
  on("picture", draw);
  on("colors", draw);
  on("strip", () => viewer.setStrip(model.get("strip")));
  on("linked", () => viewer.setLinked(model.get("linked")));
  on("wireframe", () => viewer.setWireframe(model.get("wireframe")));
  on("orbit", () => viewer.setOrbit(model.get("orbit")));
  return () => viewer.destroy();
}

export default { render };
