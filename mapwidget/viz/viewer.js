// The viewer of mapwidget's pictures (mapwidget/viz/html.py inlines it after three.js and the
// page's data, the JSON element with id "data"). It draws a list of pictures, as
// mapwidget.viz.display composed them: one WebGL canvas per shape, orbit cameras that turn
// together, the colour bar, the notes, the readout, the chart and a menu over the pictures. The
// look is the page's theme (mapwidget.viz.theme.THEME). Names from files are set as text
// (textContent), never parsed as markup.
(function () {
  "use strict";

  function decode(b64, Type) {
    const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
    return new Type(bytes.buffer);
  }
  function element(tag, className, parent) {
    const e = document.createElement(tag);
    if (className) e.className = className;
    if (parent) parent.appendChild(e);
    return e;
  }
  function lines(box, texts, colour) {
    box.replaceChildren();
    for (const text of texts) {
      const line = element("div", "", box);
      line.textContent = text;
      if (colour) line.style.color = colour;
    }
  }
  function legend(box, entries) {
    for (const [text, colour] of entries) {
      const line = element("div", "", box);
      const swatch = element("span", "", line);
      swatch.textContent = "\u25a0 ";
      swatch.style.color = colour;
      line.appendChild(document.createTextNode(text));
    }
  }

  function viewer(THREE, root, data) {
    const theme = data.theme;
    const luts = {};
    for (const name in data.luts) luts[name] = decode(data.luts[name], Uint8Array);
    const [W, H] = data.canvas;
    // each shape is centred and scaled to radius 1: from this distance its bounding sphere fits the
    // canvas with a margin whichever way the orbit turns it (the narrower field of view decides);
    // the field of view, the first view and its distance are mapwidget.viz.camera's
    const FOV = data.camera.fov, half = (FOV / 2) * Math.PI / 180;
    const narrow = Math.atan(Math.tan(half) * Math.min(1, W / H));
    const fit = (data.camera.distance * Math.sin(half)) / Math.sin(narrow);
    const [elevation, azimuth] = data.camera.view.map((deg) => (deg * Math.PI) / 180);
    const orbit = { theta: azimuth, phi: Math.PI / 2 - elevation, dist: fit };
    // three.js r155+ lights physically: the theme's legacy intensities times π give the same light
    const light = (x) => x * Math.PI;
    // and, as pythreejs' three.js (r97) did, colours are drawn as given: no colour management,
    // no sRGB output (otherwise every colour shows paler here than in the live widget)
    THREE.ColorManagement.enabled = false;
    const grey = Math.round(255 * theme.placeholder);

    const title = document.getElementById("title");
    const notes = document.getElementById("notes");
    const row = document.getElementById("panes");
    const readout = document.getElementById("readout");
    const views = {};

    function makeView(shape) {
      const box = element("div", "view");
      const label = element("div", "label", box);
      label.id = "label-" + shape.id;
      const canvas = element("canvas", "", box);
      canvas.id = "canvas-" + shape.id;
      canvas.width = W; canvas.height = H;
      const renderer = new THREE.WebGLRenderer({ canvas: canvas, antialias: true, preserveDrawingBuffer: true });
      renderer.outputColorSpace = THREE.LinearSRGBColorSpace;
      renderer.setClearColor(new THREE.Color(theme.background), 1);
      const scene = new THREE.Scene();
      const geometry = new THREE.BufferGeometry();
      const positions = decode(shape.positions, Float32Array);
      geometry.setAttribute("position", new THREE.BufferAttribute(positions, 3));
      geometry.setAttribute("normal", new THREE.BufferAttribute(decode(shape.normals, Float32Array), 3));
      const colors = new THREE.BufferAttribute(new Uint8Array(3 * shape.n).fill(grey), 3, true);
      geometry.setAttribute("color", colors);
      geometry.setIndex(new THREE.BufferAttribute(decode(shape.index, Uint32Array), 1));
      const material = new THREE.MeshLambertMaterial({ vertexColors: true, side: THREE.DoubleSide });
      const mesh = new THREE.Mesh(geometry, material);
      scene.add(mesh);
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
      views[shape.id] = { renderer, scene, camera, colors, box, label, shape, mesh, material, positions, points, marker, faceted: null };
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
        orbit.dist = Math.min(5 * fit, Math.max(1.2, orbit.dist * (e.deltaY > 0 ? 1.1 : 0.9)));
        renderAll();
      }, { passive: false });
    }

    function renderAll() {
      for (const id in views) {
        const v = views[id];
        if (!v.box.isConnected) continue;
        v.camera.position.set(
          orbit.dist * Math.sin(orbit.phi) * Math.sin(orbit.theta),
          orbit.dist * Math.cos(orbit.phi),
          orbit.dist * Math.sin(orbit.phi) * Math.cos(orbit.theta)
        );
        v.camera.lookAt(0, 0, 0);
        v.renderer.render(v.scene, v.camera);
      }
      // how many times the page has drawn: what a test (or a script driving the page) waits on
      document.body.dataset.draws = String(Number(document.body.dataset.draws || 0) + 1);
    }

    function paint(v, pane) {
      if (pane.face_colors) {
        // one colour per face: a copy of the mesh with corners of its own, made on first use
        if (!v.faceted) {
          v.faceted = new THREE.Mesh(v.mesh.geometry.toNonIndexed(), v.material);
          v.scene.add(v.faceted);
        }
        const rgb = decode(pane.face_colors, Uint8Array), corner = v.faceted.geometry.getAttribute("color");
        for (let f = 0; f < rgb.length / 3; f++)
          for (let c = 0; c < 3; c++) for (let j = 0; j < 3; j++) corner.array[9 * f + 3 * c + j] = rgb[3 * f + j];
        corner.needsUpdate = true;
      } else {
        v.colors.array.set(decode(pane.colors, Uint8Array));
        v.colors.needsUpdate = true;
      }
      v.mesh.visible = !pane.face_colors;
      if (v.faceted) v.faceted.visible = !!pane.face_colors;
      const at = (i) => [v.positions[3 * i], v.positions[3 * i + 1], v.positions[3 * i + 2]];
      if (pane.marks.length) {
        const xyz = new Float32Array(pane.marks.flatMap(at));
        const rgb = new Float32Array(pane.mark_colors.flatMap((c) => new THREE.Color(c).toArray()));
        v.points.geometry.setAttribute("position", new THREE.BufferAttribute(xyz, 3));
        v.points.geometry.setAttribute("color", new THREE.BufferAttribute(rgb, 3));
      }
      v.points.visible = pane.marks.length > 0;
      v.marker.visible = pane.picked !== null && pane.picked !== undefined;
      if (v.marker.visible) v.marker.position.set(...at(pane.picked));
      v.label.textContent = pane.title + (pane.label ? " \u2014 " + pane.label : "");
    }

    function drawBar(bar) {
      const c = document.getElementById("colorbar");
      const g = c.getContext("2d");
      g.clearRect(0, 0, c.width, c.height);
      const scaled = bar.cmap !== undefined;
      c.style.visibility = scaled ? "visible" : "hidden";
      document.getElementById("lo").textContent = scaled ? bar.lo.toPrecision(3) : "";
      document.getElementById("hi").textContent = scaled ? bar.hi.toPrecision(3) : "";
      document.getElementById("barlabel").textContent = bar.label;
      if (!scaled) return;
      const lut = luts[bar.cmap];
      for (let x = 0; x < c.width; x++) {
        const j = 3 * Math.round((255 * x) / (c.width - 1));
        g.fillStyle = "rgb(" + lut[j] + "," + lut[j + 1] + "," + lut[j + 2] + ")";
        g.fillRect(x, 0, 1, c.height);
      }
    }

    const chartBox = element("div", "chart");
    const chartTitle = element("div", "label", chartBox);
    const chartCanvas = element("canvas", "", chartBox);
    chartCanvas.id = "chart"; chartCanvas.width = 360; chartCanvas.height = 260;

    function drawChart(chart) {
      chartBox.style.display = chart ? "" : "none";
      if (!chart) return;
      chartTitle.textContent = chart.title.replace("\n", " ");
      const s = chart.values, c = chartCanvas, g = c.getContext("2d");
      const pad = 34, w = c.width - pad - 8, h = c.height - pad - 8;
      const bars = chart.kind === "bars";
      const lo = bars ? 0 : Math.min(...s, 1) * 0.95, hi = Math.max(...s, 1) * 1.05;
      const X = (i) => pad + (s.length > 1 ? (w * i) / (s.length - 1) : w / 2);
      const Y = (v) => 8 + h - (h * (v - lo)) / (hi - lo);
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
      g.fillText(hi.toFixed(2), 2, 14); g.fillText(lo.toFixed(2), 2, 8 + h);
      g.fillText(chart.xlabel + ": " + (bars ? "0 .. " + (s.length - 1) : "1 .. " + s.length), pad, c.height - 6);
    }

    function show(i) {
      const pic = data.pictures[i];
      row.replaceChildren();
      const boxes = pic.panes.map((pane) => {
        const v = views[pane.shape];
        paint(v, pane);
        return v.box;
      });
      if (pic.columns.length) {
        for (const column of pic.columns) {
          const box = element("div", "column", row);
          element("b", "", box).textContent = column.name;
          lines(element("div", "notes", box), column.notes, theme.note);
          for (const p of column.panes) box.appendChild(boxes[p]);
          const text = element("div", "readout", box);
          legend(text, column.legend);
          for (const line of column.readout) element("div", "", text).textContent = line;
        }
      } else {
        for (const box of boxes) row.appendChild(box);
      }
      row.appendChild(chartBox);
      lines(notes, pic.notes, theme.note);
      readout.replaceChildren();
      legend(readout, pic.legend);
      for (const line of pic.readout) element("div", "", readout).textContent = line;
      drawBar(pic.bar);
      drawChart(pic.chart);
      renderAll();
    }

    title.textContent = data.title;
    document.title = data.title;
    data.shapes.forEach(makeView);
    const menu = document.getElementById("which");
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
    menu.addEventListener("change", () => show(Number(menu.value)));
    show(data.start);
  }

  viewer(THREE, document.body, JSON.parse(document.getElementById("data").textContent));
})();
