"""From a trait change in the kernel to the redrawn canvases: the live view against pythreejs.

In one JupyterLab page (headless Chromium, as the browser tests run it), one notebook makes two
inspectors of the same pair, one drawing through pythreejs (the ``"widget"`` renderer) and one
through the live view (``"anywidget"``), on the 52,565-vertex david pair (``large/david0`` ->
``large/david6``, the identity map) and on the generated demo pair. For each, in turn, the
kernel is told ``ins.index = i`` (a Jupyter execute request from the page) and the clock runs
until both of that inspector's canvases show the new indicator (element screenshots, polled: the
figures include one poll, about the time of a screenshot, printed as the resolution). Also the
bytes the kernel sends for one index change (buffers and JSON, counted where ipywidgets hands
them to the comm).

    python benchmarks/live_update.py [--repeats 7] [--pairs demo david]

Needs what the browser tests need (``pip install -e ".[test]"``, Debian's chromium) and, for the
david pair, ``$MAPWIDGET_DATA``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))

from helpers import KERNEL_IDLE_JS, RUN_JS, launch_chromium, start_jupyter, stop_jupyter  # noqa: E402

#: In the page: send ``code`` to the kernel, then, frame by frame, look at the canvases until every
#: one of them differs from how it looked before; the milliseconds that took.
TIMED_JS = """async ([code, ids]) => {
    const canvases = ids.map((i) => document.querySelectorAll("canvas[data-bench]")[i]);
    const small = document.createElement("canvas");
    small.width = 120; small.height = 108;
    const g = small.getContext("2d", { willReadFrequently: true });
    const look = (c) => { g.drawImage(c, 0, 0, 120, 108); return g.getImageData(0, 0, 120, 108).data; };
    const differs = (a, b) => { let d = 0; for (let i = 0; i < a.length; i += 4) d += Math.abs(a[i] - b[i]) + Math.abs(a[i + 1] - b[i + 1]) + Math.abs(a[i + 2] - b[i + 2]); return d / (a.length / 4) > 0.5; };
    const before = canvases.map(look);
    const kernel = window.jupyterapp.shell.currentWidget.sessionContext.session.kernel;
    const start = performance.now();
    kernel.requestExecute({ code });
    while (true) {
        await new Promise((done) => requestAnimationFrame(done));
        if (canvases.every((c, i) => differs(look(c), before[i]))) return performance.now() - start;
        if (performance.now() - start > 30000) return -1;
    }
}"""


SETUP = {
    "demo": "from mapwidget import datasets\nd = datasets.demo_pair()\nM, N, t = d.source, d.target, d.map\n",
    "david": (
        "import numpy as np, os\n"
        "data = os.environ['MAPWIDGET_DATA']\n"
        "M = mw.load_shape(data + '/large/david0.off')\nN = mw.load_shape(data + '/large/david6.off')\n"
        "t = np.arange(M.n_vertices)\n"
    ),
}
SPY = """
import ipywidgets, json
_sent = [0]
_orig = ipywidgets.Widget._send
def _spy(widget, msg, buffers=None):
    _sent[0] += len(json.dumps(msg, default=str)) + sum(memoryview(b).nbytes for b in (buffers or []))
    return _orig(widget, msg, buffers)
ipywidgets.Widget._send = _spy
"""


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--pairs", nargs="+", default=["demo", "david"], choices=list(SETUP))
    args = ap.parse_args()
    import nbformat
    from playwright.sync_api import sync_playwright

    root = Path(tempfile.mkdtemp(prefix="mapwidget-live-bench-"))
    cells = ["import mapwidget as mw\n" + SPY]
    for pair in args.pairs:
        make = "mw.MapInspector(M, N, t, k=30, k_max=30" + (", k_source=300)" if pair == "david" else ")")
        cells.append(SETUP[pair] + f"mw.renderers.default = 'widget'\n{pair}_widget = {make}\n{pair}_widget")
        cells.append(f"mw.renderers.default = 'anywidget'\n{pair}_live = {make}\n{pair}_live")
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(c) for c in cells])
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nbformat.write(nb, root / "bench.ipynb")
    proc, base = start_jupyter(root, "lab", root / "cache")
    results = {}
    try:
        with sync_playwright() as p:
            browser = launch_chromium(p)
            page = browser.new_page(viewport={"width": 1400, "height": 1600})
            page.goto(f"{base}/lab/workspaces/bench/tree/bench.ipynb")
            page.wait_for_function(KERNEL_IDLE_JS, timeout=120_000)
            page.evaluate("() => window.jupyterapp.commands.execute('notebook:run-all-cells')")
            page.wait_for_function(
                f"() => document.querySelectorAll('.jupyter-widgets canvas').length >= {4 * len(args.pairs)}",
                timeout=900_000,
            )
            page.wait_for_function(KERNEL_IDLE_JS, timeout=900_000)
            page.wait_for_timeout(2000)
            outputs = page.locator(".jp-OutputArea-output").filter(has=page.locator("canvas"))
            # the floor under every figure: a request the kernel answers at once, and its reply
            results["round_trip_ms"] = statistics.median(
                page.evaluate(
                    """async () => { const k = window.jupyterapp.shell.currentWidget.sessionContext.session.kernel;
                    const s = performance.now(); await k.requestExecute({ code: "pass" }).done; return performance.now() - s; }"""
                )
                for _ in range(7)
            )
            marked = 0
            for n, pair in enumerate(args.pairs):
                for m, kind in enumerate(("widget", "live")):
                    output = outputs.nth(2 * n + m)
                    selector = "canvas[data-shape]" if kind == "live" else "canvas"
                    ids = []
                    for i in range(2):
                        output.locator(selector).nth(i).evaluate("(c) => c.setAttribute('data-bench', '1')")
                        ids.append(marked)
                        marked += 1
                    output.locator(selector).first.scroll_into_view_if_needed()
                    name = f"{pair}_{kind}"
                    times, sent = [], []
                    for r in range(args.repeats):
                        page.evaluate(RUN_JS, "_sent[0] = 0")
                        ms = page.evaluate(TIMED_JS, [f"{name}.index = {2 + r % 5}", ids])
                        if ms < 0:
                            raise RuntimeError(f"{name}: the canvases did not change in 30 s")
                        times.append(ms)
                        page.wait_for_function(KERNEL_IDLE_JS, timeout=60_000)
                        sent.append(int(page.evaluate(RUN_JS, "print(_sent[0])")))
                    results[name] = {"ms": times, "bytes": sent}
                    if kind == "live":  # how much of it is drawing: both canvases drawn again, read back
                        results[name]["draw_ms"] = output.locator(".mw-root").first.evaluate(
                            """(root) => { const t = []; const g = document.createElement("canvas").getContext("2d");
                            for (let i = 0; i < 5; i++) { const s = performance.now(); root.__mapwidget.render();
                            for (const c of root.querySelectorAll("canvas[data-shape]")) g.drawImage(c, 0, 0, 1, 1);
                            g.getImageData(0, 0, 1, 1); t.push(performance.now() - s); }
                            return t.sort((a, b) => a - b)[2]; }"""
                        )
            browser.close()
    finally:
        stop_jupyter(proc)
    print(f"# {time.strftime('%Y-%m-%d')} on {os.cpu_count()} cores, JupyterLab in headless Chromium (SwiftShader)")
    print(f"kernel round trip of an empty request: median {results['round_trip_ms']:.0f} ms")
    for pair in args.pairs:
        w, live = results[f"{pair}_widget"], results[f"{pair}_live"]
        for kind, r in (("pythreejs", w), ("live view", live)):
            print(
                f"{pair:6s} {kind:10s}: index change to redrawn canvases median {statistics.median(r['ms']):7.0f} ms "
                f"(min {min(r['ms']):.0f}, max {max(r['ms']):.0f}), {statistics.median(r['bytes']) / 1e3:8.1f} kB sent"
            )
        print(f"{pair:6s} live view: drawing both canvases alone takes {live['draw_ms']:.0f} ms (median of 5)")
        ratio = statistics.median(live["ms"]) / statistics.median(w["ms"])
        print(
            f"{pair:6s} live view / pythreejs: time {ratio:.2f}x, bytes {statistics.median(live['bytes']) / statistics.median(w['bytes']):.2f}x"
        )
    print(json.dumps(results))


if __name__ == "__main__":
    main()
