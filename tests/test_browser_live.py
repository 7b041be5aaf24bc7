"""The live view (issue #39) in a real browser: JupyterLab without pythreejs, Notebook 7, marimo.

- JupyterLab with pythreejs' front end disabled (a lab page config with
  ``"disabledExtensions": {"jupyter-threejs": true}``, the situation of every host
  that fetches front ends by name) and ``VSCODE_PID`` in the kernel's environment
  (what VS Code sets), so the ``"anywidget"`` renderer is detected;
- Notebook 7 with the live renderer selected (``MAPWIDGET_RENDERER=anywidget``);
- marimo (``marimo run``, headless), where an inspector that ends a cell shows its live view.

In each: both shapes draw on canvases in the output itself (no iframe), a trait set in the kernel
redraws both, a double click on the source reaches Python, nothing is fetched from outside the
server and the page reports no error of ours. Screenshots go to ``artifacts/ui/live-<host>/``.
marimo has a module of its own (tests/test_browser_marimo.py).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from helpers import (
    KERNEL_IDLE_JS,
    RUN_JS,
    centre_in_view,
    launch_chromium,
    png_array,
    require_chromium,
    session_cache,
    start_jupyter,
    stop_jupyter,
    wait_until,
)

pytestmark = pytest.mark.ui

ROOT = Path(__file__).resolve().parent.parent
ARTIFACTS = ROOT / "artifacts" / "ui"
CANVASES = ".mw-root canvas[data-shape]"
SETUP = (
    "import mapwidget as mw\n"
    "from mapwidget import datasets\n"
    "d = datasets.demo_pair(subdivisions=3)\n"
    "w = mw.MapInspector(d.source, d.target, d.map, k=20, k_max=30)\n"
    "print(mw.renderers.default)\n"
    "w"
)


#: What the front ends and the GL driver say on every page, widgets or not: not ours. Notebook 7.6
#: raises "Cannot read properties of undefined (reading 'schema')" on an empty notebook too
#: (tests/test_browser.py subtracts it as its baseline); the GL notes come from reading canvases back.
THEIRS = ("Failed to load resource", "GL Driver Message", "@lumino/coreutils", "reading 'schema'")


def _ours(message) -> bool:
    """A page error or console error that is not the front end's own or the GL driver's notes."""
    text = message if isinstance(message, str) else message.text
    return not any(theirs in text for theirs in THEIRS)


@pytest.fixture(scope="module", params=["lab", "notebook"])
def server(request, tmp_path_factory):
    """A Jupyter server with one notebook that makes an inspector, and the page with it run."""
    require_chromium()
    import nbformat
    from playwright.sync_api import sync_playwright

    front_end = request.param
    root = tmp_path_factory.mktemp(f"live-{front_end}")
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(SETUP)])
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nbformat.write(nb, root / "live.ipynb")
    if front_end == "lab":  # pythreejs cannot load; the kernel says it runs in VS Code
        env, disabled = {"VSCODE_PID": "4242"}, ("jupyter-threejs",)
    else:  # the live renderer chosen
        env, disabled = {"MAPWIDGET_RENDERER": "anywidget"}, ()
    proc, base = start_jupyter(root, front_end, session_cache(tmp_path_factory), env=env, disabled=disabled)
    out = ARTIFACTS / f"live-{front_end}"
    out.mkdir(parents=True, exist_ok=True)
    outside, errors = [], []
    url = f"{base}/lab/workspaces/live/tree/live.ipynb" if front_end == "lab" else f"{base}/notebooks/live.ipynb"
    with sync_playwright() as p:
        browser = launch_chromium(p)
        page = browser.new_page(viewport={"width": 1400, "height": 1500})
        page.on("pageerror", lambda e: errors.append(f"pageerror: {e}") if _ours(str(e)) else None)
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" and _ours(m) else None)

        def only_the_server(route):
            if route.request.url.startswith(base):
                route.continue_()
            else:  # nothing from outside: anything else is refused and recorded
                outside.append(route.request.url)
                route.abort()

        page.route("**/*", only_the_server)
        page.goto(url)
        page.wait_for_function(KERNEL_IDLE_JS, timeout=120_000)
        page.evaluate("() => window.jupyterapp.commands.execute('notebook:run-all-cells')")
        page.wait_for_function(f"() => document.querySelectorAll('{CANVASES}').length >= 2", timeout=180_000)
        page.wait_for_function(KERNEL_IDLE_JS, timeout=180_000)
        yield front_end, page, out, errors, outside
        browser.close()
    stop_jupyter(proc)


def _shots(page, out, tag):
    canvases = page.locator(CANVASES)
    shots = []
    for i, side in enumerate(("source", "target")):
        centre_in_view(canvases.nth(i))
        shots.append(png_array(canvases.nth(i).screenshot(path=str(out / f"{tag}-{side}.png"))))
    return shots


def _drawn(shot):
    """Share of the canvas that is not background (taken from its corners)."""
    corners = np.array([shot[3, 3], shot[3, -4], shot[-4, 3], shot[-4, -4]])
    return (np.abs(shot - np.median(corners, axis=0)).sum(axis=2) > 30).mean()


def test_both_shapes_draw_in_the_output_itself(server):
    front_end, page, out, errors, outside = server
    output = page.locator(".jp-OutputArea-output").filter(has=page.locator(CANVASES))
    assert output.count() == 1 and output.locator("iframe").count() == 0  # drawn in the output, not a page
    assert "anywidget" in page.locator(".jp-OutputArea-output").first.inner_text()  # the renderer in use
    for shot in _shots(page, out, "initial"):
        assert shot.std() > 10 and 0.05 < _drawn(shot) < 0.9, "a live canvas is blank or not framed"
    page.screenshot(path=str(out / "page.png"), full_page=True)
    text = output.inner_text()
    assert "w1 on N and w1∘T on M, one scale" in text and "s1 = " in text  # the bar and readout, as text
    assert errors == [] and outside == [], (errors, outside)


def test_a_trait_set_in_the_kernel_changes_both_canvases(server):
    _, page, out, errors, outside = server
    before = _shots(page, out, "before-index")
    page.evaluate(RUN_JS, "w.index = 3")

    def changed():
        shots = _shots(page, out, "index-3")
        return shots if all(np.abs(a - b).mean() > 0.5 for a, b in zip(shots, before)) else None

    wait_until(changed, timeout=60, what="both live canvases to show indicator 3", pause=page.wait_for_timeout)
    assert "s3 = " in page.locator(".mw-readout").first.inner_text()
    assert errors == [] and outside == [], (errors, outside)


def test_a_double_click_on_the_source_sets_selected_vertex(server):
    _, page, out, errors, outside = server
    canvas = page.locator(CANVASES).first
    shot = _shots(page, out, "before-pick")[0]
    corners = np.array([shot[3, 3], shot[3, -4], shot[-4, 3], shot[-4, -4]])
    ys, xs = np.nonzero(np.abs(shot - np.median(corners, axis=0)).sum(axis=2) > 30)
    box = canvas.bounding_box()
    scale = box["width"] / shot.shape[1]
    k = len(xs) // 2
    canvas.dblclick(position={"x": xs[k] * scale, "y": ys[k] * scale})
    picked = wait_until(
        lambda: page.evaluate(RUN_JS, "print(w.selected_vertex)").strip() not in ("", "None") or None,
        timeout=30,
        what="the double click to reach the kernel",
        pause=page.wait_for_timeout,
    )
    vertex = int(page.evaluate(RUN_JS, "print(w.selected_vertex)"))
    assert picked and 0 <= vertex < 2562
    # the vertex set in the kernel is marked in the view, and its readout says where it goes
    page.wait_for_function("() => document.body.innerText.includes('vertex x = ')", timeout=30_000)
    page.evaluate(RUN_JS, "w.selected_vertex = 7")
    page.wait_for_function("() => document.body.innerText.includes('vertex x = 7 on M')", timeout=30_000)
    page.screenshot(path=str(out / "picked.png"), full_page=True)
    assert errors == [] and outside == [], (errors, outside)
