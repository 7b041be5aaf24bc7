"""inspector.save_html: one offline file, tested in headless Chromium from file:// with the network blocked."""

from __future__ import annotations

import shutil
import subprocess
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

import mapwidget as mw
from mapwidget import datasets

from helpers import PIXELS, launch_chromium, require_chromium, wait_for_draw

NAME = "<img src=x onerror=alert(1)>"


# pixels of a canvas's outermost two rows and columns that are not background: a shape cut by the frame
EDGE = """(id) => {
  const c = document.getElementById(id), t = document.createElement("canvas");
  t.width = c.width; t.height = c.height;
  const g = t.getContext("2d"); g.drawImage(c, 0, 0);
  const d = g.getImageData(0, 0, t.width, t.height).data;
  let n = 0;
  for (let y = 0; y < t.height; y++) for (let x = 0; x < t.width; x++) {
    if (x > 1 && y > 1 && x < t.width - 2 && y < t.height - 2) continue;
    const i = 4 * (y * t.width + x);
    if (Math.abs(d[i] - 233) + Math.abs(d[i + 1] - 235) + Math.abs(d[i + 2] - 239) > 30) n++;
  }
  return n;
}"""


@pytest.fixture(scope="module")
def page_file(tmp_path_factory):
    d = datasets.demo_pair(subdivisions=3)
    source = mw.Shape(d.source.vertices, d.source.faces, name=NAME)
    analysis = mw.analyze_map(source, d.target, d.map, k=20)
    path = tmp_path_factory.mktemp("html") / "inspector.html"
    mw.save_html(analysis, path)
    return path, analysis


def test_the_page_is_self_contained(page_file):
    path, analysis = page_file
    text = path.read_text()
    assert (
        "http://" not in text.replace("http://www.w3.org", "")
        and "https://" not in text.split('<script type="module">')[0]
    )
    assert "<img" not in text.split("<script")[0]  # the name is data, not markup
    assert text.count("<script") == 2 and "THREE" in text  # the data, and the viewer module (three.js inlined)
    # the vendored library ships with its licence
    vendor = Path(mw.viz.html.__file__).parent / "vendor"
    assert "MIT License" in (vendor / "LICENSE-three.txt").read_text()
    with pytest.raises(ValueError, match="does not exist"):
        mw.save_html(analysis, path.parent / "missing" / "x.html")


def _page_said(message):
    """An error or warning of the page itself. The GL driver's performance notes are left out:
    reading a WebGL canvas back into a 2D one (this test's :data:`helpers.PIXELS`) stalls a
    software-composited browser (helpers.launch_chromium) and says so, whatever the page does."""
    if message.type not in ("error", "warning"):
        return False
    return not (message.text.startswith("[.WebGL-") and "GL Driver Message (OpenGL, Performance" in message.text)


@pytest.mark.ui
def test_the_page_works_offline_in_chromium(page_file):
    require_chromium()
    from playwright.sync_api import sync_playwright

    path, analysis = page_file
    with sync_playwright() as p:
        browser = launch_chromium(p)
        context = browser.new_context()
        outside = []

        def block(route):
            if route.request.url.startswith("file://"):
                route.continue_()
            else:  # no network at all: anything else is refused and recorded
                outside.append(route.request.url)
                route.abort()

        context.route("**/*", block)
        page = context.new_page()
        errors, dialogs, console_errors = [], [], []
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.on("dialog", lambda dialog: (dialogs.append(dialog.message), dialog.dismiss()))
        page.on("console", lambda m: console_errors.append(m.text) if _page_said(m) else None)
        page.goto(path.as_uri())
        draws = wait_for_draw(page)
        source, target = page.evaluate(PIXELS, "canvas-source"), page.evaluate(PIXELS, "canvas-target")
        assert source[0] > 0.03 and target[0] > 0.03, (source, target)  # both shapes are drawn
        # the menu holds the top and bottom indicators with their singular values
        labels = page.eval_on_selector_all("#which option", "els => els.map(e => e.textContent)")
        s = analysis.singular_values
        assert labels[0] == f"stretch: #1, s = {s[0]:.3f}" and labels[5] == f"shrink: #20, s = {s[-1]:.3f}"
        page.select_option("#which", "5")
        draws = wait_for_draw(page, draws)
        after = page.evaluate(PIXELS, "canvas-source")
        assert after[1] != source[1]  # the control changed the colours
        assert "Φ_M U20" in page.text_content("#barlabel")  # the shrink end is labelled as such
        page.select_option("#which", label="global view (XYZ colour transfer)")
        draws = wait_for_draw(page, draws)
        global_view = page.evaluate(PIXELS, "canvas-source")
        assert global_view[1] != after[1]
        assert "global view" in page.text_content("#barlabel")
        # the texture: checks drawn one colour per face, on both shapes
        page.select_option("#which", label="texture")
        draws = wait_for_draw(page, draws)
        texture = page.evaluate(PIXELS, "canvas-source")
        assert texture[1] != global_view[1] and texture[0] > 0.03
        assert "texture transfer" in page.text_content("#barlabel")
        # one orbit turns both cameras
        box = page.locator("#canvas-source").bounding_box()
        before_drag = page.evaluate(PIXELS, "canvas-target")[1]
        page.mouse.move(box["x"] + 200, box["y"] + 190)
        page.mouse.down()
        page.mouse.move(box["x"] + 280, box["y"] + 190, steps=5)
        page.mouse.up()
        draws = wait_for_draw(page, draws)
        assert page.evaluate(PIXELS, "canvas-target")[1] != before_drag
        # framed: no shape touches its canvas's edge, whichever way the orbit turns it (the
        # creature is long: the tail and the head left the frame before)
        for step in range(6):
            for canvas in ("canvas-source", "canvas-target"):
                assert page.evaluate(EDGE, canvas) == 0, (step, canvas)
            page.mouse.move(box["x"] + 200, box["y"] + 190)
            page.mouse.down()
            page.mouse.move(box["x"] + 260, box["y"] + 150, steps=3)
            page.mouse.up()
            draws = wait_for_draw(page, draws)
        assert NAME in page.text_content("#title") and page.locator("img").count() == 0
        browser.close()
    assert errors == [] and dialogs == [] and console_errors == [] and outside == []


def test_inspector_save_html_starts_at_its_view(tmp_path):
    pytest.importorskip("pythreejs")
    d = datasets.demo_pair(subdivisions=2)
    ins = mw.MapInspector(d.source, d.target, d.map, k=10, k_max=20)
    ins.end = "shrink"
    ins.cmap = "viridis"
    ins.save_html(tmp_path / "view.html")
    text = (tmp_path / "view.html").read_text()
    data = text.split('<script type="application/json" id="data">')[1].split("</script>")[0]
    import json

    payload = json.loads(data)
    shown = payload["pictures"][payload["start"]]
    assert shown["bar"]["cmap"] == "viridis" and "viridis" in payload["luts"]
    assert shown["chart"]["selected"] == ins.analysis.k - 1
    assert np.allclose(shown["chart"]["values"], ins.analysis.singular_values)
    # the inspector's page carries its other views too
    assert {"global view (XYZ colour transfer)", "regions", "score"} <= {p["title"] for p in payload["pictures"]}


def test_the_viewer_script_is_valid_javascript():
    """``viewer.js`` (shipped beside the module, inlined in every page) parses: ``node --check``."""
    node = shutil.which("node")
    if node is None:
        pytest.fail("node is missing: scripts/test.sh installs Debian's nodejs")
    script = resources.files("mapwidget.viz") / "viewer.js"
    done = subprocess.run([node, "--check", str(script)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


# a browser where WebGL is off: every canvas refuses a WebGL context
REFUSE_WEBGL = """const get = HTMLCanvasElement.prototype.getContext;
HTMLCanvasElement.prototype.getContext = function (kind, ...rest) {
  return /webgl/.test(kind) ? null : get.call(this, kind, ...rest);
};"""
FIGURE_DRAWS = "() => [...document.querySelectorAll('.mw-figure')].map(r => Number(r.dataset.draws || 0))"


@pytest.mark.ui
@pytest.mark.parametrize("webgl", [True, False], ids=["webgl", "no-webgl"])
def test_a_page_of_two_figures_draws_each_with_one_viewer(tmp_path, webgl):
    """Two inspectors' figures (mw.renderers.offline_page) on one page: the viewer, loaded once,
    draws each in place of its PNG, and each figure's menu switches that figure alone. Without
    WebGL each figure keeps its PNG."""
    pytest.importorskip("pythreejs")
    require_chromium()
    from playwright.sync_api import sync_playwright

    d = datasets.demo_pair(subdivisions=3)
    source = mw.Shape(d.source.vertices, d.source.faces, name=NAME)
    first = mw.MapInspector(source, d.target, d.map, k=10)
    second = mw.MapInspector(d.source, d.target, np.arange(d.source.n_vertices), k=10)
    refuse = "" if webgl else f"<script>{REFUSE_WEBGL}</script>"
    path = tmp_path / "figures.html"
    path.write_text(
        f"<!DOCTYPE html><html><head><meta charset='utf-8'>{refuse}</head><body><p>text</p>"
        f"{first.figure_html()}<p>between</p>{second.figure_html()}{mw.viz.html.figures_script()}</body></html>",
        encoding="utf-8",
    )
    with sync_playwright() as p:
        browser = launch_chromium(p)
        page = browser.new_page(viewport={"width": 1000, "height": 900})
        errors, dialogs = [], []
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.on("dialog", lambda dialog: (dialogs.append(dialog.message), dialog.dismiss()))
        page.goto(path.as_uri())
        page.wait_for_function("() => document.querySelectorAll('.mapwidget-figure[data-mounted]').length === 2")
        if not webgl:
            assert page.locator(".mw-figure").count() == 0
            shown = page.eval_on_selector_all("img.mw-fallback", "els => els.map(i => !i.hidden && i.naturalWidth > 0)")
            assert shown == [True, True]
            browser.close()
            assert errors == [] and dialogs == []
            return
        page.wait_for_function(f"() => ({FIGURE_DRAWS})().length === 2 && ({FIGURE_DRAWS})().every(n => n > 0)")
        assert page.eval_on_selector_all("img.mw-fallback", "els => els.map(i => i.hidden)") == [True, True]
        # no element ids: two figures on one page must not share them
        assert page.evaluate("() => document.querySelectorAll('.mapwidget-figure [id]').length") == 0
        assert NAME in page.locator(".mw-figure").first.text_content()
        draws = page.evaluate(FIGURE_DRAWS)
        page.locator(".mw-figure").nth(1).locator("select").select_option(index=3)
        page.wait_for_function(f"() => ({FIGURE_DRAWS})()[1] > {draws[1]}")
        assert page.evaluate(FIGURE_DRAWS)[0] == draws[0]  # the other figure did not redraw
        browser.close()
    assert errors == [] and dialogs == []
